"""What every output says about where it came from: the package version and the paper it reproduces.

The version is read from the installed package's metadata, so it is typed once (``pyproject.toml``). This
module imports nothing of foilsweep, so any layer may use it without an arrow pointing up to the package.
"""

from __future__ import annotations

from importlib import metadata

__all__ = ["REFERENCE", "VERSION"]

try:
    VERSION = metadata.version("foilsweep")
except metadata.PackageNotFoundError:  # sources on sys.path without an install: say so, do not guess
    VERSION = "0+unknown"

#: the paper, for the CF ``references`` attribute of trajectories and cubes
REFERENCE = (
    "X. Wang and S. Alben, Dynamics and locomotion of flexible foils in a frictional environment, "
    "Proc. R. Soc. A (2018)"
)
