"""Analytic linear cantilever model of the paper's Appendix B: the frictionless small-amplitude foil.

The linearised foil (s ≈ x, zeta ≈ x + i y) obeys the Euler–Bernoulli beam equation

    y_tt = -B y_xxxx,   y(0, t) = A sin 2πt,  y_x(0, t) = 0,  y_xx(1, t) = y_xxx(1, t) = 0,

with y(x, 0) = y0(x), y_t(x, 0) = y_t0(x). Writing y = u + A sin 2πt and expanding u in the cantilever modes
phi_i(x) (roots omega_i of cosh w cos w + 1 = 0, eigenvalues lambda_i = B omega_i^4) gives

    y(x, t) = A sin 2πt + sum_i [B_i sin 2πt + C_i cos(sqrt(lambda_i) t) + D_i sin(sqrt(lambda_i) t)] phi_i(x)

with B_i, C_i, D_i exactly as in Appendix B. Everything is nondimensional (heave period 1, foil length 1).
This module is the reference the nonlinear solver is validated against (``fig:lincomp``, ``fig:lmcompA``) and
the source of the linear resonances B = 4π²/omega_i^4 and of the dashed mu = 0 curve of ``fig:resonancemu``.

Modes are indexed from 1 as in the paper. The modes are evaluated in a rewritten form that uses only
exp(-omega x), exp(omega (x - 1)) and trigonometric terms, so they stay accurate to round-off for high i
(the textbook cosh/sinh form loses about omega_i / ln 10 digits to cancellation).
"""

from __future__ import annotations

from collections.abc import Callable
from functools import lru_cache

import numpy as np

__all__ = [
    "omega",
    "phi",
    "phi_xx",
    "phi_derivative",
    "resonant_B",
    "LinearCantilever",
    "paper_initial_state",
    "paper_initial_curvature",
    "periodic_initial_state",
    "periodic_initial_curvature",
    "periodic_tip_amplitude",
    "amplitude_curve",
    "pinned_omega",
    "pinned_resonant_B",
]

FOUR_PI2 = 4.0 * np.pi**2
_RESONANCE_RTOL = 1e-12


def _characteristic(w: float) -> float:
    # cosh w cos w + 1 divided by cosh w: same roots, no overflow for large w.
    return np.cos(w) + 1.0 / np.cosh(w)


@lru_cache(maxsize=8)
def _omega_cached(k: int) -> tuple[float, ...]:
    from scipy.optimize import brentq  # here, not at the top: scipy.optimize costs most of a second to import

    roots = []
    for i in range(1, k + 1):
        # Exactly one root in ((i - 1)π, iπ): cos changes sign there and |sech| < 1 cannot add another.
        lo, hi = (i - 1) * np.pi, i * np.pi
        if i == 1:
            lo = 1.0
        roots.append(brentq(_characteristic, lo, hi, xtol=1e-15, rtol=4 * np.finfo(float).eps, maxiter=200))
    return tuple(roots)


def omega(k: int) -> np.ndarray:
    """First ``k`` roots omega_1 < ... < omega_k of cosh w cos w + 1 = 0.

    Parameters
    ----------
    k : int
        Number of roots (k >= 1).

    Returns
    -------
    numpy.ndarray
        Shape (k,), accurate to about 1e-15 relative (brentq on the bracket ((i-1)π, iπ)).
        For large i, omega_i → (i - 1/2)π.
    """
    if isinstance(k, bool) or not isinstance(k, (int, np.integer)) or k < 1:
        raise ValueError(f"k must be a positive integer, got {k!r}")
    return np.array(_omega_cached(int(k)))


def _check_mode(i) -> int:
    if isinstance(i, bool) or not isinstance(i, (int, np.integer)) or i < 1:
        raise ValueError(f"i (mode index, 1-based) must be a positive integer, got {i!r}")
    return int(i)


def _mode_constants(w: float) -> tuple[float, float, float]:
    """Return (sigma, a, b) with phi = a e^{w(x-1)} + b e^{-wx} - cos wx + sigma sin wx.

    sigma = (cosh w + cos w)/(sinh w + sin w); a = (1 - sigma) e^w / 2; b = (1 + sigma)/2, all written with
    e^{-w} only so that nothing overflows or cancels.
    """
    e = np.exp(-w)
    den = 1.0 - e * e + 2.0 * e * np.sin(w)  # 2 e^{-w} (sinh w + sin w)
    sigma = (1.0 + e * e + 2.0 * e * np.cos(w)) / den
    a = (np.sin(w) - np.cos(w) - e) / den
    b = (1.0 + e * (np.sin(w) + np.cos(w))) / den
    return sigma, a, b


def phi_derivative(i: int, x, order: int = 0) -> np.ndarray:
    """``order``-th x-derivative of the cantilever mode phi_i at ``x``.

    phi_i(x) = cosh(w x) - cos(w x) + sigma_i (sin(w x) - sinh(w x)), w = omega_i,
    sigma_i = (cosh w + cos w)/(sinh w + sin w): the paper's normalisation (then ∫0^1 phi_i² dx = 1 and
    |phi_i(1)| = 2). Evaluated in the stable form a e^{w(x-1)} + b e^{-w x} - cos(w x) + sigma sin(w x).

    Parameters
    ----------
    i : int
        Mode number, 1-based.
    x : array_like
        Positions along the beam (normally in [0, 1]).
    order : int
        Derivative order >= 0.
    """
    i = _check_mode(i)
    if isinstance(order, bool) or not isinstance(order, (int, np.integer)) or order < 0:
        raise ValueError(f"order must be a non-negative integer, got {order!r}")
    x = np.asarray(x, dtype=float)
    w = omega(i)[-1]
    sigma, a, b = _mode_constants(w)
    wx = w * x
    # d^k/d(wx)^k of (-cos + sigma sin): rotate by k quarter turns.
    k = order % 4
    trig = {
        0: -np.cos(wx) + sigma * np.sin(wx),
        1: np.sin(wx) + sigma * np.cos(wx),
        2: np.cos(wx) - sigma * np.sin(wx),
        3: -np.sin(wx) - sigma * np.cos(wx),
    }[k]
    return w**order * (a * np.exp(w * (x - 1.0)) + (-1) ** order * b * np.exp(-wx) + trig)


def phi(i: int, x) -> np.ndarray:
    """Cantilever mode phi_i(x) (1-based ``i``), see :func:`phi_derivative`."""
    return phi_derivative(i, x, 0)


def phi_xx(i: int, x) -> np.ndarray:
    """Second x-derivative phi_i''(x) of the cantilever mode (1-based ``i``)."""
    return phi_derivative(i, x, 2)


def resonant_B(k: int) -> np.ndarray:
    """Linear resonant rigidities B_i = 4π² / omega_i^4, i = 1..k (decreasing; B_1 ≈ 3.194)."""
    return FOUR_PI2 / omega(k) ** 4


def _pinned_characteristic(b: float) -> float:
    # tan b = tanh b written without the poles of tan
    return np.sin(b) - np.cos(b) * np.tanh(b)


@lru_cache(maxsize=8)
def _pinned_cached(k: int) -> tuple[float, ...]:
    # Exactly one root in (iπ, iπ + π/2): there tan rises from 0 to +inf and tanh stays within (0, 1).
    from scipy.optimize import brentq

    return tuple(
        brentq(_pinned_characteristic, i * np.pi + 1e-3, i * np.pi + 0.5 * np.pi - 1e-9, xtol=1e-15,
               rtol=4 * np.finfo(float).eps, maxiter=200)
        for i in range(1, k + 1)
    )  # fmt: skip


def pinned_omega(k: int) -> np.ndarray:
    """First ``k`` roots of tan b = tanh b: the elastic modes of the pinned-free beam (a pinned, torque-free
    leading edge, ``simulate(leading_edge="pinned")``), beside its rigid rotation about the pin at zero
    frequency. beta_1 = 3.9266, and beta_i -> (i + 1/4)π."""
    if isinstance(k, bool) or not isinstance(k, (int, np.integer)) or k < 1:
        raise ValueError(f"k must be a positive integer, got {k!r}")
    return np.array(_pinned_cached(int(k)))


def pinned_resonant_B(k: int) -> np.ndarray:
    """Linear resonant rigidities of the pinned edge, B_i = 4π² / beta_i^4 (B_1 ≈ 0.166, against 3.19 for
    the clamp)."""
    return FOUR_PI2 / pinned_omega(k) ** 4


def _check_positive_int(name: str, value) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 1:
        raise ValueError(f"{name} must be a positive integer, got {value!r}")
    return int(value)


def _check_finite(name: str, value, positive: bool = False) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a real number, got {value!r}") from None
    if not np.isfinite(v) or (positive and v <= 0):
        raise ValueError(f"{name} must be {'positive and ' if positive else ''}finite, got {value!r}")
    return v


@lru_cache(maxsize=8)
def _quadrature(modes: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Gauss–Legendre nodes/weights on [0, 1] and the mode table phi_i(nodes), shape (modes, nq).

    The error of n-point Gauss–Legendre on exp(±w x), cos(w x) behaves like (w/2)^{2n}/(2n)!, negligible once
    n > e w / 4; n = ceil(w_max) + 64 leaves many digits to spare, so mode projections of smooth data are
    exact to round-off (about 1e-15).
    """
    w_max = (modes - 0.5) * np.pi + 1.0
    nq = int(np.ceil(w_max)) + 64
    z, wq = np.polynomial.legendre.leggauss(nq)
    xq = 0.5 * (z + 1.0)
    wq = 0.5 * wq
    table = np.array([phi(i, xq) for i in range(1, modes + 1)])
    return xq, wq, table


def _forcing_ratio(modes: int) -> tuple[np.ndarray, np.ndarray]:
    """Return (∫phi_i, ∫phi_i²) for i = 1..modes by quadrature."""
    _, wq, table = _quadrature(modes)
    return table @ wq, (table**2) @ wq


def _coefficient_B(A: float, B: float, modes: int) -> np.ndarray:
    """Appendix B's B_i = 4π² A ∫phi_i / ((lambda_i - 4π²) ∫phi_i²); ValueError at exact resonance."""
    lam = B * omega(modes) ** 4
    near = np.abs(lam - FOUR_PI2) <= _RESONANCE_RTOL * FOUR_PI2
    if np.any(near):
        i = int(np.argmax(near)) + 1
        raise ValueError(
            f"B = {B!r} is an exact linear resonance of mode {i} (lambda_{i} = B omega_{i}^4 = 4π²): "
            "the Appendix B solution does not exist there"
        )
    integral, norm = _forcing_ratio(modes)
    return FOUR_PI2 * A * integral / ((lam - FOUR_PI2) * norm)


class LinearCantilever:
    """The Appendix B solution for given heave amplitude, rigidity and initial state.

    Parameters
    ----------
    A : float
        Heave amplitude (y(0, t) = A sin 2πt).
    B : float
        Bending rigidity (> 0). Exactly resonant values (B omega_i^4 = 4π² within 1e-12 relative) raise
        ValueError.
    y0, y_t0 : callable
        Initial deflection y(x, 0) and velocity y_t(x, 0), vectorised callables of x on [0, 1].
    modes : int
        Number of cantilever modes kept (default 30).

    Attributes
    ----------
    omega, lam : ndarray
        omega_i and lambda_i = B omega_i^4.
    B_i, C_i, D_i : ndarray
        The coefficients of Appendix B, by Gauss–Legendre projection (exact to about 1e-13).
    """

    def __init__(self, A: float, B: float, y0: Callable, y_t0: Callable, modes: int = 30):
        self.A = _check_finite("A", A)
        self.B = _check_finite("B", B, positive=True)
        self.modes = _check_positive_int("modes", modes)
        if not callable(y0):
            raise ValueError("y0 must be a callable of x")
        if not callable(y_t0):
            raise ValueError("y_t0 must be a callable of x")
        self.omega = omega(self.modes)
        self.lam = self.B * self.omega**4
        self.B_i = _coefficient_B(self.A, self.B, self.modes)
        xq, wq, table = _quadrature(self.modes)
        _, norm = _forcing_ratio(self.modes)
        f0 = np.broadcast_to(np.asarray(y0(xq), dtype=float), xq.shape)
        f1 = np.broadcast_to(np.asarray(y_t0(xq), dtype=float), xq.shape)
        self.C_i = (table @ (wq * f0)) / norm
        self.D_i = ((table @ (wq * (f1 - 2 * np.pi * self.A))) / norm - 2 * np.pi * self.B_i) / np.sqrt(
            self.lam
        )

    def _modes_at(self, x: np.ndarray, order: int = 0) -> np.ndarray:
        return np.stack([phi_derivative(i, x, order) for i in range(1, self.modes + 1)], axis=-1)

    def _evaluate(self, x, t, time_order: int, x_order: int = 0) -> np.ndarray:
        x, t = np.broadcast_arrays(np.asarray(x, dtype=float), np.asarray(t, dtype=float))
        root = np.sqrt(self.lam)
        tt = t[..., None]
        if time_order == 0:
            a_i = (
                self.B_i * np.sin(2 * np.pi * tt)
                + self.C_i * np.cos(root * tt)
                + self.D_i * np.sin(root * tt)
            )
            base = self.A * np.sin(2 * np.pi * t)
        else:
            a_i = (
                2 * np.pi * self.B_i * np.cos(2 * np.pi * tt)
                - root * self.C_i * np.sin(root * tt)
                + root * self.D_i * np.cos(root * tt)
            )
            base = 2 * np.pi * self.A * np.cos(2 * np.pi * t)
        out = np.sum(a_i * self._modes_at(x, x_order), axis=-1)
        return out + base if x_order == 0 else out

    def y(self, x, t) -> np.ndarray:
        """Deflection y(x, t); ``x`` and ``t`` broadcast against each other."""
        return self._evaluate(x, t, 0)

    def y_t(self, x, t) -> np.ndarray:
        """Velocity y_t(x, t); ``x`` and ``t`` broadcast against each other."""
        return self._evaluate(x, t, 1)

    def y_xx(self, x, t) -> np.ndarray:
        """Curvature at linear order, y_xx(x, t)."""
        return self._evaluate(x, t, 0, 2)

    def tip(self, t) -> np.ndarray:
        """Free-end deflection y(1, t)."""
        t = np.asarray(t, dtype=float)
        return self.y(np.ones_like(t), t)


def _paper_shape(c: float):
    def y0(x):
        x = np.asarray(x, dtype=float)
        return c * (-(x**4) / 24 + x**3 / 6 - x**2 / 4)

    return y0


def paper_initial_state(A: float, c: float | None = None) -> tuple[Callable, Callable]:
    """The initial state of ``fig:lincomp``: y0 = c(-x⁴/24 + x³/6 - x²/4), y_t0 = y0 + 2πA.

    Parameters
    ----------
    A : float
        Heave amplitude.
    c : float, optional
        Shape amplitude; default ``A`` (the paper uses c = 0.01 at A = 0.01).

    Returns
    -------
    (y0, y_t0) : tuple of callables of x
    """
    A = _check_finite("A", A)
    c = A if c is None else _check_finite("c", c)
    y0 = _paper_shape(c)

    def y_t0(x):
        return y0(x) + 2 * np.pi * A

    return y0, y_t0


def paper_initial_curvature(A: float, s, c: float | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Curvature and its rate for :func:`paper_initial_state` on nodes ``s`` (kappa ≈ y_xx at linear order).

    kappa0 = y0''(s) = -c (1 - s)² / 2 and kappa_t0 = y0''(s) too (the constant 2πA has no curvature).
    """
    A = _check_finite("A", A)
    c = A if c is None else _check_finite("c", c)
    s = np.asarray(s, dtype=float)
    kappa0 = -c * (1.0 - s) ** 2 / 2.0
    return kappa0, kappa0.copy()


def _periodic_velocity_coefficients(A: float, B: float, modes: int) -> np.ndarray:
    return 2 * np.pi * _coefficient_B(A, B, modes)


def periodic_initial_state(A: float, B: float, modes: int = 30) -> tuple[Callable, Callable]:
    """Initial state for which the linear solution is periodic (C_i = D_i = 0).

    y0 = 0 and y_t0 = sum_i 2π B_i phi_i(x) + 2πA; then y(x, t) = (A + sum_i B_i phi_i(x)) sin 2πt.
    """
    A = _check_finite("A", A)
    B = _check_finite("B", B, positive=True)
    modes = _check_positive_int("modes", modes)
    coef = _periodic_velocity_coefficients(A, B, modes)

    def y0(x):
        return np.zeros_like(np.asarray(x, dtype=float))

    def y_t0(x):
        x = np.asarray(x, dtype=float)
        return sum(coef[i - 1] * phi(i, x) for i in range(1, modes + 1)) + 2 * np.pi * A

    return y0, y_t0


def periodic_initial_curvature(A: float, B: float, s, modes: int = 30) -> tuple[np.ndarray, np.ndarray]:
    """(kappa0, kappa_t0) = (0, sum_i 2π B_i phi_i''(s)) on nodes ``s``: the periodic state's curvature."""
    A = _check_finite("A", A)
    B = _check_finite("B", B, positive=True)
    modes = _check_positive_int("modes", modes)
    s = np.asarray(s, dtype=float)
    coef = _periodic_velocity_coefficients(A, B, modes)
    kappa_t0 = sum(coef[i - 1] * phi_xx(i, s) for i in range(1, modes + 1))
    return np.zeros_like(s), np.asarray(kappa_t0, dtype=float)


def periodic_tip_amplitude(A: float, B: float, modes: int = 30) -> float:
    """Amplitude |A + sum_i B_i phi_i(1)| of the periodic linear tip motion y(1, t) (mu = 0)."""
    A = _check_finite("A", A)
    B = _check_finite("B", B, positive=True)
    modes = _check_positive_int("modes", modes)
    tips = np.array([phi(i, 1.0) for i in range(1, modes + 1)])
    return float(abs(A + _coefficient_B(A, B, modes) @ tips))


def amplitude_curve(A: float, B_values, modes: int = 30) -> np.ndarray:
    """:func:`periodic_tip_amplitude` over an array of rigidities: the dashed mu = 0 curve of fig:resonancemu.

    Exactly resonant entries (where the linear amplitude is unbounded) are ``inf`` instead of an error.
    """
    A = _check_finite("A", A)
    modes = _check_positive_int("modes", modes)
    B_values = np.asarray(B_values, dtype=float)
    if np.any(~np.isfinite(B_values)) or np.any(B_values <= 0):
        raise ValueError("B_values must be positive and finite")
    w4 = omega(modes) ** 4
    integral, norm = _forcing_ratio(modes)
    tips = np.array([phi(i, 1.0) for i in range(1, modes + 1)])
    lam = B_values[..., None] * w4
    with np.errstate(divide="ignore", invalid="ignore"):
        coef = FOUR_PI2 * A * integral / ((lam - FOUR_PI2) * norm)
        out = np.abs(A + coef @ tips)
    resonant = np.any(np.abs(lam - FOUR_PI2) <= _RESONANCE_RTOL * FOUR_PI2, axis=-1)
    return np.where(resonant, np.inf, out)


def forced_tip_amplitude(A: float, B_values, leading_edge: str = "pinned") -> np.ndarray:
    """Amplitude of the free end's periodic linear motion (mu = 0) for a heave y(0, t) = A sin 2πt, solved
    directly rather than by modes: y = Y(x) sin 2πt with B Y'''' = 4π² Y, Y(0) = A, and Y'(0) = 0
    (``"clamped"``) or Y''(0) = 0 (``"pinned"``, torque-free), Y''(1) = Y'''(1) = 0 at the free end.

    Y is a combination of cosh, sinh, cos, sin of beta x with beta = (4π² / B)^(1/4); the four edge
    conditions are a 4 x 4 linear system, singular at the resonances (``resonant_B``,
    ``pinned_resonant_B``), where the entry is ``inf``. As B -> infinity the pinned foil becomes a rigid
    rod turning about its centre of percussion, Y = A (1 - 3x/2), so the free end moves with amplitude A / 2.
    """
    A = _check_finite("A", A)
    if leading_edge not in ("clamped", "pinned"):
        raise ValueError(f"leading_edge must be 'clamped' or 'pinned', got {leading_edge!r}")
    B_values = np.asarray(B_values, dtype=float)
    if np.any(~np.isfinite(B_values)) or np.any(B_values <= 0):
        raise ValueError("B_values must be positive and finite")
    out = np.empty(B_values.shape)
    for index, B in np.ndenumerate(B_values):
        b = (FOUR_PI2 / B) ** 0.25
        # rows: the basis cosh, sinh, cos, sin (of b x) and its x-derivatives divided by b^order
        ch, sh, c, s = np.cosh(b), np.sinh(b), np.cos(b), np.sin(b)
        edge_row = [0.0, 1.0, 0.0, 1.0] if leading_edge == "clamped" else [1.0, 0.0, -1.0, 0.0]
        matrix = np.array([[1.0, 0.0, 1.0, 0.0], edge_row, [ch, sh, -c, -s], [sh, ch, s, -c]])
        rhs = np.array([A, 0.0, 0.0, 0.0])
        # scale by cosh b so the system stays well conditioned at large b (short waves, small B)
        matrix[2:] /= ch
        if abs(np.linalg.det(matrix)) < 1e-13:
            out[index] = np.inf
            continue
        coef = np.linalg.solve(matrix, rhs)
        out[index] = abs(coef @ np.array([ch, sh, c, s]))
    return out
