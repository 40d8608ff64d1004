"""The compiled kernel against the plain-numpy oracle (tests/naive.py) and against scipy quadrature."""

import math

import numpy as np
import pytest
from scipy.integrate import quad

import naive
from foilsweep.kernel import _residual as r
from foilsweep.kernel import evaluate, unit_velocity_mean

RNG = np.random.default_rng(20261212)


def compiled_mean(u0, u1, eps):
    m0 = math.sqrt(u0[0] ** 2 + u0[1] ** 2 + eps**2)
    m1 = math.sqrt(u1[0] ** 2 + u1[1] ** 2 + eps**2)
    return np.array(unit_velocity_mean(u0[0], u0[1], m0, u1[0], u1[1], m1, eps**2))


def quad_mean(u0, u1, eps):
    u0, u1 = np.asarray(u0, float), np.asarray(u1, float)

    def comp(k):
        def f(s):
            u = u0 + s * (u1 - u0)
            norm = math.sqrt(u @ u + eps**2)
            return u[k] / norm if norm > 0 else 0.0

        # breakpoints at the closest approach to zero, where the integrand turns fastest
        w = u1 - u0
        pts = []
        if w @ w > 0:
            s0 = -(u0 @ w) / (w @ w)
            if 0 < s0 < 1:
                pts = [s0]
        return quad(f, 0.0, 1.0, points=pts or None, epsabs=1e-13, epsrel=1e-12, limit=200)[0]

    return np.array([comp(0), comp(1)])


def test_friction_mean_matches_textbook_formula_to_roundoff():
    for _ in range(2000):
        u0, u1 = RNG.normal(size=2), RNG.normal(size=2)
        eps = RNG.choice([0.0, 1e-3, 0.3])
        np.testing.assert_allclose(
            compiled_mean(u0, u1, eps), naive.unit_velocity_mean(u0, u1, eps), rtol=0, atol=2e-13
        )


CASES = {
    "generic": ([0.3, -1.2], [1.1, 0.4], 0.0),
    "constant velocity": ([0.7, -0.2], [0.7, -0.2], 0.0),
    "nearly constant": ([0.7, -0.2], [0.7 + 1e-11, -0.2 - 3e-12], 0.0),
    "through zero exactly": ([-1.0, 0.5], [1.0, -0.5], 0.0),
    "one end at rest": ([0.0, 0.0], [0.4, 0.9], 0.0),
    "both ends at rest": ([0.0, 0.0], [0.0, 0.0], 0.0),
    "passes 1e-9 from zero": ([-1.0, 1e-9], [1.0, 1e-9], 0.0),
    "passes 1e-6 from zero, regularised": ([-0.2, 1e-6], [0.3, 1e-6], 1e-4),
    "tiny velocities, regularised": ([-1e-5, 2e-6], [3e-5, -1e-6], 1e-4),
    "antiparallel approach": ([-2.0, -1.0], [-1e-7, -0.5e-7], 0.0),
    "at rest, regularised": ([0.0, 0.0], [0.0, 0.0], 1e-3),
}


@pytest.mark.parametrize("name", CASES)
def test_friction_mean_against_quadrature_including_near_zero_velocity(name):
    u0, u1, eps = CASES[name]
    np.testing.assert_allclose(compiled_mean(u0, u1, eps), quad_mean(u0, u1, eps), rtol=0, atol=1e-9)


def test_friction_mean_is_continuous_through_a_velocity_zero():
    # the line through exact zero is the limit of lines passing ever closer to it
    exact = compiled_mean([-1.0, 0.5], [1.0, -0.5], 0.0)
    for d in (1e-4, 1e-8, 1e-12):
        near = compiled_mean([-1.0, 0.5 + d], [1.0, -0.5 + d], 0.0)
        assert np.max(np.abs(near - exact)) < 50 * d * (1 + abs(math.log(d)))


def _kernel_inputs(free, first, n=24, dt=1 / 300):
    """Random but physical-looking state: a bent foil, two previous steps, random trial unknowns."""
    s = np.linspace(0, 1, n + 1)
    kappa = 0.4 * np.sin(3 * s) * (1 - s)
    t = 0.37
    A = 0.2

    def zeta_of(k, X0, tt):
        th = naive.cumtrapz_from_start(k, 1 / n)
        return X0 + 1j * A * np.sin(2 * np.pi * tt) + naive.cumtrapz_from_start(np.exp(1j * th), 1 / n)

    z1 = zeta_of(kappa * 0.98, -0.01, t - dt)
    z2 = zeta_of(kappa * 0.95, -0.02, t - 2 * dt)
    v1 = (z1 - z2) / dt + 0.01 * RNG.normal(size=n + 1)
    v2 = v1 * 0.97
    m = n + 1 if free else n
    z = np.empty(m)
    z[:n] = kappa[:n] + 0.01 * RNG.normal(size=n)
    if free:
        z[n] = -0.005
    if first:
        cv, ca = 2.0 / dt, 2.0 / dt**2
        vr, ar = naive.start_velocity_acceleration(0.0 * z1, z1, v1, dt)
    else:
        cv, ca = naive.BDF2[0] / dt, naive.BDF2[0] ** 2 / dt**2
        vr = naive.bdf2_velocity(0.0 * z1, z1, z2, dt)
        ar = naive.bdf2_twice_acceleration(0.0 * z1, z1, z2, v1, v2, dt)
    return dict(z=z, t=t, A=A, dt=dt, n=n, cv=cv, ca=ca, vr=vr, ar=ar, hist=([z1, z2], [v1, v2]))


@pytest.mark.parametrize("free", [False, True])
@pytest.mark.parametrize("first", [False, True])
@pytest.mark.parametrize("mu", [(0.0, 0.0), (1.0, 1.0), (100.0, 0.01)])
def test_compiled_residual_matches_naive_to_roundoff(free, first, mu):
    k = _kernel_inputs(free, first)
    B, eps = 0.7, 1e-3
    prm = np.zeros(r.N_PRM)
    prm[r.P_B], prm[r.P_MUT], prm[r.P_MUF], prm[r.P_EPS2] = B, mu[0], mu[1], eps**2
    prm[r.P_H], prm[r.P_CV], prm[r.P_CA] = 1 / k["n"], k["cv"], k["ca"]
    prm[r.P_YLE] = k["A"] * math.sin(2 * math.pi * k["t"])
    rhs = np.array([k["vr"].real, k["vr"].imag, k["ar"].real, k["ar"].imag])
    wk = np.zeros((r.N_ROWS, k["n"] + 1))
    F = np.empty(k["z"].size)
    g0 = evaluate(k["z"], free, prm, rhs, wk, F)
    Fn, fields = naive.residual(
        k["z"], free, k["A"], B, mu[0], mu[1], eps, k["t"], *k["hist"], k["dt"], first_step=first
    )
    # kappa_new is a small difference of terms of size ca/B (inertia over rigidity): round-off lives there
    roundoff = 1e-14 * k["ca"] / B
    np.testing.assert_allclose(F, Fn, rtol=0, atol=roundoff)
    np.testing.assert_allclose(wk[r.TENSION], fields["tension"], rtol=0, atol=1e-14 * k["ca"])
    assert g0 == pytest.approx(fields["G"][0], rel=0, abs=1e-14 * k["ca"])
    np.testing.assert_allclose(wk[r.X] + 1j * wk[r.Y], fields["zeta"], rtol=0, atol=1e-14)


def test_bdf_weights_are_second_order():
    # independent of the kernel: the formulas the kernel is matched against have the claimed order
    errs_v, errs_a = [], []
    for dt in (0.02, 0.01, 0.005):
        t = 1.0
        z = [np.sin(t - j * dt) for j in range(5)]
        v = [naive.bdf2_velocity(z[j], z[j + 1], z[j + 2], dt) for j in range(3)]
        a = naive.bdf2_twice_acceleration(z[0], z[1], z[2], v[1], v[2], dt)
        errs_v.append(abs(v[0] - np.cos(t)))
        errs_a.append(abs(a + np.sin(t)))
    for errs in (errs_v, errs_a):
        orders = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
        assert np.all((orders > 1.8) & (orders < 2.2)), orders


@pytest.mark.parametrize("omega", [1.0, 0.5, 0.25, 1 / 16])
def test_variable_step_bdf2_is_exact_on_quadratics(omega):
    # subdivided steps use BDF2 with unequal spacing; it must differentiate quadratics in time exactly
    from foilsweep.kernel._stepper import _time_coefficients

    hn = 0.01
    h_prev = hn / omega
    t_n = 0.3
    times = np.array(
        [t_n - hn - 2 * h_prev, t_n - hn - h_prev, t_n - hn, t_n]
    )  # last step hn, earlier h_prev

    def pos(t):
        return 0.2 + 1.3 * t - 0.7 * t**2

    def vel(t):
        return 1.3 - 1.4 * t

    n1 = 3
    p0 = np.full((2, n1), pos(times[2]))
    p1 = np.full((2, n1), pos(times[1]))
    # velocities one and two steps back as the scheme would hold them (exact for a quadratic)
    v0 = np.full((2, n1), vel(times[2]))
    v1 = np.full((2, n1), vel(times[1]))
    rhs = np.zeros((4, n1))
    prm = np.zeros(r.N_PRM)
    _time_coefficients(p0, p1, v0, v1, hn, omega, False, rhs, prm)
    v = prm[r.P_CV] * pos(times[3]) + rhs[0, 0]
    a = prm[r.P_CA] * pos(times[3]) + rhs[2, 0]
    assert v == pytest.approx(vel(times[3]), abs=1e-10)
    assert a == pytest.approx(-1.4, abs=1e-7)
