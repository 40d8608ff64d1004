"""What this machine can hold: available memory and free disk, for refusing work that would not fit."""

from __future__ import annotations

import os
import shutil
from pathlib import Path

__all__ = ["available_memory", "free_disk", "format_bytes", "trajectory_bytes"]


def available_memory() -> int | None:
    """Bytes of memory available to a new process (MemAvailable, else free pages), or None if unknown."""
    try:
        with open("/proc/meminfo", encoding="ascii") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except OSError:
        pass
    try:
        return os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    except (ValueError, OSError, AttributeError):
        return None


def free_disk(path: str | os.PathLike) -> tuple[int, int | None, int]:
    """``(free bytes, free inodes or None, block size)`` of the file system that holds (or would hold)
    ``path``: its nearest existing ancestor."""
    p = Path(path).absolute()
    while not p.exists():
        p = p.parent
    free = shutil.disk_usage(p).free
    try:
        st = os.statvfs(p)
    except (OSError, AttributeError):
        return free, None, 4096
    inodes = st.f_favail if st.f_files > 0 else None  # some file systems report no inode limit as 0
    return free, inodes, max(512, st.f_frsize or st.f_bsize or 4096)


def format_bytes(n: float) -> str:
    for unit in ("B", "KiB", "MiB", "GiB", "TiB", "PiB"):
        if abs(n) < 1024 or unit == "PiB":
            return f"{n:.3g} {unit}" if unit != "B" else f"{int(n)} B"
        n /= 1024
    return f"{n:.3g} PiB"


#: float64 values saved per node and per saved step (x, y, x_t, y_t, kappa, tension), and per saved step
_FIELDS, _SCALARS_AND_INTS = 6, 16


def trajectory_bytes(n: int, saved_steps: int, free: bool = True) -> int:
    """Bytes a trajectory of ``saved_steps`` saved steps at ``n`` intervals needs in memory: the saved
    arrays (allocated at once, and about as much again when reduced or copied) plus the solver's dense
    m x m matrices (the inverse Jacobian, the structured Jacobian and its four arrays of node tangents)."""
    m = n + 1 if free else n
    saved = saved_steps * (_FIELDS * (n + 1) + _SCALARS_AND_INTS) * 8
    return int(2 * saved + 6 * m * m * 8)
