"""The compiled time loop: predictor, implicit step, bookkeeping and saving, with no Python per step.

Time discretisation (documented choice for "second-order BDF from previous steps"): BDF2 is applied twice,
once to positions for the velocity and once to the stored velocities for the acceleration,

    v_k = (3 z_k - 4 z_{k-1} + z_{k-2}) / (2 dt),     a_k = (3 v_k - 4 v_{k-1} + v_{k-2}) / (2 dt).

Both are second order; the composite is A-stable and damps the unresolved stiff bending modes.

First step (an ordinary second-kind solve instead of the paper's first-kind start at t0, which is badly
conditioned at fine n): the equation is imposed at t1 with trapezoidal velocity and a backward-difference
acceleration,

    v_1 = 2 (z_1 - z_0)/dt - v_0,      a_1 = (v_1 - v_0)/dt,

so z_1 = z_0 + dt v_0 + dt^2 a(t_1)/2: a local error O(dt^3) in position and O(dt^2) in velocity, which
is what a second-order global method needs of its start (checked by the convergence-order tests).

Predictor: cubic extrapolation of the unknowns from the last four steps (quadratic, linear, and the initial
rate, while fewer are known), so the quasi-Newton solve begins O(dt^4) from its answer; the solve's
convergence test measures from this predictor, and the accepted unknowns take the last quasi-Newton
correction (``_broyden.solve``; docs/step_control.md, "The cubic start as the test's reference too").
"""

import math

import numpy as np
from numba import njit

from ._broyden import OK, SINGULAR, solve
from ._jacobian import inverse_jacobian
from ._residual import (
    COS,
    DISS,
    KAPPA,
    N_PRM,
    N_ROWS,
    P_B,
    P_CA,
    P_CV,
    P_EPS2,
    P_H,
    P_MUF,
    P_MUT,
    P_PINNED,
    P_THLE,
    P_THLE_T,
    P_X0,
    P_YLE,
    SIN,
    TENSION,
    THETA,
    UM,
    VX,
    VY,
    X,
    Y,
    dissipation_density,
    evaluate,
)

# columns of the float output table (S_THETA_LE: the leading edge's angle theta(0, t))
S_POWER, S_WORK, S_DISSIPATION, S_KINETIC, S_BENDING, S_RESIDUAL, S_THETA_LE = range(7)
N_SCALARS = 7
# columns of the integer output table
I_ITER, I_NEV, I_REG, I_SUB = range(4)
N_INTS = 4
# entries of the accumulator vector (travels with restarts); A_STALE: quasi-Newton iterations beyond
# FRESH_ITERATIONS summed over the steps since H was last refreshed
A_WORK, A_DISS, A_PREV_POWER, A_PREV_DISS, A_HAVE_PREV, A_REG, A_SUB, A_STALE = range(8)
N_ACC = 8
# levels of unknowns the state keeps for the predictor (cubic: four; ``run`` takes fewer, see there)
Z_LEVELS = 4
# A carried H slowly goes stale (it is only corrected along the steps taken): once the iterations it costs
# beyond what a fresh Jacobian typically needs (about 2 a step) add up to STALE_LIMIT, the next step starts
# from a fresh Jacobian (the structured one of ``_jacobian`` and its inverse, which cost about as much as
# 20-25 iterations at n = 64; the finite-difference one cost about 45). Measured (n = 64, 400 steps a
# period): the free base at mu_t = 100 goes from 3.3 to 2.5 iterations a step; the smooth case refreshes
# about once in 1600 steps. With the structured Jacobian a limit of 80 instead of 160 takes the fixed base
# at mu = 100 from 5.4 to 4.9 iterations a step and was the fastest of 20, 40, 80 and 160 there (three
# alternating rounds; the smooth case is unchanged).
FRESH_ITERATIONS, STALE_LIMIT = 2.0, 80.0
# entries of the failure report
F_CODE, F_STEP, F_T, F_STEPSIZE, F_RESIDUAL = range(5)


@njit(cache=True, nogil=True)
def _trapz(row, h):
    n = row.size - 1
    acc = 0.5 * (row[0] + row[n])
    for j in range(1, n):
        acc += row[j]
    return acc * h


@njit(cache=True, nogil=True)
def _time_coefficients(p0, p1, v0, v1, hn, omega, start, rhs, prm):
    """Affine time formulas v = cv z + rv, a = ca z + ra for a step of length ``hn``.

    ``p0``/``v0`` (2, n+1) are positions/velocities one step back, ``p1``/``v1`` two steps back, and
    ``omega`` = hn / (length of the previous step): variable-step BDF2 (applied twice), which is the
    usual BDF2 at omega = 1 and lets a step be subdivided. ``start`` selects the first-step formulas.
    """
    n1 = p0.shape[1]
    if start:
        cv = 2.0 / hn
        ca = cv / hn
        for c in range(2):
            for j in range(n1):
                rv = -cv * p0[c, j] - v0[c, j]
                rhs[c, j] = rv
                rhs[2 + c, j] = (rv - v0[c, j]) / hn
    else:
        c0 = (1.0 + 2.0 * omega) / (1.0 + omega)
        c1 = -(1.0 + omega)
        c2 = omega * omega / (1.0 + omega)
        cv = c0 / hn
        ca = c0 * cv / hn
        for c in range(2):
            for j in range(n1):
                rv = (c1 * p0[c, j] + c2 * p1[c, j]) / hn
                rhs[c, j] = rv
                rhs[2 + c, j] = (c0 * rv + c1 * v0[c, j] + c2 * v1[c, j]) / hn
    prm[P_CV] = cv
    prm[P_CA] = ca


@njit(cache=True, nogil=True)
def set_leading_edge(prm, t, A, pitch, pitch_phase):
    """The leading edge's prescribed motion at time ``t``: heave y(0) = A sin 2 pi t and, for a pitching
    clamp, theta(0) = pitch sin(2 pi t + pitch_phase) with its rate (left 0 at pitch = 0)."""
    prm[P_YLE] = A * math.sin(2.0 * math.pi * t)
    if pitch != 0.0:
        phase = 2.0 * math.pi * t + pitch_phase
        prm[P_THLE] = pitch * math.sin(phase)
        prm[P_THLE_T] = 2.0 * math.pi * pitch * math.cos(phase)


@njit(cache=True, nogil=True)
def input_power(wk, g0, prm):
    """The power the leading edge puts into the foil: its force on the foil, -(T s + N n) at s = 0 with
    N = -B kappa_s, dotted with the edge velocity, plus its moment -B kappa(0) times theta_t(0). At
    theta(0) = 0 and no pitching this is the paper's y_t(0) B kappa_s(0), evaluated as it always was."""
    if wk[THETA, 0] == 0.0 and prm[P_THLE_T] == 0.0:
        return wk[VY, 0] * g0
    c = wk[COS, 0]
    s = wk[SIN, 0]
    t0 = wk[TENSION, 0]
    force_x = -(t0 * c + g0 * s)
    force_y = g0 * c - t0 * s
    return wk[VX, 0] * force_x + wk[VY, 0] * force_y - prm[P_B] * wk[KAPPA, 0] * prm[P_THLE_T]


@njit(cache=True, nogil=True)
def _accumulate(acc, wk, g0, h, hn, eps, mu_t, mu_f, prm):
    """Input work and dissipation (trapezoid in time over every (sub)step), regularisation count."""
    n = wk.shape[1] - 1
    power = input_power(wk, g0, prm)
    dissipation_density(prm, wk)
    diss = _trapz(wk[DISS], h)
    if acc[A_HAVE_PREV] != 0.0:
        acc[A_WORK] += 0.5 * hn * (acc[A_PREV_POWER] + power)
        acc[A_DISS] += 0.5 * hn * (acc[A_PREV_DISS] + diss)
    acc[A_PREV_POWER] = power
    acc[A_PREV_DISS] = diss
    acc[A_HAVE_PREV] = 1.0
    # did the regularisation of the unit velocity act? (a whole sub-interval within 10 eps of rest)
    if mu_t != 0.0 or mu_f != 0.0:
        band2 = (10.0 * eps) ** 2
        for j in range(n):
            if wk[UM, j] ** 2 - eps * eps < band2 and wk[UM, j + 1] ** 2 - eps * eps < band2:
                acc[A_REG] += 1.0
                break
    return power


@njit(cache=True, nogil=True)
def _push_state(pos, vel, zh, wk, z):
    """Shift position/velocity levels (k-1 -> k-2) and unknown levels, then store the accepted step."""
    n1 = pos.shape[2]
    for c in range(2):
        for j in range(n1):
            pos[1, c, j] = pos[0, c, j]
            vel[1, c, j] = vel[0, c, j]
    for j in range(n1):
        pos[0, 0, j] = wk[X, j]
        pos[0, 1, j] = wk[Y, j]
        vel[0, 0, j] = wk[VX, j]
        vel[0, 1, j] = wk[VY, j]
    for level in range(zh.shape[0] - 1, 0, -1):
        for j in range(z.size):
            zh[level, j] = zh[level - 1, j]
    for j in range(z.size):
        zh[0, j] = z[j]


@njit(cache=True, nogil=True)
def _subdivided_step(k, dt, A, pitch, pitch_phase, eps, mu_t, mu_f, tol, maxit, stall_after, hist_pos,
                     hist_vel, hist_z, nhist, H, acc, z, F, wk, rhs, prm, scratch, info, free,
                     max_level):  # fmt: skip
    """Redo step k as 2, 4, ... 2**max_level substeps (variable-step BDF2) when the full step fails.

    The motion can turn faster than the step resolves (the foil whipping over at small B): then the
    predictor is far off and the quasi-Newton solve has no good start. On success ``wk`` holds the
    state at t_k, ``acc`` the accumulated energetics, and the number of substeps is returned; 0 on
    failure (``info`` then describes the last failed substep).
    """
    n1 = hist_pos.shape[2]
    m = z.size
    h = prm[P_H]
    sp = np.empty((2, 2, n1))
    sv = np.empty((2, 2, n1))
    zs = np.empty((2, m))
    acc_try = np.empty(acc.size)
    iters = 0
    nev = 0
    for level in range(1, max_level + 1):
        M = 2**level
        hs = dt / M
        # element loops, not slice assignments: those compile numba's broadcasting and its shape-error
        # message formatting, about a fifth of the kernel's compile time from an empty cache
        for a in range(2):
            for c in range(2):
                for j in range(n1):
                    sp[a, c, j] = hist_pos[a, c, j]
                    sv[a, c, j] = hist_vel[a, c, j]
        for a in range(2):
            for i in range(m):
                zs[a, i] = hist_z[a, i]
        for i in range(acc.size):
            acc_try[i] = acc[i]
        ok = True
        for j in range(1, M + 1):
            t = (k - 1) * dt + j * hs
            set_leading_edge(prm, t, A, pitch, pitch_phase)
            first = j == 1
            _time_coefficients(sp[0], sp[1], sv[0], sv[1], hs, 1.0 / M if first else 1.0,
                               first and nhist[0] == 1, rhs, prm)  # fmt: skip
            # predictor: linear in time from the last two known states
            ratio = 1.0 / M if first else 1.0
            if first and nhist[1] < 2:
                ratio = 0.0
            for i in range(m):
                z[i] = zs[0, i] + ratio * (zs[0, i] - zs[1, i])
            if first:
                evaluate(z, free, prm, rhs, wk, F)
                inverse_jacobian(z, free, prm, rhs, wk, F, H, scratch[4])
                nev += 1
            code = solve(z, H, free, prm, rhs, wk, F, scratch, tol, maxit, stall_after, info)
            iters += int(info[0])
            nev += int(info[1])
            if code != OK:
                ok = False
                break
            _accumulate(acc_try, wk, info[4], h, hs, eps, mu_t, mu_f, prm)
            _push_state(sp, sv, zs, wk, z)
        if ok:
            for i in range(acc.size):
                acc[i] = acc_try[i]
            info[0] = iters
            info[1] = nev
            return M
    return 0


@njit(cache=True, nogil=True)
def run(
    nsteps,
    k_start,
    fresh_jacobian,
    dt,
    free,
    pinned,
    A,
    pitch,
    pitch_phase,
    B,
    mu_t,
    mu_f,
    eps,
    tol,
    maxit,
    stall_after,
    hist_pos,
    hist_vel,
    hist_z,
    nhist,
    H,
    acc,
    save_every,
    max_subdivision,
    out_fields,
    out_scalars,
    out_ints,
    report,
):
    """Advance ``nsteps`` steps from global step ``k_start`` (time ``k_start * dt``).

    ``fresh_jacobian``: start from a finite-difference inverse Jacobian at the first step's predictor
    (a fresh run) instead of the ``H`` passed in (a continued one). ``pinned``: a torque-free leading
    edge (kappa(0) = 0, unknown 0 is theta(0)); otherwise clamped at theta(0) = pitch sin(2 pi t +
    pitch_phase).

    History (updated in place, so a later call continues seamlessly):
    ``hist_pos``/``hist_vel`` (2, 2, n+1): [level, x|y, node] for steps k-1 (level 0) and k-2;
    ``hist_z`` (4, m): unknowns at k-1 .. k-4 (a (3, m) one works too: the quadratic predictor only);
    ``nhist`` = [levels of pos/vel, levels of z];
    ``H`` (m, m): inverse-Jacobian approximation; ``acc``: accumulators (see ``A_*``).

    Every step whose global index is a multiple of ``save_every`` is written to ``out_fields``
    (nsave, 6, n+1) as x, y, x_t, y_t, kappa, tension, ``out_scalars`` and ``out_ints``.
    Returns the number of snapshots written; on failure ``report`` holds code, step, t, step size, residual.
    """
    n1 = hist_pos.shape[2]
    n = n1 - 1
    h = 1.0 / n
    m = hist_z.shape[1]
    wk = np.zeros((N_ROWS, n1))
    rhs = np.zeros((4, n1))
    prm = np.zeros(N_PRM)
    prm[P_B] = B
    prm[P_MUT] = mu_t
    prm[P_MUF] = mu_f
    prm[P_EPS2] = eps * eps
    prm[P_H] = h
    prm[P_X0] = hist_pos[0, 0, 0]
    prm[P_PINNED] = 1.0 if pinned else 0.0
    z = np.empty(m)
    F = np.empty(m)
    scratch = np.empty((6, m))
    info = np.zeros(6)
    refresh = fresh_jacobian
    isave = 0
    report[F_CODE] = OK
    for i in range(nsteps):
        k = k_start + i + 1
        t = k * dt  # from the global step index, so chunked and restarted runs see identical times
        set_leading_edge(prm, t, A, pitch, pitch_phase)
        _time_coefficients(
            hist_pos[0], hist_pos[1], hist_vel[0], hist_vel[1], dt, 1.0, nhist[0] == 1, rhs, prm
        )
        nz = nhist[1]
        for j in range(m):
            if nz >= 4:
                z[j] = 4.0 * hist_z[0, j] - 6.0 * hist_z[1, j] + 4.0 * hist_z[2, j] - hist_z[3, j]
            elif nz >= 3:
                z[j] = 3.0 * hist_z[0, j] - 3.0 * hist_z[1, j] + hist_z[2, j]
            elif nz == 2:
                z[j] = 2.0 * hist_z[0, j] - hist_z[1, j]
            else:
                z[j] = hist_z[0, j]
        if acc[A_STALE] > STALE_LIMIT:
            refresh = True
        refreshed = 0  # residual evaluations of a refresh before the solve (counted with the step's)
        if refresh:
            # a fresh run, H belongs to the smaller steps of a subdivision, or H has gone stale
            evaluate(z, free, prm, rhs, wk, F)
            refresh = False
            acc[A_STALE] = 0.0
            refreshed = 1
            if inverse_jacobian(z, free, prm, rhs, wk, F, H, scratch[4]) < 0:
                report[F_CODE] = SINGULAR
                report[F_STEP] = k
                report[F_T] = t
                report[F_STEPSIZE] = np.nan
                report[F_RESIDUAL] = np.nan
                return isave
        code = solve(z, H, free, prm, rhs, wk, F, scratch, tol, maxit, stall_after, info)
        if code == OK:
            power = _accumulate(acc, wk, info[4], h, dt, eps, mu_t, mu_f, prm)
            if info[5] > 0.0:
                acc[A_STALE] = 0.0
            else:
                acc[A_STALE] += max(0.0, info[0] - FRESH_ITERATIONS)
        else:
            substeps = _subdivided_step(
                k, dt, A, pitch, pitch_phase, eps, mu_t, mu_f, tol, maxit, stall_after, hist_pos, hist_vel,
                hist_z, nhist, H, acc, z, F, wk, rhs, prm, scratch, info, free, max_subdivision,
            )  # fmt: skip
            if substeps == 0:
                report[F_CODE] = code
                report[F_STEP] = k
                report[F_T] = t
                report[F_STEPSIZE] = info[2]
                report[F_RESIDUAL] = info[3]
                return isave
            power = acc[A_PREV_POWER]
            acc[A_SUB] += substeps
            refresh = True
        info[1] += refreshed
        _push_state(hist_pos, hist_vel, hist_z, wk, z)
        nhist[0] = min(nhist[0] + 1, 2)
        nhist[1] = min(nhist[1] + 1, hist_z.shape[0])
        if k % save_every == 0:
            for j in range(n1):
                out_fields[isave, 0, j] = wk[X, j]
                out_fields[isave, 1, j] = wk[Y, j]
                out_fields[isave, 2, j] = wk[VX, j]
                out_fields[isave, 3, j] = wk[VY, j]
                out_fields[isave, 4, j] = wk[KAPPA, j]
                out_fields[isave, 5, j] = wk[TENSION, j]
            ke = 0.0
            be = 0.0
            for j in range(n1):
                wj = h if 0 < j < n else 0.5 * h
                ke += wj * 0.5 * (wk[VX, j] ** 2 + wk[VY, j] ** 2)
                be += wj * 0.5 * B * wk[KAPPA, j] ** 2
            out_scalars[isave, S_POWER] = power
            out_scalars[isave, S_WORK] = acc[A_WORK]
            out_scalars[isave, S_DISSIPATION] = acc[A_DISS]
            out_scalars[isave, S_KINETIC] = ke
            out_scalars[isave, S_BENDING] = be
            out_scalars[isave, S_RESIDUAL] = info[3]
            out_scalars[isave, S_THETA_LE] = wk[THETA, 0]
            out_ints[isave, I_ITER] = int(info[0])
            out_ints[isave, I_NEV] = int(info[1])
            out_ints[isave, I_REG] = int(acc[A_REG])
            out_ints[isave, I_SUB] = int(acc[A_SUB])
            acc[A_REG] = 0.0
            acc[A_SUB] = 0.0
            isave += 1
    return isave


@njit(cache=True, nogil=True)
def initial_state(kappa0, kappa_t0, x0, x0_t, y0, y0_t, theta0, theta0_t, hist_pos, hist_vel):
    """Shape and velocity at the initial time from kappa, kappa_t (trapezoid, like the residual), the
    leading edge at angle ``theta0`` turning at ``theta0_t``."""
    n1 = kappa0.size
    n = n1 - 1
    h = 1.0 / n
    th = theta0
    tht = theta0_t
    hist_pos[0, 0, 0] = x0
    hist_pos[0, 1, 0] = y0
    hist_vel[0, 0, 0] = x0_t
    hist_vel[0, 1, 0] = y0_t
    c_prev = 1.0
    s_prev = 0.0
    fx_prev = 0.0  # d/dt of cos(theta) = -theta_t sin(theta)
    fy_prev = 0.0
    if theta0 != 0.0 or theta0_t != 0.0:  # (the paper's start keeps its bits)
        c_prev = math.cos(theta0)
        s_prev = math.sin(theta0)
        fx_prev = -theta0_t * s_prev
        fy_prev = theta0_t * c_prev
    for j in range(1, n1):
        th += 0.5 * h * (kappa0[j - 1] + kappa0[j])
        tht += 0.5 * h * (kappa_t0[j - 1] + kappa_t0[j])
        c = math.cos(th)
        s = math.sin(th)
        fx = -tht * s
        fy = tht * c
        hist_pos[0, 0, j] = hist_pos[0, 0, j - 1] + 0.5 * h * (c_prev + c)
        hist_pos[0, 1, j] = hist_pos[0, 1, j - 1] + 0.5 * h * (s_prev + s)
        hist_vel[0, 0, j] = hist_vel[0, 0, j - 1] + 0.5 * h * (fx_prev + fx)
        hist_vel[0, 1, j] = hist_vel[0, 1, j - 1] + 0.5 * h * (fy_prev + fy)
        c_prev = c
        s_prev = s
        fx_prev = fx
        fy_prev = fy
