"""foilsweep: an inextensible elastic foil heaved through anisotropic Coulomb friction (Wang & Alben)."""

from importlib import import_module

from .metadata import VERSION as __version__  # from the installed metadata: typed once, in pyproject.toml

__all__ = ["simulate", "ConvergenceError", "open_cube", "linear", "analysis", "__version__"]

from .errors import ConvergenceError  # noqa: E402
from .simulate import simulate  # noqa: E402  (the function shadows its module name on purpose)

_LAZY = {
    "open_cube": ("foilsweep.sweep", "open_cube"),
}


def __getattr__(name):
    # Lazy so that the heavier layers (dask, zarr, matplotlib) load only when used.
    if name in _LAZY:
        module, attr = _LAZY[name]
        return getattr(import_module(module), attr)
    if name in ("linear", "analysis", "dynamics", "sweep", "figures", "kernel"):
        return import_module(f"foilsweep.{name}")
    raise AttributeError(f"module 'foilsweep' has no attribute {name!r}")
