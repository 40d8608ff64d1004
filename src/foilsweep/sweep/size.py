"""Refuse, before any work, a sweep whose cube would not fit the disk or whose run would not fit memory."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ..resources import available_memory, format_bytes, free_disk, trajectory_bytes
from ._errors import TooLargeError
from .config import Grid
from .cube import cube_variables, extra_coords

__all__ = ["check_fits", "cube_footprint"]

#: bytes of an object (string) chunk budgeted per point: a message or a continuation state
_STRING_BYTES = {"message": 256, "restart_state": 4096}


def cube_footprint(config: dict, block: int = 4096) -> tuple[int, int]:
    """``(bytes on disk, files)`` one finished point adds to the cube: each variable is its own chunk
    file, rounded up to the file system's block."""
    sizes = {d: len(v[0]) for d, v in extra_coords(config).items()}
    total = files = 0
    for name, spec in cube_variables(config).items():
        count = int(np.prod([sizes[d] for d in spec.dims], dtype=np.int64)) if spec.dims else 1
        raw = _STRING_BYTES.get(name, 64) if spec.dtype == "object" else count * np.dtype(spec.dtype).itemsize
        total += math.ceil((raw + 4) / block) * block  # + the crc32c
        files += 1
    return total, files


def check_fits(out: Path, config: dict, grid: Grid, pending: int, workers: int) -> None:
    """Raise :class:`TooLargeError` with the numbers if the pending points' chunks would not fit the disk
    (bytes or inodes) under ``out``, or ``workers`` simultaneous points would not fit memory."""
    problems = []
    free, inodes, block = free_disk(out)
    per_point, files = cube_footprint(config, block)
    need = pending * per_point
    if need > free:
        problems.append(
            f"the cube needs about {format_bytes(need)} for {pending} points ({format_bytes(per_point)} in "
            f"{files} chunk files each) but {out.parent} has {format_bytes(free)} free"
        )
    if inodes is not None and pending * files > inodes:
        problems.append(
            f"the cube needs {pending * files} files ({files} per point x {pending} points) but the file "
            f"system has {inodes} free inodes"
        )
    numerics = config["numerics"]
    saved = config["periods"] * numerics["steps_per_period"] // numerics["save_every"] + 1
    per_worker = trajectory_bytes(numerics["n"], saved, config["base"] == "free")
    memory = available_memory()
    running = max(1, min(workers, pending))
    if memory is not None and running * per_worker > memory:
        problems.append(
            f"{running} points at once need about {format_bytes(running * per_worker)} of memory "
            f"({format_bytes(per_worker)} each: n = {numerics['n']}, {saved} saved steps) but "
            f"{format_bytes(memory)} is available; fewer --workers, a larger save_every or fewer periods"
        )
    if problems:
        raise TooLargeError(f"sweep {config['name']} would not fit: " + "; ".join(problems))
