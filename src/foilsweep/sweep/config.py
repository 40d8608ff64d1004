"""Sweep configs: load YAML, validate against the shipped JSON Schema, fill defaults, expand the grid."""

from __future__ import annotations

import copy
import difflib
import hashlib
import importlib
import inspect
import json
import math
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field
from functools import cache
from importlib import resources
from pathlib import Path
from typing import Any

import jsonschema
import numpy as np
import yaml

from ..numerics import MIN_N, numerics_problems
from ..settle import SETTLE_DEFAULTS

__all__ = [
    "ConfigError",
    "Grid",
    "Point",
    "config_fingerprint",
    "default_save_every",
    "expand_grid",
    "load_config",
    "normalize_config",
    "schema",
    "validate_config",
]

SWEPT = ("A", "B", "mu_t", "mu_f")
DEFAULT_STORE = {"shapes": True, "tip": True, "spectrum": True, "phases": 10, "f_max": 5.0}
DEFAULT_PERIODICITY = {"max_period": 20, "rtol": 1e-3}
#: the settle keys a sweep sets (window, max_period and class_rtol come from its window and periodicity)
DEFAULT_SETTLE = {k: SETTLE_DEFAULTS[k] for k in ("rtol", "drift", "fit", "min_periods")}
DEFAULT_DIRECTIONS = ["forward", "backward"]
# Lower bounds of each physical parameter, as simulate() enforces them: (bound, strict).
_BOUNDS = {"A": (0.0, False), "B": (0.0, True), "mu_t": (0.0, False), "mu_f": (0.0, False)}
# Keys of the normalised config that do not change a cube's content, so resuming with them changed is fine.
_COSMETIC = ("name", "description")


class ConfigError(ValueError):
    """An invalid sweep config. ``problems`` lists every problem as ``"key.path: what is wrong"``."""

    def __init__(self, problems: list[str], source: str | None = None):
        self.problems = list(problems)
        self.source = source
        head = f"invalid sweep config {source}" if source else "invalid sweep config"
        super().__init__(head + ":\n" + "\n".join(f"  {p}" for p in self.problems))


@cache
def schema() -> dict:
    """The JSON Schema of a sweep config (``foilsweep/sweep/config.schema.json``, shipped in the package)."""
    text = resources.files("foilsweep.sweep").joinpath("config.schema.json").read_text(encoding="utf-8")
    out = json.loads(text)
    # One contract with simulate(): its smallest n, not a number typed twice.
    out["properties"]["numerics"]["properties"]["n"]["minimum"] = MIN_N
    return out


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
        return [f"config: must be a mapping of keys to values, got {_show(obj)}"]
    validator = jsonschema.Draft202012Validator(schema())
    problems: list[str] = []
    for error in sorted(validator.iter_errors(obj), key=lambda e: [str(p) for p in e.absolute_path]):
        problems.extend(_describe(error))
    problems.extend(_semantic_problems(obj))
    # Keep the order, drop repeats (an `if/then/else` can report the same thing twice).
    return list(dict.fromkeys(problems))


def normalize_config(raw: Any, source: str | None = None) -> dict:
    """Validate ``raw`` and return a deep copy with every default filled in.

    Defaults: ``description`` "", ``grid.mu_f`` "same", ``window`` min(periods, 50, max(2, periods // 2)),
    ``initial`` "rest", ``numerics`` from the signature of :func:`foilsweep.simulate` (``save_every`` as
    documented in docs/trajectory.md), ``periodicity`` {max_period: 20, rtol: 1e-3}, ``store``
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
    config["grid"].setdefault("mu_f", "same")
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
    config["numerics"] = _resolve_numerics(config.get("numerics", {}), source)
    for key in ("friction_eps", "tol"):
        if key in config["numerics"]:
            config["numerics"][key] = float(config["numerics"][key])
    spp, every = config["numerics"]["steps_per_period"], config["numerics"]["save_every"]
    if "settle" in config and spp % (2 * every):
        raise ConfigError(
            [f"settle: needs the state at every half period, so numerics.save_every ({every}) must divide "
             f"numerics.steps_per_period / 2 ({spp / 2:g})"],
            source=source,
        )  # fmt: skip
    return config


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


def default_save_every(steps_per_period: int) -> int:
    """simulate()'s default save_every (the largest divisor of steps_per_period not above spp / 50)."""
    try:
        from foilsweep.simulate import default_save_every as simulate_default
    except ImportError:  # simulate not importable: the rule documented in docs/trajectory.md
        limit = max(1, steps_per_period // 50)
        return max(d for d in range(1, limit + 1) if steps_per_period % d == 0)
    return int(simulate_default(steps_per_period))


@dataclass(frozen=True)
class Point:
    """One simulation of a sweep: its position in the cube and its parameters."""

    index: tuple[int, ...]  # position along the cube's dims, in Grid.dims order
    A: float
    B: float
    mu_t: float
    mu_f: float
    branch: str | None = None

    @property
    def parameters(self) -> dict[str, float]:
        return {"A": self.A, "B": self.B, "mu_t": self.mu_t, "mu_f": self.mu_f}

    def label(self) -> str:
        text = ", ".join(f"{k}={v:.6g}" for k, v in self.parameters.items())
        return f"{text} ({self.branch})" if self.branch else text


class Chains(Sequence):
    """The chains of a grid, made on demand: a grid of a million points costs nothing until iterated.

    Chain ``j`` of a plain grid is the point at flat index ``j`` (C order over the dims); of a
    continuation grid, branch ``j // m`` and the ``j % m``-th combination (C order) of the other axes,
    with ``m`` the number of those combinations.
    """

    def __init__(self, grid: Grid, continuation: dict | None):
        self.grid = grid
        self.swept = tuple(d for d in grid.dims if d != "branch")
        self.shape = tuple(len(grid.coords[d]) for d in self.swept)
        self.continuation = continuation
        if continuation:
            self.axis = self.swept.index(continuation["axis"])
            self.others = [d for d in range(len(self.swept)) if d != self.axis]
            self.rest_shape = tuple(self.shape[d] for d in self.others)
            self.per_branch = int(np.prod(self.rest_shape))
            self.order = np.argsort(grid.coords[self.swept[self.axis]], kind="stable")
            self.branches = list(continuation["directions"])
        self._values = {d: [float(v) for v in grid.coords[d]] for d in self.swept}

    def __len__(self) -> int:
        if not self.continuation:
            return int(np.prod(self.shape))
        return len(self.branches) * self.per_branch

    def _point(self, branch_index, branch, idx) -> Point:
        values = {d: self._values[d][i] for d, i in zip(self.swept, idx, strict=True)}
        mu_f = values["mu_t"] if self.grid.mu_f_same else values["mu_f"]
        index = ((branch_index,) if self.continuation else ()) + tuple(int(i) for i in idx)
        return Point(index, values["A"], values["B"], values["mu_t"], mu_f, branch)

    def __getitem__(self, j):
        if isinstance(j, slice):
            return [self[i] for i in range(*j.indices(len(self)))]
        j = _position(j, len(self))
        if not self.continuation:
            return [self._point(0, None, np.unravel_index(j, self.shape))]
        b, r = divmod(j, self.per_branch)
        branch = self.branches[b]
        rest = np.unravel_index(r, self.rest_shape) if self.rest_shape else ()
        order = self.order[::-1] if branch == "backward" else self.order
        chain = []
        for i in order:
            idx = [0] * len(self.swept)
            idx[self.axis] = int(i)
            for d, k in zip(self.others, rest, strict=True):
                idx[d] = int(k)
            chain.append(self._point(b, branch, idx))
        return chain

    def __iter__(self) -> Iterator[list[Point]]:
        for j in range(len(self)):
            yield self[j]


def _position(i: int, size: int) -> int:
    """A sequence index (negative counts from the end) as a position in [0, size), else IndexError."""
    j = i + size if i < 0 else i
    if not 0 <= j < size:
        raise IndexError(i)
    return j


class _Points(Sequence):
    def __init__(self, chains: Chains):
        self.chains = chains
        self.per_chain = len(chains[0]) if len(chains) else 0

    def __len__(self) -> int:
        return len(self.chains) * self.per_chain

    def __getitem__(self, i):
        if isinstance(i, slice):
            return [self[k] for k in range(*i.indices(len(self)))]
        c, k = divmod(_position(i, len(self)), self.per_chain)
        return self.chains[c][k]

    def __iter__(self):
        for chain in self.chains:
            yield from chain


@dataclass
class Grid:
    """The expanded grid of a normalised config.

    ``dims`` are the cube's swept dimensions in order (``branch`` first for continuation sweeps, then
    ``A, B, mu_t`` and ``mu_f`` unless ``mu_f: same``); ``coords`` their values. ``chains`` lists the
    simulations in the order they must run: one single-point chain per grid point, or for a continuation
    sweep one chain per branch and combination of the other axes, each point starting from the previous
    point's final state. It is a lazy sequence (:class:`Chains`): the points of a large grid are made only
    as they are visited, so planning and the template cost no more for a million points than for ten.
    """

    dims: tuple[str, ...]
    coords: dict[str, np.ndarray]
    mu_f_same: bool
    chains: Sequence[list[Point]] = field(default_factory=list)

    @property
    def shape(self) -> tuple[int, ...]:
        return tuple(len(self.coords[d]) for d in self.dims)

    @property
    def size(self) -> int:
        return int(np.prod(self.shape, dtype=np.int64))

    @property
    def single(self) -> bool:
        """Whether every chain is one point (no continuation): chain j is then flat index j."""
        return not isinstance(self.chains, Chains) or not self.chains.continuation

    @property
    def points(self) -> Sequence[Point]:
        return (
            _Points(self.chains) if isinstance(self.chains, Chains) else [p for c in self.chains for p in c]
        )


def axis_values(spec: Any) -> np.ndarray:
    """The values of one grid axis, sorted ascending: a list, a {start, stop, num, spacing} range (a
    descending range too), or one number. Sorted so that label slices (``cube.sel(A=slice(0.1, 0.2))``)
    select what they say; the order a list was typed in means nothing to the cube."""
    return np.sort(_axis_values(spec))


def _axis_values(spec: Any) -> np.ndarray:
    if isinstance(spec, (int, float)) and not isinstance(spec, bool):
        return np.array([float(spec)])
    if isinstance(spec, dict):
        start, stop, num = float(spec["start"]), float(spec["stop"]), int(spec["num"])
        if num == 1:
            return np.array([start])
        if spec.get("spacing", "linear") == "log":
            return np.geomspace(start, stop, num)
        return np.linspace(start, stop, num)
    return np.asarray(spec, dtype=float)


def expand_grid(config: dict) -> Grid:
    """Expand a config's grid into the cube's dims, coordinates and the ordered chains of points.

    Accepts a raw or normalised config (a raw one is normalised first). Axis values are sorted ascending.
    A continuation sweep runs along ``continuation.axis`` in increasing order on the ``forward`` branch and
    decreasing on ``backward``. The chains are made lazily (see :class:`Grid`).
    """
    if "store" not in config or "numerics" not in config:
        config = normalize_config(config)
    grid = config["grid"]
    same = grid.get("mu_f", "same") == "same"
    coords = {name: axis_values(grid[name]) for name in ("A", "B", "mu_t")}
    if not same:
        coords["mu_f"] = axis_values(grid["mu_f"])
    continuation = config.get("continuation")
    dims = (("branch",) if continuation else ()) + tuple(coords)
    if continuation:
        coords = {"branch": np.array(list(continuation["directions"]), dtype=object), **coords}
    out = Grid(dims=dims, coords=coords, mu_f_same=same)
    out.chains = Chains(out, continuation)
    return out


def reorder_grid(grid: Grid, stored: dict[str, np.ndarray], continuation: dict | None) -> Grid:
    """The grid with each axis in the order a cube stores it. A cube written before axes were sorted holds
    them as the config listed them; its points must be written where its coordinates say."""
    coords = dict(grid.coords)
    for d, values in stored.items():
        if d in coords and d != "branch" and sorted(values.tolist()) == coords[d].tolist():
            coords[d] = np.asarray(values, dtype=float)
    out = Grid(dims=grid.dims, coords=coords, mu_f_same=grid.mu_f_same)
    out.chains = Chains(out, continuation)
    return out


# --------------------------------------------------------------------------------------------- internals


def _path(parts) -> str:
    text = ""
    for part in parts:
        text += f"[{part}]" if isinstance(part, int) else (f".{part}" if text else str(part))
    return text or "config"


def _show(value: Any) -> str:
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


def _describe(error: jsonschema.ValidationError) -> list[str]:
    parts = list(error.absolute_path)
    path = _path(parts)
    value, kind, arg, sch = error.instance, error.validator, error.validator_value, error.schema
    if kind == "additionalProperties":
        allowed = sorted(sch.get("properties", {}))
        out = []
        for key in sorted(set(value) - set(allowed), key=str):
            near = difflib.get_close_matches(str(key), allowed, n=1)
            hint = f"; did you mean {near[0]!r}?" if near else f"; allowed: {', '.join(allowed)}"
            out.append(f"{_path([*parts, key])}: unknown key{hint}")
        return out
    if kind == "required":
        missing = [k for k in arg if k not in value]
        return [f"{_path([*parts, k])}: required key is missing" for k in missing]
    if kind == "type":
        return [f"{path}: must be {_type_words(arg)}, got {_show(value)}"]
    if kind == "enum":
        return [f"{path}: must be one of {', '.join(map(str, arg))}; got {_show(value)}"]
    if kind == "const":
        return [
            f"{path}: must be {arg!r} or an axis (a list, a start/stop/num range or a number); "
            f"got {_show(value)}"
        ]
    if kind == "minimum":
        if sch.get("type") == "integer" and arg == 1:
            return [f"{path}: must be a positive integer, got {_show(value)}"]
        return [f"{path}: must be at least {arg}, got {_show(value)}"]
    if kind == "exclusiveMinimum":
        return [f"{path}: must be greater than {arg}, got {_show(value)}"]
    if kind == "minItems":
        return [f"{path}: must not be empty"]
    if kind == "uniqueItems":
        return [f"{path}: must not repeat an entry, got {value}"]
    if kind == "pattern":
        return [
            f"{path}: must be letters, digits, '_', '-' or '.', starting with a letter or digit; "
            f"got {_show(value)}"
        ]
    return [f"{path}: {error.message}"]


def _finite_number(value) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def _semantic_problems(obj: dict) -> list[str]:
    problems: list[str] = []
    grid = obj.get("grid") if isinstance(obj.get("grid"), dict) else {}
    lengths: dict[str, int] = {}
    for name in SWEPT:
        spec = grid.get(name)
        if spec is None or spec == "same":
            continue
        values = _axis_problems(f"grid.{name}", name, spec, problems)
        if values is not None:
            lengths[name] = len(values)
    periods, window = obj.get("periods"), obj.get("window")
    if _is_int(periods) and _is_int(window) and window > periods:
        problems.append(f"window: must not exceed periods ({periods}), got {window}")
    numerics = obj.get("numerics") if isinstance(obj.get("numerics"), dict) else {}
    spp, every = numerics.get("steps_per_period"), numerics.get("save_every")
    if isinstance(obj.get("settle"), dict):
        if _is_int(spp) and _is_int(every) and spp >= 1 and every >= 1 and spp % (2 * every):
            problems.append(
                f"settle: needs the state at every half period, so numerics.save_every ({every}) must "
                f"divide numerics.steps_per_period / 2 ({spp / 2:g})"
            )
        if _is_int(window) and window < 2:
            problems.append(f"settle: needs a window of at least 2 periods to compare, got window {window}")
    if _is_int(spp) and _is_int(every) and spp >= 1 and every >= 1:
        problems.extend(
            f"numerics.{key}: {message}"
            for key, message in numerics_problems(steps_per_period=spp, save_every=every, prefix="numerics.")
        )
    for key in ("friction_eps", "tol"):
        value = numerics.get(key)
        if isinstance(value, float) and not math.isfinite(value):
            problems.append(f"numerics.{key}: must be finite, got {value!r}")
    cont = obj.get("continuation")
    if isinstance(cont, dict) and cont.get("axis") in SWEPT:
        axis = cont["axis"]
        if axis == "mu_f" and grid.get("mu_f", "same") == "same":
            problems.append(
                "continuation.axis: mu_f is not a dimension when grid.mu_f is 'same' "
                "(continue along mu_t instead, or give grid.mu_f values)"
            )
        elif lengths.get(axis) == 1:
            problems.append(
                f"continuation.axis: grid.{axis} has a single value; continuation needs at least two"
            )
    store = obj.get("store") if isinstance(obj.get("store"), dict) else {}
    f_max = store.get("f_max")
    if isinstance(f_max, float) and not math.isfinite(f_max):
        problems.append(f"store.f_max: must be finite, got {f_max!r}")
    return problems


def _is_int(value) -> bool:
    return isinstance(value, int) and not isinstance(value, bool)


def _axis_problems(path: str, name: str, spec, problems: list[str]):
    bound, strict = _BOUNDS[name]
    relation = "greater than" if strict else "at least"

    def bad(v):
        return v <= bound if strict else v < bound

    if _finite_number(spec):
        if bad(spec):
            problems.append(f"{path}: {name} must be {relation} {bound:g}, got {spec!r}")
            return None
        return [spec]
    if isinstance(spec, float):
        problems.append(f"{path}: must be a finite number, got {spec!r}")
        return None
    if isinstance(spec, list):
        if not spec or not all(_finite_number(v) for v in spec):
            for i, v in enumerate(spec):
                if isinstance(v, float) and not math.isfinite(v):
                    problems.append(f"{path}[{i}]: must be a finite number, got {v!r}")
            return None
        ok = True
        for i, v in enumerate(spec):
            if bad(v):
                problems.append(f"{path}[{i}]: {name} must be {relation} {bound:g}, got {v!r}")
                ok = False
        seen = {}
        for i, v in enumerate(spec):
            if float(v) in seen:
                problems.append(
                    f"{path}[{i}]: repeats the value {v!r} of {path}[{seen[float(v)]}]; "
                    "axis values must be distinct"
                )
                ok = False
            seen.setdefault(float(v), i)
        return spec if ok else None
    if not isinstance(spec, dict) or not {"start", "stop", "num"} <= set(spec):
        return None
    start, stop, num = spec["start"], spec["stop"], spec["num"]
    ok = True
    for key, v in (("start", start), ("stop", stop)):
        if isinstance(v, float) and not math.isfinite(v):
            problems.append(f"{path}.{key}: must be a finite number, got {v!r}")
            ok = False
        elif _finite_number(v) and bad(v):
            problems.append(f"{path}.{key}: {name} must be {relation} {bound:g}, got {v!r}")
            ok = False
    if not (_finite_number(start) and _finite_number(stop) and _is_int(num) and num >= 1) or not ok:
        return None
    if spec.get("spacing") == "log":
        for key, v in (("start", start), ("stop", stop)):
            if v <= 0:
                problems.append(f"{path}.{key}: must be greater than 0 for spacing: log, got {v!r}")
                ok = False
    if num > 1 and start == stop:
        problems.append(f"{path}.stop: equals start ({start!r}) with num {num}; the values would repeat")
        ok = False
    return axis_values(spec) if ok else None


def _simulate_defaults() -> dict:
    """simulate()'s numerics defaults (its DEFAULT_* constants, else its signature); {} if unavailable."""
    try:
        module = importlib.import_module("foilsweep.simulate")
    except ImportError:
        return {}
    out = {
        name: p.default
        for name, p in inspect.signature(module.simulate).parameters.items()
        if p.default is not inspect.Parameter.empty and p.default is not None
    }
    for key in ("n", "steps_per_period", "friction_eps", "tol"):
        value = getattr(module, f"DEFAULT_{key.upper()}", None)
        if value is not None:
            out[key] = value
    return out


def _resolve_numerics(given: dict, source: str | None) -> dict:
    numerics = dict(given)
    defaults = _simulate_defaults()
    problems = []
    for key in ("n", "steps_per_period"):
        if key not in numerics:
            if defaults.get(key) is None:
                problems.append(
                    f"numerics.{key}: not given, and foilsweep.simulate is not available to "
                    "supply its default"
                )
            else:
                numerics[key] = int(defaults[key])
    for key in ("friction_eps", "tol"):
        if key not in numerics and isinstance(defaults.get(key), (int, float)):
            numerics[key] = float(defaults[key])
    if problems:
        raise ConfigError(problems, source=source)
    numerics.setdefault("save_every", default_save_every(numerics["steps_per_period"]))
    bad = numerics_problems(
        **{k: numerics[k] for k in ("n", "steps_per_period", "save_every")}, prefix="numerics."
    )
    if bad:
        raise ConfigError([f"numerics.{key}: {message}" for key, message in bad], source=source)
    return numerics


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


def _content(config: dict) -> dict:
    out = {k: v for k, v in config.items() if k not in _COSMETIC and not k.startswith("_")}
    if isinstance(out.get("grid"), dict):
        # Compare what is simulated, not how it was written: [1, 2] and {start: 1, stop: 2, num: 2} agree.
        out["grid"] = {
            # In the order written, as before axes were sorted: the fingerprints of existing cubes stand.
            k: v if v == "same" else [float(x) for x in _axis_values(v)]
            for k, v in out["grid"].items()
        }
    return out


def _canonical(config: dict) -> str:
    return json.dumps(_jsonable(_content(config)), sort_keys=True, separators=(",", ":"))


def canonical_json(config: dict) -> str:
    """The normalised config as sorted JSON (private keys dropped); stored in the cube's attributes."""
    return json.dumps(_jsonable({k: v for k, v in config.items() if not k.startswith("_")}), sort_keys=True)
