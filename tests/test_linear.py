"""Tests of foilsweep.linear (Appendix B) against independent truth: known roots, closed forms, the PDE."""

import numpy as np
import pytest

from foilsweep import linear

KNOWN_ROOTS = [1.8751040687, 4.6940911330, 7.8547574382, 10.9955407349]


def gauss(n=600):
    z, w = np.polynomial.legendre.leggauss(n)
    return 0.5 * (z + 1), 0.5 * w


def textbook_phi(w, x):
    sigma = (np.cosh(w) + np.cos(w)) / (np.sinh(w) + np.sin(w))
    return np.cosh(w * x) - np.cos(w * x) + sigma * (np.sin(w * x) - np.sinh(w * x))


def exact_periodic_shape(A, B, x):
    """Y with B Y'''' = 4π² Y, Y(0) = A, Y'(0) = 0, Y''(1) = Y'''(1) = 0, so Y(x) sin 2πt solves the beam."""
    k = (4 * np.pi**2 / B) ** 0.25

    def basis(x, d):
        # d-th derivatives of cosh kx, sinh kx, cos kx, sin kx
        ch, sh = np.cosh(k * x), np.sinh(k * x)
        return k**d * np.array(
            [
                ch if d % 2 == 0 else sh,
                sh if d % 2 == 0 else ch,
                np.cos(k * x + d * np.pi / 2),
                np.sin(k * x + d * np.pi / 2),
            ]
        )

    M = np.array([basis(0.0, 0), basis(0.0, 1), basis(1.0, 2), basis(1.0, 3)])
    c = np.linalg.solve(M, [A, 0.0, 0.0, 0.0])
    return c @ basis(np.asarray(x, dtype=float), 0)


def test_roots_match_known_values_and_equation():
    w = linear.omega(30)
    np.testing.assert_allclose(w[:4], KNOWN_ROOTS, atol=1e-9)
    # residual of the original equation, scaled by cosh
    assert np.max(np.abs(np.cos(w) + 1 / np.cosh(w))) < 1e-13
    assert np.all(np.diff(w) > 0)
    np.testing.assert_allclose(w[10:], (np.arange(11, 31) - 0.5) * np.pi, atol=1e-6)


def test_resonant_B_is_4pi2_over_omega4():
    np.testing.assert_allclose(linear.resonant_B(4), 4 * np.pi**2 / np.array(KNOWN_ROOTS) ** 4, rtol=1e-9)
    assert linear.resonant_B(1)[0] == pytest.approx(3.1934, abs=1e-3)


def test_phi_agrees_with_textbook_form_where_that_is_accurate():
    x = np.linspace(0, 1, 41)
    for i in (1, 2, 3, 4):
        w = KNOWN_ROOTS[i - 1]
        np.testing.assert_allclose(linear.phi(i, x), textbook_phi(w, x), atol=1e-8)


def test_modes_are_orthonormal_up_to_high_index():
    x, wq = gauss()
    modes = np.array([linear.phi(i, x) for i in range(1, 31)])
    gram = (modes * wq) @ modes.T
    np.testing.assert_allclose(gram, np.eye(30), atol=1e-11)


@pytest.mark.parametrize("i", [1, 2, 5, 12, 30])
def test_boundary_conditions_by_finite_differences(i):
    w = linear.omega(i)[-1]
    h = 2e-3 / w  # the modes are entire functions, so central differences across x = 0 and x = 1 are fine

    def f(x):
        return linear.phi(i, x)

    d1_0 = (f(h) - f(-h)) / (2 * h)
    d2_1 = (f(1 + h) - 2 * f(1.0) + f(1 - h)) / h**2
    d3_1 = (f(1 + 2 * h) - 2 * f(1 + h) + 2 * f(1 - h) - f(1 - 2 * h)) / (2 * h**3)
    assert abs(f(0.0)) < 1e-12
    assert abs(d1_0) / w < 1e-5
    assert abs(d2_1) / w**2 < 1e-4
    assert abs(d3_1) / w**3 < 1e-3
    # and the mode is genuinely non-trivial at the free end
    assert abs(f(1.0)) == pytest.approx(2.0, rel=1e-9)
    # phi'''' = omega^4 phi (finite differences at interior points)
    x = np.array([0.2, 0.55, 0.9])
    d4 = (f(x + 2 * h) - 4 * f(x + h) + 6 * f(x) - 4 * f(x - h) + f(x - 2 * h)) / h**4
    np.testing.assert_allclose(d4 / w**4, f(x), atol=2e-3)


def test_phi_xx_matches_finite_differences():
    for i in (1, 3, 20):
        w = linear.omega(i)[-1]
        h = 1e-3 / w
        x = np.linspace(0.05, 0.95, 7)
        fd = (linear.phi(i, x + h) - 2 * linear.phi(i, x) + linear.phi(i, x - h)) / h**2
        np.testing.assert_allclose(linear.phi_xx(i, x) / w**2, fd / w**2, atol=1e-5)


def test_free_vibration_satisfies_beam_pde_by_finite_differences():
    # A = 0: y = sum of modes times cos/sin(sqrt(lambda) t) must solve y_tt = -B y_xxxx exactly.
    B = 0.7
    y0, y_t0 = linear.paper_initial_state(0.0, c=0.02)
    model = linear.LinearCantilever(0.0, B, y0, y_t0, modes=6)
    x = np.array([0.25, 0.5, 0.8])
    t = 0.37
    hx, ht = 5e-3, 2e-4
    y = model.y
    y_tt = (y(x, t + ht) - 2 * y(x, t) + y(x, t - ht)) / ht**2
    y_xxxx = (y(x + 2 * hx, t) - 4 * y(x + hx, t) + 6 * y(x, t) - 4 * y(x - hx, t) + y(x - 2 * hx, t)) / hx**4
    scale = np.max(np.abs(y_tt))
    assert scale > 1e-4
    np.testing.assert_allclose(y_tt + B * y_xxxx, 0.0, atol=3e-3 * scale)


def test_forced_linear_solution_satisfies_pde_and_heave_condition():
    A, B = 0.01, 1.0
    y0, y_t0 = linear.paper_initial_state(A, c=0.01)
    model = linear.LinearCantilever(A, B, y0, y_t0, modes=30)
    t = np.linspace(0, 3, 13)
    np.testing.assert_allclose(model.y(np.zeros_like(t), t), A * np.sin(2 * np.pi * t), atol=1e-15)
    np.testing.assert_allclose(
        model.y_t(np.zeros_like(t), t), 2 * np.pi * A * np.cos(2 * np.pi * t), atol=1e-14
    )
    # y_t is the time derivative of y
    h = 1e-5
    x = np.linspace(0, 1, 9)
    fd = (model.y(x, 1.3 + h) - model.y(x, 1.3 - h)) / (2 * h)
    np.testing.assert_allclose(model.y_t(x, 1.3), fd, atol=1e-8)


def test_initial_conditions_reproduced_at_t0():
    A, B = 0.01, 1.0
    y0, y_t0 = linear.paper_initial_state(A, c=0.01)
    model = linear.LinearCantilever(A, B, y0, y_t0)
    x = np.linspace(0, 1, 21)
    np.testing.assert_allclose(model.y(x, 0.0), y0(x), atol=1e-9)
    np.testing.assert_allclose(model.y_t(x, 0.0), y_t0(x), atol=1e-9)
    np.testing.assert_allclose(model.tip(0.0), y0(1.0), atol=1e-9)


def test_paper_initial_state_and_curvature():
    y0, y_t0 = linear.paper_initial_state(0.01, c=0.01)
    assert y0(1.0) == pytest.approx(0.01 * (-1 / 24 + 1 / 6 - 1 / 4))
    assert y_t0(0.3) == pytest.approx(y0(0.3) + 2 * np.pi * 0.01)
    s = np.linspace(0, 1, 9)
    k0, kt0 = linear.paper_initial_curvature(0.05, s)  # c defaults to A
    h = 1e-4
    y0c, _ = linear.paper_initial_state(0.05)
    fd = (y0c(s + h) - 2 * y0c(s) + y0c(s - h)) / h**2
    np.testing.assert_allclose(k0, fd, atol=1e-7)
    np.testing.assert_allclose(kt0, fd, atol=1e-7)


@pytest.mark.parametrize("B", [0.05, 0.5, 1.0, 6.0])
def test_periodic_state_matches_closed_form_and_is_periodic(B):
    A = 0.05
    x = np.linspace(0, 1, 11)
    exact = exact_periodic_shape(A, B, x)
    assert linear.periodic_tip_amplitude(A, B) == pytest.approx(abs(exact[-1]), rel=1e-6)
    y0, y_t0 = linear.periodic_initial_state(A, B)
    model = linear.LinearCantilever(A, B, y0, y_t0)
    np.testing.assert_allclose(model.C_i, 0, atol=1e-14)
    np.testing.assert_allclose(model.D_i, 0, atol=1e-14)
    for t in (0.25, 0.8, 7.3):
        np.testing.assert_allclose(
            model.y(x, t), exact * np.sin(2 * np.pi * t), atol=1e-6 * np.max(abs(exact))
        )
        np.testing.assert_allclose(model.y(x, t + 5), model.y(x, t), atol=1e-12)
    k0, kt0 = linear.periodic_initial_curvature(A, B, x)
    np.testing.assert_array_equal(k0, 0.0)
    # kappa_t0 = d/dt y_xx at t = 0 = 2π Y''(x), Y'' by finite differences of the closed form
    h = 1e-3
    Y_xx = (exact_periodic_shape(A, B, x + h) - 2 * exact + exact_periodic_shape(A, B, x - h)) / h**2
    # the 30-mode series converges slowly only at the clamped end, where phi_i''(0) = 2 omega_i^2
    scale = np.max(abs(2 * np.pi * Y_xx))
    np.testing.assert_allclose(kt0[1:], 2 * np.pi * Y_xx[1:], atol=1e-3 * scale)
    np.testing.assert_allclose(kt0[0], 2 * np.pi * Y_xx[0], atol=2e-2 * scale)


def test_amplitude_curve_is_vectorised_and_peaks_at_resonances():
    A = 0.05
    Bs = np.array([0.5, 1.0, 6.0])
    curve = linear.amplitude_curve(A, Bs)
    np.testing.assert_allclose(curve, [linear.periodic_tip_amplitude(A, b) for b in Bs], rtol=1e-13)
    B1 = linear.resonant_B(1)[0]
    assert linear.amplitude_curve(A, [B1 * 1.001])[0] > 50 * linear.amplitude_curve(A, [B1 * 1.5])[0]
    assert np.isinf(linear.amplitude_curve(A, [B1]))[0]
    # far above the first resonance the foil moves rigidly with the heave
    assert linear.amplitude_curve(A, [1e6])[0] == pytest.approx(A, rel=1e-4)


def test_bad_input_raises_value_error_naming_argument():
    B1 = linear.resonant_B(1)[0]
    y0, y_t0 = linear.paper_initial_state(0.01)
    with pytest.raises(ValueError, match="B = .*resonance"):
        linear.LinearCantilever(0.01, B1, y0, y_t0)
    with pytest.raises(ValueError, match="B must"):
        linear.LinearCantilever(0.01, -1.0, y0, y_t0)
    with pytest.raises(ValueError, match="A must"):
        linear.LinearCantilever(np.nan, 1.0, y0, y_t0)
    with pytest.raises(ValueError, match="modes must"):
        linear.LinearCantilever(0.01, 1.0, y0, y_t0, modes=0)
    with pytest.raises(ValueError, match="y0 must"):
        linear.LinearCantilever(0.01, 1.0, 3.0, y_t0)
    with pytest.raises(ValueError, match="k must"):
        linear.omega(0)
    with pytest.raises(ValueError, match=r"i \(mode"):
        linear.phi(0, 0.5)
    with pytest.raises(ValueError, match="B_values"):
        linear.amplitude_curve(0.05, [1.0, -2.0])


def test_solution_broadcasts_over_x_and_t():
    y0, y_t0 = linear.paper_initial_state(0.01)
    model = linear.LinearCantilever(0.01, 1.0, y0, y_t0, modes=10)
    x = np.linspace(0, 1, 7)
    t = np.linspace(0, 2, 5)
    grid = model.y(x[None, :], t[:, None])
    assert grid.shape == (5, 7)
    for i, ti in enumerate(t):
        np.testing.assert_allclose(grid[i], [model.y(xj, ti) for xj in x], rtol=1e-14, atol=1e-18)
    np.testing.assert_allclose(model.tip(t), grid[:, -1], rtol=1e-14, atol=1e-18)


def test_pinned_free_beam_roots_are_the_tabulated_ones():
    # Blevins, Formulas for Natural Frequency and Mode Shape, table 8-1 (pinned-free): beta_i L
    tabulated = [3.92660231, 7.06858275, 10.21017612, 13.35176878]
    beta = linear.pinned_omega(6)
    np.testing.assert_allclose(beta[:4], tabulated, atol=1e-8)
    np.testing.assert_allclose(np.tan(beta), np.tanh(beta), rtol=1e-10)
    np.testing.assert_allclose(beta[4:], [(i + 0.25) * np.pi for i in (5, 6)], rtol=1e-6)  # asymptote
    np.testing.assert_allclose(linear.pinned_resonant_B(1), 4 * np.pi**2 / 3.92660231**4, rtol=1e-8)
    assert linear.pinned_resonant_B(1)[0] == pytest.approx(0.166, abs=1e-3)
    with pytest.raises(ValueError, match="k must be"):
        linear.pinned_omega(0)


def test_forced_tip_amplitude_clamped_agrees_with_the_modal_sum():
    # two independent methods: a direct 4 x 4 edge-condition solve against the 30-mode expansion
    B = np.geomspace(0.01, 10.0, 23)
    direct = linear.forced_tip_amplitude(0.05, B, "clamped")
    modal = linear.amplitude_curve(0.05, B)
    np.testing.assert_allclose(direct, modal, rtol=1e-5)


def test_forced_tip_amplitude_pinned_rigid_limit_and_resonances():
    # a stiff pinned rod heaved at the pin turns about its centre of percussion: Y = A (1 - 3x/2)
    np.testing.assert_allclose(linear.forced_tip_amplitude(0.01, [1e7]), 0.005, rtol=1e-5)
    # unbounded at tan b = tanh b, finite between
    for b in linear.pinned_resonant_B(3):
        near = linear.forced_tip_amplitude(0.01, [b * (1 + 1e-6)])[0]
        between = linear.forced_tip_amplitude(0.01, [b * 1.3])[0]
        assert near > 1e3 * between


def test_forced_tip_amplitude_names_bad_input():
    with pytest.raises(ValueError, match="leading_edge"):
        linear.forced_tip_amplitude(0.01, [1.0], "hinged")
    with pytest.raises(ValueError, match="B_values"):
        linear.forced_tip_amplitude(0.01, [0.0])
