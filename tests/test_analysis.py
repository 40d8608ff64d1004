"""foilsweep.analysis on synthetic trajectories whose period, symmetry, spectrum and means are known."""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from foilsweep import analysis, linear
from synthetic import free_end_trajectory, locomoting_trajectory, make_trajectory, sinusoids, times

GOLDEN = (np.sqrt(5) - 1) / 2

# (components (a, nu, phase), period, symmetric). Symmetry y(t + 1/2 + j) = -y(t) holds iff every component
# flips sign under the same shift: a component at nu = m / N flips under 1/2 + j iff m (1/2 + j) / N is half
# an odd integer -- worked out by hand for each case.
CASES = {
    "sym P1 (odd harmonics)": ([(0.3, 1, 0.0), (0.05, 3, 0.3)], 1, True),
    "asym P1 (even harmonic)": ([(0.3, 1, 0.0), (0.05, 2, 0.3)], 1, False),
    "sym P3": ([(0.3, 1, 0.0), (0.08, 1 / 3, 0.2)], 3, True),
    "asym P5": ([(0.3, 1, 0.0), (0.08, 2 / 5, 0.2)], 5, False),
    "P6 (never exactly symmetric)": ([(0.3, 1, 0.0), (0.08, 1 / 6, 0.2)], 6, False),
    "sym P13": ([(0.3, 1, 0.0), (0.1, 1 / 13, 0.0)], 13, True),
    "asym P13": ([(0.3, 1, 0.0), (0.1, 1 / 13, 0.0), (0.05, 2 / 13, 0.4)], 13, False),
    "sym P7": ([(0.3, 1, 0.0), (0.1, 1 / 7, 0.5)], 7, True),
    "sym P9": ([(0.3, 1, 0.0), (0.1, 1 / 9, 0.5), (0.03, 3 / 9, 0.1)], 9, True),
    "asym P10": ([(0.3, 1, 0.0), (0.1, 1 / 10, 0.5)], 10, False),
    "asym P15": ([(0.3, 1, 0.0), (0.1, 1 / 15, 0.0), (0.05, 2 / 15, 0.4)], 15, False),
    "sym P17": ([(0.3, 1, 0.0), (0.1, 1 / 17, 0.2), (0.02, 3 / 17, 0.0)], 17, True),
    "asym P20": ([(0.3, 1, 0.0), (0.1, 1 / 20, 0.5)], 20, False),
    "quasi-periodic": ([(0.3, 1, 0.0), (0.1, GOLDEN, 0.0)], 0, False),
    "quasi-periodic, incommensurate with 1/2": ([(0.3, 1, 0.0), (0.1, 1 + np.sqrt(2) / 10, 0.0)], 0, False),
}


def run(components, periods=44, spp=50, noise=0.0, t_start=0.0, seed=0):
    f, f_t = sinusoids(components)
    ds = free_end_trajectory(f, f_t, periods, spp, t_start=t_start)
    if noise:
        rng = np.random.default_rng(seed)
        scale_y = 0.5 * float(np.ptp(ds.y.isel(s=-1).values))
        scale_v = 0.5 * float(np.ptp(ds.y_t.isel(s=-1).values))
        ds["y"] = ds.y + noise * scale_y * rng.standard_normal(ds.y.shape)
        ds["y_t"] = ds.y_t + noise * scale_v * rng.standard_normal(ds.y_t.shape)
    return ds


@pytest.mark.parametrize("name", list(CASES))
@pytest.mark.parametrize("noise", [0.0, 1e-6])
def test_periodicity_and_symmetry_of_known_signals(name, noise):
    components, period, symmetric = CASES[name]
    ds = run(components, noise=noise)
    result = analysis.periodicity(ds, periods=42)
    assert (result.period, result.symmetric) == (period, symmetric)
    if period:
        assert result.mismatch < 1e-3
    else:
        assert result.mismatch > 1e-3


@pytest.mark.parametrize("spp", [49, 50, 64])
@pytest.mark.parametrize("t_start", [0.0, 137.0])
def test_odd_samples_per_period_and_restarted_times(spp, t_start):
    # with an odd number of samples per period the half-integer times are interpolated
    for name in ("sym P3", "asym P5", "sym P13"):
        components, period, symmetric = CASES[name]
        ds = run(components, periods=30, spp=spp, t_start=t_start)
        result = analysis.periodicity(ds, periods=28)
        assert (result.period, result.symmetric) == (period, symmetric), name


def test_slow_transient_does_not_spoil_period_but_fast_one_does():
    f, f_t = sinusoids(CASES["sym P1 (odd harmonics)"][0])
    t_mid = 20.0

    def with_drift(rate):
        # the free end drifts slowly (rate per period, relative to the scale 0.35) across the window
        def g(t):
            return f(t) + rate * 0.35 * (t - t_mid)

        def g_t(t):
            return f_t(t) + rate * 0.35

        return analysis.periodicity(free_end_trajectory(g, g_t, 40, 50), periods=40)

    slow = with_drift(2e-4)  # 8e-3 of the scale across the window, 2e-4 per period
    assert slow.period == 1
    assert with_drift(5e-3).period == 0


def decaying_component(nu, eps, rate=0.003):
    """Symmetric period 1 plus a slowly decaying component of frequency nu and amplitude eps."""

    def f(t):
        return 0.3 * np.sin(2 * np.pi * t) + eps * np.exp(-rate * t) * np.cos(2 * np.pi * nu * t)

    def f_t(t):
        w = 2 * np.pi * nu
        return 0.6 * np.pi * np.cos(2 * np.pi * t) - eps * np.exp(-rate * t) * (
            rate * np.cos(w * t) + w * np.sin(w * t)
        )

    return analysis.periodicity(free_end_trajectory(f, f_t, 44), periods=42)


def test_residual_component_passing_by_accident_is_not_a_period():
    # nu = 0.27 returns nearly at N = 11 (11 nu = 2.97): N = 11 passes 1e-3 but only 2.6 times better than
    # N = 4, so it is an accident; the state is period 1, still settling (mismatch above rtol)
    result = decaying_component(0.27, 8e-4)
    assert result.period == 1 and result.symmetric
    assert 1e-3 < result.mismatch < 1e-2
    # the same decaying component at exactly nu = 1/4 is a period-4 state: it returns 80 times better at 4
    assert decaying_component(0.25, 8e-4).period == 4
    # ... unless it is below the tolerance: then the smallest period within rtol, 1, is the answer
    assert decaying_component(0.25, 2e-4).period == 1


def test_period_needs_two_repetitions_and_bad_arguments():
    ds = run(CASES["sym P13"][0], periods=20)
    assert analysis.periodicity(ds, periods=20).period == 0  # 13 cannot be confirmed in 20 periods
    assert np.isnan(analysis.return_mismatch(ds, 20, 20)[12])
    with pytest.raises(ValueError, match="max_period"):
        analysis.periodicity(ds, max_period=0)
    with pytest.raises(ValueError, match="rtol"):
        analysis.periodicity(ds, rtol=-1)
    with pytest.raises(ValueError, match="periods"):
        analysis.periodicity(ds, periods=50)
    with pytest.raises(ValueError, match="periods"):
        analysis.periodicity(ds, periods=1)
    with pytest.raises(ValueError, match="ds"):
        analysis.periodicity(ds.drop_vars("y_t"))


def test_symmetry_mismatch_finds_the_shift():
    ds = run(CASES["sym P13"][0])
    mism = analysis.symmetry_mismatch(ds, 13, periods=40)
    assert np.nanargmin(mism) == 6  # 2j + 1 = 13
    assert np.sum(mism < 1e-3) == 1


def test_trailing_window_and_free_end():
    ds = run(CASES["sym P1 (odd harmonics)"][0], periods=20, spp=50)
    w = analysis.trailing(ds, 5)
    assert w.sizes["t"] == 5 * 50 + 1
    assert float(w.t[0]) == pytest.approx(15.0)
    assert float(w.t[-1]) == pytest.approx(20.0)
    assert analysis.trailing(ds).sizes["t"] == 10 * 50 + 1  # default: second half
    end = analysis.free_end(ds)
    assert set(end.data_vars) >= {"y", "y_t", "x", "x_t"}
    assert end.y.dims == ("t",)
    np.testing.assert_array_equal(end.y.values, ds.y.values[:, -1])
    assert analysis.samples_per_period(ds) == 50
    with pytest.raises(ValueError, match="periods"):
        analysis.trailing(ds, 21)
    with pytest.raises(ValueError, match="periods"):
        analysis.trailing(ds, -1)


def dense_extremes(f, lo, count):
    pos, neg = [], []
    for m in range(count):
        t = np.linspace(lo + m, lo + m + 1, 200001)
        pos.append(f(t).max())
        neg.append(f(t).min())
    return np.array(pos), np.array(neg)


def test_vibration_amplitude_matches_dense_extremes():
    components = [(0.3, 1, 0.1), (0.06, 2, 1.0), (0.04, 0.5, 0.0)]  # period 2, lopsided
    f, _ = sinusoids(components)
    ds = run(components, periods=12, spp=50)
    va = analysis.vibration_amplitude(ds, periods=8)
    pos, neg = dense_extremes(f, 4.0, 8)
    np.testing.assert_allclose(va.positive, pos, atol=2e-5)
    np.testing.assert_allclose(va.negative, neg, atol=2e-5)
    assert va.amplitude == pytest.approx(np.mean((pos - neg) / 2), abs=2e-5)
    # alternate periods differ (period 2) -- visible in the per-period values
    assert abs(va.positive[0] - va.positive[1]) > 1e-2


def test_vibration_amplitude_of_pure_tone():
    ds = run([(0.2, 1, 0.7)], periods=6, spp=20)
    va = analysis.vibration_amplitude(ds, periods=4)
    np.testing.assert_allclose(va.positive, 0.2, rtol=2e-4)
    np.testing.assert_allclose(va.negative, -0.2, rtol=2e-4)


def test_spectrum_amplitude_and_psd():
    components = [(0.3, 1, 0.0), (0.05, 3, 0.3), (0.02, 0.5, 1.1)]
    T = 20
    ds = run(components, periods=T, spp=50)
    freq, amp = analysis.spectrum(ds, periods=T)
    assert freq[1] == pytest.approx(1 / T)
    for a, nu, _ in components:
        k = int(round(nu * T))
        assert freq[k] == pytest.approx(nu)
        assert amp[k] == pytest.approx(a, rel=1e-9)
    others = np.delete(amp, [int(round(nu * T)) for _, nu, _ in components])
    assert np.max(others) < 1e-10
    freq, psd = analysis.spectrum(ds, periods=T, kind="psd")
    y = ds.y.isel(s=-1).values[:-1]
    assert np.sum(psd) * (freq[1] - freq[0]) == pytest.approx(np.mean(y**2), rel=1e-10)  # Parseval
    assert psd[T] == pytest.approx(0.3**2 / 2 * T, rel=1e-9)
    with pytest.raises(ValueError, match="kind"):
        analysis.spectrum(ds, kind="power")


def test_spectrum_of_quasi_periodic_signal_peaks_at_its_frequency():
    ds = run(CASES["quasi-periodic"][0], periods=40)
    freq, amp = analysis.spectrum(ds, periods=40)
    mask = (freq > 0.1) & (freq < 0.9)
    assert freq[mask][np.argmax(amp[mask])] == pytest.approx(GOLDEN, abs=1 / 40)


def test_resonance_peaks_exact_for_parabolic_peaks():
    B = np.logspace(-2.5, 1, 36)
    u = np.log(B)
    true_B = np.array([3.3, 0.0837, 0.0104])
    heights = np.array([1.0, 0.6, 0.4])
    a = np.max([h - 4.0 * (u - np.log(b)) ** 2 for h, b in zip(heights, true_B, strict=True)], axis=0)
    peaks = analysis.resonance_peaks(B, a)
    np.testing.assert_allclose(peaks.B, true_B, rtol=1e-10)
    np.testing.assert_allclose(peaks.amplitude, heights, rtol=1e-10)
    # shuffled input and a failed (NaN) point away from the peaks change nothing
    rng = np.random.default_rng(1)
    order = rng.permutation(B.size)
    a_nan = a.copy()
    a_nan[15] = np.nan
    peaks2 = analysis.resonance_peaks(B[order], a_nan[order])
    np.testing.assert_allclose(peaks2.B, true_B, rtol=1e-10)


def test_resonance_peaks_refine_below_grid_spacing():
    B = np.logspace(-1.5, 0.9, 40)
    step = np.log(B[1] / B[0])
    B0 = 2.71
    a = 1.0 / np.sqrt((np.log(B / B0) / 0.15) ** 2 + 1.0)
    peaks = analysis.resonance_peaks(B, a)
    assert peaks.B.size == 1
    assert abs(np.log(peaks.B[0] / B0)) < 0.1 * step


def test_resonance_peaks_of_linear_curve_near_linear_resonances():
    B = np.logspace(np.log10(0.005), np.log10(20), 400)
    curve = linear.amplitude_curve(0.05, B)
    peaks = analysis.resonance_peaks(B, curve)
    step = np.log(B[1] / B[0])
    expected = analysis.linear_resonances(3)
    np.testing.assert_allclose(np.log(peaks.B[:3] / expected), 0.0, atol=step)


def test_mean_speed_and_power_with_drift():
    u0, g, a = -0.12, 3e-4, 0.05

    def X0(t):
        return u0 * t + 0.5 * g * t**2 + a * np.sin(2 * np.pi * t)

    def X0_t(t):
        return u0 + g * t + 2 * np.pi * a * np.cos(2 * np.pi * t)

    def wave(t, xi):
        return 0.1 * np.cos(2 * np.pi * (t - xi / 0.3))

    def power(t):
        return 0.8 + 0.3 * np.sin(4 * np.pi * t) + 1e-3 * t

    ds = locomoting_trajectory(X0, X0_t, wave, periods=20, power=power)
    m = analysis.mean_speed(ds, periods=10)
    assert m.value == pytest.approx(u0 + g * 15.0, rel=1e-9)  # mean of a linear trend over [10, 20]
    assert m.drift == pytest.approx(g, rel=1e-6)
    p = analysis.mean_power(ds, periods=10)
    assert p.value == pytest.approx(0.8 + 1e-3 * 15.0, rel=1e-9)
    assert p.drift == pytest.approx(1e-3, rel=1e-6)
    s = analysis.settledness(ds, periods=10)
    assert s.speed == pytest.approx(g / abs(u0 + g * 15.0), rel=1e-6)
    assert not s.steady  # speed changes by about 2.6 % over the window


def test_per_period_series_follow_known_trends():
    u0, g = -0.12, 3e-4

    def X0(t):
        return u0 * t + 0.5 * g * t**2

    def X0_t(t):
        return u0 + g * t

    ds = locomoting_trajectory(
        X0, X0_t, lambda t, xi: 0.1 * np.cos(2 * np.pi * (t - xi)), periods=8, power=lambda t: 1 + 0.01 * t
    )
    speed = analysis.per_period(ds, "speed")
    np.testing.assert_allclose(speed.t_end, np.arange(1, 9))
    np.testing.assert_allclose(speed, -(u0 + g * (np.arange(8) + 0.5)), rtol=1e-12)
    np.testing.assert_allclose(
        analysis.per_period(ds, "power", periods=4), 1 + 0.01 * (np.arange(4, 8) + 0.5)
    )
    np.testing.assert_allclose(analysis.per_period(ds, "amplitude"), 0.1, rtol=1e-3)
    with pytest.raises(ValueError, match="quantity"):
        analysis.per_period(ds, "velocity")


def test_settled_locomotion_is_steady():
    def X0(t):
        return -0.1 * t + 0.03 * np.sin(2 * np.pi * t)

    def X0_t(t):
        return -0.1 + 0.06 * np.pi * np.cos(2 * np.pi * t)

    def wave(t, xi):
        return 0.1 * np.sin(2 * np.pi * (t - xi / 0.1))

    ds = locomoting_trajectory(X0, X0_t, wave, periods=12, power=lambda t: 1 + np.cos(2 * np.pi * t) ** 2)
    s = analysis.settledness(ds)
    assert s.steady
    assert s.speed < 1e-12 and s.power < 1e-12 and s.amplitude < 1e-6
    assert analysis.mean_speed(ds).value == pytest.approx(-0.1, rel=1e-12)


@pytest.mark.parametrize("bend", [0.0, 0.08])
def test_wave_speed_of_travelling_wave(bend):
    c = 0.27

    def wave(t, xi):
        return (0.02 + 0.1 * xi) * np.cos(2 * np.pi * (t - xi / c) + 0.4)

    def X0(t):
        return -c * t

    def X0_t(t):
        return -c + 0 * t

    ds = locomoting_trajectory(X0, X0_t, wave, periods=6, n=64, bend=bend)
    field = analysis.body_frame(ds, periods=4)
    assert field.sizes["t"] == 4 * 50  # whole periods, the repeated last phase left out
    tt, xx = np.meshgrid(field.t.values, field.xi.values, indexing="ij")
    np.testing.assert_allclose(field.values, wave(tt, xx), atol=1e-4)  # cubic splines, 17 nodes a wavelength
    ws = analysis.wave_speed(ds, periods=4)
    assert ws.speed == pytest.approx(c, rel=1e-4)
    assert ws.straightness < 1e-4
    # a standing wave with a node: its phase jumps by π, the contours are not straight lines
    standing = locomoting_trajectory(
        X0, X0_t, lambda t, xi: 0.1 * np.cos(2 * np.pi * t) * np.cos(5 * xi + 0.3), periods=6, n=64
    )
    assert analysis.wave_speed(standing, periods=4).straightness > 0.1


def test_leading_edge_recentred_path_closes():
    a = 0.04

    def X0(t):
        return -0.1 * t + a * np.sin(2 * np.pi * t)

    def X0_t(t):
        return -0.1 + 2 * np.pi * a * np.cos(2 * np.pi * t)

    ds = locomoting_trajectory(X0, X0_t, lambda t, xi: 0.1 * np.sin(2 * np.pi * t) + 0 * xi, periods=4)
    le = analysis.leading_edge(ds, periods=2, recentre=True)
    t = le.t.values
    np.testing.assert_allclose(le.x.values, a * np.sin(2 * np.pi * t), atol=1e-12)
    assert le.attrs["mean_velocity"] == pytest.approx(-0.1)
    raw = analysis.leading_edge(ds, periods=2)
    np.testing.assert_allclose(raw.x.values, X0(t), atol=1e-12)


def lorenz_trajectory(periods=44, spp=50):
    """Chaotic free end: y = 0.02 x_L(t) of the Lorenz system (10, 28, 8/3), y_t from its right-hand side."""

    def rhs(_, u):
        x, y, z = u
        return [10 * (y - x), x * (28 - z) - y, x * y - 8 / 3 * z]

    t = times(periods, spp)
    sol = solve_ivp(rhs, (0, t[-1] + 20), [1.0, 1.0, 20.0], dense_output=True, rtol=1e-10, atol=1e-10)
    u = sol.sol(t + 20)  # skip the approach to the attractor
    f, f_t = 0.02 * u[0], 0.02 * 10 * (u[1] - u[0])
    s = np.linspace(0, 1, 9)
    y = f[:, None] * s
    y_t = f_t[:, None] * s
    x = np.broadcast_to(s, y.shape).copy()
    return make_trajectory(t, s, x, y, np.zeros_like(x), y_t, samples_per_period=spp)


def test_chaotic_signal_is_not_periodic():
    result = analysis.periodicity(lorenz_trajectory(), periods=42)
    assert result == (0, False, result.mismatch)
    assert result.mismatch > 1e-2


def test_resonance_peaks_prominence_filters_ripples():
    B = np.logspace(-1, 1, 81)
    u = np.log(B)
    a = np.exp(-((u - 0.7) ** 2) / 0.1) + 1e-4 * np.sin(40 * u)
    assert analysis.resonance_peaks(B, a).B.size > 1
    peaks = analysis.resonance_peaks(B, a, prominence=0.01)
    assert peaks.B.size == 1
    assert peaks.B[0] == pytest.approx(np.exp(0.7), rel=5e-3)


def test_analysis_rejects_bad_input():
    ds = run(CASES["sym P1 (odd harmonics)"][0], periods=6)
    with pytest.raises(ValueError, match="ds must be an xarray.Dataset"):
        analysis.periodicity(ds.y)
    with pytest.raises(ValueError, match="x_t"):
        analysis.mean_speed(ds.drop_vars("x_t"))
    with pytest.raises(ValueError, match="power"):
        analysis.mean_power(ds)
    with pytest.raises(ValueError, match="periods"):
        analysis.vibration_amplitude(ds, periods="all")
    with pytest.raises(ValueError, match="xi_range"):
        analysis.wave_speed(ds, xi_range=(0.9, 0.1))
    with pytest.raises(ValueError, match="B and amplitude"):
        analysis.resonance_peaks([1, 2, 3], [1, 2])
    uneven = ds.isel(t=np.r_[0:100, 101 : ds.sizes["t"]])
    with pytest.raises(ValueError, match="uniformly spaced"):
        analysis.periodicity(uneven)


def test_signal_spectrum_of_linear_model_shows_heave_and_first_natural_frequency():
    # fig:lincomp(b): the linear tip from the paper's initial state, t < 20
    A, B = 0.01, 1.0
    model = linear.LinearCantilever(A, B, *linear.paper_initial_state(A, c=0.01))
    t = np.arange(20 * 50) / 50
    freq, amp = analysis.signal_spectrum(t, model.tip(t))
    natural = linear.omega(1)[0] ** 2 * np.sqrt(B) / (2 * np.pi)  # sqrt(lambda_1) / 2π ≈ 0.56
    top_two = freq[np.argsort(amp)[-2:]]
    assert np.min(np.abs(top_two - 1.0)) < 1e-12  # the heave, on its bin
    assert np.min(np.abs(top_two - natural)) <= 1 / 20  # the first mode, within a bin
    with pytest.raises(ValueError, match="same length"):
        analysis.signal_spectrum(t, t[:-1])


def test_restarted_segment_can_be_analysed_over_its_whole_length():
    # a run continued with restart= does not repeat its start time: P periods span P - dt_save
    components = CASES["sym P3"][0]
    fresh = run(components, periods=12)
    segment = fresh.isel(t=slice(1, None))
    assert float(segment.t[-1] - segment.t[0]) < 12
    assert analysis.periodicity(segment, periods=12)[:2] == (3, True)
    f1, a1 = analysis.spectrum(fresh, periods=12)
    f2, a2 = analysis.spectrum(segment, periods=12)
    np.testing.assert_array_equal(f1, f2)
    np.testing.assert_array_equal(a1, a2)  # the same samples, each phase once
    assert f1[1] == pytest.approx(1 / 12)
    va = analysis.vibration_amplitude(segment, periods=12)
    assert va.positive.size == 12
    full = analysis.vibration_amplitude(fresh, periods=12).positive
    # only the first period lacks a sample (its start), where this signal happens to peak
    np.testing.assert_allclose(va.positive[1:], full[1:], atol=1e-12)
    assert 0 < full[0] - va.positive[0] < 1e-2
    with pytest.raises(ValueError, match="periods"):
        analysis.trailing(segment, 12.1)
