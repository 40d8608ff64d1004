"""How a sweep config's problems read: a JSON Schema error turned into ``"key.path: what is wrong"``."""

from __future__ import annotations

import difflib
from typing import Any

import jsonschema

__all__ = ["describe", "key_path", "show"]


def key_path(parts) -> str:
    text = ""
    for part in parts:
        text += f"[{part}]" if isinstance(part, int) else (f".{part}" if text else str(part))
    return text or "config"


def show(value: Any) -> str:
    if isinstance(value, str):
        return repr(value)
    if value is None:
        return "nothing (null)"
    if isinstance(value, bool):
        return str(value).lower()
    if isinstance(value, dict):
        return "a mapping"
    if isinstance(value, list):
        return "a list"
    return repr(value)


_TYPE_WORDS = {
    "integer": "an integer",
    "number": "a number",
    "string": "a string",
    "boolean": "true or false",
    "object": "a mapping",
    "array": "a list",
}


def _type_words(types) -> str:
    types = [types] if isinstance(types, str) else list(types)
    return " or ".join(_TYPE_WORDS.get(t, t) for t in types)


def describe(error: jsonschema.ValidationError) -> list[str]:
    parts = list(error.absolute_path)
    path = key_path(parts)
    value, kind, arg, sch = error.instance, error.validator, error.validator_value, error.schema
    if kind == "additionalProperties":
        allowed = sorted(sch.get("properties", {}))
        out = []
        for key in sorted(set(value) - set(allowed), key=str):
            near = difflib.get_close_matches(str(key), allowed, n=1)
            hint = f"; did you mean {near[0]!r}?" if near else f"; allowed: {', '.join(allowed)}"
            out.append(f"{key_path([*parts, key])}: unknown key{hint}")
        return out
    if kind == "required":
        missing = [k for k in arg if k not in value]
        return [f"{key_path([*parts, k])}: required key is missing" for k in missing]
    if kind == "type":
        return [f"{path}: must be {_type_words(arg)}, got {show(value)}"]
    if kind == "enum":
        return [f"{path}: must be one of {', '.join(map(str, arg))}; got {show(value)}"]
    if kind == "const":
        return [
            f"{path}: must be {arg!r} or an axis (a list, a start/stop/num range or a number); "
            f"got {show(value)}"
        ]
    if kind == "minimum":
        if sch.get("type") == "integer" and arg == 1:
            return [f"{path}: must be a positive integer, got {show(value)}"]
        return [f"{path}: must be at least {arg}, got {show(value)}"]
    if kind == "exclusiveMinimum":
        return [f"{path}: must be greater than {arg}, got {show(value)}"]
    if kind == "minItems":
        return [f"{path}: must not be empty"]
    if kind == "uniqueItems":
        return [f"{path}: must not repeat an entry, got {value}"]
    if kind == "pattern":
        return [
            f"{path}: must be letters, digits, '_', '-' or '.', starting with a letter or digit; "
            f"got {show(value)}"
        ]
    return [f"{path}: {error.message}"]
