"""The nonlinear solver against the analytic linear cantilever (paper, Appendix B), friction off."""

import numpy as np
import pytest

import foilsweep
from foilsweep import linear


def tip_error(A, n=64, spp=400, periods=20):
    s = np.linspace(0.0, 1.0, n + 1)
    kappa0, kappa_t0 = linear.paper_initial_curvature(A, s)
    ds = foilsweep.simulate(A=A, B=1.0, mu_t=0.0, periods=periods, n=n, steps_per_period=spp,
                            kappa0=kappa0, kappa_t0=kappa_t0)  # fmt: skip
    exact = linear.LinearCantilever(A, 1.0, *linear.paper_initial_state(A)).tip(ds.t.values)
    return np.max(np.abs(ds.y.isel(s=-1).values - exact)) / np.max(np.abs(exact))


def test_paper_case_A001_within_3_percent_at_default_numerics():
    # the nonlinear model itself departs from linear theory by about 1 % at A = 0.01
    assert tip_error(0.01) < 0.03


def test_small_amplitude_within_1_percent_and_converging():
    coarse = tip_error(0.001, n=32, spp=200)
    default = tip_error(0.001)
    assert default < 0.01
    assert default < coarse / 3  # second order: a factor ~4 per halving of h and dt


@pytest.mark.parametrize("B, n", [(0.05, 128), (0.5, 64), (1.0, 64), (6.0, 64)])
def test_periodic_initial_state_gives_the_linear_tip_amplitude(B, n):
    # B = 0.05 has four times the wavenumber content of B = 1 near its second mode: it needs n = 128
    A = 0.001
    s = np.linspace(0.0, 1.0, n + 1)
    kappa0, kappa_t0 = linear.periodic_initial_curvature(A, B, s)
    ds = foilsweep.simulate(A=A, B=B, mu_t=0.0, periods=3, n=n, kappa0=kappa0, kappa_t0=kappa_t0)
    amplitude = np.max(np.abs(ds.y.isel(s=-1).values))
    assert amplitude == pytest.approx(linear.periodic_tip_amplitude(A, B), rel=0.01)
