"""Integrity of a cube: read every chunk, name each damaged point and file, and reset damaged points.

A cube made with checksums (attribute ``integrity``, :data:`cube.INTEGRITY`) has zarr's ``crc32c`` codec
on every array and every chunk of a finished point on disk, so a flipped byte, a truncated chunk and a
deleted chunk are all found. An older cube (no checksums) still opens and resumes; there only chunks that
no longer decode are found, and a deleted chunk is indistinguishable from an unwritten one.
"""

from __future__ import annotations

import os
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import zarr

from .cube import CONVERGED, FAILED, INTEGRITY, PENDING

__all__ = ["Damage", "VerifyReport", "reset_points", "verify_cube"]

#: the variables every failed point writes (its other chunks are never written)
_FAILED_WRITES = ("status", "message")
#: bytes read at once while checking one array
_BLOCK_BYTES = 64 * 2**20


@dataclass(frozen=True)
class Damage:
    """One damaged chunk: the variable, its file (relative to the cube), the point (None: not a point's)."""

    variable: str
    file: str
    index: tuple[int, ...] | None
    problem: str


@dataclass
class VerifyReport:
    path: Path
    checksums: bool
    dims: tuple[str, ...] = ()
    coords: dict = field(default_factory=dict)
    damage: list[Damage] = field(default_factory=list)
    chunks: int = 0

    @property
    def points(self) -> list[tuple[int, ...]]:
        """The damaged points (indices along ``dims``), each once, in order."""
        return sorted({d.index for d in self.damage if d.index is not None})

    @property
    def unrepairable(self) -> list[Damage]:
        """Damage a recomputation cannot fix: coordinates, metadata."""
        return [d for d in self.damage if d.index is None]

    @property
    def ok(self) -> bool:
        return not self.damage

    def label(self, index: tuple[int, ...]) -> str:
        parts = []
        for d, i in zip(self.dims, index, strict=True):
            values = self.coords.get(d)
            parts.append(f"{d}={values[i]:.6g}" if values is not None and values.dtype.kind == "f" else
                         f"{d}={values[i] if values is not None else i}")  # fmt: skip
        return ", ".join(parts)

    def describe(self, limit: int = 50) -> str:
        how = "crc32c checksums" if self.checksums else "no checksums (older cube: only undecodable chunks)"
        head = f"cube {self.path}: {self.chunks} chunks read ({how})"
        if self.ok:
            return head + "; no damage"
        lines = [head + f"; {len(self.points)} damaged points, {len(self.unrepairable)} damaged other files"]
        by_point: dict = {}
        for d in self.damage:
            by_point.setdefault(d.index, []).append(d)
        shown = 0
        for index, items in by_point.items():
            if shown >= limit:
                lines.append(f"  ... and {len(by_point) - shown} more")
                break
            where = self.label(index) if index is not None else "cube"
            files = "; ".join(f"{d.file}: {d.problem}" for d in items)
            lines.append(f"  damaged {where}: {files}")
            shown += 1
        if self.points:
            lines.append("  resume (foilsweep sweep CONFIG --out CUBE) recomputes the damaged points")
        if self.unrepairable:
            lines.append("  coordinates or metadata are damaged: re-create the cube (--overwrite)")
        return "\n".join(lines)


def _chunk_file(name: str, chunk: tuple[int, ...]) -> str:
    return "/".join([name, "c", *map(str, chunk)])


def _present_chunks(path: Path, name: str, ndim: int) -> set[tuple[int, ...]]:
    """Chunk coordinates that have a file (default v3 key encoding ``c/i/j/...``)."""
    root = path / name / "c"
    out = set()
    if not root.is_dir():
        return out
    for dirpath, _, files in os.walk(root):
        rel = Path(dirpath).relative_to(root).parts
        if len(rel) == ndim - 1:
            for f in files:
                try:
                    out.add(tuple(int(p) for p in (*rel, f)))
                except ValueError:
                    continue
    return out


def _read_checked(arr, name: str, swept: int, present, report: VerifyReport):
    """Read the whole array in blocks; chunk by chunk where a block fails. Returns the values (damaged
    chunks as fill) and the damaged chunks as ``{chunk: problem}``."""
    shape = arr.shape
    out = np.full(shape, arr.fill_value, dtype=arr.dtype) if arr.dtype.kind != "T" else None
    bad: dict = {}
    report.chunks += len(present)
    if not shape:
        try:
            return arr[...], bad
        except Exception as exc:  # noqa: BLE001 - any decoding failure is damage
            return None, {(): f"unreadable ({type(exc).__name__}: {exc})"}
    per_row = max(1, int(np.prod(shape[1:], dtype=np.int64)) * max(1, arr.dtype.itemsize))
    step = max(1, _BLOCK_BYTES // per_row)
    for start in range(0, shape[0], step):
        block = slice(start, min(shape[0], start + step))
        try:
            values = arr[block]
            if out is not None:
                out[block] = values
            continue
        except Exception:  # noqa: BLE001 - find the chunks that fail
            pass
        for chunk in sorted(c for c in present if block.start <= c[0] < block.stop):
            sel = tuple(slice(i * s, (i + 1) * s) for i, s in zip(chunk, arr.chunks, strict=True))
            try:
                values = arr[sel]
                if out is not None:
                    out[sel] = values
            except Exception as exc:  # noqa: BLE001
                bad[chunk] = f"unreadable ({type(exc).__name__}: {str(exc)[:120]})"
    return out, bad


def verify_cube(path: str | os.PathLike) -> VerifyReport:
    """Read every chunk of a cube and report each damaged one, with its point.

    Damage: a chunk that does not decode (checksum mismatch, truncated, garbage) and, in a cube with
    checksums, a missing chunk of a finished point (converged: every variable; failed: status, message).
    Raises FileNotFoundError if there is no cube at ``path``.
    """
    path = Path(path)
    if not path.exists():
        raise FileNotFoundError(f"no cube at {path}")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            group = zarr.open_group(str(path), mode="r", use_consolidated=False)
            attrs = dict(group.attrs)
        except Exception as exc:  # noqa: BLE001
            report = VerifyReport(path, False)
            report.damage.append(Damage("", "zarr.json", None, f"unreadable ({type(exc).__name__}: {exc})"))
            return report
        report = VerifyReport(path, attrs.get("integrity") == INTEGRITY)
        names = sorted(group.keys())
        arrays = {}
        for name in names:
            try:
                arrays[name] = group[name]
            except Exception as exc:  # noqa: BLE001
                report.damage.append(Damage(name, f"{name}/zarr.json", None, f"unreadable ({exc})"))
        if "status" not in arrays:
            if not any(d.variable == "status" for d in report.damage):
                report.damage.append(Damage("status", "status/zarr.json", None, "missing"))
            return report
        dims = tuple(arrays["status"].metadata.dimension_names or ())
        report.dims = dims
        swept = len(dims)
        point_vars, other = {}, {}
        for name, arr in arrays.items():
            names_ = tuple(arr.metadata.dimension_names or ())
            if names_[:swept] == dims and arr.chunks[:swept] == (1,) * swept and name not in dims:
                point_vars[name] = arr
            else:
                other[name] = arr
        for name, arr in other.items():
            present = _present_chunks(path, name, arr.ndim) if arr.ndim else set()
            values, bad = _read_checked(arr, name, 0, present, report)
            for chunk, problem in bad.items():
                report.damage.append(Damage(name, _chunk_file(name, chunk), None, problem))
            if name in dims and values is not None and not bad:
                report.coords[name] = np.asarray(values)
        status_arr = point_vars["status"]
        present = {name: _present_chunks(path, name, arr.ndim) for name, arr in point_vars.items()}
        status, bad_status = _read_checked(status_arr, "status", swept, present["status"], report)
        for chunk, problem in bad_status.items():
            report.damage.append(Damage("status", _chunk_file("status", chunk), chunk[:swept], problem))
            status[chunk[:swept]] = PENDING  # recomputed anyway; its other chunks are not judged
        for name, arr in point_vars.items():
            if name == "status":
                continue
            _, bad = _read_checked(arr, name, swept, present[name], report)
            for chunk, problem in bad.items():
                report.damage.append(Damage(name, _chunk_file(name, chunk), chunk[:swept], problem))
        if report.checksums:
            zeros = lambda arr: (0,) * (arr.ndim - swept)  # noqa: E731 - per-point dims are one chunk
            for code, needed in ((CONVERGED, list(point_vars)), (FAILED, list(_FAILED_WRITES))):
                for index in map(tuple, np.argwhere(status == code)):
                    for name in needed:
                        if name not in point_vars:
                            continue
                        chunk = index + zeros(point_vars[name])
                        if chunk not in present[name]:
                            report.damage.append(Damage(name, _chunk_file(name, chunk), index, "missing"))
    report.damage.sort(key=lambda d: (d.index is not None, d.index or (), d.variable))
    return report


def reset_points(path: str | os.PathLike, indices) -> int:
    """Make points pending again: delete every chunk of theirs in every per-point array (status last is not
    needed: a deleted status chunk reads as pending). Returns how many points were reset."""
    path = Path(path)
    indices = [tuple(int(i) for i in index) for index in indices]
    if not indices:
        return 0
    group = zarr.open_group(str(path), mode="r", use_consolidated=False)
    dims = tuple(group["status"].metadata.dimension_names or ())
    swept = len(dims)
    # status first: from then on the point is pending whatever else a crash leaves behind
    for name in sorted(group.array_keys(), key=lambda k: k != "status"):
        arr = group[name]
        if tuple(arr.metadata.dimension_names or ())[:swept] != dims or name in dims:
            continue
        tail = (0,) * (arr.ndim - swept)
        for index in indices:
            f = path / _chunk_file(name, index + tail)
            f.unlink(missing_ok=True)
    return len(indices)
