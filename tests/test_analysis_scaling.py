"""Power-law fits and boundary-layer derivatives against known exponents and analytic shapes."""

import numpy as np
import pytest
import xarray as xr
from scipy.optimize import brentq

from foilsweep import analysis


def test_fit_recovers_exact_power_law():
    x = np.logspace(-1, 2, 9)
    fit = analysis.fit_power_law(x, 3.0 * x ** (5 / 12))
    assert fit.exponent == pytest.approx(5 / 12, abs=1e-12)
    assert fit.prefactor == pytest.approx(3.0, rel=1e-12)
    assert fit.interval[1] - fit.interval[0] < 1e-10
    assert fit.r2 == pytest.approx(1.0)
    xm, slopes = analysis.local_exponents(x, 3.0 * x ** (5 / 12))
    np.testing.assert_allclose(slopes, 5 / 12, atol=1e-12)


def test_fit_interval_covers_known_exponent_at_its_confidence_level():
    rng = np.random.default_rng(2024)
    x = np.array([0.3, 1, 3, 5, 10, 30, 100])  # the paper's mu_t values
    a, C, sigma = 0.25, 0.08, 0.05
    covered, widths = 0, []
    trials = 400
    for _ in range(trials):
        y = C * x**a * np.exp(sigma * rng.standard_normal(x.size))
        fit = analysis.fit_power_law(x, y)
        covered += fit.interval[0] <= a <= fit.interval[1]
        widths.append(fit.interval[1] - fit.interval[0])
    # 95 % intervals: binomial standard deviation over 400 trials is about 1.1 %
    assert 0.91 <= covered / trials <= 0.99
    # and the interval is informative: much narrower than the exponent itself
    assert np.median(widths) < 0.1
    # a single noisy realisation: exponent close, interval covering
    y = C * x**a * np.exp(sigma * np.random.default_rng(7).standard_normal(x.size))
    fit = analysis.fit_power_law(x, y)
    assert fit.interval[0] < a < fit.interval[1]
    assert abs(fit.exponent - a) < 0.05
    assert fit.covers(a) and abs(fit.deviation(a)) < 3
    assert not fit.covers(analysis.PAPER_SCALING["power"])  # 5/12 is many intervals away from 1/4 here
    assert abs(fit.deviation(5 / 12)) > 3


def test_fit_range_and_bad_input():
    x = np.logspace(0, 3, 16)
    y = np.where(x < 30, x**0.5, np.sqrt(30.0) * (x / 30) ** 0.2)  # broken power law
    assert analysis.fit_power_law(x, y, x_range=(1, 20)).exponent == pytest.approx(0.5, abs=1e-12)
    assert analysis.fit_power_law(x, y, x_range=(40, 1000)).exponent == pytest.approx(0.2, abs=1e-12)
    with pytest.raises(ValueError, match="y must be positive"):
        analysis.fit_power_law(x, -y)
    with pytest.raises(ValueError, match="confidence"):
        analysis.fit_power_law(x, y, confidence=1.5)
    with pytest.raises(ValueError, match="same length"):
        analysis.fit_power_law(x, y[:-1])


# An analytic graph y = g(x) with a steep slope, laid out at uniform arclength nodes.
a_, k_, b_ = 0.15, 4.0, 0.3


def g(x):
    return a_ * np.sin(k_ * x) + b_ * x**2


def g1(x):
    return a_ * k_ * np.cos(k_ * x) + 2 * b_ * x


def g2(x):
    return -a_ * k_**2 * np.sin(k_ * x) + 2 * b_


def g4(x):
    return a_ * k_**4 * np.sin(k_ * x)


def arclength_nodes(n):
    z, w = np.polynomial.legendre.leggauss(60)  # exact to round-off for this entire integrand on [0, 1]

    def s_of(x):
        u = 0.5 * x * (z + 1)
        return 0.5 * x * np.sum(w * np.sqrt(1 + g1(u) ** 2))

    s = np.linspace(0, 1, n + 1)
    x = np.array([0.0] + [brentq(lambda u, sj=sj: s_of(u) - sj, 0, 1, xtol=1e-15) for sj in s[1:]])
    return s, x, g(x)


@pytest.fixture(scope="module")
def body():
    return arclength_nodes(128)


def test_x_derivatives_from_shape_match_analytic_graph(body):
    s, x, y = body
    d = analysis.shape_derivatives(s, x, y)
    assert np.max(np.abs(g1(x))) > 0.5  # a steep shape: x and s derivatives differ a lot
    np.testing.assert_allclose(d.y_x, g1(x), atol=1e-8)
    np.testing.assert_allclose(d.y_xx, g2(x), atol=1e-5)
    np.testing.assert_allclose(d.y_xxxx, g4(x), atol=2e-3 * np.max(np.abs(g4(x))))
    # derivatives in s are not derivatives in x: the naive d4y/ds4 is far off
    h = s[1] - s[0]
    naive = (y[4:] - 4 * y[3:-1] + 6 * y[2:-2] - 4 * y[1:-3] + y[:-4]) / h**4
    assert np.max(np.abs(naive - g4(x[2:-2]))) > 0.1 * np.max(np.abs(g4(x)))


def test_x_derivatives_with_given_curvature(body):
    s, x, y = body
    kappa = g2(x) / (1 + g1(x) ** 2) ** 1.5
    d = analysis.shape_derivatives(s, x, y, kappa=kappa)
    np.testing.assert_allclose(d.y_xxxx, g4(x), atol=2e-4 * np.max(np.abs(g4(x))))
    # second-order convergence at least: halve n, the error grows
    s2, x2, y2 = arclength_nodes(32)
    d2 = analysis.shape_derivatives(s2, x2, y2)
    err_coarse = np.max(np.abs(d2.y_xxxx - g4(x2)))
    err_fine = np.max(np.abs(analysis.shape_derivatives(s, x, y).y_xxxx - g4(x)))
    assert err_fine < err_coarse / 16


def test_boundary_layer_from_dataset_and_collapse():
    # Profiles y_x(xi; mu) = mu^(-1/4) G(xi mu^(1/3)) collapse under the paper's rescaling and not under
    # another one; shapes built as trajectories so that boundary_layer() differentiates them.
    n = 64
    s = np.linspace(0, 1, n + 1)
    profiles = []
    for mu in (10.0, 30.0, 100.0):
        # slope profile, integrated to y along x ~ s (small slopes: x and s nearly equal, boundary_layer
        # differentiates in x exactly anyway)
        xs = np.linspace(0, 1, 4001)
        slope = 0.2 * mu**-0.25 * (xs * mu ** (1 / 3)) * np.exp(-xs * mu ** (1 / 3))
        ys = np.concatenate([[0], np.cumsum(0.5 * (slope[1:] + slope[:-1]) * np.diff(xs))])
        arc = np.concatenate([[0], np.cumsum(np.hypot(np.diff(xs), np.diff(ys)))])
        x = np.interp(s * arc[-1], arc, xs)
        y = np.interp(x, xs, ys)
        ds = xr.Dataset(
            {"x": (("t", "s"), np.array([x, x])), "y": (("t", "s"), np.array([y, y]))},
            coords={"t": [0.0, 0.02], "s": s * arc[-1]},
            attrs={"mu_t": mu},
        )
        bl = analysis.boundary_layer(ds)
        np.testing.assert_allclose(
            bl.y_x.values, np.interp(bl.xi.values, xs, slope), atol=2e-3 * np.max(np.abs(slope))
        )
        profiles.append(bl)
    good = [analysis.rescale_boundary_layer(p) for p in profiles]
    bad = [analysis.rescale_boundary_layer(p, exponents=(0.5, 0.25, -0.75)) for p in profiles]
    m_good = analysis.collapse_metric([(r.X.values, r.Y1.values) for r in good], x_range=(0, 4))
    m_bad = analysis.collapse_metric([(r.X.values, r.Y1.values) for r in bad], x_range=(0, 4))
    assert m_good < 1e-2
    assert m_bad > 10 * m_good


def test_collapse_metric_values():
    X = np.linspace(0, 5, 50)
    assert analysis.collapse_metric([(X, np.sin(X)), (X[::2], np.sin(X[::2]))]) < 1e-2
    # two curves differing by a factor 2: spread/size = (1/2)/sqrt(5/2) = 0.316...
    m = analysis.collapse_metric([(X, np.exp(-X)), (X, 2 * np.exp(-X))])
    assert m == pytest.approx(0.5 / np.sqrt(2.5), rel=1e-12)
    with pytest.raises(ValueError, match="curves"):
        analysis.collapse_metric([(X, X)])
