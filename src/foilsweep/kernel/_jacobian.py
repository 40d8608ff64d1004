"""The step residual's Jacobian by the chain rule through its structure (a "structured" Jacobian).

The residual (``_residual``) is a chain of cheap linear recurrences around one local nonlinearity: the
shape integrated from the leading edge (theta, then x, y), node-local velocity and acceleration
components, the friction means of each interval, and the backward sweep (T, G, kappa_new) from the free
end. Differentiating each link by hand gives every column of dF/dz at once: the forward recurrences are
carried for all columns side by side (one vector of tangents per node) and the backward sweep likewise,
O(n m) multiply-adds and no trigonometric function, square root or logarithm beyond those the residual
already computed. No residual evaluation is needed, and ``wk`` is left as it was.

Only the friction means, a closed form with branches (``_friction.unit_velocity_mean``), are
differentiated numerically, and locally: central differences in each of the four node velocity
components of one interval, with a step 1e-5 of the distance from zero of the interval's velocity line
(the scale on which the unit velocity turns), so the truncation error is about 1e-10 relative. The finite-
difference Jacobian (``_broyden.fd_inverse_jacobian``, m residual evaluations) stays as the reference the
tests check this one against (tests/test_kernel.py: central differences of ``evaluate`` agree to 1e-9
without friction and 1e-6 with it, the reference's own error).

Measured at n = 64 (fixed base, mu = 100, one state between the heave extremes; a noisy 2-core machine,
side by side in one process): the structured Jacobian takes 132-141 us (about 50 of them the local
differences), against 300-550 us for the m finite-difference columns; with the inverse (``invert_in_place``,
Gauss-Jordan, about 0.7x LAPACK's time) a refresh costs 190-300 us against 580-750 us for the
finite-difference Jacobian and LAPACK's inverse.
"""

import math

import numpy as np
from numba import njit

from ._friction import unit_velocity_mean
from ._residual import (
    AN,
    AT,
    COS,
    KAPPA,
    P_B,
    P_CA,
    P_CV,
    P_EPS2,
    P_H,
    P_MUF,
    P_MUT,
    P_PINNED,
    SIN,
    TENSION,
    UM,
    UN,
    US,
    G,
)

#: relative step of the local central differences (of the velocity line's distance from zero)
MEAN_STEP = 1e-5


@njit(cache=True, nogil=True, inline="always")
def _mean_at(a0, b0, a1, b1, eps2):
    m0 = math.sqrt(a0 * a0 + b0 * b0 + eps2)
    m1 = math.sqrt(a1 * a1 + b1 * b1 + eps2)
    return unit_velocity_mean(a0, b0, m0, a1, b1, m1, eps2)


@njit(cache=True, nogil=True)
def mean_partials(a0, b0, a1, b1, eps2, floor, out):
    """Derivatives of the interval's friction mean (ms, mn) with respect to (a0, b0, a1, b1) (the node
    velocity components u_s, u_n at both ends) into ``out[0, :]`` (ms) and ``out[1, :]`` (mn).

    Central differences with a step ``MEAN_STEP`` times the distance r from zero of the velocity line
    over the interval (regularised: sqrt(r^2 + eps2)), bounded below by ``floor`` (a velocity scale of the
    whole foil times 1e-6): the unit velocity turns on the scale r. An interval exactly at rest under the
    exact law (r = 0, floor = 0) has no derivative; it gets zeros.
    """
    wx = a1 - a0
    wy = b1 - b0
    w2 = wx * wx + wy * wy
    sig = 0.0
    if w2 > 0.0:
        sig = min(1.0, max(0.0, -(a0 * wx + b0 * wy) / w2))
    cx = a0 + sig * wx
    cy = b0 + sig * wy
    r = max(math.sqrt(cx * cx + cy * cy + eps2), floor)
    if not r > 0.0:
        for k in range(4):
            out[0, k] = 0.0
            out[1, k] = 0.0
        return
    step = MEAN_STEP * r
    inv = 0.5 / step
    for k in range(4):
        d0 = step if k == 0 else 0.0
        d1 = step if k == 1 else 0.0
        d2 = step if k == 2 else 0.0
        d3 = step if k == 3 else 0.0
        sp, np_ = _mean_at(a0 + d0, b0 + d1, a1 + d2, b1 + d3, eps2)
        sm, nm = _mean_at(a0 - d0, b0 - d1, a1 - d2, b1 - d3, eps2)
        out[0, k] = (sp - sm) * inv
        out[1, k] = (np_ - nm) * inv


@njit(cache=True, nogil=True)
def jacobian(z, free, prm, wk, J):
    """J = dF/dz at ``z``, whose fields ``wk`` holds (as ``evaluate`` left them); ``wk`` is not changed.

    Columns: the curvature kappa_i (i < n; for a pinned edge column 0 is theta(0)) and, for a free base,
    X0 (column n). Tangents are carried for every column at once: forward from the leading edge for
    theta, x, y and the node components (u_s, u_n, a.s, a.n), then backward from the free end through
    the sweep, in the residual's own recurrences (see ``_residual``'s docstring for them).
    """
    n = wk.shape[1] - 1
    m = z.size
    h = prm[P_H]
    B = prm[P_B]
    mut = prm[P_MUT]
    muf = prm[P_MUF]
    eps2 = prm[P_EPS2]
    cv = prm[P_CV]
    ca = prm[P_CA]
    pinned = prm[P_PINNED] != 0.0
    kap = wk[KAPPA]
    # tangents of the node components, [node, column]. Every pass below over the columns touches at most
    # five arrays: with more, the compiler's runtime overlap checks exceed its limit and it keeps the loop
    # scalar (measured: the fused loops took about twice as long)
    dus = np.empty((n + 1, m))
    dun = np.empty((n + 1, m))
    dat = np.empty((n + 1, m))
    dan = np.empty((n + 1, m))
    dth = np.zeros(m)
    dx = np.zeros(m)
    dy = np.zeros(m)
    if free:
        dx[n] = 1.0  # X0 moves every node by the same amount
    if pinned:
        dth[0] = 1.0  # z[0] is theta(0): it turns the whole foil
    half = 0.5 * h
    for j in range(n + 1):
        c = wk[COS, j]
        s = wk[SIN, j]
        if j > 0:
            # x_j = x_{j-1} + h/2 (cos theta_{j-1} + cos theta_j), theta_j = theta_{j-1} + h/2 (kappa_{j-1} +
            # kappa_j): columns j - 1 and j gain h/2 in theta_j; the others keep theta_{j-1}'s tangent
            cp = wk[COS, j - 1]
            sp = wk[SIN, j - 1]
            hs = half * (sp + s)
            hc = half * (cp + c)
            for i in range(m):
                t = dth[i]
                dx[i] -= hs * t
                dy[i] += hc * t
            for i in (j - 1, j):
                if i < n and not (pinned and i == 0):
                    dth[i] += half
                    dx[i] -= half * s * half
                    dy[i] += half * c * half
        us = wk[US, j]
        un = wk[UN, j]
        rus = dus[j]
        run = dun[j]
        for i in range(m):
            along = dx[i] * c + dy[i] * s
            rus[i] = cv * along + un * dth[i]
        for i in range(m):
            across = -dx[i] * s + dy[i] * c
            run[i] = cv * across - us * dth[i]
        at = wk[AT, j]
        an = wk[AN, j]
        rat = dat[j]
        ran = dan[j]
        for i in range(m):
            rat[i] = ca * (dx[i] * c + dy[i] * s) + an * dth[i]
        for i in range(m):
            ran[i] = ca * (-dx[i] * s + dy[i] * c) - at * dth[i]
    # backward sweep, every column at once (the friction means' tangents from the local partials); kappa_j's
    # own column (i = j: T and q depend on kappa_j directly) gets its extra terms in dq and in row j
    fmax = 0.0
    for j in range(n + 1):
        fmax = max(fmax, wk[UM, j])
    floor = 1e-6 * fmax
    part = np.zeros((2, 4))
    dS = np.zeros(m)
    dq = np.empty(m)
    dq_next = np.empty(m)
    dg = np.empty(m)
    dg_next = np.zeros(m)
    dk = np.zeros(m)  # kappa_new's tangent at the node last done
    for i in range(m):
        dq_next[i] = -dan[n, i]  # T(1) = kappa(1) = 0
    friction = mut != 0.0 or muf != 0.0
    h_muf = muf * h
    h_mut = mut * h
    hb = half / B
    for j in range(n - 1, -1, -1):
        if friction:
            mean_partials(wk[US, j], wk[UN, j], wk[US, j + 1], wk[UN, j + 1], eps2, floor, part)
        ps0, ps1, ps2, ps3 = h_muf * part[0, 0], h_muf * part[0, 1], h_muf * part[0, 2], h_muf * part[0, 3]
        pn0, pn1, pn2, pn3 = h_mut * part[1, 0], h_mut * part[1, 1], h_mut * part[1, 2], h_mut * part[1, 3]
        kj = kap[j]
        us0 = dus[j]
        un0 = dun[j]
        us1 = dus[j + 1]
        un1 = dun[j + 1]
        at0 = dat[j]
        at1 = dat[j + 1]
        an0 = dan[j]
        row = J[j]
        curv = not (pinned and j == 0)  # column j is kappa_j
        for i in range(m):
            dS[i] += ps0 * us0[i] + ps1 * un0[i] + ps2 * us1[i] + ps3 * un1[i]
        for i in range(m):
            dS[i] += half * (at0[i] + at1[i])
        for i in range(m):
            dq[i] = -an0[i] - dS[i] * kj
        if curv:
            # kappa_j's own column: dT gains -B kappa_j, so dq gains -B kappa_j^2 + T_j
            dq[j] += wk[TENSION, j] - B * kj * kj
        for i in range(m):
            dg[i] = pn0 * us0[i] + pn1 * un0[i] + pn2 * us1[i] + pn3 * un1[i]
        for i in range(m):
            dg[i] += dg_next[i] - half * (dq[i] + dq_next[i])
        for i in range(m):
            dk[i] -= hb * (dg[i] + dg_next[i])
        for i in range(m):
            row[i] = dk[i]
        if curv:
            row[j] -= 1.0
        dq, dq_next = dq_next, dq
        dg, dg_next = dg_next, dg
    if free:
        # F[n] = (T(0) cos theta(0) + G(0) sin theta(0)) / ca (T(0)/ca while theta(0) = 0), with
        # dT(0) = -B kappa_0 d kappa_0 - dS(0)
        c0 = wk[COS, 0]
        s0 = wk[SIN, 0]
        t0 = wk[TENSION, 0]
        g0 = wk[G, 0]
        k0 = kap[0]
        for i in range(m):
            dT0 = -dS[i]
            th = 0.0
            if i == 0:
                if pinned:
                    th = 1.0
                else:
                    dT0 -= B * k0
            J[n, i] = (dT0 * c0 - t0 * s0 * th + dg_next[i] * s0 + g0 * c0 * th) / ca


@njit(cache=True, nogil=True)
def invert_in_place(A):
    """A <- A^{-1} by Gauss-Jordan elimination with partial (row) pivoting; False (A then undefined) when
    a pivot is zero or not finite.

    m^3 multiply-adds in contiguous row updates, which the compiler vectorises; at m = 64 about 0.6-0.7x
    the time of LAPACK's getrf + getri through ``np.linalg.inv`` (measured side by side, 160-190 us
    against 250-290 us on a loaded 2-core machine), with the same accuracy (|A^{-1} A - I| about 1e-14 on
    a random matrix) and no allocation of a result.
    """
    m = A.shape[0]
    perm = np.empty(m, np.int64)
    prow = np.empty(m)
    for k in range(m):
        p = k
        big = abs(A[k, k])
        for i in range(k + 1, m):
            v = abs(A[i, k])
            if v > big:
                big = v
                p = i
        if not (big > 0.0 and math.isfinite(big)):
            return False
        perm[k] = p
        if p != k:
            for j in range(m):
                t = A[k, j]
                A[k, j] = A[p, j]
                A[p, j] = t
        piv = 1.0 / A[k, k]
        A[k, k] = 1.0
        for j in range(m):
            prow[j] = A[k, j] * piv
        # every row, the pivot row too (one loop without a branch): its update is overwritten just below
        for i in range(m):
            f = A[i, k]
            A[i, k] = 0.0
            for j in range(m):
                A[i, j] -= f * prow[j]
        for j in range(m):
            A[k, j] = prow[j]
    # the row interchanges, undone as column interchanges in reverse order
    for k in range(m - 1, -1, -1):
        p = perm[k]
        if p != k:
            for i in range(m):
                t = A[i, k]
                A[i, k] = A[i, p]
                A[i, p] = t
    return True


@njit(cache=True, nogil=True)
def inverse_jacobian(z, free, prm, rhs, wk, F0, H, work):
    """Refresh ``H`` with the inverse of the structured Jacobian at ``z`` (``wk`` the fields of z, which
    stay). The signature and return of ``_broyden.fd_inverse_jacobian`` (``rhs``, ``F0`` and ``work`` are
    not needed): the residual evaluations it added, here none, or -1 when J is singular or not finite
    (H is then kept)."""
    m = z.size
    J = np.empty((m, m))
    jacobian(z, free, prm, wk, J)
    for i in range(m):
        for j in range(m):
            if not math.isfinite(J[i, j]):
                return -1
    if not invert_in_place(J):
        return -1
    for i in range(m):
        for j in range(m):
            H[i, j] = J[i, j]
    return 0
