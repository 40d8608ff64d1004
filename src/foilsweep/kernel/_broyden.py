"""Quasi-Newton solve of one step: good-Broyden updates of an inverse Jacobian carried from step to step.

The inverse-Jacobian approximation H is initialised (and, when convergence stalls, refreshed) from the
structured Jacobian (``_jacobian``: the chain rule through the residual's recurrences, no residual
evaluations; ``fd_inverse_jacobian``, a forward-difference one, is kept as its reference); between
refreshes every iteration applies the rank-one "good" Broyden update

    H <- H + (s - H y) (s^T H) / (s^T H y),     s = step, y = change of residual,

whose two products need only H F and s^T H (in the main iteration H y = H F + s, since the step was
s = -H F_old, and H F also yields the next step): two passes over H, then one to update it. H F is summed
eight rows at a time (``_rows_times``), each row in the plain order, so the bits are those of a row-by-row
loop. Convergence is tested on the size of the quasi-Newton step (in curvature units), never on the raw
residual, which scales like 1/(B dt^2); the residual scaled by B/ca (curvature units again) only has to be
below ``RESIDUAL_LIMIT``, a guard against a step test passed far from any root.
"""

import math

import numpy as np
from numba import njit

from ._jacobian import inverse_jacobian
from ._residual import P_B, P_CA, P_PINNED, evaluate, evaluate_from, refresh_nodes

# return codes (FAR_FROM_ROOT: the step test passed at a point whose residual says it is no solution;
# JUMPED: a pinned edge's angle ended more than THETA_JUMP from its prediction, see below)
OK, STALLED, NOT_FINITE, SINGULAR, FAR_FROM_ROOT, JUMPED = 0, 1, 2, 3, 4, 5
# The step test is relative to the distance from the predictor, so an iteration that has wandered far off
# can pass it: a solve is only accepted where the scaled residual |F| B/ca (about the distance to the root
# in curvature units, since dF/dz ~ ca/B) is below RESIDUAL_LIMIT. Accepted steps measured (n = 64, 400
# steps a period): 1e-13 to 1e-6, 2e-4 at the stiff start of a pinned free foil at mu_t = 1e4; the one
# false acceptance found (that start at n = 32, 200 steps a period, 2026-12-20) had 1e10 and sent the foil
# to x0 = -1e13 within 17 steps.
RESIDUAL_LIMIT = 1e-2
# Broyden has stalled when after EARLY_STALL iterations its step is above STALL_RATIO times its first;
# from a refreshed H it gets BUDGET_AFTER_REFRESH times stall_after iterations before Newton takes over
EARLY_STALL, STALL_RATIO, BUDGET_AFTER_REFRESH = 4, 0.1, 2
# A pinned edge's angle theta(0) (z[0]) is the foil's rigid orientation: nothing holds it, and the step's
# equations have other roots with the foil turned and reshaped. A solve that lands on one is accepted by
# the step test, which is relative to the distance from the predictor, and the state jumps: measured
# (n = 64, 400 steps a period, A = 0.1, B = 0.05, mu = 0.1, tol 1e-4) theta(0) went 44.8 rad from its
# prediction in one step at t = 112.64, the curvature from 13 to 0.7, and theta(0) then ran to -5.6e9
# rad by t = 150, "converged" at every step. In resolved runs theta(0) ends within 1e-5-3e-3 of its
# prediction, and within 0.11 rad at the fastest tumbling measured (A = 0.1, B = 0.05-0.3, mu = 0.1); a
# step that moves it more than THETA_JUMP (rad) is not accepted (it is redone in substeps, and the run
# fails, saying so, if they jump too)
THETA_JUMP = 1.0
# The step test's floor for a free base's X0 (relative to 1 + |X0|): the corrections a solve can still
# resolve end near 1e-15-1e-12 (stalls measured at tol 1e-9); 1e-13 a step is 4e-11 a period of speed
X0_ROUND_OFF = 1e-13
# The same floor for the curvature unknowns (relative to 1 + max |kappa|). With the cubic predictor the
# distance from the predictor is O(dt^4), and at the tight tol of the Lyapunov and Floquet twins (1e-9)
# tol times it fell below round-off: steps stalled and were subdivided where their twin's were not, a jump
# of the truncation error's size between the two (measured at the band's period-5 orbit, A = 0.3,
# B = 0.373, mu = 1, n = 64, 400 steps: Floquet's leading multiplier 9.2 at d0 = 1e-6 and 1352 at 1e-8, the
# orbit's contraction 0.2; with the floor 0.181 at both, and exp(5 lambda) of its Lyapunov exponent 0.179).
# 1e-13 still let tol 1e-11 stall at mu = 100 (n = 32, 200 steps, 20 periods; without a floor it raised
# ConvergenceError there); at 3e-13 tol 1e-9 and 1e-11 agree to 7e-12 with no step subdivided. At
# tol >= 3e-4 the floor never binds (tol 1e-9 (1 + |kappa|) is above it), so default runs keep their bits
KAPPA_ROUND_OFF = 3e-13


@njit(cache=True, nogil=True)
def fd_inverse_jacobian(z, free, prm, rhs, wk, F0, H, work):
    """Refresh ``H`` with the inverse of a forward-difference Jacobian at ``z`` (F0 = F(z) on entry, and
    ``wk`` the fields of z: the columns are done last to first, each re-evaluating only the nodes it moves,
    see ``evaluate_from``; ``wk`` is left at a perturbed point)."""
    m = z.size
    n = wk.shape[1] - 1
    J = np.empty((m, m))
    # curvature columns n-1 .. 0, then X0 of a free base (it moves every node: a full evaluation)
    for jj in range(m):
        j = n - 1 - jj if jj < n else n
        zj = z[j]
        step = 1e-7 * max(1.0, abs(zj))
        z[j] = zj + step
        if j < n:
            # the nodes beyond j still hold column j + 1's perturbed fields: redo from j on
            evaluate_from(z, free, prm, rhs, wk, work, j)
        else:
            evaluate(z, free, prm, rhs, wk, work)
        z[j] = zj
        for i in range(m):
            J[i, j] = (work[i] - F0[i]) / step
    try:
        Hn = np.linalg.inv(J)
    except Exception:  # singular: keep the old H; the caller's iteration then fails and says where
        return -1
    for i in range(m):
        for j in range(m):
            H[i, j] = Hn[i, j]
    return m


@njit(cache=True, nogil=True)
def _max_abs(v):
    r = 0.0
    for i in range(v.size):
        a = abs(v[i])
        if not a <= r:  # also propagates NaN
            r = a
    return r


@njit(cache=True, nogil=True)
def _rows_times(H, F, p):
    """p = H F, eight rows at a time.

    Each p_i is summed over j in the plain order, so the bits are those of the row-by-row loop; running
    eight independent sums side by side only keeps the floating-point adder busy instead of waiting on one
    chain of dependent additions (the row-by-row loop cannot be vectorised without reassociating, which
    would change the bits; measured at m = 64: 2.2x faster).
    """
    m = F.size
    i = 0
    while i + 8 <= m:
        r0 = H[i]
        r1 = H[i + 1]
        r2 = H[i + 2]
        r3 = H[i + 3]
        r4 = H[i + 4]
        r5 = H[i + 5]
        r6 = H[i + 6]
        r7 = H[i + 7]
        a0 = a1 = a2 = a3 = a4 = a5 = a6 = a7 = 0.0
        for j in range(m):
            f = F[j]
            a0 += r0[j] * f
            a1 += r1[j] * f
            a2 += r2[j] * f
            a3 += r3[j] * f
            a4 += r4[j] * f
            a5 += r5[j] * f
            a6 += r6[j] * f
            a7 += r7[j] * f
        p[i] = a0
        p[i + 1] = a1
        p[i + 2] = a2
        p[i + 3] = a3
        p[i + 4] = a4
        p[i + 5] = a5
        p[i + 6] = a6
        p[i + 7] = a7
        i += 8
    while i < m:
        acc = 0.0
        row = H[i]
        for j in range(m):
            acc += row[j] * F[j]
        p[i] = acc
        i += 1


@njit(cache=True, nogil=True)
def _broyden_step(H, d, F, p, sH):
    """Good-Broyden update of ``H`` after the step ``d`` (taken from H F_old = -d) reached F, and the next
    step -H F with the updated H written into ``d``: p = H F and s^T H first, then one pass to update.

    With y = F - F_old, H y = p + d, so s - H y = -p and H <- H - p (s^T H) / (s^T H y); the next step is
    -p (1 - (s^T H F) / (s^T H y)). The module docstring's good-Broyden update, one product with H fewer
    than forming H y and s^T H separately. (s^T H accumulates row by row, a loop the compiler vectorises
    over j; the sums are in the same order as when both products shared one pass, so the same bits.)
    """
    m = d.size
    _rows_times(H, F, p)
    for j in range(m):
        sH[j] = 0.0
    denom = 0.0
    for i in range(m):
        si = d[i]
        row = H[i]
        for j in range(m):
            sH[j] += si * row[j]
        denom += si * (p[i] + si)
    if denom == 0.0 or not math.isfinite(denom):
        return False
    inv = 1.0 / denom
    shf = 0.0
    for j in range(m):
        shf += sH[j] * F[j]
    scale = -(1.0 - shf * inv)
    for i in range(m):
        coef = -p[i] * inv
        row = H[i]
        for j in range(m):
            row[j] += coef * sH[j]
        d[i] = scale * p[i]
    return True


@njit(cache=True, nogil=True)
def _converged(d, z, zpred, tol, free):
    """Whether the accepted iterate ``z`` is within ``tol`` of the step's truncation error, the next
    quasi-Newton step ``d`` being its remaining error.

    Milne's device: z - zpred estimates the step's local truncation error, so the nonlinear error is kept a
    fraction tol of the discretisation error (with a floor for an exact predictor, and KAPPA_ROUND_OFF below
    which a correction is round-off). The curvature entries
    are judged together (max norm), a free base's X0 (z[n], a position) on its own, against its own
    distance from the predictor. Until 2026-12-20 X0 shared the curvature's max norm: its error was allowed
    a fraction tol of the *curvature's* truncation error, and |X0| (growing as the foil swims) raised the
    floor. Translation is a neutral mode, so X0's errors are never damped; they add up, with a sign, into
    the swimming speed: -u_bar came out 5.5 % high for a slow swimmer (A = 0.1, B = 83.8, mu_t = 0.3,
    mu_f = 0.01; 0.2 % at A = 0.07, B = 28.9, mu_t = 1), where tol = 1e-7 and 800 steps a period agree to
    0.5 % (docs/settle.md, "The swimming speed and the solver's tolerance")."""
    m = z.size
    nk = m - 1 if free else m
    diff = 0.0
    big = 0.0
    dn = 0.0
    for i in range(nk):
        diff = max(diff, abs(z[i] - zpred[i]))
        big = max(big, abs(z[i]))
        dn = max(dn, abs(d[i]))
    if not dn <= max(tol * (diff + 1e-9 * (1.0 + big)), KAPPA_ROUND_OFF * (1.0 + big)):
        return False
    if free:
        # (a correction below X0_ROUND_OFF is round-off: without that floor a tight tol, with X0 at rest
        # and its predictor exact, asks for 1e-18 and stalls; at the default tol the floor never binds)
        x0 = z[m - 1]
        scale = 1.0 + abs(x0)
        return abs(d[m - 1]) <= max(tol * (abs(x0 - zpred[m - 1]) + 1e-9 * scale), X0_ROUND_OFF * scale)
    return True


@njit(cache=True, nogil=True)
def _norm2(v):
    acc = 0.0
    for i in range(v.size):
        acc += v[i] * v[i]
    return math.sqrt(acc)


@njit(cache=True, nogil=True)
def _apply_inverse(H, F, out):
    _rows_times(H, F, out)
    for i in range(F.size):
        out[i] = -out[i]


@njit(cache=True, nogil=True)
def _newton_line_search(z, H, free, prm, rhs, wk, F, scratch, tol, maxit, out):
    """Fallback: damped Newton with a fresh (structured) Jacobian each iteration.

    Used only when the carried Broyden iteration stalls, typically where friction switches direction
    (part of the foil nearly at rest) and the residual is steep. The damping uses Deuflhard's natural
    monotonicity test, which is affine invariant (unlike a test on |F|, blind to the residual's poor
    scaling): a damped step lambda d is accepted when the simplified Newton correction at the trial point,
    -J^{-1} F(z + lambda d) with the same J, is smaller than (1 - lambda/4) |d|.
    """
    m = z.size
    d = scratch[1]
    dbar = scratch[3]
    work = scratch[4]
    ztrial = scratch[2]
    nev = 0
    dn = np.inf
    g0 = out[4]
    for it in range(maxit):
        # wk holds the fields of z (the solve's last evaluation, then the line search's accepted one)
        if inverse_jacobian(z, free, prm, rhs, wk, F, H, work) < 0:
            dn = np.inf
            break
        out[5] += 1.0
        _apply_inverse(H, F, d)
        dn = _max_abs(d)
        if not math.isfinite(dn):
            break
        if _converged(d, z, scratch[5], tol, free):
            out[0] += it
            out[1] += nev
            out[2] = dn
            out[4] = g0
            return OK
        d_norm = _norm2(d)
        lam = 1.0
        for _ in range(30):
            for i in range(m):
                ztrial[i] = z[i] + lam * d[i]
            g0 = evaluate(ztrial, free, prm, rhs, wk, work)
            nev += 1
            _apply_inverse(H, work, dbar)
            dbar_norm = _norm2(dbar)
            if math.isfinite(dbar_norm) and dbar_norm <= (1.0 - 0.25 * lam) * d_norm:
                break
            lam *= 0.5
        for i in range(m):
            z[i] = ztrial[i]
            F[i] = work[i]
    out[0] += maxit
    out[1] += nev
    out[2] = dn
    out[4] = g0
    return STALLED if math.isfinite(dn) else NOT_FINITE


@njit(cache=True, nogil=True)
def solve(z, H, free, prm, rhs, wk, F, scratch, tol, maxit, stall_after, out):
    """Solve F(z) = 0 in place starting from the predictor in ``z``.

    ``scratch`` is a (6, m) array. The iteration stops when its next quasi-Newton step d would be smaller
    than ``tol`` times the distance from the predictor (an estimate of the step's truncation error; see
    ``_converged``), and the accepted ``z`` is the last iterate plus d (the final correction, without its
    evaluation). On return ``wk`` holds the shape and node rows of the accepted ``z`` exactly (what the
    step history is built from); its backward-sweep rows (tension, shear, the new curvature), ``F`` and
    ``out[3:5]`` are the last evaluated iterate's, |d| away. A Newton fallback accepts its last evaluated
    point, whose fields are all exact.
    ``out`` (6 entries) receives (iterations, residual evaluations, final step size, scaled residual,
    B kappa_s(0), fresh Jacobians computed).
    Broyden from the carried H first; when it stalls (see below) H is refreshed once from a
    fresh Jacobian (at the iterate, or at the predictor if the iterate is no better) and
    Broyden goes on for up to ``BUDGET_AFTER_REFRESH * stall_after`` iterations; if that stalls too (or
    meets a non-finite step or a rejected update), Newton with fresh Jacobians and a line search takes
    over. Returns a code.
    """
    m = z.size
    p = scratch[0]
    d = scratch[1]
    sH = scratch[3]
    zpred = scratch[5]
    out[5] = 0.0
    for i in range(m):
        zpred[i] = z[i]
    g0 = evaluate(z, free, prm, rhs, wk, F)
    nev = 1
    it = 0
    code = STALLED
    dn = np.inf
    # A carried H goes stale where friction is stiff (at mu = 100 the Jacobian's leading singular value, on
    # the mode that rotates the whole foil, changes by 5-15 % a step, and much more as the foil comes to
    # rest): Broyden then stalls. Once per step, when it has not reduced its step tenfold after
    # EARLY_STALL iterations (or after 2/3 of the budget), H is refreshed from a fresh
    # Jacobian and Broyden starts again with a larger budget: at the current iterate, or at the predictor
    # if the iterate is no better (its step no smaller than the first). At the heave extremes, where part
    # of the foil comes to rest, the stalled iterate has often wandered off: from it even Newton needed 6-10
    # fresh Jacobians, from the predictor a fresh H converges in 2 iterations.
    refresh_at = (2 * stall_after) // 3
    refreshed = refresh_at == 0
    budget = stall_after if refreshed else refresh_at
    since = 0  # iterations since H was last (re)started
    dn0 = np.inf
    _apply_inverse(H, F, d)
    while since < budget or not refreshed:
        dn = _max_abs(d)
        if not math.isfinite(dn):
            break
        if _converged(d, z, zpred, tol, free):
            code = OK
            # the final correction: take the step the test was judged on, and redo at z + d what the
            # history needs (shape, node velocities and accelerations; the tension and shear of z stay,
            # |d| away). The accepted unknowns' error is then the iteration's contraction times |d|, not
            # |d|, and a smooth function of the state (docs/step_control.md)
            for i in range(m):
                z[i] += d[i]
            refresh_nodes(z, free, prm, rhs, wk)
            break
        if since == 0 and not refreshed:
            dn0 = dn
        if not refreshed and (since == budget or (since >= EARLY_STALL and dn > STALL_RATIO * dn0)):
            refreshed = True
            if dn >= dn0:
                for i in range(m):
                    z[i] = zpred[i]
                g0 = evaluate(z, free, prm, rhs, wk, F)
                nev += 1
            if inverse_jacobian(z, free, prm, rhs, wk, F, H, scratch[4]) < 0:
                break
            out[5] = 1.0
            since = 0
            budget = BUDGET_AFTER_REFRESH * stall_after
            _apply_inverse(H, F, d)
            continue
        for i in range(m):
            z[i] += d[i]
        g0 = evaluate(z, free, prm, rhs, wk, F)
        nev += 1
        it += 1
        since += 1
        if not math.isfinite(_max_abs(F)):
            for i in range(m):
                z[i] -= d[i]
            g0 = evaluate(z, free, prm, rhs, wk, F)
            nev += 1
            break
        if not _broyden_step(H, d, F, p, sH):
            break
    out[0] = it
    out[1] = nev
    out[2] = dn
    out[4] = g0
    if code != OK:
        if not math.isfinite(_max_abs(F)):
            code = NOT_FINITE
        else:
            code = _newton_line_search(z, H, free, prm, rhs, wk, F, scratch, tol, maxit, out)
    # residual scaled by B/ca (curvature units times dt^2 B): comparable across dt and B
    out[3] = _max_abs(F) * prm[P_B] / prm[P_CA]
    if code == OK and not out[3] <= RESIDUAL_LIMIT:
        code = FAR_FROM_ROOT
    if code == OK and prm[P_PINNED] != 0.0 and not abs(z[0] - zpred[0]) <= THETA_JUMP:
        code = JUMPED
    return code
