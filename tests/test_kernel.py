"""The compiled kernel against the plain-numpy oracle (tests/naive.py) and against scipy quadrature."""

import math

import numpy as np
import pytest
from scipy.integrate import quad

import naive
from foilsweep.kernel import _residual as r
from foilsweep.kernel import evaluate, unit_velocity_mean
from foilsweep.kernel._residual import evaluate_from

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


@pytest.mark.parametrize("free", [False, True])
@pytest.mark.parametrize("first", [False, True])
@pytest.mark.parametrize("edge", ["pitched", "pinned"])
def test_compiled_residual_of_a_pitched_or_pinned_edge_matches_naive_to_roundoff(free, first, edge):
    k = _kernel_inputs(free, first)
    B, eps, mu = 0.7, 1e-3, (1.0, 0.1)
    prm = np.zeros(r.N_PRM)
    prm[r.P_B], prm[r.P_MUT], prm[r.P_MUF], prm[r.P_EPS2] = B, mu[0], mu[1], eps**2
    prm[r.P_H], prm[r.P_CV], prm[r.P_CA] = 1 / k["n"], k["cv"], k["ca"]
    prm[r.P_YLE] = k["A"] * math.sin(2 * math.pi * k["t"])
    z = k["z"].copy()
    theta0 = 0.0
    if edge == "pitched":
        theta0 = prm[r.P_THLE] = 0.3
    else:
        prm[r.P_PINNED] = 1.0
        z[0] = -0.2  # the unknown angle at the pin
    rhs = np.array([k["vr"].real, k["vr"].imag, k["ar"].real, k["ar"].imag])
    wk = np.zeros((r.N_ROWS, k["n"] + 1))
    F = np.empty(z.size)
    g0 = evaluate(z, free, prm, rhs, wk, F)
    Fn, fields = naive.residual(z, free, k["A"], B, mu[0], mu[1], eps, k["t"], *k["hist"], k["dt"],
                                first_step=first, theta0=theta0, pinned=edge == "pinned")  # fmt: skip
    roundoff = 1e-14 * k["ca"] / B
    np.testing.assert_allclose(F, Fn, rtol=0, atol=roundoff)
    np.testing.assert_allclose(wk[r.TENSION], fields["tension"], rtol=0, atol=1e-14 * k["ca"])
    assert g0 == pytest.approx(fields["G"][0], rel=0, abs=1e-14 * k["ca"])
    np.testing.assert_allclose(wk[r.X] + 1j * wk[r.Y], fields["zeta"], rtol=0, atol=1e-14)
    # and the partial re-evaluation the Jacobian columns use gives the same bits from any node on
    if edge == "pinned":
        z2 = z.copy()
        z2[5] += 1e-3
        F_full, F_part = np.empty(z.size), np.empty(z.size)
        wk_full = np.zeros_like(wk)
        evaluate(z2, free, prm, rhs, wk_full, F_full)
        evaluate_from(z2, free, prm, rhs, wk, F_part, 5)
        assert np.array_equal(F_full, F_part)


@pytest.mark.parametrize("scale", [1e-3, 1.0, 10.0, 60.0])
def test_the_rotated_tangent_is_cos_and_sin_of_theta(scale):
    # the shape turns its tangent node by node by a short series (turns up to ROTATE_MAX) and takes cos and
    # sin of theta for larger ones (scale 10 and 60 on 64 intervals turn 0.2-2 rad an interval): either way
    # it is cos/sin(theta) to round-off accumulated over the nodes
    n = 64
    worst = 0.0
    for trial in range(200):
        z = scale * RNG.standard_normal(n)
        wk = np.zeros((r.N_ROWS, n + 1))
        prm = np.zeros(r.N_PRM)
        prm[r.P_H] = 1.0 / n
        if trial % 2:  # a pitched clamp starts at an angle
            prm[r.P_THLE] = RNG.uniform(-1.0, 1.0)
        r.shape(z, False, prm, wk)
        theta = wk[r.THETA]
        error = max(np.max(np.abs(wk[r.COS] - np.cos(theta))), np.max(np.abs(wk[r.SIN] - np.sin(theta))))
        worst = max(worst, error)
        # the positions are the trapezoidal integral of that tangent
        trapezoid = 0.5 / n * (np.cos(theta[1:]) + np.cos(theta[:-1]))
        np.testing.assert_allclose(np.diff(wk[r.X]), trapezoid, atol=1e-15)
    assert worst < 5e-14, worst


def test_the_turn_series_is_cos_minus_one_and_sin_to_an_ulp():
    turn = r.ROTATE_MAX
    d = np.concatenate([np.linspace(-turn, turn, 4001), np.geomspace(1e-12, turn, 400)])
    d = d[d != 0.0]
    got = np.array([r._cos_minus_one_sin(x) for x in d])
    cm1 = -2.0 * np.sin(0.5 * d) ** 2  # cos d - 1 without cancellation
    assert np.max(np.abs(got[:, 0] - cm1) / np.abs(cm1)) < 4.5e-16
    assert np.max(np.abs(got[:, 1] - np.sin(d)) / np.abs(np.sin(d))) < 2.3e-16
    assert r._cos_minus_one_sin(0.0) == (0.0, 0.0)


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


def test_fused_broyden_step_is_the_good_broyden_update():
    # solve's one-pass-fewer update: H y is formed as H F + s because the step was s = -H F_old
    from foilsweep.kernel._broyden import _broyden_step

    m = 12
    H = RNG.normal(size=(m, m)) + 3 * np.eye(m)
    F_old, F = RNG.normal(size=m), RNG.normal(size=m)
    d = -H @ F_old
    y = F - F_old  # the good-Broyden update written out: H + (s - H y)(s^T H) / (s^T H y)
    H_ref = H + np.outer(d - H @ y, d @ H) / (d @ H @ y)
    step = d.copy()
    assert _broyden_step(H, step, F, np.empty(m), np.empty(m))
    np.testing.assert_allclose(H, H_ref, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(step, -H_ref @ F, rtol=1e-11, atol=1e-12)


@pytest.mark.parametrize("m", [1, 7, 8, 9, 17, 64])
def test_blocked_products_sum_each_row_in_the_plain_order(m):
    # H F is summed eight rows at a time so that the sums overlap: each entry must still be the plain
    # left-to-right sum, bit for bit (what makes the blocked kernel's results identical to the row loop's)
    from foilsweep.kernel._broyden import _apply_inverse, _rows_times

    H = RNG.normal(size=(m, m))
    F = RNG.normal(size=m) * 10.0 ** RNG.integers(-8, 8, size=m)  # magnitudes apart: order shows in the bits
    plain = np.empty(m)
    for i in range(m):
        acc = 0.0
        for j in range(m):
            acc += float(H[i, j]) * float(F[j])
        plain[i] = acc
    p = np.empty(m)
    _rows_times(H, F, p)
    assert p.tobytes() == plain.tobytes()
    _apply_inverse(H, F, p)
    assert p.tobytes() == (-plain).tobytes()


def _step_inputs(A, B, mu, periods, leading_edge="clamped", n=32, spp=200):
    """The state of a fixed-base run after ``periods`` and what the kernel's time loop would pass the solve
    of its next step: the predictor (the extrapolation the run's levels of unknowns allow), prm, rhs and
    the carried inverse Jacobian."""
    import foilsweep
    from foilsweep.kernel import _stepper as st

    ds = foilsweep.simulate(A=A, B=B, mu_t=mu, n=n, steps_per_period=spp, periods=periods,
                            leading_edge=leading_edge)  # fmt: skip
    pos, vel = ds.restart_position.values, ds.restart_velocity.values
    hz = ds.restart_unknowns.values
    prm = np.zeros(r.N_PRM)
    prm[[r.P_B, r.P_MUT, r.P_MUF, r.P_EPS2, r.P_H]] = B, mu, mu, (1e-3 * 2 * math.pi * A) ** 2, 1.0 / n
    prm[r.P_PINNED] = 1.0 if leading_edge == "pinned" else 0.0
    prm[r.P_X0] = pos[0, 0, 0]
    t = (ds.attrs["restart_step"] + 1) / spp
    prm[r.P_YLE] = A * math.sin(2 * math.pi * t)
    rhs = np.zeros((4, n + 1))
    st._time_coefficients(pos[0], pos[1], vel[0], vel[1], 1.0 / spp, 1.0, False, rhs, prm)
    assert ds.restart_levels.values[1] == hz.shape[0] == 4
    zpred = 4 * hz[0] - 6 * hz[1] + 4 * hz[2] - hz[3]
    return zpred, prm, rhs, ds.restart_inverse_jacobian.values


def _stiff_step():
    """One step of the friction-dominated fixed-base case (mu = 100) between the heave extremes (the
    state after 0.6 periods)."""
    return _step_inputs(0.1, 10.0, 100.0, 0.6)


def test_a_stale_inverse_jacobian_is_refreshed_and_the_fields_are_the_accepted_ones():
    # a carried H far off (here 1e-3 of the identity) stalls Broyden; solve refreshes it once from a
    # finite-difference Jacobian and converges with Broyden, and wk holds the fields of the accepted z
    from foilsweep.kernel._broyden import OK, solve

    zpred, prm, rhs, H_carried = _stiff_step()
    m = zpred.size
    wk = np.zeros((r.N_ROWS, m + 1))
    results = {}
    for label, H in (("stale", 1e-3 * np.eye(m)), ("carried", H_carried.copy())):
        z, F, out = zpred.copy(), np.empty(m), np.zeros(6)
        code = solve(z, H, False, prm, rhs, wk, F, np.empty((6, m)), 1e-3, 60, 12, out)
        assert code == OK
        F_check, wk_check = np.empty(m), np.zeros_like(wk)
        g0 = evaluate(z, False, prm, rhs, wk_check, F_check)
        # the accepted z took the last quasi-Newton correction d (the final correction): the shape and the
        # node rows the history needs are z's exactly; the sweep's rows and F are the last evaluated
        # iterate's, |d| away (a fraction tol of the predictor's distance)
        nodes = [r.KAPPA, r.THETA, r.COS, r.SIN, r.X, r.Y, r.VX, r.VY, r.AX, r.AY, r.US, r.UN, r.UM]
        nodes += [r.AT, r.AN]
        np.testing.assert_array_equal(wk[nodes], wk_check[nodes])
        swept = [r.TENSION, r.G, r.KNEW]
        scale = np.abs(wk_check[swept]).max()
        assert 0 < np.abs(wk[swept] - wk_check[swept]).max() < 1e-3 * scale
        assert abs(out[4] - g0) < 1e-3 * abs(g0)
        results[label] = (z, out.copy())
    z_stale, out_stale = results["stale"]
    assert out_stale[5] == 1  # one fresh Jacobian, no Newton fallback (which would take several)
    assert out_stale[1] < 2 * m
    # both within the solve's tolerance of each other: a fraction 1e-3 of the predictor's distance
    z_carried = results["carried"][0]
    assert np.abs(z_stale - z_carried).max() < 1e-2 * np.abs(z_carried - zpred).max()


def test_a_pinned_solve_that_ends_far_from_its_predicted_angle_is_not_accepted():
    # The guard against a pinned edge's jump to another root (kernel._broyden.THETA_JUMP, 1 rad), met
    # directly: the step of a tumbling pinned foil (A = 0.1, B = 0.05, mu = 0.1, after 3.3 periods) from
    # its predictor converges with theta(0) 1e-5 from the prediction; from the same predictor turned by
    # -1.5 rad it converges back to that same root, 1.5 rad from what it was given, and is refused
    from foilsweep.kernel._broyden import JUMPED, OK, THETA_JUMP, solve

    zpred, prm, rhs, H_carried = _step_inputs(0.1, 0.05, 0.1, 3.3, leading_edge="pinned", n=16)
    m = zpred.size
    wk = np.zeros((r.N_ROWS, m + 1))
    ends = {}
    for shift in (0.0, -1.5):
        z, F, out = zpred.copy(), np.empty(m), np.zeros(6)
        z[0] += shift
        code = solve(z, H_carried.copy(), False, prm, rhs, wk, F, np.empty((6, m)), 1e-3, 60, 12, out)
        ends[shift] = code, z
    code, root = ends[0.0]
    assert code == OK and abs(root[0] - zpred[0]) < 1e-3
    code, z = ends[-1.5]
    assert code == JUMPED and abs(z[0] - (zpred[0] - 1.5)) > THETA_JUMP
    assert np.abs(z - root).max() < 1e-2 * np.abs(root - zpred).max()  # the same root, not another


def _random_step_state(free, edge, n=16, seed=0):
    """A residual's inputs at a random curvature and random O(1) node velocities and accelerations
    (the Jacobian is a property of ``evaluate`` whatever state it is asked at)."""
    rng = np.random.default_rng(seed)
    m = n + free
    prm = np.zeros(r.N_PRM)
    prm[[r.P_B, r.P_H, r.P_CV, r.P_CA, r.P_YLE, r.P_X0]] = 0.7, 1.0 / n, 300.0, 1.35e5, 0.05, 0.1
    prm[r.P_THLE] = 0.3 if edge == "pitched" else 0.0
    prm[r.P_PINNED] = 1.0 if edge == "pinned" else 0.0
    z = 0.5 * rng.normal(size=m)
    if edge == "pinned":
        z[0] = 0.3  # theta(0)
    wk = np.zeros((r.N_ROWS, n + 1))
    r.shape(z, free, prm, wk)
    rhs = np.empty((4, n + 1))
    for row, (coef, pos) in enumerate(((r.P_CV, r.X), (r.P_CV, r.Y), (r.P_CA, r.X), (r.P_CA, r.Y))):
        rhs[row] = -prm[coef] * wk[pos] + rng.normal(size=n + 1)
    return z, prm, rhs


def _central_jacobian(z, free, prm, rhs, rel_step):
    m = z.size
    wk = np.zeros((r.N_ROWS, (m - free) + 1))
    J, Fp, Fm = np.empty((m, m)), np.empty(m), np.empty(m)
    for j in range(m):
        step = rel_step * max(1.0, abs(z[j]))
        zp, zm = z.copy(), z.copy()
        zp[j] += step
        zm[j] -= step
        evaluate(zp, free, prm, rhs, wk, Fp)
        evaluate(zm, free, prm, rhs, wk, Fm)
        J[:, j] = (Fp - Fm) / (2 * step)
    return J


@pytest.mark.parametrize("free", [False, True])
@pytest.mark.parametrize("edge", ["clamped", "pitched", "pinned"])
@pytest.mark.parametrize("friction", [(0, 0, 0), (1.0, 0.3, 1e-3), (100.0, 30.0, 1e-3), (10.0, 3.0, 0.0)])
def test_structured_jacobian_is_the_derivative_of_the_residual(free, edge, friction):
    # against central differences of evaluate: without friction the residual is smooth and Richardson's
    # extrapolation of two steps is accurate to about 1e-11; the friction means turn on the scale of the
    # velocity's distance from zero, so there the reference is a small step (its own error about 1e-7)
    from foilsweep.kernel._jacobian import jacobian

    z, prm, rhs = _random_step_state(free, edge)
    mu_t, mu_f, eps = friction
    prm[[r.P_MUT, r.P_MUF, r.P_EPS2]] = mu_t, mu_f, eps**2
    m = z.size
    wk, F = np.zeros((r.N_ROWS, (m - free) + 1)), np.empty(m)
    evaluate(z, free, prm, rhs, wk, F)
    fields = wk.copy()
    J = np.empty((m, m))
    jacobian(z, free, prm, wk, J)
    np.testing.assert_array_equal(wk, fields)  # the fields are left as they were
    if mu_t == 0.0:
        coarse, fine = (_central_jacobian(z, free, prm, rhs, s) for s in (1e-4, 5e-5))
        reference, tol = (4 * fine - coarse) / 3, 1e-9
    else:
        reference, tol = _central_jacobian(z, free, prm, rhs, 1e-7), 1e-6
    error = np.abs(J - reference).max()
    assert error < tol * np.abs(reference).max()
    # the check sees the friction terms: leaving them out is a hundred times the error
    if mu_t != 0.0:
        prm[[r.P_MUT, r.P_MUF]] = 0.0
        J0 = np.empty((m, m))
        jacobian(z, free, prm, wk, J0)
        assert np.abs(J - J0).max() > 100 * error


def test_structured_inverse_jacobian_agrees_with_the_finite_difference_one_on_a_stiff_step():
    from foilsweep.kernel._broyden import fd_inverse_jacobian
    from foilsweep.kernel._jacobian import inverse_jacobian

    zpred, prm, rhs, _ = _stiff_step()
    m = zpred.size
    wk, F, work = np.zeros((r.N_ROWS, m + 1)), np.empty(m), np.empty(m)
    H_fd, H = np.empty((m, m)), np.empty((m, m))
    evaluate(zpred, False, prm, rhs, wk, F)
    assert fd_inverse_jacobian(zpred, False, prm, rhs, wk, F, H_fd, work) == m  # m evaluations
    evaluate(zpred, False, prm, rhs, wk, F)
    assert inverse_jacobian(zpred, False, prm, rhs, wk, F, H, work) == 0  # none
    # forward differences at a step 1e-7 are good to about 1e-6 of the inverse's scale
    assert np.abs(H - H_fd).max() < 1e-4 * np.abs(H).max()


def test_gauss_jordan_inverse_against_lapack_and_on_singular_input():
    from foilsweep.kernel._jacobian import invert_in_place

    rng = np.random.default_rng(7)
    for m in (1, 2, 5, 17, 65):
        A = rng.normal(size=(m, m))
        if m > 1:
            A[0, 0] = 0.0  # needs a row interchange
            A[:, [0, 1]] = A[:, [1, 0]] * [1e6, 1e-6]  # badly scaled columns
        inverse = A.copy()
        assert invert_in_place(inverse)
        reference = np.linalg.inv(A)
        assert np.abs(inverse - reference).max() < 1e-10 * np.abs(reference).max()
        # a quasi-Newton step d = -H F solves J d = -F to the residual (J H - I) F: that one is at round-off
        # (condition numbers here up to 1e13, from the columns scaled by 1e6 and 1e-6)
        assert np.abs(A @ inverse - np.eye(m)).max() < 1e-13
    singular = rng.normal(size=(6, 6))
    singular[3] = 2 * singular[1]
    singular[:, 2] = 0.0  # an exactly zero column: no pivot
    assert not invert_in_place(singular.copy())
    bad = rng.normal(size=(6, 6))
    bad[2, 4] = np.nan
    assert not invert_in_place(bad.copy())
