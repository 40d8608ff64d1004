"""Cost of writing one point into a cube: the writer on this checkout against xarray's region write.

Every point of a finished cube is written again into two fresh templates of the same config, once through
``CubeWriter.write`` and once the way it was written before (``Dataset.to_zarr(region=...)`` for the data,
then the status byte through zarr), the two methods alternating point by point so that both see the same
load. Prints the median and mean milliseconds per point of each, and checks that the two stores hold the
same bytes in every chunk file (the cubes are identical, not merely close).

Run:  .venv/bin/python benchmarks/cube_write.py CUBE.zarr [--points N]
"""

from __future__ import annotations

import argparse
import json
import shutil
import statistics
import sys
import tempfile
import time
import warnings
from pathlib import Path

import numpy as np
import xarray as xr
import zarr

from foilsweep.sweep.config import expand_grid, normalize_config
from foilsweep.sweep.cube import CubeWriter, write_template


def region_write(writer: CubeWriter, index, status, values) -> None:
    """The earlier write: the point's data as a Dataset through xarray's region write, then its status."""
    data = writer.point_arrays(values)
    data = {n: v.astype(object) if writer.specs[n].dtype == "object" else v for n, v in data.items()}
    ds = xr.Dataset({name: (writer.dims + writer.specs[name].dims, v) for name, v in data.items()})
    region = {d: slice(i, i + 1) for d, i in zip(writer.dims, index, strict=True)}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ds.to_zarr(writer.path, region=region, mode="r+", consolidated=None, write_empty_chunks=True)
    zarr.open_group(str(writer.path), mode="r+")["status"][tuple(index)] = np.int8(status)


def stored_files(root: Path) -> dict[str, bytes]:
    return {str(p.relative_to(root)): p.read_bytes() for p in sorted(root.rglob("*")) if p.is_file()}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("cube", type=Path)
    ap.add_argument("--points", type=int, default=0, help="at most this many points (0: all)")
    args = ap.parse_args(argv)
    cube = xr.open_zarr(args.cube)
    config = normalize_config(json.loads(cube.attrs["config"]))
    grid = expand_grid(config)
    points = grid.points[: args.points] if args.points else grid.points
    with tempfile.TemporaryDirectory() as tmp:
        paths = {"CubeWriter.write": Path(tmp) / "new.zarr", "xarray region write": Path(tmp) / "old.zarr"}
        writers = {}
        for label, path in paths.items():
            if writers:  # one template, copied (it records the time it was created)
                shutil.copytree(next(iter(paths.values())), path)
            else:
                write_template(path, config, grid)
            writers[label] = CubeWriter(path, config, grid)
        names = [n for n in writers["CubeWriter.write"].specs if n != "status"]
        times: dict[str, list[float]] = {label: [] for label in paths}
        for point in points:
            sel = {d: i for d, i in zip(grid.dims, point.index, strict=True)}
            one = cube[names].isel(sel).load()
            values = {n: one[n].values for n in names}
            status = int(cube["status"].isel(sel).values)
            for label, writer in writers.items():
                start = time.perf_counter()
                if label == "CubeWriter.write":
                    writer.write(point.index, status, values)
                else:
                    region_write(writer, point.index, status, values)
                times[label].append(time.perf_counter() - start)
        print(f"{args.cube}: {len(points)} points, {len(names) + 1} variables each")
        for label, t in times.items():
            median, mean = statistics.median(t) * 1e3, statistics.mean(t) * 1e3
            print(f"  {label:<22} median {median:7.2f} ms  mean {mean:7.2f} ms")
        ratio = statistics.median(times["xarray region write"]) / statistics.median(times["CubeWriter.write"])
        print(f"  speed-up (medians): {ratio:.1f}x")
        a, b = (stored_files(p) for p in paths.values())
        differ = sorted(k for k in set(a) | set(b) if a.get(k) != b.get(k))
        if differ:
            print(f"  stores DIFFER in {len(differ)} files, e.g. {differ[:5]}")
            return 1
        print(f"  stores identical: {len(a)} files, byte for byte")
    return 0


if __name__ == "__main__":
    sys.exit(main())
