"""What a run does with what is at ``--out``: one decision, shown by the dry run and carried out by the run.

:func:`decide` reads the cube (verifying it when resuming) and writes nothing; it raises the refusal the run
would raise, or returns a :class:`Decision` saying what the run works from: a new cube, a replaced one, or a
resumed one with its damaged points (and, with ``retry_failed``, its failed points) pending again.
:func:`prepare` carries that out under the run's lock. ``plan_sweep`` and ``run_sweep`` both call
:func:`decide`, so the plan says exactly what the run does.
"""

from __future__ import annotations

import json
import shutil
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ._errors import CubeDamagedError, SweepError
from .config import Grid, config_differences, config_fingerprint, reorder_grid
from .cube import FAILED, PENDING, is_cube, read_attrs, write_template
from .verify import VerifyReport, reset_points, verify_cube

__all__ = ["NEW", "OVERWRITE", "RESUME", "ConfigMismatchError", "Decision", "decide", "prepare"]

#: the three things a run can do with ``--out``
NEW, OVERWRITE, RESUME = "new", "overwrite", "resume"


class ConfigMismatchError(SweepError):
    """``--out`` holds a cube made from another config; ``differences`` names the differing keys."""

    def __init__(self, out: Path, differences: list[str]):
        self.out, self.differences = out, differences
        super().__init__(
            f"{out} was made from a different config (differs in: {', '.join(differences)}); "
            "use --overwrite to replace it, or --out for a new cube"
        )


@dataclass(frozen=True)
class Decision:
    """What a run does at ``out``.

    ``action`` is :data:`NEW` (nothing there, or an empty directory), :data:`OVERWRITE` (a cube replaced
    by a new template) or :data:`RESUME`. ``grid`` is in the stored cube's order when resuming. ``status``
    is the status the run works from: the stored one with the damaged points (``report.points``) pending,
    and the failed ones too with ``retry_failed``; all pending for a new template. ``fits_pending`` is the
    count the disk and memory check prices (the pending points before ``retry_failed``, as failed points
    already hold their chunks).
    """

    out: Path
    action: str
    grid: Grid
    status: np.ndarray
    fits_pending: int
    report: VerifyReport | None = None
    retried: int = 0

    @property
    def damaged(self) -> list[tuple[int, ...]]:
        return self.report.points if self.report is not None else []

    @property
    def pending(self) -> int:
        return int(np.count_nonzero(self.status == PENDING))

    @property
    def finished(self) -> int:
        return self.grid.size - self.pending

    def describe(self) -> str:
        """The plan's ``state``: ``new``, ``overwrite: ...`` or ``resume: ...``."""
        if self.action == NEW:
            return NEW
        if self.action == OVERWRITE:
            return f"overwrite: the cube at {self.out} is replaced"
        text = f"resume: {self.finished} of {self.grid.size} points already finished"
        if self.damaged:
            text += f"; {len(self.damaged)} damaged points recomputed"
        if self.retried:
            text += f"; {self.retried} failed points run again"
        return text


def decide(
    out: Path, config: dict, grid: Grid, *, overwrite: bool = False, retry_failed: bool = False
) -> Decision:
    """What a run of ``config`` does at ``out``; reads (and verifies a cube to resume), writes nothing.

    Raises
    ------
    SweepError
        ``out`` is a file, or a non-empty directory that is not a cube (refused even with ``overwrite``),
        or a cube of another grid shape.
    ConfigMismatchError
        ``out`` holds a cube of another config (and not ``overwrite``).
    CubeDamagedError
        The cube to resume has damaged coordinates or metadata (damaged points are made pending instead).
    """
    exists = out.exists()
    if exists and not out.is_dir():
        raise SweepError(f"--out {out} exists and is not a directory")
    cube = exists and is_cube(out)
    if exists and not cube and any(out.iterdir()):
        # Not even --overwrite deletes a directory that is not ours.
        raise SweepError(
            f"{out} exists and is not a foilsweep cube; refusing to touch it (pick another --out)"
        )
    if not cube or overwrite:
        status = np.full(grid.shape, PENDING, dtype=np.int8)
        return Decision(out, OVERWRITE if cube else NEW, grid, status, fits_pending=grid.size)
    attrs = read_attrs(out)
    if attrs.get("config_fingerprint") != config_fingerprint(config):
        stored = json.loads(attrs.get("config", "{}"))
        differences = config_differences(stored, config) if stored else ["(no stored config)"]
        if differences:
            raise ConfigMismatchError(out, differences)
        # The same content under another fingerprint: one computed before log-spaced axes were hashed at
        # fingerprint.LOG_AXIS_DIGITS (its last bits came from that machine's numpy). The cube resumes.
    import zarr

    shape = tuple(zarr.open_array(str(out / "status"), mode="r").shape)  # metadata: works if damaged
    if shape != grid.shape:
        raise SweepError(f"{out} has shape {shape}, the config's grid {grid.shape}; use --overwrite")
    # verify before reading the stored coordinates: a damaged coordinate is refused as damage (exit 3)
    report = verify_cube(out)
    if report.unrepairable:
        raise CubeDamagedError(report.describe(limit=10))
    grid = reorder_grid(grid, _stored_coords(out, grid), config.get("continuation"))
    status = _status_with_pending(out, report.points)
    fits_pending = int(np.count_nonzero(status == PENDING))
    retried = 0
    if retry_failed:
        retried = int(np.count_nonzero(status == FAILED))
        status = np.where(status == FAILED, PENDING, status).astype(status.dtype)
    return Decision(out, RESUME, grid, status, fits_pending, report, retried)


def prepare(decision: Decision, config: dict, progress: bool = True) -> int:
    """Carry the decision out (under the cube's lock): write the template of a new or replaced cube, or
    reset a resumed cube's damaged points to pending. Returns how many points were reset."""
    out = decision.out
    # Under the lock no one else writes a template of this cube: any left is from a killed run.
    for stale in out.parent.glob(f".{out.name}.template-*") if out.parent.is_dir() else ():
        shutil.rmtree(stale, ignore_errors=True)
    if decision.action == RESUME:
        if decision.damaged and progress:
            text = decision.report.describe(limit=10)
            print(
                text.replace("resume (foilsweep sweep CONFIG --out CUBE) recomputes", "recomputing"),
                file=sys.stderr,
            )
        return reset_points(out, decision.damaged)
    out.parent.mkdir(parents=True, exist_ok=True)
    write_template(out, config, decision.grid)
    return 0


def _stored_coords(out: Path, grid: Grid) -> dict:
    import zarr

    group = zarr.open_group(str(out), mode="r", use_consolidated=False)
    return {d: np.asarray(group[d][...]) for d in grid.dims if d != "branch" and d in group}


def _status_with_pending(out: Path, points: list[tuple[int, ...]]) -> np.ndarray:
    """The stored status with ``points`` pending, as it reads once :func:`prepare` has reset them; read
    around their chunks when one of them does not decode (row by row, then point by point in a bad row)."""
    import zarr

    arr = zarr.open_array(str(out / "status"), mode="r")
    try:
        status = np.asarray(arr[...])
    except Exception:  # noqa: BLE001 - a damaged status chunk (verify has named it): read the others
        status = np.full(arr.shape, PENDING, dtype=arr.dtype)
        damaged = set(points)
        for row in range(arr.shape[0]):
            try:
                status[row] = arr[row]
            except Exception:  # noqa: BLE001
                for rest in np.ndindex(arr.shape[1:]):
                    index = (row, *rest)
                    if index not in damaged:
                        status[index] = arr[index]
    for index in points:
        status[index] = PENDING
    return status
