"""The state a trajectory ends in and the next one starts from: one type, from a trajectory to a cube's text
and back to ``simulate(restart=...)``.

A :class:`RestartState` wraps the ``restart_*`` variables of a trajectory with its attributes. It is made
from a trajectory (:meth:`RestartState.of`), stored in a cube as text (:meth:`~RestartState.encode`, JSON
metadata + base64 npz, no pickle; the format older cubes hold) and read back (:meth:`RestartState.decode`).
``simulate`` checks it (:meth:`~RestartState.solver_state`) before any of it reaches the compiled kernel,
which trusts shapes: a wrong one writes past its arrays.
"""

from __future__ import annotations

import base64
import io
import json
import math
import numbers
from typing import NamedTuple

import numpy as np
import xarray as xr

from . import parameters
from .kernel import _stepper as stepper

__all__ = ["RESTART_FIELDS", "RestartState"]

RESTART_FIELDS = (
    "restart_position",
    "restart_velocity",
    "restart_unknowns",
    "restart_inverse_jacobian",
    "restart_levels",
    "restart_accumulators",
)


class SolverState(NamedTuple):
    """A checked restart state as the kernel takes it (fresh arrays, safe to step in place)."""

    attrs: dict
    position: np.ndarray
    velocity: np.ndarray
    unknowns: np.ndarray
    inverse_jacobian: np.ndarray
    levels: np.ndarray
    accumulators: np.ndarray
    step: int
    t: float


class RestartState:
    """The solver state of the end of a trajectory: the previous steps the BDF formulas need and the
    quasi-Newton inverse Jacobian, with the trajectory's attributes (parameters, numerics, restart_step,
    restart_t). ``dataset`` is its xarray form; ``simulate(restart=)`` takes either."""

    __slots__ = ("dataset",)

    def __init__(self, dataset: xr.Dataset):
        self.dataset = dataset

    def __repr__(self) -> str:
        attrs = self.dataset.attrs if isinstance(self.dataset, xr.Dataset) else {}
        return f"RestartState(t={attrs.get('restart_t')!r}, step={attrs.get('restart_step')!r})"

    @classmethod
    def of(cls, trajectory: xr.Dataset) -> RestartState:
        """The part of a trajectory that a restart needs: its ``restart_*`` variables and attributes."""
        return cls(trajectory[[name for name in trajectory.data_vars if name.startswith("restart_")]])

    def encode(self) -> str:
        """The state as text for a cube's ``restart_state`` variable: ``npz:`` + JSON metadata + newline +
        base64 npz. The ``history`` attribute is dropped so that equal runs store equal states."""
        state = self.dataset
        arrays = {name: np.asarray(var.values) for name, var in state.variables.items()}
        meta = {
            "dims": {name: list(var.dims) for name, var in state.variables.items()},
            "coords": list(state.coords),
            "attrs": {k: v for k, v in state.attrs.items() if k != "history"},
        }
        buffer = io.BytesIO()
        np.savez(buffer, **arrays)
        head = json.dumps(meta, default=lambda o: o.item() if hasattr(o, "item") else str(o))
        return "npz:" + head + "\n" + base64.b64encode(buffer.getvalue()).decode("ascii")

    @classmethod
    def decode(cls, text: str) -> RestartState:
        """Inverse of :meth:`encode` (the text a cube stores)."""
        if not text.startswith("npz:"):
            raise ValueError(f"not an encoded restart state (it starts {text[:8]!r}, not 'npz:')")
        head, _, body = text[4:].partition("\n")
        meta = json.loads(head)
        with np.load(io.BytesIO(base64.b64decode(body)), allow_pickle=False) as data:
            arrays = {name: data[name] for name in meta["dims"]}
        coords = {c: (meta["dims"][c], arrays[c]) for c in meta["coords"]}
        variables = {n: (d, arrays[n]) for n, d in meta["dims"].items() if n not in coords}
        return cls(xr.Dataset(variables, coords=coords, attrs=meta["attrs"]))

    def solver_state(self) -> SolverState:
        """Every field and attribute checked against the others; ValueError saying what is wrong."""
        return _check(self.dataset)


def _real(label: str, value) -> float:
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ValueError(f"{label} must be a real number, got {value!r}")
    value = float(value)
    if not math.isfinite(value):
        raise ValueError(f"{label} must be finite, got {value!r}")
    if value < 0:
        raise ValueError(f"{label} must be >= 0, got {value!r}")
    return value


def _check(ds) -> SolverState:
    if not isinstance(ds, xr.Dataset) or "restart_position" not in ds:
        raise ValueError(
            "restart must be a Dataset returned by foilsweep.simulate (it has no restart_* state)"
        )
    missing = [f for f in RESTART_FIELDS if f not in ds]
    if missing:
        raise ValueError(f"restart is missing {', '.join(missing)}; pass a Dataset returned by simulate")
    if any("t" in ds[f].dims for f in RESTART_FIELDS):
        raise ValueError(
            "restart has a 't' dimension on its restart_* state: it looks like trajectories joined with "
            "xr.concat (their states stacked, their attributes the first's). Pass the Dataset the last "
            "simulate() call returned (restart=b, not xr.concat([a, b], 't'))"
        )
    attrs = dict(ds.attrs)
    # What a restart carries over: every parameter it fixes, and those it inherits that have no default
    # (a parameter added later with a default is read as that default from an older trajectory).
    carried = [
        p
        for p in parameters.declared()
        if (p.on_restart == "match" and not p.since_older)
        or (p.on_restart == "inherit" and p.default is None)
    ]
    for key in [p.name for p in carried] + ["restart_step", "restart_t"]:
        if key not in attrs:
            raise ValueError(f"restart.attrs[{key!r}] is missing; pass a Dataset returned by simulate")
    for key in ("n", "steps_per_period", "restart_step"):
        value = attrs[key]
        if isinstance(value, (bool, np.bool_)) or not isinstance(value, (numbers.Integral,)):
            raise ValueError(f"restart.attrs[{key!r}] must be an integer, got {value!r}")
    declared = parameters.by_name()
    parameters.check_value(declared["base"], attrs["base"], label="restart.attrs['base']")
    for p in declared.values():
        if p.on_restart == "match" and p.since_older and p.name in attrs:
            parameters.check_value(p, attrs[p.name], label=f"restart.attrs[{p.name!r}]")
    n, spp, k = int(attrs["n"]), int(attrs["steps_per_period"]), int(attrs["restart_step"])
    if n < parameters.MIN_N or spp < 1 or k < 0:
        raise ValueError(
            f"restart.attrs: n ({n}) must be >= {parameters.MIN_N}, steps_per_period ({spp}) >= 1, "
            f"restart_step ({k}) >= 0"
        )
    for p in declared.values():
        if p.on_restart == "inherit" and p.name in attrs:
            parameters.check_value(p, attrs[p.name], label=f"restart.attrs[{p.name!r}]")
    t = _real("restart.attrs['restart_t']", attrs["restart_t"])
    origin = attrs.get("t_origin", 0.0)
    if not math.isclose(t, float(origin) + k / spp, rel_tol=1e-9, abs_tol=1e-9):
        raise ValueError(
            f"restart.attrs: restart_t ({t!r}) is not restart_step / steps_per_period ({k} / {spp}); "
            "the attributes were edited or belong to another run"
        )
    if "t" in ds.coords and ds.sizes.get("t", 0) and float(ds["t"].values[-1]) > t + 1e-9:
        raise ValueError(
            f"restart's saved times go past its restart state (t = {float(ds['t'].values[-1]):g} > "
            f"restart_t = {t:g}): it looks like trajectories joined with xr.concat. Pass the Dataset the "
            "last simulate() call returned"
        )
    m = n + 1 if attrs["base"] == "free" else n
    expected = {
        "restart_position": (2, 2, n + 1),
        "restart_velocity": (2, 2, n + 1),
        "restart_unknowns": (stepper.Z_LEVELS, m),
        "restart_inverse_jacobian": (m, m),
        "restart_levels": (2,),
        "restart_accumulators": (stepper.N_ACC,),
    }
    arrays = {}
    levels_top = stepper.Z_LEVELS
    for name, shape in expected.items():
        values = ds[name].values
        if name == "restart_unknowns" and values.shape == (stepper.Z_LEVELS - 1, m):
            # a state from before the cubic predictor (three levels): a fourth, unused until the run has
            # made it (restart_levels says three at most), so such states still resume and continue
            values = np.concatenate([values, np.zeros((1, m))])
            levels_top = stepper.Z_LEVELS - 1
        if name == "restart_accumulators" and values.shape == (stepper.A_STALE,):
            # a state written before the stale-H counter (the last entry) existed: it starts at zero, as a
            # fresh run's does, so cubes written then still resume and continue
            values = np.append(values, 0.0)
        if values.shape != shape:
            raise ValueError(
                f"restart.{name} has shape {values.shape}, but n = {n} and base = {attrs['base']!r} in its "
                f"attributes need {shape}; the state and attributes do not belong together"
            )
        kind = "i" if name == "restart_levels" else "f"
        if values.dtype.kind not in ("iu" if kind == "i" else "fiu"):
            raise ValueError(
                f"restart.{name} must hold {'integers' if kind == 'i' else 'numbers'}, got {values.dtype}"
            )
        if kind == "f" and not np.all(np.isfinite(values)):
            raise ValueError(f"restart.{name} holds non-finite values")
        arrays[name] = np.array(values, dtype=np.int64 if kind == "i" else float)
    levels = arrays["restart_levels"]
    if not (1 <= levels[0] <= 2 and 1 <= levels[1] <= levels_top):
        raise ValueError(
            f"restart.restart_levels must be within [1, 2] and [1, {levels_top}], got {levels.tolist()}"
        )
    return SolverState(
        attrs=attrs,
        position=arrays["restart_position"],
        velocity=arrays["restart_velocity"],
        unknowns=arrays["restart_unknowns"],
        inverse_jacobian=arrays["restart_inverse_jacobian"],
        levels=levels,
        accumulators=arrays["restart_accumulators"],
        step=k,
        t=t,
    )
