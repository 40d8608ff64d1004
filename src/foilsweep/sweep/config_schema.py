"""The JSON Schema of a sweep config: the shipped file, whose parameter parts are written from the
declaration in :mod:`foilsweep.parameters` (grid axes, top-level keys, ``numerics``).

``python -m foilsweep.sweep.config_schema`` rewrites ``config.schema.json`` from the declaration; a test
fails when the shipped file and the declaration disagree.
"""

from __future__ import annotations

import copy
import json
from functools import cache
from importlib import resources
from pathlib import Path

from .. import parameters

__all__ = ["build_schema", "schema", "shipped_schema", "write_schema"]

SCHEMA_FILE = "config.schema.json"


def shipped_schema() -> dict:
    """The schema file as shipped in the package, as it is on disk."""
    text = resources.files("foilsweep.sweep").joinpath(SCHEMA_FILE).read_text(encoding="utf-8")
    return json.loads(text)


@cache
def schema() -> dict:
    """The JSON Schema of a sweep config (``foilsweep/sweep/config.schema.json``, shipped in the package),
    its parameter parts from the declaration."""
    return build_schema(shipped_schema())


def _json_number(value):
    # 0 rather than 0.0, so that a message reads "must be at least 0"
    return int(value) if float(value).is_integer() else value


def _bounds(p: parameters.Parameter) -> dict:
    if (p.config_type or p.type) is int:
        low, high = p.integer_bounds()
        return {k: v for k, v in (("minimum", low), ("maximum", high)) if v is not None}
    out = {}
    if p.minimum is not None:
        out["exclusiveMinimum" if p.exclusive_minimum else "minimum"] = _json_number(p.minimum)
    if p.maximum is not None:
        out["exclusiveMaximum" if p.exclusive_maximum else "maximum"] = _json_number(p.maximum)
    return out


def fragment(p: parameters.Parameter) -> dict:
    """The schema of one parameter where a config holds it."""
    description = p.meaning + ("" if p.units == "1" else f" ({p.units})")
    if p.where == "grid":
        if p.same_as is None:
            return {"description": description, "$ref": "#/$defs/axis"}
        return {
            "description": f"{description}. same: {p.name} = {p.same_as} at every point (a coordinate along "
            f"{p.same_as}, not a dimension); or an axis.",
            "type": ["array", "object", "number", "string"],
            "if": {"type": "string"},
            "then": {"const": "same"},
            "else": {"$ref": "#/$defs/axis"},
        }
    if p.choices:
        return {"description": description, "enum": list(p.choices)}
    kind = {int: "integer", float: "number", str: "string"}[p.config_type or p.type]
    return {"description": description, "type": kind, **_bounds(p)}


def _merged(properties: dict, declared: list[parameters.Parameter]) -> dict:
    """``properties`` with each declared parameter's entry written in place, new ones added at the end."""
    out = {}
    names = {p.name: p for p in declared}
    for key, value in properties.items():
        out[key] = fragment(names[key]) if key in names else value
    for p in declared:
        if p.name not in out:
            out[p.name] = fragment(p)
    return out


def _required(properties: dict, declared: list[parameters.Parameter], before: list[str]) -> list[str]:
    names = {p.name: p for p in declared}
    keep = [k for k in before if k not in names]
    return [k for k in properties if k in keep or (k in names and names[k].in_config_required)]


def build_schema(base: dict, declared: list[parameters.Parameter] | None = None) -> dict:
    """``base`` (the shipped schema) with every parameter's part written from the declaration."""
    declared = list(parameters.declared() if declared is None else declared)
    out = copy.deepcopy(base)
    props = out["properties"]
    grid = [p for p in declared if p.where == "grid"]
    top = [p for p in declared if p.where == "top"]
    numerics = [p for p in declared if p.where == "numerics"]
    props["grid"]["properties"] = _merged(props["grid"]["properties"], grid)
    props["grid"]["required"] = [p.name for p in grid if p.in_config_required]
    props["numerics"]["properties"] = _merged(props["numerics"]["properties"], numerics)
    props["continuation"]["properties"]["axis"] = {"enum": [p.name for p in grid]}
    out["properties"] = props = _merged(props, top)
    out["required"] = _required(props, top, base.get("required", []))
    return out


def write_schema(path: str | Path | None = None) -> Path:
    """Rewrite the schema file (the package's own by default) from the declaration; returns its path."""
    path = Path(path) if path is not None else Path(__file__).with_name(SCHEMA_FILE)
    base = json.loads(path.read_text(encoding="utf-8"))
    path.write_text(json.dumps(build_schema(base), indent=2, ensure_ascii=False) + "\n", encoding="utf-8")
    return path


if __name__ == "__main__":
    print(write_schema())
