"""Sweep configs: load YAML, validate (the JSON Schema, then what it cannot express), fill in defaults.

The grid (:mod:`.grid`), the fingerprint (:mod:`.fingerprint`), the schema (:mod:`.config_schema`), the
wording of problems (:mod:`.wording`) and the semantic checks (:mod:`.checks`) live beside this module;
every parameter's bounds and defaults come from :mod:`foilsweep.parameters`.
"""

from __future__ import annotations

import copy
from pathlib import Path
from typing import Any

import jsonschema
import yaml

from .. import parameters
from ..parameters import default_save_every, numerics_problems
from ..settle import SETTLE_DEFAULTS
from .checks import semantic_problems
from .config_schema import schema

# The grid, the fingerprint, the schema and the wording of problems live in modules of their own; every name
# that was importable from here still is (run.py reads _jsonable, older tests _axis_values).
from .fingerprint import _jsonable, canonical_json, config_differences, config_fingerprint  # noqa: F401
from .grid import Chains, Grid, Point, _axis_values, axis_values, expand_grid, reorder_grid  # noqa: F401
from .wording import describe, show

__all__ = [
    "Chains",
    "ConfigError",
    "Grid",
    "Point",
    "axis_values",
    "canonical_json",
    "config_differences",
    "config_fingerprint",
    "default_save_every",
    "expand_grid",
    "load_config",
    "normalize_config",
    "reorder_grid",
    "schema",
    "validate_config",
]

SWEPT = tuple(p.name for p in parameters.placed("grid"))
DEFAULT_STORE = {"shapes": True, "tip": True, "spectrum": True, "phases": 10, "f_max": 5.0}
DEFAULT_PERIODICITY = {"max_period": 20, "rtol": 1e-3}
#: the settle keys a sweep sets (window, max_period and class_rtol come from its window and periodicity)
DEFAULT_SETTLE = {k: SETTLE_DEFAULTS[k] for k in ("rtol", "drift", "fit", "min_periods")}
#: what a config's ``dynamics: {}`` means (foilsweep.dynamics; a config without the key computes none)
DEFAULT_DYNAMICS = {"lyapunov": False, "lyapunov_periods": 50, "floquet": False}
DEFAULT_DIRECTIONS = ["forward", "backward"]


class ConfigError(ValueError):
    """An invalid sweep config. ``problems`` lists every problem as ``"key.path: what is wrong"``."""

    def __init__(self, problems: list[str], source: str | None = None):
        self.problems = list(problems)
        self.source = source
        head = f"invalid sweep config {source}" if source else "invalid sweep config"
        super().__init__(head + ":\n" + "\n".join(f"  {p}" for p in self.problems))


class _UniqueKeyLoader(yaml.SafeLoader):
    """A safe loader that refuses a mapping key given twice (plain YAML keeps the last one silently)."""

    def construct_mapping(self, node, deep=False):
        seen: dict = {}
        for key_node, _ in node.value:
            key = self.construct_object(key_node, deep=deep)
            try:
                hash(key)
            except TypeError:
                continue  # the base class reports unhashable keys itself
            if key in seen:
                raise yaml.constructor.ConstructorError(
                    None,
                    None,
                    f"duplicate key {key!r} (first given on line {seen[key] + 1}); a YAML mapping keeps "
                    "only the last, so say it once",
                    key_node.start_mark,
                )
            seen[key] = key_node.start_mark.line
        return super().construct_mapping(node, deep=deep)


def load_yaml(text: str):
    """Parse YAML as :func:`yaml.safe_load` does, but refuse duplicate mapping keys."""
    return yaml.load(text, Loader=_UniqueKeyLoader)  # noqa: S506 - a SafeLoader subclass


def load_config(path: str | Path) -> dict:
    """Read a YAML sweep config, validate it and return it normalised (every default filled in).

    Parameters
    ----------
    path
        The YAML file.

    Returns
    -------
    dict
        The normalised config (see :func:`normalize_config`); the original text is kept under the private
        key ``"_text"`` so the cube can carry it verbatim.

    Raises
    ------
    ConfigError
        If the file cannot be read or parsed, or the config is invalid; the message lists every problem.
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise ConfigError([f"cannot read {path}: {exc.strerror or exc}"], source=str(path)) from None
    try:
        raw = load_yaml(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f"line {mark.line + 1}, column {mark.column + 1}: " if mark is not None else ""
        problem = getattr(exc, "problem", None) or str(exc)
        raise ConfigError([f"YAML syntax error at {where}{problem}"], source=str(path)) from None
    config = normalize_config(raw, source=str(path))
    config["_text"] = text
    return config


def validate_config(obj: Any) -> list[str]:
    """Every problem of a raw (not yet normalised) config, each as ``"key.path: message"``; empty if valid.

    Unknown keys are problems. Schema problems come first, then the checks a schema cannot express
    (finite values, positive B, log ranges above zero, distinct axis values, window within periods, ...).
    """
    if not isinstance(obj, dict):
        return [f"config: must be a mapping of keys to values, got {show(obj)}"]
    validator = jsonschema.Draft202012Validator(schema())
    problems: list[str] = []
    for error in sorted(validator.iter_errors(obj), key=lambda e: [str(p) for p in e.absolute_path]):
        problems.extend(describe(error))
    problems.extend(semantic_problems(obj))
    # Keep the order, drop repeats (an `if/then/else` can report the same thing twice).
    return list(dict.fromkeys(problems))


def normalize_config(raw: Any, source: str | None = None) -> dict:
    """Validate ``raw`` and return a deep copy with every default filled in.

    Defaults: ``description`` "", ``grid.mu_f`` "same", ``window`` min(periods, 50, max(2, periods // 2)),
    ``initial`` "rest", ``numerics`` the declared defaults of :mod:`foilsweep.parameters` (simulate's;
    ``save_every`` by its rule, as documented in docs/trajectory.md), ``periodicity`` {max_period: 20,
    rtol: 1e-3}, ``store``
    {shapes, tip, spectrum: true, phases: 10, f_max: 5.0}, ``continuation.directions`` [forward, backward].
    Axis ranges are kept as written; :func:`expand_grid` turns them into values.

    Raises
    ------
    ConfigError
        If the config is invalid (every problem listed).
    """
    if isinstance(raw, dict) and "_text" in raw:
        raw = {k: v for k, v in raw.items() if k != "_text"}
    problems = validate_config(raw)
    if problems:
        raise ConfigError(problems, source=source)
    config = copy.deepcopy(raw)
    config.setdefault("description", "")
    for p in parameters.placed("grid"):
        if p.same_as is not None:
            config["grid"].setdefault(p.name, "same")
    config.setdefault("window", min(config["periods"], 50, max(2, config["periods"] // 2)))
    config.setdefault("initial", "rest")
    config["periodicity"] = {**DEFAULT_PERIODICITY, **config.get("periodicity", {})}
    config["store"] = {**DEFAULT_STORE, **config.get("store", {})}
    config["store"]["f_max"] = float(config["store"]["f_max"])
    if "continuation" in config:
        config["continuation"].setdefault("directions", list(DEFAULT_DIRECTIONS))
    if config.get("settle", 0) is None:
        del config["settle"]  # null is the fixed-length protocol, as if absent (same fingerprint)
    elif "settle" in config:
        config["settle"] = {**DEFAULT_SETTLE, **config["settle"]}
        for key in ("rtol", "drift"):
            config["settle"][key] = float(config["settle"][key])
    if "dynamics" in config:
        config["dynamics"] = {**DEFAULT_DYNAMICS, **config["dynamics"]}
    config["numerics"] = _resolve_numerics(config.get("numerics", {}), source)
    spp, every = config["numerics"]["steps_per_period"], config["numerics"]["save_every"]
    if "settle" in config and spp % (2 * every):
        raise ConfigError(
            [f"settle: needs the state at every half period, so numerics.save_every ({every}) must divide "
             f"numerics.steps_per_period / 2 ({spp / 2:g})"],
            source=source,
        )  # fmt: skip
    return config


def _resolve_numerics(given: dict, source: str | None) -> dict:
    """``numerics`` with the declared defaults filled in: the fixed ones first, then those computed by a
    rule (save_every), the key order cubes have always had; numbers as floats."""
    numerics = dict(given)
    declared = parameters.placed("numerics")
    for p in declared:
        if p.name not in numerics and p.default_rule is None and p.default is not None:
            numerics[p.name] = p.type(p.default)
    for p in declared:
        if p.name not in numerics and p.default_rule is not None:
            numerics[p.name] = p.default_rule(numerics)
    for p in declared:
        if p.type is float and p.name in numerics:
            numerics[p.name] = float(numerics[p.name])
    bad = numerics_problems(
        **{k: numerics[k] for k in ("n", "steps_per_period", "save_every")}, prefix="numerics."
    )
    if bad:
        raise ConfigError([f"numerics.{key}: {message}" for key, message in bad], source=source)
    return numerics
