"""Closed-form sub-interval integral of the (regularised) unit velocity for Coulomb friction.

On a sub-interval the tangential and normal velocity components (u_s, u_n) are interpolated linearly
between the nodes (Alben 2013), u(σ) = u0 + σ w for σ in [0, 1], and the friction needs the mean over
the interval of the unit velocity  u / |u|_ε  with  |u|_ε = sqrt(|u|^2 + ε^2)  (ε = 0 is the exact
Coulomb law, with the unit velocity taken as 0 where the velocity is 0).

Write u = c ŵ⊥ + (p0 + σ|w|) ŵ with ŵ = w/|w|, c the (constant) component perpendicular to the line and p
the component along it. Then, with m0 = |u0|_ε, m1 = |u1|_ε,

    mean = c ŵ⊥ · L/|w| + ŵ · (m1 - m0)/|w|,        L = ln((p1 + m1) / (p0 + m0)).

Everything is evaluated without cancellation: (m1 - m0)/|w| = (p0 + p1)/(m0 + m1); L/|w| through log1p of
an increment computed in closed form; p + m (or its conjugate (c^2 + ε^2)/(m - p)) picked by sign. One
logarithm and three divisions per interval (four on the conjugate branch), node magnitudes reused: with
q = d/(p0 + m0) (d = 1 + g; the other sign's branch is its mirror) the increment is x = |w| q and
L/|w| = log1p(x)/|w|, and 1/|w| is formed once for ŵ as well (the residual evaluates this on every
interval, and divisions were most of its cost). The limits are handled exactly: w = 0 (constant velocity),
a velocity line through zero (c = 0, where the L term carries no weight), and an interval at rest (ε = 0).
"""

import math

from numba import njit


@njit(cache=True, nogil=True, inline="always")
def unit_velocity_mean(a0, b0, m0, a1, b1, m1, eps2):
    """Mean over one sub-interval of u/|u|_ε for u linear from (a0, b0) to (a1, b1).

    ``m0``, ``m1`` are ``sqrt(a^2 + b^2 + eps2)`` at the two ends (passed in because the caller has
    them). Returns the two components of the mean (multiply by the interval length for the integral).
    """
    msum = m0 + m1
    if msum == 0.0:
        return 0.0, 0.0  # at rest over the whole interval (only possible with eps2 == 0)
    wx = a1 - a0
    wy = b1 - b0
    w2 = wx * wx + wy * wy
    if w2 == 0.0:
        return a0 / m0, b0 / m0
    w = math.sqrt(w2)
    iw = 1.0 / w
    ex = wx * iw
    ey = wy * iw
    p0 = ex * a0 + ey * b0
    p1 = ex * a1 + ey * b1
    c = ex * b0 - ey * a0
    g = (p0 + p1) / msum  # (m1 - m0)/|w|
    lw = 0.0  # L/|w|
    if c != 0.0:
        k2 = c * c + eps2
        if p0 + p1 >= 0.0:
            base = p0 + m0 if p0 >= 0.0 else k2 / (m0 - p0)
            d = 1.0 + g
        else:
            base = m1 - p1 if p1 <= 0.0 else k2 / (m1 + p1)
            d = 1.0 - g
        if base > 0.0:
            q = d / base
            x = w * q
            # L/|w| = log1p(x)/|w| = q log1p(x)/x; the series of log1p(x)/x where x is tiny
            lw = q * (1.0 - 0.5 * x) if x < 1e-8 else math.log1p(x) * iw
    return -c * ey * lw + ex * g, c * ex * lw + ey * g
