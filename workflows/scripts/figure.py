"""Draw one paper figure from its cubes: figure.py LABEL key=CUBE ... --stem results/figures/LABEL.

The plotting function is foilsweep.figures.FIGURES[LABEL]; each key=CUBE becomes its keyword argument
(a key given several times becomes a list). Writes STEM.pdf and STEM.png in the shared style.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import foilsweep
from foilsweep import figures


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("label", choices=sorted(figures.FIGURES))
    parser.add_argument("cubes", nargs="+", help="key=path of each cube (zarr) the figure reads")
    parser.add_argument("--stem", required=True, help="output path without extension")
    parser.add_argument("--options", default="{}", help="extra keyword arguments as JSON")
    args = parser.parse_args(argv)
    kwargs: dict = {}
    for item in args.cubes:
        key, _, path = item.partition("=")
        cube = foilsweep.open_cube(path, chunks=None)  # read whole: no dask graph (open_cube)
        if key in kwargs:
            kwargs[key] = (kwargs[key] if isinstance(kwargs[key], list) else [kwargs[key]]) + [cube]
        else:
            kwargs[key] = cube
    kwargs.update(json.loads(args.options))
    fig = figures.FIGURES[args.label](**kwargs)
    Path(args.stem).parent.mkdir(parents=True, exist_ok=True)
    for path in figures.save(fig, args.stem):
        print(path)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
