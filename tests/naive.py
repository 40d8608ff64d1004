"""Slow, obvious reference implementations (plain numpy) that the compiled kernel is tested against.

Written independently of ``foilsweep.kernel``: whole-array numpy, textbook antiderivatives, explicit
weight tables. Nothing here is fast or clever on purpose.
"""

import numpy as np

# BDF2 weights on (z_k, z_{k-1}, z_{k-2}) for the first derivative, times 1/dt
BDF2 = np.array([3.0, -4.0, 1.0]) / 2.0


def bdf2_velocity(z_k, z_km1, z_km2, dt):
    return (BDF2[0] * z_k + BDF2[1] * z_km1 + BDF2[2] * z_km2) / dt


def bdf2_twice_acceleration(z_k, z_km1, z_km2, v_km1, v_km2, dt):
    """BDF2 of the stored velocities, with v_k itself from BDF2 of positions."""
    v_k = bdf2_velocity(z_k, z_km1, z_km2, dt)
    return (BDF2[0] * v_k + BDF2[1] * v_km1 + BDF2[2] * v_km2) / dt


def start_velocity_acceleration(z_1, z_0, v_0, dt):
    """First step: trapezoidal velocity, backward-difference acceleration at t1."""
    v_1 = 2.0 * (z_1 - z_0) / dt - v_0
    return v_1, (v_1 - v_0) / dt


def unit_velocity_mean(u0, u1, eps=0.0):
    """Mean over sigma in [0,1] of u/sqrt(|u|^2+eps^2), u = u0 + sigma (u1 - u0), by textbook antiderivatives.

    With Q = p s^2 + q s + r:  int ds/sqrt(Q) = asinh((2 p s + q)/sqrt(4 p r - q^2)) / sqrt(p)  and
    int s ds/sqrt(Q) = sqrt(Q)/p - q/(2p) int ds/sqrt(Q), for p > 0 and 4 p r > q^2; the constant
    velocity (p = 0) is done directly and a line through zero (4 p r = q^2) by quadrature.
    """
    u0 = np.asarray(u0, dtype=float)
    w = np.asarray(u1, dtype=float) - u0
    p = w @ w
    q = 2.0 * (u0 @ w)
    r = u0 @ u0 + eps**2
    disc = 4.0 * p * r - q * q
    if p == 0:
        norm = np.sqrt(r)
        return u0 / norm if norm > 0 else 0.0 * u0  # constant velocity over the interval
    if disc <= 0:  # a line through zero velocity with eps = 0: fall back on adaptive quadrature
        from scipy.integrate import quad

        def f(s, k):
            u = u0 + s * w
            norm = np.sqrt(u @ u)
            return u[k] / norm if norm > 0 else 0.0

        return np.array([quad(f, 0.0, 1.0, args=(k,), limit=200)[0] for k in range(2)])

    def prim1(s):
        return np.arcsinh((2.0 * p * s + q) / np.sqrt(disc)) / np.sqrt(p)

    def prim_s(s):
        return np.sqrt(p * s * s + q * s + r) / p - q / (2.0 * p) * prim1(s)

    i1 = prim1(1.0) - prim1(0.0)
    i_s = prim_s(1.0) - prim_s(0.0)
    return u0 * i1 + w * i_s


def cumtrapz_from_start(f, h):
    out = np.zeros_like(f)
    out[1:] = np.cumsum(0.5 * h * (f[1:] + f[:-1]))
    return out


def integral_to_end(f, h):
    """int_s^1 f ds' at every node (trapezoid)."""
    return cumtrapz_from_start(f[::-1], h)[::-1]


def residual(z, free, A, B, mu_t, mu_f, eps, t, pos_hist, vel_hist, dt, first_step=False, theta0=0.0,
             pinned=False):  # fmt: skip
    """The step residual written the obvious way.

    ``pos_hist``/``vel_hist`` are lists of complex node arrays, most recent first (z_{k-1}, z_{k-2}).
    ``theta0``: the clamp's angle theta(0); ``pinned``: z[0] is theta(0) and kappa(0) = 0 (the residual's
    first entry is then kappa_new(0), the moment condition). Returns (F, fields) with fields a dict of the
    intermediate arrays.
    """
    z = np.asarray(z, dtype=float)
    n = z.size - 1 if free else z.size
    h = 1.0 / n
    kappa = np.append(z[:n], 0.0)
    if pinned:
        theta0, kappa[0] = z[0], 0.0
    X0 = z[n] if free else 0.0
    theta = theta0 + cumtrapz_from_start(kappa, h)
    zeta = X0 + 1j * A * np.sin(2 * np.pi * t) + cumtrapz_from_start(np.exp(1j * theta), h)
    if first_step:
        v, a = start_velocity_acceleration(zeta, pos_hist[0], vel_hist[0], dt)
    else:
        v = bdf2_velocity(zeta, pos_hist[0], pos_hist[1], dt)
        a = bdf2_twice_acceleration(zeta, pos_hist[0], pos_hist[1], vel_hist[0], vel_hist[1], dt)
    s_hat = np.exp(1j * theta)
    n_hat = 1j * s_hat

    def dot(a_, b_):
        return (a_ * np.conj(b_)).real

    u_s, u_n = dot(v, s_hat), dot(v, n_hat)
    a_s, a_n = dot(a, s_hat), dot(a, n_hat)
    # exact-on-each-interval friction integrals, accumulated from the free end
    fs = np.zeros(n)
    fn = np.zeros(n)
    for j in range(n):
        m = unit_velocity_mean([u_s[j], u_n[j]], [u_s[j + 1], u_n[j + 1]], eps)
        fs[j], fn[j] = m * h
    fric_s_to_end = np.append(np.cumsum(fs[::-1])[::-1], 0.0)
    fric_n_to_end = np.append(np.cumsum(fn[::-1])[::-1], 0.0)
    tension = -0.5 * B * kappa**2 - integral_to_end(a_s, h) - mu_f * fric_s_to_end
    G = -integral_to_end(-a_n + tension * kappa, h) + mu_t * fric_n_to_end
    kappa_new = -integral_to_end(G, h) / B
    F = kappa_new[:n] - kappa[:n]
    if free:
        ca = 2.0 / dt**2 if first_step else 9.0 / (4.0 * dt**2)
        # zero horizontal force at the leading edge: T cos theta + B kappa_s sin theta
        F = np.append(F, (tension[0] * np.cos(theta0) + G[0] * np.sin(theta0)) / ca)
    return F, {"zeta": zeta, "v": v, "a": a, "tension": tension, "G": G, "kappa_new": kappa_new}
