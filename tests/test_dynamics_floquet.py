"""foilsweep.dynamics beyond lambda_1 (issue 13, items 2-4, the estimator's known answer): the Benettin core
on the Henon map, Arnoldi on matrices with known eigenvalues, Floquet multipliers of a foil's periodic
orbit against its Lyapunov exponent, the rotation number on synthetic tori and locked orbits, the class.

Small numerics (n = 16, 100-150 steps a period). Runtime: about 20 s on one free core (numba compile
included).
"""

from __future__ import annotations

import math
from functools import cache

import numpy as np
import pytest

import foilsweep
from foilsweep.dynamics import (
    DYNAMICS_CLASSES,
    ROTATION_TOL,
    arnoldi,
    benettin,
    characterise,
    classify,
    floquet,
    lyapunov,
    map_lyapunov,
    rotation_number,
    section,
    weighted_birkhoff,
    zero_allowance,
)

PERIODIC = dict(A=0.1, B=1.0, mu_t=1.0, base="fixed")
CHAOTIC = dict(A=0.3, B=0.2, mu_t=1.0, base="fixed")
SMALL = dict(n=16, steps_per_period=100)
GOLDEN = (math.sqrt(5.0) - 1.0) / 2.0

# J. C. Sprott, Chaos and Time-Series Analysis (Oxford University Press, 2003), Appendix A (common chaotic
# systems), Henon map a = 1.4, b = 0.3: Lyapunov exponents 0.41922, -1.62319 (natural log, per iterate)
HENON_LAMBDA = 0.41922


def henon(x, a=1.4, b=0.3):
    return np.array([1.0 - a * x[0] ** 2 + x[1], b * x[0]])


def test_the_benettin_core_gives_the_henon_maps_exponent_from_the_literature():
    r = map_lyapunov(henon, [0.1, 0.1], periods=50000, transient=1000, d0=1e-8, blocks=10)
    assert r.lyapunov_error < 2e-3
    assert abs(r.lyapunov - HENON_LAMBDA) < 3 * r.lyapunov_error
    # the table's two exponents sum to ln|det J| = ln b (a check that the value is read right)
    assert HENON_LAMBDA - 1.62319 == pytest.approx(math.log(0.3), abs=1e-4)


def test_the_benettin_core_on_a_linear_map_gives_its_leading_eigenvalue():
    M = np.array([[2.0, 1.0], [0.0, 0.5]])  # eigenvalues 2 and 0.5
    growth, _, _ = benettin(
        lambda x: M @ x, lambda x: M @ x, np.zeros(2), np.array([0.0, 1e-6]),
        lambda a, b: float(np.linalg.norm(b - a)),
        lambda a, b, d0: a + d0 * (b - a) / np.linalg.norm(b - a), 1e-6, 60,
    )  # fmt: skip
    np.testing.assert_allclose(growth[30:], math.log(2.0), rtol=1e-9)


def _known_matrix():
    """8 x 8, eigenvalues 0.9 e^{+-0.7i}, -0.6, 0.45, 0.2 e^{+-2i}, 0.05, -0.01, in a random basis."""
    rng = np.random.default_rng(7)
    blocks = np.zeros((8, 8))
    blocks[:2, :2] = 0.9 * np.array([[math.cos(0.7), -math.sin(0.7)], [math.sin(0.7), math.cos(0.7)]])
    blocks[2, 2], blocks[3, 3] = -0.6, 0.45
    blocks[4:6, 4:6] = 0.2 * np.array([[math.cos(2.0), -math.sin(2.0)], [math.sin(2.0), math.cos(2.0)]])
    blocks[6, 6], blocks[7, 7] = 0.05, -0.01
    S = rng.normal(size=(8, 8))
    return S @ blocks @ np.linalg.inv(S), rng.normal(size=8)


def test_arnoldi_finds_known_eigenvalues():
    M, v0 = _known_matrix()
    full = arnoldi(lambda v: M @ v, v0, 8)
    expected = [0.9 * np.exp(0.7j), 0.9 * np.exp(-0.7j), -0.6, 0.45]
    np.testing.assert_allclose(full.values[:4], expected, atol=1e-10)
    assert full.residuals[0] < 1e-10
    # a smaller Krylov space has the leading pair to within its residual estimate
    part = arnoldi(lambda v: M @ v, v0, 5)
    assert abs(part.values[0] - expected[0]) < 10 * part.residuals[0] + 1e-12
    # with rtol it stops once the leading residual is that small, and the leading value is that good
    early = arnoldi(lambda v: M @ v, v0, 8, rtol=1e-3)
    assert early.values.size < 8 and early.residuals[0] < 1e-3 * abs(early.values[0])
    assert abs(early.values[0] - expected[0]) < 1e-2


def test_arnoldi_refuses_bad_input():
    with pytest.raises(ValueError, match="krylov"):
        arnoldi(lambda v: v, np.ones(3), 0)
    with pytest.raises(ValueError, match="start vector"):
        arnoldi(lambda v: v, np.zeros(3), 2)


@cache
def _settled():
    return foilsweep.simulate(**PERIODIC, **SMALL, periods=40, tol=1e-9)


@cache
def _floquet(period=1, krylov=16, rtol=1e-8):
    return floquet(restart=_settled(), period=period, transient=0, krylov=krylov, rtol=rtol)


def test_periodic_orbit_multiplier_agrees_with_its_lyapunov_exponent():
    r = _floquet()
    lam = lyapunov(restart=_settled(), transient=0, periods=60, blocks=6)
    assert r.period == 1 and 0 < r.modulus < 1
    assert r.exponent == pytest.approx(math.log(r.modulus))
    assert abs(r.exponent - lam.lyapunov) < 3 * lam.lyapunov_error


def test_a_period_5_orbit_of_the_band_at_paper_numerics_has_one_multiplier_whatever_the_kick():
    # The band's period-5 window at B = 0.373 (A = 0.3, mu = 1, n = 64, 400 steps a period; bandstaircase).
    # When the twins' tight tol fell below round-off (before kernel._broyden.KAPPA_ROUND_OFF) their steps
    # stalled and were subdivided where the reference's were not: Floquet's leading multiplier came out
    # 9.2 at d0 = 1e-6 and 1352 at 1e-8 (it scaled with 1/d0: noise), and the Lyapunov exponent +0.9, for an
    # orbit the settle criterion saw contract by 0.2 a return. Now both kicks give the same multiplier, and
    # it is the Lyapunov exponent's
    ds = foilsweep.simulate(A=0.3, B=0.373, mu_t=1.0, periods=200, settle={})
    assert ds.attrs["settle_period"] == 5 and ds.attrs["settled"] == 1
    a, b = (floquet(restart=ds, d0=d0) for d0 in (1e-6, 1e-8))
    assert a.period == b.period == 5
    assert 0 < a.modulus < 1 and b.modulus == pytest.approx(a.modulus, rel=1e-2)
    lam = lyapunov(restart=ds, transient=0, periods=60, blocks=6)
    assert abs(a.exponent - lam.lyapunov) < 3 * lam.lyapunov_error + 0.01


def test_the_two_period_map_of_a_p1_orbit_has_the_squared_multiplier():
    one, two = _floquet(1), _floquet(2)
    assert two.modulus == pytest.approx(one.modulus**2, rel=1e-4)
    assert two.exponent == pytest.approx(one.exponent, abs=1e-4)


def test_the_leading_multiplier_is_converged_in_the_krylov_dimension():
    a, b = _floquet(), _floquet(krylov=20, rtol=1e-300)  # stopped at rtol, and the largest space
    assert a.multipliers.size < b.multipliers.size
    assert a.modulus == pytest.approx(b.modulus, rel=1e-6) and a.kind == b.kind
    assert a.kind in ("real_positive", "real_negative", "complex")
    assert a.residuals[0] < 1e-6 * a.modulus


def test_floquet_reads_the_period_settle_found_and_refuses_without_one():
    ds = foilsweep.simulate(**PERIODIC, **SMALL, periods=40, settle={"stop": False}, tol=1e-9)
    assert ds.attrs["settle_period"] == 1
    assert floquet(restart=ds).period == 1
    with pytest.raises(ValueError, match="period"):
        floquet(restart=foilsweep.simulate(**PERIODIC, **SMALL, periods=2))
    with pytest.raises(ValueError, match="period"):
        floquet(restart=ds, period=0)
    with pytest.raises(ValueError, match="krylov"):
        floquet(restart=ds, krylov=0)
    with pytest.raises(ValueError, match="rtol"):
        floquet(restart=ds, rtol=0.0)


def _deformed_circle(x):
    """A star-shaped closed curve around the origin, x in [0, 1) once round anticlockwise."""
    a = 2 * np.pi * x
    r = 1.0 + 0.3 * np.cos(2 * a) + 0.1 * np.sin(3 * a)
    return np.column_stack([r * np.cos(a), 0.5 * r * np.sin(a)])


def test_rotation_number_of_an_irrational_torus_to_1e_8():
    x = (0.1 + GOLDEN * np.arange(1000)) % 1.0
    r = rotation_number(_deformed_circle(x))
    assert abs(r.rotation_number - GOLDEN) < 1e-8
    assert r.error < 1e-8
    # clockwise: 1 - omega
    back = rotation_number(_deformed_circle(x)[:, ::-1])
    assert abs(back.rotation_number - (1.0 - GOLDEN)) < 1e-8


def test_rotation_number_of_a_quasiperiodic_signal_sampled_once_a_period():
    # y(t) = cos(2 pi t) + 0.5 cos(2 pi g t) sampled at integer times: (y, y_t) turns clockwise by g a period
    g = math.sqrt(2.0) - 1.0
    k = np.arange(1000)
    y = 1.0 + 0.5 * np.cos(2 * np.pi * g * k)
    y_t = -0.5 * 2 * np.pi * g * np.sin(2 * np.pi * g * k)
    r = rotation_number(np.column_stack([y, y_t]))
    assert abs(r.rotation_number - (1.0 - g)) < 1e-8


def test_a_locked_orbit_gives_p_over_q():
    x = (0.05 + 3 * np.arange(1001) / 7) % 1.0
    points = _deformed_circle(x)
    assert rotation_number(points, period=7).rotation_number == 3 / 7
    assert rotation_number(points, period=7).error == 0.0
    # unlocked reading of the same orbit: the weighted average tends to 3/7 too
    assert abs(rotation_number(points).rotation_number - 3 / 7) < 1e-10
    assert rotation_number(points[:3]).rotation_number != rotation_number(points[:3]).rotation_number  # NaN


def test_rotation_tolerance_separates_a_torus_from_chaos_at_sweep_lengths():
    # ~100 section points (a sweep's window + lyapunov_periods): a torus converges, the Henon map does not
    x = (0.1 + GOLDEN * np.arange(100)) % 1.0
    assert rotation_number(_deformed_circle(x)).error < ROTATION_TOL
    p = np.array([0.1, 0.1])
    orbit = []
    for _ in range(300):
        p = henon(p)
        orbit.append(p)
    assert rotation_number(np.array(orbit[200:])).error > 100 * ROTATION_TOL


def test_weighted_birkhoff_beats_the_plain_average_on_a_torus():
    f = np.cos(2 * np.pi * (0.1 + GOLDEN * np.arange(400)))  # mean 0 on the circle
    assert abs(weighted_birkhoff(f)) < 1e-9 < abs(np.mean(f))


@pytest.mark.parametrize(
    "period, lam, err, rot, expected",
    [
        (3, 0.5, 0.01, math.nan, "periodic"),
        (0, 0.5, 0.05, 1e-2, "chaotic"),
        (0, 0.01, 0.01, 1e-6, "quasiperiodic"),
        (0, 0.01, 0.01, 1e-2, "unsettled"),
        (0, -0.5, 0.01, 1e-6, "unsettled"),
        (0, math.nan, math.nan, 1e-6, "failed"),
    ],
)
def test_classification_rule(period, lam, err, rot, expected):
    assert classify(period, lam, err, rot, 50) == expected
    assert expected in DYNAMICS_CLASSES


def test_zero_allowance_is_the_linear_growth_of_a_torus():
    # a separation growing linearly, d_k = k d0 (renormalised each period: ln((k + 1) / k)), averages to
    # ln(P) / P over P periods
    P = 50
    growth = np.log(np.arange(2, P + 2) / np.arange(1, P + 1))
    assert float(np.mean(growth)) == pytest.approx(math.log(P + 1) / P, rel=1e-12)
    assert zero_allowance(P) == pytest.approx(math.log(P) / P)


def test_characterise_a_periodic_and_a_chaotic_foil():
    s = characterise(_settled(), period=1, window=20)
    assert s.dynamics == "periodic" and s.lyapunov is None
    assert s.floquet.modulus == _floquet().modulus  # the same computation, bit for bit
    assert s.rotation.rotation_number == 0.0
    for spp in (100, 150):  # chaotic at two resolutions
        ds = foilsweep.simulate(**CHAOTIC, n=16, steps_per_period=spp, periods=40)
        c = characterise(ds, period=0, window=20, lyapunov_periods=40)
        assert c.dynamics == "chaotic", (spp, c.lyapunov.lyapunov, c.lyapunov.lyapunov_error)
        assert c.lyapunov.lyapunov - 3 * c.lyapunov.lyapunov_error > 0
        assert c.rotation.samples == 21 + 43 and c.floquet is None
        np.testing.assert_array_equal(section(ds, 20)[-1], section(ds)[-1])


@pytest.mark.parametrize("base", ["fixed", "free"])
def test_floquet_is_the_simulate_loop_bit_for_bit(base):
    # floquet runs its twins on the kernel's states (simulate._advance), not through simulate: Arnoldi on
    # the map's action through simulate (the public pieces) must give the same Ritz values to the last bit
    from foilsweep.dynamics import _displaced, _perturbed, _state_vector
    from foilsweep.restart import RestartState

    case = dict(A=0.1, B=1.0, mu_t=1.0, mu_f=0.5, base=base, n=16, steps_per_period=100)
    r = floquet(**case, period=1, transient=10, krylov=6)
    kw = dict(n=16, steps_per_period=100, tol=1e-9, save_every=100)
    ref = RestartState.of(foilsweep.simulate(**case, periods=10, tol=1e-9)).dataset
    fx = _state_vector(foilsweep.simulate(restart=ref, periods=1, **kw))
    x = _state_vector(ref)
    eps = 1e-6 * math.sqrt(x.size)

    def apply(v):
        twin = foilsweep.simulate(restart=_displaced(ref, eps * v), periods=1, **kw)
        return (_state_vector(twin) - fx) / eps

    eig = arnoldi(apply, _state_vector(_perturbed(ref, 1.0)) - x, 6, rtol=1e-8)
    np.testing.assert_array_equal(r.multipliers, eig.values)
    np.testing.assert_array_equal(r.residuals, eig.residuals)
