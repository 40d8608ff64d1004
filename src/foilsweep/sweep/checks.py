"""The checks of a sweep config that a JSON Schema cannot express: finite values, each axis within its
parameter's declared bounds, distinct axis values, window within periods, settle's needs, ..."""

from __future__ import annotations

import math

from .. import parameters
from ..parameters import numerics_problems
from .grid import axis_values

__all__ = ["semantic_problems"]


def _finite_number(value) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def semantic_problems(obj: dict) -> list[str]:
    """Every problem the schema cannot see, each as ``"key.path: message"``."""
    problems: list[str] = []
    grid = obj.get("grid") if isinstance(obj.get("grid"), dict) else {}
    lengths: dict[str, int] = {}
    axes = parameters.placed("grid")
    for p in axes:
        spec = grid.get(p.name)
        if spec is None or spec == "same":
            continue
        values = _axis_problems(f"grid.{p.name}", p, spec, problems)
        if values is not None:
            lengths[p.name] = len(values)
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
    for p in parameters.declared():
        if p.where == "grid" or (p.config_type or p.type) is not float:
            continue
        value = (numerics if p.where == "numerics" else obj).get(p.name)
        if isinstance(value, float) and not math.isfinite(value):
            problems.append(f"{p.config_key}: must be finite, got {value!r}")
    if obj.get("leading_edge") == "pinned" and "pitch" in lengths:
        pitched = [float(v) for v in axis_values(grid["pitch"]) if v != 0.0]
        if pitched:
            problems.append(
                f"grid.pitch: must be 0 with leading_edge: pinned (a pinned edge is torque-free, its angle "
                f"is not prescribed), got {pitched[0]!r}"
            )
    cont = obj.get("continuation")
    by_name = {p.name: p for p in axes}
    if isinstance(cont, dict) and cont.get("axis") in by_name:
        axis = cont["axis"]
        same_as = by_name[axis].same_as
        if same_as is not None and grid.get(axis, "same") == "same":
            problems.append(
                f"continuation.axis: {axis} is not a dimension when grid.{axis} is 'same' "
                f"(continue along {same_as} instead, or give grid.{axis} values)"
            )
        elif not by_name[axis].in_config_required and axis not in grid:
            problems.append(f"continuation.axis: grid.{axis} is not given; continuation needs its values")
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


def _axis_problems(path: str, parameter: parameters.Parameter, spec, problems: list[str]):
    """The values of one axis, or None after adding its problems (each value within the parameter's
    declared bounds)."""
    name, bad = parameter.name, parameter.outside
    if _finite_number(spec):
        if bad(spec):
            problems.append(f"{path}: {name} must be {bad(spec)}, got {spec!r}")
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
                problems.append(f"{path}[{i}]: {name} must be {bad(v)}, got {v!r}")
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
            problems.append(f"{path}.{key}: {name} must be {bad(v)}, got {v!r}")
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
