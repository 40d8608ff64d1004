"""foilsweep.analysis on real trajectories from foilsweep.simulate (short runs, coarse numerics)."""

import numpy as np
import pytest

import foilsweep
from foilsweep import analysis, linear

N = 32


@pytest.fixture(scope="module")
def linear_periodic_run():
    A, B = 0.01, 1.0
    s = np.linspace(0, 1, N + 1)
    kappa0, kappa_t0 = linear.periodic_initial_curvature(A, B, s)
    return foilsweep.simulate(
        A=A, B=B, mu_t=0.0, mu_f=0.0, base="fixed", periods=6, n=N, steps_per_period=200,
        kappa0=kappa0, kappa_t0=kappa_t0,
    )  # fmt: skip


@pytest.fixture(scope="module")
def free_run():
    return foilsweep.simulate(
        A=0.1, B=10.0, mu_t=100.0, mu_f=0.01, base="free", periods=5, n=N, steps_per_period=200
    )


def test_linear_periodic_run_is_symmetric_period_one(linear_periodic_run):
    # mu = 0 leaves the free modes the start-up excites undamped; at n = 32 they are a few 1e-3 of the motion,
    # so the tolerance is 1e-2 (the solver's own test asks the amplitude to 1 %).
    result = analysis.periodicity(linear_periodic_run, periods=6, rtol=1e-2)
    assert (result.period, result.symmetric) == (1, True)
    va = analysis.vibration_amplitude(linear_periodic_run, periods=6)
    assert va.amplitude == pytest.approx(linear.periodic_tip_amplitude(0.01, 1.0), rel=1e-2)
    freq, amp = analysis.spectrum(linear_periodic_run, periods=6)
    assert freq[np.argmax(amp[1:]) + 1] == pytest.approx(1.0)  # the heave frequency dominates


def test_fixed_base_run_settles_on_symmetric_period_one():
    # fig:periodorbit / FIGURES.md: A = 0.3, mu = 1, B = 0.6 settles on a symmetric period-1 orbit. At this
    # coarse resolution the returns jitter at about 1.5e-3 of the motion without any trend, so the
    # classifier must see through it rather than call the state period 4 or not periodic.
    ds = foilsweep.simulate(A=0.3, B=0.6, mu_t=1.0, periods=60, n=N, steps_per_period=200)
    result = analysis.periodicity(ds, periods=40)
    assert (result.period, result.symmetric) == (1, True)
    assert analysis.settledness(ds, periods=40).steady


def test_free_run_at_large_mu_t_locomotes_left_with_travelling_wave(free_run):
    u = analysis.mean_speed(free_run, periods=2)
    assert u.value < 0
    assert u.drift < 0  # still speeding up: mu_f = 0.01 settles over hundreds of periods
    wave = analysis.wave_speed(free_run, periods=2)
    assert wave.speed > 0  # toward the free end, in the frame of the leading edge
    assert wave.straightness < 0.05  # nearly straight contours away from the leading edge
    assert wave.speed >= abs(u.value)  # the body slips behind its wave (that is what makes thrust)
    p = analysis.mean_power(free_run, periods=2)
    assert p.value > 0  # the heave does work on average
    le = analysis.leading_edge(free_run, periods=2, recentre=True)
    assert np.max(np.abs(le.x.values)) < 0.5 * abs(u.value)  # recentred path stays near its start


@pytest.mark.xfail(
    strict=True,
    reason="at mu_t = 100 the solver's wave speed is 1.65 |u| (converged: same at n = 64, 400 steps); the "
    "ratio only approaches 1 at larger mu_t (1.08 at 1e3, 0.99 at 1e4), see the test below",
)
def test_free_run_wave_speed_close_to_mean_speed(free_run):
    u = analysis.mean_speed(free_run, periods=2)
    wave = analysis.wave_speed(free_run, periods=2)
    assert wave.speed == pytest.approx(abs(u.value), rel=0.25)


def test_boundary_layer_of_real_run_uses_consistent_curvature(free_run):
    # the kernel's kappa and the curvature of its (x, y) shape must agree (same sign convention), so the
    # default source is the more accurate kappa; the clamped leading edge has zero slope
    profile = analysis.boundary_layer(free_run)
    assert profile.attrs["source"] == "kappa"
    from_shape = analysis.boundary_layer(free_run, source="shape")
    scale = float(np.max(np.abs(profile.y_x)))
    np.testing.assert_allclose(from_shape.y_x, profile.y_x, atol=1e-3 * scale)
    assert abs(float(profile.y_x[0])) < 1e-3 * scale
    assert float(profile.xi[0]) == 0.0 and float(profile.xi[-1]) > 0.9
    info = analysis.protocol(free_run, periods=2)
    assert info["window"] == pytest.approx((3.0, 5.0))
    assert info["n"] == N and info["steps_per_period"] == 200


def test_wave_speed_approaches_mean_speed_as_transverse_friction_grows():
    # the paper's travelling-wave argument (y_x - y_t / U -> 0 outside the boundary layer) gives U_w = |u|
    # in the limit of large mu_t; check that the ratio tends to 1
    ratios = []
    for mu_t in (100.0, 1000.0, 10000.0):
        ds = foilsweep.simulate(
            A=0.1, B=10.0, mu_t=mu_t, mu_f=0.01, base="free", periods=5, n=N, steps_per_period=200
        )
        ratios.append(
            analysis.wave_speed(ds, periods=2).speed / abs(analysis.mean_speed(ds, periods=2).value)
        )
    assert abs(ratios[2] - 1) < abs(ratios[1] - 1) < abs(ratios[0] - 1)
    assert abs(ratios[1] - 1) < 0.15
    assert abs(ratios[2] - 1) < 0.03


def test_continuation_segment_is_analysed_over_its_whole_length():
    first = foilsweep.simulate(A=0.1, B=1.0, mu_t=1.0, periods=3, n=N, steps_per_period=200)
    step = foilsweep.simulate(A=0.1, B=1.1, mu_t=1.0, periods=4, n=N, steps_per_period=200, restart=first)
    assert float(step.t[0]) > 3.0  # the start time is not repeated
    freq, _ = analysis.spectrum(step, periods=4)
    assert freq[1] == pytest.approx(0.25)
    assert analysis.vibration_amplitude(step, periods=4).positive.size == 4
    assert np.isfinite(analysis.periodicity(step, periods=4).mismatch)
    assert np.isfinite(analysis.mean_power(step, periods=4).value)
