"""Quasi-Newton solve of one step: good-Broyden updates of an inverse Jacobian carried from step to step.

The inverse-Jacobian approximation H is initialised (and, when convergence stalls, refreshed) from a
forward-difference Jacobian; between refreshes every iteration applies the rank-one "good" Broyden update

    H <- H + (s - H y) (s^T H) / (s^T H y),     s = step, y = change of residual,

whose two products H y and s^T H are formed in one pass over H. Convergence is tested on the size of the
quasi-Newton step (in curvature units), never on the raw residual, which scales like 1/(B dt^2).
"""

import math

import numpy as np
from numba import njit

from ._residual import P_B, P_CA, evaluate

# return codes
OK, STALLED, NOT_FINITE = 0, 1, 2


@njit(cache=True)
def fd_inverse_jacobian(z, free, prm, rhs, wk, F0, H, work):
    """Refresh ``H`` with the inverse of a forward-difference Jacobian at ``z`` (F0 = F(z) on entry)."""
    m = z.size
    J = np.empty((m, m))
    for j in range(m):
        zj = z[j]
        step = 1e-7 * max(1.0, abs(zj))
        z[j] = zj + step
        evaluate(z, free, prm, rhs, wk, work)
        z[j] = zj
        for i in range(m):
            J[i, j] = (work[i] - F0[i]) / step
    Hn = np.linalg.inv(J)
    for i in range(m):
        for j in range(m):
            H[i, j] = Hn[i, j]
    return m


@njit(cache=True)
def _max_abs(v):
    r = 0.0
    for i in range(v.size):
        a = abs(v[i])
        if not a <= r:  # also propagates NaN
            r = a
    return r


@njit(cache=True)
def _broyden_update(H, s, y, Hy, sH):
    m = s.size
    # one pass over H: Hy = H y and sH = s^T H
    for i in range(m):
        sH[i] = 0.0
    denom = 0.0
    for i in range(m):
        acc = 0.0
        si = s[i]
        row = H[i]
        for j in range(m):
            hij = row[j]
            acc += hij * y[j]
            sH[j] += si * hij
        Hy[i] = acc
        denom += si * acc
    if denom == 0.0 or not math.isfinite(denom):
        return False
    inv = 1.0 / denom
    for i in range(m):
        coef = (s[i] - Hy[i]) * inv
        row = H[i]
        for j in range(m):
            row[j] += coef * sH[j]
    return True


@njit(cache=True)
def solve(z, H, free, prm, rhs, wk, F, scratch, tol, maxit, stall_after, out):
    """Solve F(z) = 0 in place starting from the predictor in ``z``.

    ``scratch`` is a (5, m) array. On return ``wk`` holds the fields of the accepted ``z`` (the last point
    evaluated: it is accepted when the next quasi-Newton step would be smaller than ``tol * (1 + max|z|)``).
    ``out`` receives (iterations, residual evaluations, final step size, scaled residual). Returns a code.
    """
    m = z.size
    Fold = scratch[0]
    d = scratch[1]
    Hy = scratch[2]
    sH = scratch[3]
    work = scratch[4]
    g0 = evaluate(z, free, prm, rhs, wk, F)
    nev = 1
    it = 0
    since_refresh = 0
    refreshed = False
    code = OK
    while True:
        for i in range(m):
            acc = 0.0
            row = H[i]
            for j in range(m):
                acc += row[j] * F[j]
            d[i] = -acc
        dn = _max_abs(d)
        if not math.isfinite(dn):
            code = NOT_FINITE
        elif dn <= tol * (1.0 + _max_abs(z)):
            code = OK
            break
        else:
            code = STALLED
        if code != STALLED or since_refresh >= stall_after or it >= maxit:
            if refreshed or it >= maxit or not math.isfinite(_max_abs(F)):
                break
            nev += fd_inverse_jacobian(z, free, prm, rhs, wk, F, H, work)
            g0 = evaluate(z, free, prm, rhs, wk, F)
            nev += 1
            refreshed = True
            since_refresh = 0
            continue
        for i in range(m):
            z[i] += d[i]
            Fold[i] = F[i]
        g0 = evaluate(z, free, prm, rhs, wk, F)
        nev += 1
        it += 1
        since_refresh += 1
        if not math.isfinite(_max_abs(F)):
            # a step into a region where the shape blows up: go back and let a fresh Jacobian decide
            for i in range(m):
                z[i] -= d[i]
            g0 = evaluate(z, free, prm, rhs, wk, F)
            nev += 1
            since_refresh = stall_after
            continue
        for i in range(m):
            Fold[i] = F[i] - Fold[i]
        _broyden_update(H, d, Fold, Hy, sH)
    out[0] = it
    out[1] = nev
    out[2] = dn
    # residual scaled by B/ca (curvature units times dt^2 B): comparable across dt and B
    out[3] = _max_abs(F) * prm[P_B] / prm[P_CA]
    out[4] = g0
    return code
