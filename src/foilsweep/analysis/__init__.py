"""Trajectory analysis: periodicity, vibration amplitude, spectra, locomotion, scaling laws, boundary layer.

Every function takes a trajectory ``xarray.Dataset`` as returned by :func:`foilsweep.simulate` (see
``docs/trajectory.md``) and a window ``periods`` (the last ``periods`` heave periods; default the second
half of the run), and returns plain numbers, arrays or small named tuples. See ``docs/analysis.md``.

Three submodules sit beside them: :mod:`~foilsweep.analysis.cubes` reads sweep cubes (CF flag decoding,
selection, status and settle counts, the scaling and boundary-layer reductions the figures and fits share),
:mod:`~foilsweep.analysis.derived` holds total versions of the functions here for tiny or failed grids, and
:mod:`~foilsweep.analysis.paper` owns the paper's claimed values and the tolerances fits are judged by;
:mod:`~foilsweep.analysis.dynamics` marks bifurcations along a sweep axis from a cube's Floquet variables.
"""

from . import cubes, derived, dynamics, paper  # noqa: F401  (submodules: analysis.cubes, .derived, ...)
from .boundary_layer import (
    PAPER_EXPONENTS,
    ShapeDerivatives,
    boundary_layer,
    collapse_metric,
    rescale_boundary_layer,
    shape_derivatives,
)
from .locomotion import (
    Mean,
    Settledness,
    WaveSpeed,
    body_frame,
    drift_per_period,
    mean_power,
    mean_speed,
    per_period,
    period_means,
    settledness,
    wave_speed,
)
from .periodicity import Periodicity, periodicity, return_mismatch, stroboscopic, symmetry_mismatch
from .scaling import PAPER_SCALING, PowerLaw, fit_power_law, local_exponents
from .vibration import (
    Peaks,
    VibrationAmplitude,
    linear_resonances,
    resonance_peaks,
    signal_spectrum,
    spectrum,
    vibration_amplitude,
)
from .window import free_end, leading_edge, protocol, samples_per_period, trailing, values_at, window_bounds

__all__ = [
    "free_end",
    "leading_edge",
    "trailing",
    "samples_per_period",
    "values_at",
    "window_bounds",
    "protocol",
    "Periodicity",
    "periodicity",
    "return_mismatch",
    "stroboscopic",
    "symmetry_mismatch",
    "VibrationAmplitude",
    "vibration_amplitude",
    "spectrum",
    "signal_spectrum",
    "Peaks",
    "resonance_peaks",
    "linear_resonances",
    "Mean",
    "mean_speed",
    "mean_power",
    "period_means",
    "drift_per_period",
    "per_period",
    "WaveSpeed",
    "wave_speed",
    "body_frame",
    "Settledness",
    "settledness",
    "PowerLaw",
    "fit_power_law",
    "local_exponents",
    "PAPER_SCALING",
    "ShapeDerivatives",
    "shape_derivatives",
    "boundary_layer",
    "rescale_boundary_layer",
    "collapse_metric",
    "PAPER_EXPONENTS",
]
