"""What decides a cube's content: a normalised config's fingerprint, its differences from another one,
and its JSON."""

from __future__ import annotations

import hashlib
import json

import numpy as np

from .. import parameters
from .grid import _axis_values

__all__ = ["canonical_json", "config_differences", "config_fingerprint"]

# Keys of the normalised config that do not change a cube's content, so resuming with them changed is fine.
_COSMETIC = ("name", "description")


def config_fingerprint(config: dict) -> str:
    """A hash of everything in a normalised config that decides a cube's content (not name or description)."""
    return hashlib.sha256(_canonical(config).encode()).hexdigest()[:16]


def config_differences(a: dict, b: dict) -> list[str]:
    """Key paths at which two normalised configs differ in content (ignoring name and description)."""
    out: list[str] = []

    def walk(x, y, path):
        if isinstance(x, dict) and isinstance(y, dict):
            for key in sorted(set(x) | set(y)):
                walk(x.get(key), y.get(key), f"{path}.{key}" if path else key)
        elif _jsonable(x) != _jsonable(y):
            out.append(path)

    walk(_content(a), _content(b), "")
    return out


def _jsonable(value):
    if isinstance(value, dict):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    if isinstance(value, (bool, str)) or value is None:
        return value
    if isinstance(value, (int, np.integer)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        return float(value)
    return str(value)


def _defaults_left_out() -> dict:
    """Top-level keys a config may omit, with their defaults: given at the default they simulate the same
    cube as when absent (leading_edge: clamped), so they are left out of the content and a config written
    before the key existed keeps its fingerprint (its cube resumes)."""
    return {p.name: p.default for p in parameters.placed("top") if not p.in_config_required}


def _content(config: dict) -> dict:
    out = {k: v for k, v in config.items() if k not in _COSMETIC and not k.startswith("_")}
    for key, default in _defaults_left_out().items():
        if key in out and out[key] == default:
            del out[key]
    if isinstance(out.get("grid"), dict):
        # Compare what is simulated, not how it was written: [1, 2] and {start: 1, stop: 2, num: 2} agree.
        out["grid"] = {
            # In the order written, as before axes were sorted: the fingerprints of existing cubes stand.
            k: v if v == "same" else _hashed_values(v)
            for k, v in out["grid"].items()
        }
    return out


#: significant digits at which a log-spaced axis's values are compared and hashed (see _hashed_values)
LOG_AXIS_DIGITS = 10


def _hashed_values(spec) -> list[float]:
    """An axis's values as the fingerprint sees them. A log-spaced range is computed by numpy's log10 and
    power, whose last bits depend on the CPU and the numpy version (its SIMD code): the same config gave
    other fingerprints on another machine, and its cube was refused on resume. Those values are taken at
    ``LOG_AXIS_DIGITS`` significant digits; lists and linear ranges (plain arithmetic) stay exact, so their
    fingerprints are those of earlier versions."""
    values = [float(x) for x in _axis_values(spec)]
    if isinstance(spec, dict) and spec.get("spacing", "linear") == "log":
        return [float(f"{x:.{LOG_AXIS_DIGITS}g}") for x in values]
    return values


def _canonical(config: dict) -> str:
    return json.dumps(_jsonable(_content(config)), sort_keys=True, separators=(",", ":"))


def canonical_json(config: dict) -> str:
    """The normalised config as sorted JSON (private keys dropped); stored in the cube's attributes."""
    return json.dumps(_jsonable({k: v for k, v in config.items() if not k.startswith("_")}), sort_keys=True)
