"""Moved to :mod:`foilsweep.analysis.derived`; these names stay importable from here for older scripts."""

from foilsweep.analysis.derived import (  # noqa: F401
    amplitude_spectrum,
    collapse_spread,
    log_peaks,
    nearest_peak,
    powerlaw_fit,
    x_derivatives,
)
