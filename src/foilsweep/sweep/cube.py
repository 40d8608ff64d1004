"""The result cube: its variables and attributes, the zarr template, per-point region writes, open_cube."""

from __future__ import annotations

import asyncio
import datetime as _dt
import json
import os
import shutil
import warnings
from dataclasses import dataclass
from pathlib import Path

import dask.array as da
import numpy as np
import xarray as xr
import zarr
from zarr.core.sync import sync as zarr_sync

from .. import parameters
from ..metadata import REFERENCE, VERSION
from .config import Grid, canonical_json, config_fingerprint

__all__ = [
    "CONVERGED",
    "FAILED",
    "NOT_JUDGED",
    "NOT_SETTLED",
    "SETTLED",
    "PENDING",
    "ZARR_FORMAT",
    "CubeWriter",
    "VariableSpec",
    "cube_variables",
    "open_cube",
    "read_status",
    "write_template",
]

ZARR_FORMAT = 3
PENDING, CONVERGED, FAILED = 0, 1, 2
STATUS_MEANINGS = "pending converged failed"
#: values of the ``settled`` flag variable
NOT_SETTLED, SETTLED, NOT_JUDGED = 0, 1, 2
SETTLED_MEANINGS = "not_settled settled not_judged"
REFERENCES = REFERENCE  # the paper, typed once in foilsweep.metadata


@dataclass(frozen=True)
class VariableSpec:
    """One per-point variable of the cube: its own dims (beyond the swept ones), dtype and CF attributes."""

    dims: tuple[str, ...]
    dtype: str
    long_name: str
    units: str = "1"
    extra: tuple = ()

    @property
    def attrs(self) -> dict:
        return {"long_name": self.long_name, "units": self.units, **dict(self.extra)}


def extra_coords(config: dict) -> dict[str, tuple[np.ndarray, dict]]:
    """Coordinates of the per-point dims (window_period, frequency, phase, s, sample) for a config."""
    window = config["window"]
    numerics = config["numerics"]
    per_period = numerics["steps_per_period"] // numerics["save_every"]
    store = config["store"]
    out = {
        "window_period": (
            np.arange(1, window + 1),
            {"long_name": "period within the analysed window, counted from its start", "units": "1"},
        ),
    }
    if store["spectrum"]:
        # The analysed window is `window` periods long, so the spectrum's resolution is 1/window.
        k = np.arange(int(np.floor(store["f_max"] * window + 1e-9)) + 1)
        out["frequency"] = (k / window, {"long_name": "frequency in heave frequencies", "units": "1"})
    if store["shapes"]:
        phases = store["phases"]
        out["phase"] = (
            np.arange(phases) / phases,
            {"long_name": "phase within the last simulated period", "units": "1"},
        )
        out["s"] = (np.arange(numerics["n"] + 1) / numerics["n"], {"long_name": "arclength", "units": "1"})
    if store["tip"]:
        # Closed like the analysis window: from t_end - window to t_end, window * per_period + 1 samples.
        out["sample"] = (
            np.arange(window * per_period + 1) / per_period,
            {"long_name": "time since the start of the analysed window", "units": "1"},
        )
    return out


#: what max_turning says about a point's resolution (measured: docs/sweeps.md, "Is a point resolved?")
TURNING_COMMENT = (
    "a resolution check at the point's n, necessary but not sufficient: in the states measured "
    "(benchmarks/resolution.py) it was 0.01-0.06 rad where amplitude and power agreed with twice the n to "
    "0.7 % or better, and 0.36-1.8 rad where the larger of the two changed by 17-68 % at twice the n or "
    "the finer run failed, except where the finer n found another attractor: a small value does not "
    "exclude one. "
    "foilsweep.analysis.cubes.under_resolved marks the points above 0.2 rad"
)

#: the variables that say how long a point took: they differ run to run, the rest of a cube does not
TIMING = ("wall_time", "cpu_time")


def cube_variables(config: dict) -> dict[str, VariableSpec]:
    """The cube's per-point variables for a normalised config (the optional ones as ``store`` asks)."""
    v = {
        "status": VariableSpec(
            (),
            "int8",
            "point status",
            extra=(("flag_values", [PENDING, CONVERGED, FAILED]), ("flag_meanings", STATUS_MEANINGS)),
        ),
        "message": VariableSpec((), "object", "why the point failed (empty when it converged)"),
        "amplitude": VariableSpec((), "float64", "vibration amplitude A_v of the free end over the window"),
        "amplitude_positive": VariableSpec(
            ("window_period",), "float64", "largest positive local maximum of the free-end y in each period"
        ),
        "amplitude_negative": VariableSpec(
            ("window_period",),
            "float64",
            "largest negative local maximum (minimum) of the free-end y in each period",
        ),
        "period": VariableSpec(
            (), "int16", "period of the long-time state in heave periods (0: not periodic)"
        ),
        "symmetric": VariableSpec((), "bool", "state invariant under y -> -y with a half-period shift"),
        "periodicity_mismatch": VariableSpec(
            (), "float64", "relative mismatch of the stroboscopic map at the detected period"
        ),
        "speed": VariableSpec((), "float64", "locomotion speed -u_bar (NaN for a fixed base)"),
        "speed_drift": VariableSpec((), "float64", "drift of -u_bar per period over the window"),
        "mean_power": VariableSpec((), "float64", "mean input power P_bar over the window"),
        "power_drift": VariableSpec((), "float64", "drift of P_bar per period over the window"),
        "max_turning": VariableSpec(
            (),
            "float64",
            "largest angle the foil turns through over one arclength interval, h max|kappa|, over the "
            "saved states of the analysed window",
            units="rad",
            extra=(("comment", TURNING_COMMENT),),
        ),
        "regularised_steps": VariableSpec(
            (), "int64", "time steps in which the friction regularisation acted"
        ),
        "iterations": VariableSpec((), "float64", "mean quasi-Newton iterations per saved step"),
        "t_end": VariableSpec((), "float64", "final simulated time"),
        "periods_run": VariableSpec(
            (),
            "float64",
            "heave periods simulated for the point (periods is the cap when settle is set)",
            units="heave periods",
        ),
        "settled": VariableSpec(
            (),
            "int8",
            "whether the state had settled onto a periodic orbit by the end of the point (foilsweep.settle)",
            extra=(
                ("flag_values", [NOT_SETTLED, SETTLED, NOT_JUDGED]),
                ("flag_meanings", SETTLED_MEANINGS),
                (
                    "comment",
                    "with settle set the point stopped when settled; without, it ran all periods "
                    "and the criterion was only monitored; not_judged: window too short",
                ),
            ),
        ),
        "contraction": VariableSpec(
            (),
            "float64",
            "modulus of the leading Floquet multiplier of the periodic orbit (of its N-period map), "
            "fitted to the decay of the stroboscopic returns; NaN when not periodic or not measured",
        ),
        "wall_time": VariableSpec((), "float64", "wall-clock time of the point", units="s"),
        "cpu_time": VariableSpec(
            (),
            "float64",
            "CPU time of the thread that ran the point (time.thread_time): its cost without the time it "
            "waited for other processes, so comparable across busy and idle machines (wall_time is not)",
            units="s",
        ),
    }
    dynamics = config.get("dynamics", {})
    if dynamics.get("lyapunov") or dynamics.get("floquet"):
        periods = dynamics["lyapunov_periods"]
        which = "" if dynamics.get("lyapunov") else " (with floquet only: of the non-periodic points)"
        v["lyapunov"] = VariableSpec(
            (),
            "float64",
            f"largest Lyapunov exponent of the period-1 map, from the point's final state over {periods} "
            f"more periods (foilsweep.dynamics.lyapunov){which}; NaN if the twin run failed or not computed",
            units="1/heave period",
        )
        v["lyapunov_error"] = VariableSpec(
            (), "float64", "standard error of lyapunov (over block means)", units="1/heave period"
        )
    if dynamics.get("floquet"):
        v.update(_floquet_variables())
    if config.get("continuation"):
        v["restart_state"] = VariableSpec(
            (), "object", "final solver state of the point, where its branch resumes (JSON + base64 npz)"
        )
    store = config["store"]
    if store["spectrum"]:
        v["spectrum"] = VariableSpec(("frequency",), "float64", "amplitude spectrum of the free-end y")
    if store["shapes"]:
        v["shape_x"] = VariableSpec(("phase", "s"), "float64", "x of the foil over the last period")
        v["shape_y"] = VariableSpec(("phase", "s"), "float64", "y of the foil over the last period")
    if store["tip"]:
        v["tip_y"] = VariableSpec(("sample",), "float64", "free-end y over the window")
        v["tip_y_t"] = VariableSpec(("sample",), "float64", "free-end vertical velocity y_t over the window")
    return v


def _floquet_variables() -> dict[str, VariableSpec]:
    from ..dynamics import DYNAMICS_CLASSES, FLOQUET_KINDS, ROTATION_TOL, SIGMAS

    return {
        "dynamics": VariableSpec(
            (),
            "int8",
            "state class of the point (foilsweep.dynamics.classify)",
            extra=(
                ("flag_values", list(range(len(DYNAMICS_CLASSES)))),
                ("flag_meanings", " ".join(DYNAMICS_CLASSES)),
                (
                    "comment",
                    "periodic: period > 0; chaotic: lyapunov > "
                    f"{SIGMAS:g} lyapunov_error + ln(P)/P (P = lyapunov_periods); quasiperiodic: |lyapunov| "
                    f"within that and rotation_error < {ROTATION_TOL:g}; unsettled: otherwise; failed: the "
                    "twin runs failed",
                ),
            ),
        ),
        "rotation_number": VariableSpec(
            (),
            "float64",
            "rotation number of the free end's stroboscopic section around its centre, turns per heave "
            "period in [0, 1) (weighted Birkhoff average; exactly p/N for a period-N state); NaN where "
            "undefined",
        ),
        "rotation_error": VariableSpec(
            (),
            "float64",
            "difference of the rotation number's weighted averages over the two halves of the section "
            "(its convergence; 0 for a periodic state)",
        ),
        "floquet_modulus": VariableSpec(
            (),
            "float64",
            "modulus of the leading Floquet multiplier of the periodic state's N-period map (Arnoldi on "
            "twin runs, foilsweep.dynamics.floquet); NaN when not periodic or its runs failed",
        ),
        "floquet_kind": VariableSpec(
            (),
            "int8",
            "kind of the leading Floquet multiplier",
            extra=(
                ("flag_values", list(range(len(FLOQUET_KINDS)))),
                ("flag_meanings", " ".join(FLOQUET_KINDS)),
            ),
        ),
        "floquet_angle": VariableSpec(
            (),
            "float64",
            "argument |arg rho| of the leading Floquet multiplier in [0, pi] (0 real positive, pi real "
            "negative); NaN when not periodic",
            units="rad",
        ),
    }


def protocol_text(config: dict) -> str:
    """One sentence saying how every point of the cube was obtained (start, run length, window)."""
    start = {
        "rest": "from rest",
        "paper": "from the paper's Appendix B initial state",
        "periodic": "from the linear periodic state",
    }[config["initial"]]
    cont = config.get("continuation")
    if cont:
        how = (
            f"continuation along {cont['axis']} ({', '.join(cont['directions'])}): the first point of each "
            f"branch {start}, every later point from its predecessor's final state; {config['periods']} "
            "periods per point"
        )
    else:
        how = f"each point {start}, {config['periods']} periods"
    if config.get("settle") is not None:
        how += (
            " at most, stopped once settled (foilsweep.settle: "
            + ", ".join(f"{k} {v}" for k, v in config["settle"].items())
            + ")"
        )
    return f"{how}; analysed over the last {config['window']} periods"


def source_commit() -> str:
    """The git commit of the foilsweep sources this process runs ("+dirty" when they differ from it), or
    "unknown" outside a git checkout (an installed wheel)."""
    import subprocess

    here = Path(__file__).resolve().parent
    try:
        head = subprocess.run(
            ["git", "-C", str(here), "rev-parse", "HEAD"], capture_output=True, text=True, timeout=10
        )
        if head.returncode != 0:
            return "unknown"
        dirty = subprocess.run(
            ["git", "-C", str(here), "status", "--porcelain", "--", str(here.parent)],
            capture_output=True,
            text=True,
            timeout=10,
        )
    except (OSError, subprocess.SubprocessError):
        return "unknown"
    return head.stdout.strip() + ("+dirty" if dirty.stdout.strip() else "")


def _attrs(config: dict, fingerprint: str) -> dict:
    numerics = config["numerics"]
    now = _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ")
    attrs = {
        "title": config["description"] or f"foilsweep sweep {config['name']}",
        "source": f"foilsweep {VERSION}",
        "history": f"{now} created by foilsweep {VERSION} sweep {config['name']}",
        "references": REFERENCES,
        "Conventions": "CF-1.10",
        "foilsweep_version": VERSION,
        "foilsweep_commit": source_commit(),
        "sweep_name": config["name"],
        "base": config["base"],
        # the edge condition: every cube says it (a config without the key is the paper's clamp)
        "leading_edge": config.get("leading_edge", "clamped"),
        "initial": config["initial"],
        "periods": config["periods"],
        "window": config["window"],
        "protocol": protocol_text(config),
        "mu_f_same": int(config["grid"]["mu_f"] == "same"),
        "continuation_axis": (config.get("continuation") or {}).get("axis", ""),
        "numerics": json.dumps(numerics, sort_keys=True),
        "config": canonical_json(config),
        "config_yaml": config.get("_text", ""),
        "config_fingerprint": fingerprint,
    }
    attrs.update({f"numerics_{k}": v for k, v in numerics.items()})
    return attrs


#: dataset attribute of a cube whose every array carries crc32c checksums and whose finished points have
#: every chunk written (even one equal to the fill value), so a missing chunk is damage, not "empty"
INTEGRITY = "crc32c-v1"


def checksum_codecs(compress: bool) -> list:
    """The bytes codecs of every cube array: zstd (for arrays worth compressing), then zarr's crc32c."""
    from zarr.codecs import Crc32cCodec, ZstdCodec

    return [ZstdCodec(level=0, checksum=False), Crc32cCodec()] if compress else [Crc32cCodec()]


def write_template(path: str | Path, config: dict, grid: Grid) -> None:
    """Write the empty cube (coordinates, attributes, unwritten chunk-1 arrays) atomically at ``path``.

    The template goes to a sibling temporary directory first and is renamed into place, so a crash never
    leaves a half-written template under ``path``. Data chunks are not written (``compute=False``): they
    read as the fill value (NaN, 0, false, status pending) until their point is written. The work is
    metadata only, whatever the grid's size: each variable is one lazy dask block (zarr chunks stay 1
    per point) and the string variables are created empty straight through zarr.
    """
    path = Path(path)
    tmp = path.with_name(f".{path.name}.template-{os.getpid()}")
    if tmp.exists():
        shutil.rmtree(tmp)
    try:
        _write_template(tmp, config, grid)
        if path.exists():
            shutil.rmtree(path)
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            shutil.rmtree(tmp, ignore_errors=True)


def _write_template(tmp: Path, config: dict, grid: Grid) -> None:
    coords: dict = {}
    for d in grid.dims:
        attrs = _coord_attrs(d)
        coords[d] = (d, grid.coords[d], attrs)
    if grid.mu_f_same:
        coords["mu_f"] = (
            "mu_t",
            grid.coords["mu_t"].copy(),
            _coord_attrs("mu_f") | {"comment": "mu_f = mu_t"},
        )
    for d, (values, attrs) in extra_coords(config).items():
        coords[d] = (d, values, attrs)
    ds = xr.Dataset(coords=coords)
    encoding = {c: {"compressors": checksum_codecs(False)} for c in ds.coords}
    chunk_swept = (1,) * len(grid.dims)
    strings = {}
    for name, spec in cube_variables(config).items():
        dims = grid.dims + spec.dims
        extra_shape = tuple(ds.sizes[d] for d in spec.dims)
        shape = grid.shape + extra_shape
        chunks = chunk_swept + extra_shape
        if spec.dtype == "object":
            strings[name] = (dims, shape, chunks, spec)
            continue
        # One dask block per variable: the template's cost must not grow with the grid (compute=False
        # writes no chunk anyway; chunk-1 blocks made a 10^5-point template take minutes).
        ds[name] = (dims, da.zeros(shape, dtype=spec.dtype, chunks=shape), spec.attrs)
        # One value per chunk: compressing it costs time (~15 % of a point's write) and saves nothing.
        encoding[name] = {"chunks": chunks, "compressors": checksum_codecs(bool(spec.dims))}
    ds.attrs.update(_attrs(config, config_fingerprint(config)))
    ds.attrs["integrity"] = INTEGRITY
    ds.to_zarr(tmp, mode="w-", compute=False, zarr_format=ZARR_FORMAT, consolidated=False, encoding=encoding)
    group = zarr.open_group(str(tmp), mode="r+", use_consolidated=False)
    extra = {"coordinates": "mu_f"} if grid.mu_f_same else {}
    for name, (dims, shape, chunks, spec) in strings.items():
        # Strings cannot be a lazy xarray template (it would load them to pick a dtype): made empty here,
        # reading as "" until written.
        group.create_array(
            name,
            shape=shape,
            chunks=chunks,
            dtype=str,
            fill_value="",
            compressors=checksum_codecs(False),
            dimension_names=list(dims),
            attributes={**spec.attrs, **extra},
        )
    # Consolidated now too (point writes change no metadata), so even an interrupted cube opens quietly.
    consolidate(tmp)


def _coord_attrs(name: str) -> dict:
    known = {
        "A": {"long_name": "heave amplitude A", "units": "1"},
        "B": {"long_name": "bending rigidity B", "units": "1"},
        "mu_t": {"long_name": "transverse friction coefficient mu_t", "units": "1"},
        "mu_f": {"long_name": "forward friction coefficient mu_f", "units": "1"},
        "branch": {"long_name": "continuation direction along the continuation axis", "units": "1"},
    }
    if name in known:
        return known[name]
    p = parameters.by_name()[name]  # an axis declared later (pitch, pitch_phase): from its declaration
    return {"long_name": f"{p.meaning.split(';')[0].split(',')[0]} {name}", "units": p.units}


class CubeWriter:
    """Writes finished points into an existing cube, each into its own chunk-aligned region.

    Picklable and stateless between writes, so dask workers write their own points in parallel: chunks are
    1 along every swept dim, so two writers never touch the same chunk. A point is written in two steps:
    its data, then its status. The status is the commit mark: a point whose status is not pending is
    complete; a run killed mid-write only redoes that point.

    The data goes straight through zarr, every variable's chunk in one batch of concurrent writes (zarr's
    own asynchronous array API), not through ``xarray.Dataset.to_zarr(region=...)``: the values are the
    ones xarray would store (each cast to the variable's dtype; no variable has an encoding that changes
    them), and the chunk bytes are identical, at a fraction of the cost (``benchmarks/cube_write.py``).
    The open arrays are cached per writer process and dropped when it is pickled.
    """

    def __init__(self, path: str | Path, config: dict, grid: Grid):
        self.path = Path(path)
        self.dims = grid.dims
        present = set(zarr.open_group(str(self.path), mode="r", use_consolidated=False).array_keys())
        # Only what the store holds: a cube from an older version may lack a newer variable.
        self.specs = {k: v for k, v in cube_variables(config).items() if k in present}
        self.sizes = {d: len(v[0]) for d, v in extra_coords(config).items()}
        self._arrays: dict | None = None

    def __getstate__(self) -> dict:
        return {**self.__dict__, "_arrays": None}

    def _open(self) -> dict:
        if self._arrays is None:
            group = zarr.open_group(str(self.path), mode="r+", use_consolidated=False)
            # write_empty_chunks: a finished point has every chunk on disk (even all-NaN), so a missing
            # chunk is damage that verify can name (cube.INTEGRITY)
            # (specs holds only the arrays the store has: checked once, in __init__)
            self._arrays = {
                name: group[name].with_config({"write_empty_chunks": True}) for name in self.specs
            }
        return self._arrays

    def point_arrays(self, values: dict) -> dict[str, np.ndarray]:
        """One point's data (not its status): each variable's values cast to its dtype and shaped as its
        chunk (length-1 swept dims); ValueError on a value of the wrong shape."""
        one = (1,) * len(self.dims)
        data = {}
        for name, spec in self.specs.items():
            if name == "status" or name not in values:
                continue
            shape = tuple(self.sizes[d] for d in spec.dims)
            value = np.asarray(values[name], dtype=object if spec.dtype == "object" else spec.dtype)
            if value.shape != shape:
                raise ValueError(f"point variable {name!r} has shape {value.shape}, the cube expects {shape}")
            if spec.dtype == "object":
                value = value.astype(str)
            data[name] = value.reshape(one + shape)
        return data

    def write(self, index: tuple[int, ...], status: int, values: dict) -> None:
        """Write one point. ``values`` maps variable names to scalars or arrays of the spec's shape."""
        data = self.point_arrays(values)
        arrays = self._open()
        at = tuple(slice(i, i + 1) for i in index)

        async def all_chunks():
            await asyncio.gather(
                *(arrays[name].async_array.setitem(at, value) for name, value in data.items())
            )

        if data:
            zarr_sync(all_chunks())
        # The commit mark, once the data is on disk: one byte into the point's own status chunk.
        arrays["status"][tuple(index)] = np.int8(status)

    def write_record(self, record: dict) -> dict:
        """Write a point record (see ``points``); returns it without its values, failed if unstorable."""
        try:
            self.write(record["index"], record["status"], record["values"])
        except (ValueError, TypeError) as exc:
            message = f"cannot store the point: {exc}"
            self.write(record["index"], FAILED, {"message": message})
            record = {**record, "status": FAILED, "message": message}
        return {k: v for k, v in record.items() if k != "values"}

    def read_record(self, index: tuple[int, ...], label: str) -> dict:
        """The record of a point written by a worker, read back from the cube as :meth:`write_record`
        returned it there: status, message and the measured times (``seconds``, ``cpu_seconds``)."""
        arrays = self._open()
        at = tuple(index)

        def value(name: str, default):
            return arrays[name][at] if name in arrays else default

        return {
            "index": at,
            "label": label,
            "status": int(arrays["status"][at]),
            "message": str(value("message", "")),
            "seconds": float(value("wall_time", 0.0)),
            "cpu_seconds": float(value("cpu_time", 0.0)),
        }


def read_status(path: str | Path) -> np.ndarray:
    """The status array of a cube (0 pending, 1 converged, 2 failed), read without consolidated metadata.

    Raises ValueError naming the cube if a status chunk is damaged (``foilsweep verify`` names which).
    """
    try:
        return np.asarray(zarr.open_array(Path(path) / "status", mode="r")[...])
    except (FileNotFoundError, KeyError):
        raise
    except Exception as exc:  # noqa: BLE001 - a damaged chunk raises anything from zstd to reshape
        raise ValueError(
            f"{path}: the status array is damaged ({type(exc).__name__}: {exc}); "
            f"`foilsweep verify {path}` names the points, resuming the sweep recomputes them"
        ) from exc


def read_restart_state(path: str | Path, index: tuple[int, ...]) -> str | None:
    """The stored ``restart_state`` text of one point, or None if the cube has no such variable."""
    group = zarr.open_group(str(path), mode="r", use_consolidated=False)
    if "restart_state" not in group:
        return None
    return str(group["restart_state"][tuple(index)])


def read_attrs(path: str | Path) -> dict:
    """A cube's dataset attributes, read without consolidated metadata."""
    return dict(zarr.open_group(str(path), mode="r", use_consolidated=False).attrs)


def update_attrs(path: str | Path, **attrs) -> None:
    """Change dataset attributes of a cube in place (consolidate afterwards)."""
    zarr.open_group(str(path), mode="r+", use_consolidated=False).attrs.update(attrs)


def consolidate(path: str | Path) -> None:
    """Consolidate the cube's metadata (done once at the end of a run)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # consolidated metadata is not (yet) part of the zarr v3 spec
        zarr.consolidate_metadata(str(path))


def is_cube(path: str | Path) -> bool:
    """Whether ``path`` holds a foilsweep cube (a zarr group with a config fingerprint)."""
    try:
        return "config_fingerprint" in read_attrs(path)
    except Exception:  # noqa: BLE001 - anything unreadable is "not a cube"
        return False


def open_cube(path: str | Path, *, chunks: dict | int | str | None = "stored") -> xr.Dataset:
    """Open a sweep cube lazily as an :class:`xarray.Dataset`.

    Parameters
    ----------
    path
        The cube's zarr directory (``results/cubes/<name>.zarr``).
    chunks
        ``"stored"`` (the default) gives dask arrays of the cube's own chunks, one per point (xarray's
        ``chunks={}``): what a large cube, or one still being written, wants. Anything else is passed to
        :func:`xarray.open_zarr`. ``None`` gives no dask: each variable
        is read whole, straight through zarr, the first time it is used, and kept. That is what a script
        that reads most of a cube wants (the workflow's figures and fits). A dask graph of one task per
        point and variable costs more than the reads: loading a 216-point cube took 5.3-7.4 s through
        dask and 1.2-1.7 s without.

    Returns
    -------
    xarray.Dataset
        Dims ``A, B, mu_t`` (``mu_f`` too unless ``mu_f: same``, ``branch`` for continuation sweeps),
        per-point variables as documented in docs/sweeps.md, the config and provenance in ``attrs``.
        Points not yet run have ``status == 0`` (pending); use ``ds.where(ds.status == 1)`` for converged.

    Raises
    ------
    FileNotFoundError
        If ``path`` does not exist.
    ValueError
        If ``path`` is not a foilsweep cube.
    """
    path = Path(path)
    chunks = {} if chunks == "stored" else chunks
    if not path.exists():
        raise FileNotFoundError(f"no cube at {path}")
    if not is_cube(path):
        raise ValueError(f"{path} is not a foilsweep cube (no zarr group with a sweep config)")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", category=RuntimeWarning)
        consolidated = (path / "zarr.json").exists() and "consolidated_metadata" in (
            path / "zarr.json"
        ).read_text()
        ds = xr.open_zarr(path, consolidated=consolidated or None, chunks=chunks)
    # zarr's variable-length strings come back as numpy's StringDType, which xarray cannot promote
    # against NaN: plain ds.where(ds.status == 1) would fail. Python strings keep every idiom working.
    for name, var in ds.data_vars.items():
        if var.dtype.kind == "T":
            ds[name] = var.astype(object)
    return ds


def _resolution_line(ds: xr.Dataset, converged: int) -> str:
    from foilsweep.analysis.cubes import UNDER_RESOLVED_TURNING, under_resolved

    try:
        coarse = int(under_resolved(ds).values.sum())
    except Exception as exc:  # noqa: BLE001 - a damaged chunk: say so, as for status
        return f"  under-resolved: max_turning DAMAGED ({type(exc).__name__}: {exc})"
    return (
        f"  under-resolved: {coarse} of {converged} converged points turn more than "
        f"{UNDER_RESOLVED_TURNING:g} rad over one interval (max_turning; docs/sweeps.md)"
    )


def describe_cube(path: str | Path) -> str:
    """A text summary of a cube (``foilsweep show``): dims, status counts, variables and provenance."""
    ds = open_cube(path)
    lines = [f"cube {path}", f"  title: {ds.attrs.get('title', '')}"]
    for d in ds["status"].dims:
        values = ds[d].values
        if values.dtype.kind in "fi" and len(values) > 1:
            span = f"{values.min():.6g} .. {values.max():.6g}"
        else:
            span = ", ".join(str(v) for v in values[:6]) + (" ..." if len(values) > 6 else "")
        lines.append(f"  dim {d}: {len(values)} ({span})")
    if ds.attrs.get("mu_f_same"):
        lines.append("  mu_f = mu_t (coordinate along mu_t)")
    try:
        status = np.asarray(ds["status"].values)
    except Exception as exc:  # noqa: BLE001 - a damaged chunk: say so, the rest still describes the cube
        lines.append(
            f"  status: DAMAGED ({type(exc).__name__}: {exc}); `foilsweep verify {path}` names the points"
        )
        status = np.zeros((0,), dtype="int8")
    counts = {
        name: int(np.count_nonzero(status == code)) for code, name in enumerate(STATUS_MEANINGS.split())
    }
    lines.append("  status: " + ", ".join(f"{v} {k}" for k, v in counts.items()) + f" of {status.size}")
    failed = np.argwhere(status == FAILED)
    for idx in failed[:5]:
        where = ", ".join(f"{d}={ds[d].values[i]}" for d, i in zip(ds["status"].dims, idx, strict=True))
        lines.append(f"    failed at {where}: {ds['message'].values[tuple(idx)]}")
    if len(failed) > 5:
        lines.append(f"    ... and {len(failed) - 5} more failed points (see the variable `message`)")
    if "max_turning" in ds and status.size:
        lines.append(_resolution_line(ds, counts["converged"]))
    checks = "crc32c checksums" if ds.attrs.get("integrity") == INTEGRITY else "no checksums (older cube)"
    lines.append(f"  integrity: {checks}; `foilsweep verify` (or show --verify) reads every chunk")
    others = [v for v in ds.data_vars if v not in ("status", "message")]
    lines.append("  variables: " + ", ".join(others))
    for key in ("source", "base", "leading_edge", "initial", "protocol", "numerics"):
        # a cube written before the leading edge existed is the paper's clamp
        missing = "clamped (not recorded: an older cube)" if key == "leading_edge" else ""
        lines.append(f"  {key}: {ds.attrs.get(key, missing)}")
    lines.append("  history: " + str(ds.attrs.get("history", "")).replace("\n", "\n           "))
    return "\n".join(lines)
