"""The residual of one implicit time step: curvature in, curvature out (the paper's Numerical Methods).

Unknowns ``z``: the curvature at nodes 0..n-1 (kappa_n = 0 is built in) and, for a free base, X0 as z[n].
Given a trial curvature the shape follows by trapezoidal integration from the leading edge (zeta(0) =
X0 + i y_le, theta(0) = theta_le: 0 for the paper's clamp, the clamp's pitch angle for a pitching one).
A pinned edge (``prm[P_PINNED]`` = 1) has kappa(0) = 0 and its angle theta(0) free: z[0] is theta(0)
instead of kappa_0, and its residual F[0] = kappa_new(0) - 0 is the moment condition B kappa(0) = 0. The
velocity and acceleration by the affine time formulas

    v = cv * zeta + rv,      a = ca * zeta + ra        (per node; rv, ra carry the history),

the tension by integrating the tangential balance from the free end and the curvature by integrating the
normal balance twice from the free end, so that T(1) = kappa(1) = kappa_s(1) = 0 hold by construction:

    T(s)     = -B kappa^2 / 2 - int_s^1 (a.s + mu_f  <u/|u|>.s) ds'
    G(s)     = B kappa_s(s) = -int_s^1 (-a.n + T kappa) ds' + mu_t int_s^1 <u/|u|>.n ds'
    kappa(s) = -(1/B) int_s^1 G ds'.

Smooth terms use the trapezoidal rule; the friction integrals are done in closed form on each interval
(``_friction.unit_velocity_mean``). The residual is F = kappa_new - kappa (and, for a free base, the
horizontal force at the leading edge over ca, (T(0) cos theta(0) + B kappa_s(0) sin theta(0))/ca, which
is T(0)/ca while theta(0) = 0, so that its Jacobian column for X0 is O(1)). Everything works on
preallocated rows of ``wk``.

A change of kappa_j moves only the nodes beyond j (theta is integrated from the leading edge), so
``evaluate_from(..., j0)`` redoes the shape, the node fields and the interval friction means only from node
j0 on, reusing the rows ``wk`` holds for the nodes before it (the backward sweep, cheap, is always redone):
the same operations in the same order, so the same bits as a full ``evaluate``. The finite-difference
Jacobian uses it for its columns.
"""

import math

from numba import njit

from ._friction import unit_velocity_mean

# rows of the workspace
KAPPA, THETA, COS, SIN, X, Y, VX, VY, AX, AY, US, UN, UM, AT, AN, TENSION, G, KNEW, DISS, MS, MN = range(21)
N_ROWS = 21  # MS, MN: interval means of the unit velocity (s and n components), kept for evaluate_from

# entries of the parameter vector; P_THLE, P_THLE_T: the clamp's angle theta(0) and its rate at this time
# (a pitching clamp; 0 for the paper's), P_PINNED: 1 for a pinned leading edge (z[0] is theta(0))
P_B, P_MUT, P_MUF, P_EPS2, P_H, P_CV, P_CA, P_YLE, P_X0, P_THLE, P_THLE_T, P_PINNED = range(12)
N_PRM = 12


#: largest turn of the tangent over one interval (rad) done by rotation; larger turns (a foil whipping over
#: at small B) take cos and sin of theta itself
ROTATE_MAX = 0.25


@njit(cache=True, nogil=True, inline="always")
def _cos_minus_one_sin(d):
    """(cos d - 1, sin d) for |d| <= ROTATE_MAX by their Taylor series, truncated where the next term is
    below 1e-17 relative (d^14/14! and d^13/13! at |d| = 1/4)."""
    t = d * d
    cm1 = t * (-1.0 / 2.0 + t * (1.0 / 24.0 + t * (-1.0 / 720.0 + t * (1.0 / 40320.0 + t * (
        -1.0 / 3628800.0 + t * (1.0 / 479001600.0))))))  # fmt: skip
    sd = d * (1.0 + t * (-1.0 / 6.0 + t * (1.0 / 120.0 + t * (-1.0 / 5040.0 + t * (1.0 / 362880.0 + t * (
        -1.0 / 39916800.0))))))  # fmt: skip
    return cm1, sd


@njit(cache=True, nogil=True)
def shape(z, free, prm, wk):
    """Fill kappa, theta, cos, sin, x, y rows of ``wk`` from the unknowns ``z``."""
    _shape_from(z, free, prm, wk, 0)


@njit(cache=True, nogil=True)
def _shape_from(z, free, prm, wk, j0):
    # nodes j0.. (j0 > 0: nodes before j0 are taken from wk; theta_j0 is the first that kappa_j0 changes)
    n = wk.shape[1] - 1
    h = prm[P_H]
    kap = wk[KAPPA]
    for j in range(j0, n):
        kap[j] = z[j]
    kap[n] = 0.0
    if j0 == 0:
        x0 = z[n] if free else prm[P_X0]
        if prm[P_PINNED] != 0.0:
            th0 = z[0]
            kap[0] = 0.0
        else:
            th0 = prm[P_THLE]
        wk[THETA, 0] = th0
        if th0 == 0.0:  # the paper's clamp: the same bits as before pitching existed
            wk[COS, 0] = 1.0
            wk[SIN, 0] = 0.0
        else:
            wk[COS, 0] = math.cos(th0)
            wk[SIN, 0] = math.sin(th0)
        wk[X, 0] = x0
        wk[Y, 0] = prm[P_YLE]
        j0 = 1
    th = wk[THETA, j0 - 1]
    c_prev = wk[COS, j0 - 1]
    s_prev = wk[SIN, j0 - 1]
    xx = wk[X, j0 - 1]
    yy = wk[Y, j0 - 1]
    for j in range(j0, n + 1):
        dth = 0.5 * h * (kap[j - 1] + kap[j])
        th += dth
        if abs(dth) <= ROTATE_MAX:
            # the tangent turned by dth: rotate it (a short series; no cos/sin call on the node chain)
            cm1, sd = _cos_minus_one_sin(dth)
            c = c_prev + (c_prev * cm1 - s_prev * sd)
            s = s_prev + (s_prev * cm1 + c_prev * sd)
        else:
            c = math.cos(th)
            s = math.sin(th)
        xx += 0.5 * h * (c_prev + c)
        yy += 0.5 * h * (s_prev + s)
        wk[THETA, j] = th
        wk[COS, j] = c
        wk[SIN, j] = s
        wk[X, j] = xx
        wk[Y, j] = yy
        c_prev = c
        s_prev = s


@njit(cache=True, nogil=True)
def dissipation_density(prm, wk):
    """Fill the DISS row, the friction's dissipation per unit length (mu_t u_n^2 + mu_f u_s^2)/|u|_eps, from
    the node fields ``evaluate`` left in ``wk``. Only an accepted step's is needed, so it is not part of every
    evaluation (a division per node, about 5 % of one)."""
    mut = prm[P_MUT]
    muf = prm[P_MUF]
    for j in range(wk.shape[1]):
        us = wk[US, j]
        un = wk[UN, j]
        m = wk[UM, j]
        wk[DISS, j] = (mut * un * un + muf * us * us) / m if m > 0.0 else 0.0


@njit(cache=True, nogil=True)
def evaluate(z, free, prm, rhs, wk, F):
    """Evaluate the step residual ``F`` at unknowns ``z``; fills every row of ``wk`` on the way but DISS
    (``dissipation_density`` fills it, once a step is accepted).

    ``rhs`` rows 0..3 hold (rvx, rvy, rax, ray). Returns B kappa_s(0) (the vertical shear at the leading
    edge, from which the input power follows).
    """
    return evaluate_from(z, free, prm, rhs, wk, F, 0)


@njit(cache=True, nogil=True)
def refresh_nodes(z, free, prm, rhs, wk):
    """The shape and the node rows (velocity, acceleration, their components, |u|_eps) of ``z``, as
    ``evaluate`` computes them, without the friction means and the backward sweep: what the step history
    needs of an accepted ``z`` that was not evaluated."""
    n = wk.shape[1] - 1
    eps2 = prm[P_EPS2]
    cv = prm[P_CV]
    ca = prm[P_CA]
    _shape_from(z, free, prm, wk, 0)
    _node_fields(wk, rhs, cv, ca, eps2, 0, n)


@njit(cache=True, nogil=True, inline="always")
def _node_fields(wk, rhs, cv, ca, eps2, j0, n):
    for j in range(j0, n + 1):
        c = wk[COS, j]
        s = wk[SIN, j]
        vx = cv * wk[X, j] + rhs[0, j]
        vy = cv * wk[Y, j] + rhs[1, j]
        ax = ca * wk[X, j] + rhs[2, j]
        ay = ca * wk[Y, j] + rhs[3, j]
        wk[VX, j] = vx
        wk[VY, j] = vy
        wk[AX, j] = ax
        wk[AY, j] = ay
        us = vx * c + vy * s
        un = -vx * s + vy * c
        wk[US, j] = us
        wk[UN, j] = un
        wk[AT, j] = ax * c + ay * s
        wk[AN, j] = -ax * s + ay * c
        wk[UM, j] = math.sqrt(us * us + un * un + eps2)


@njit(cache=True, nogil=True)
def evaluate_from(z, free, prm, rhs, wk, F, j0):
    """``evaluate`` for a ``z`` that differs only in entries j0.. (0 <= j0 < n, curvature entries) from
    the point whose fields ``wk`` holds: bit for bit the same result, with the node work done from j0 on."""
    n = wk.shape[1] - 1
    h = prm[P_H]
    B = prm[P_B]
    mut = prm[P_MUT]
    muf = prm[P_MUF]
    eps2 = prm[P_EPS2]
    cv = prm[P_CV]
    ca = prm[P_CA]
    _shape_from(z, free, prm, wk, j0)
    _node_fields(wk, rhs, cv, ca, eps2, j0, n)
    kap = wk[KAPPA]
    friction = mut != 0.0 or muf != 0.0
    # backward sweep from the free end: T, G = B kappa_s, kappa_new
    ssum = 0.0
    wk[TENSION, n] = -0.5 * B * kap[n] * kap[n]
    q_next = -wk[AN, n] + wk[TENSION, n] * kap[n]
    g_next = 0.0
    k_next = 0.0
    wk[G, n] = 0.0
    wk[KNEW, n] = 0.0
    # intervals j0 - 1.. touch a node that changed; the others keep their means. The means are independent
    # of one another, so they are done in a pass of their own: their long chains (a square root, divisions,
    # a logarithm) then overlap instead of waiting on the sweep's recurrences (the same operations, so the
    # same bits)
    jlo = j0 - 1 if j0 > 0 else 0
    for j in range(jlo, n):
        ms = 0.0
        mn = 0.0
        if friction:
            ms, mn = unit_velocity_mean(
                wk[US, j], wk[UN, j], wk[UM, j], wk[US, j + 1], wk[UN, j + 1], wk[UM, j + 1], eps2
            )
        wk[MS, j] = ms
        wk[MN, j] = mn
    for j in range(n - 1, -1, -1):
        ms = wk[MS, j]
        mn = wk[MN, j]
        ssum += 0.5 * h * (wk[AT, j] + wk[AT, j + 1]) + muf * h * ms
        t = -0.5 * B * kap[j] * kap[j] - ssum
        wk[TENSION, j] = t
        q = -wk[AN, j] + t * kap[j]
        g = g_next - 0.5 * h * (q + q_next) + mut * h * mn
        k = k_next - 0.5 * h * (g + g_next) / B
        wk[G, j] = g
        wk[KNEW, j] = k
        q_next = q
        g_next = g
        k_next = k
    for j in range(n):
        F[j] = wk[KNEW, j] - kap[j]
    if free:
        if wk[THETA, 0] == 0.0:
            F[n] = wk[TENSION, 0] / ca
        else:
            F[n] = (wk[TENSION, 0] * wk[COS, 0] + wk[G, 0] * wk[SIN, 0]) / ca
    return wk[G, 0]
