"""Synthetic trajectory Datasets shaped like docs/trajectory.md, from signals whose answers are known."""

from __future__ import annotations

import numpy as np
import xarray as xr


def times(periods: float, samples_per_period: int, t_start: float = 0.0) -> np.ndarray:
    count = int(round(periods * samples_per_period))
    return t_start + np.arange(count + 1) / samples_per_period


def make_trajectory(t, s, x, y, x_t=None, y_t=None, power=None, samples_per_period=None) -> xr.Dataset:
    """Wrap arrays x(t, s), y(t, s) (and velocities, power(t)) as a trajectory Dataset with its attributes."""
    t = np.asarray(t, dtype=float)
    s = np.asarray(s, dtype=float)
    spp = samples_per_period or int(round(1 / (t[1] - t[0])))
    save_every = 2
    data = {
        "x": (("t", "s"), np.asarray(x, dtype=float), {"long_name": "horizontal position", "units": "1"}),
        "y": (("t", "s"), np.asarray(y, dtype=float), {"long_name": "vertical position", "units": "1"}),
    }
    if x_t is not None:
        data["x_t"] = (
            ("t", "s"),
            np.asarray(x_t, dtype=float),
            {"long_name": "horizontal velocity", "units": "1"},
        )
    if y_t is not None:
        data["y_t"] = (
            ("t", "s"),
            np.asarray(y_t, dtype=float),
            {"long_name": "vertical velocity", "units": "1"},
        )
    if power is not None:
        data["power"] = (("t",), np.asarray(power, dtype=float), {"long_name": "input power", "units": "1"})
    attrs = {
        "steps_per_period": spp * save_every,
        "save_every": save_every,
        "dt": 1.0 / (spp * save_every),
        "n": s.size - 1,
        "t_start": float(t[0]),
    }
    return xr.Dataset(data, coords={"t": t, "s": s}, attrs=attrs)


def free_end_trajectory(
    f, f_t, periods: float, samples_per_period: int = 50, n: int = 8, t_start: float = 0.0, A: float = 0.1
) -> xr.Dataset:
    """A fixed-base trajectory whose free end follows y = f(t) (velocity f_t(t)); body y blends linearly in s.

    The leading edge heaves as A sin 2πt; x = s (no locomotion).
    """
    t = times(periods, samples_per_period, t_start)
    s = np.linspace(0, 1, n + 1)
    heave = A * np.sin(2 * np.pi * t)
    heave_t = 2 * np.pi * A * np.cos(2 * np.pi * t)
    y = heave[:, None] * (1 - s) + f(t)[:, None] * s
    y_t = heave_t[:, None] * (1 - s) + f_t(t)[:, None] * s
    x = np.broadcast_to(s, y.shape).copy()
    return make_trajectory(t, s, x, y, np.zeros_like(x), y_t, samples_per_period=samples_per_period)


def sinusoids(components):
    """f(t) = sum a cos(2π nu t + phase) and f_t(t), from (a, nu, phase) triples (nu in heave frequencies)."""
    comps = [(float(a), float(nu), float(p)) for a, nu, p in components]

    def f(t):
        t = np.asarray(t, dtype=float)
        return sum(a * np.cos(2 * np.pi * nu * t + p) for a, nu, p in comps)

    def f_t(t):
        t = np.asarray(t, dtype=float)
        return sum(-2 * np.pi * nu * a * np.sin(2 * np.pi * nu * t + p) for a, nu, p in comps)

    return f, f_t


def locomoting_trajectory(
    X0, X0_t, wave, periods: float, samples_per_period: int = 50, n: int = 32, power=None, bend: float = 0.0
):
    """A free-base trajectory: leading edge at X0(t); x = X0 + s - bend s²; y = wave(t, xi) with xi = x - X0.

    Every node moves horizontally with the leading edge (x_t = X0_t), so the space-time mean of x_t is the
    mean of X0_t.
    """
    t = times(periods, samples_per_period)
    s = np.linspace(0, 1, n + 1)
    xi = s - bend * s**2
    x = X0(t)[:, None] + xi[None, :]
    x_t = np.broadcast_to(X0_t(t)[:, None], x.shape).copy()
    y = wave(t[:, None], xi[None, :])
    h = 1e-6
    y_t = (wave(t[:, None] + h, xi[None, :]) - wave(t[:, None] - h, xi[None, :])) / (2 * h)
    p = None if power is None else power(t)
    return make_trajectory(t, s, x, y, x_t, y_t, p, samples_per_period=samples_per_period)


# The band study (issue 13, item 6): a cube along B whose classes, exponents and rotation numbers are set by
# hand, so the plateaus, fractions and crossings band_staircase finds are known.
BAND_B = np.round(np.arange(0.300, 0.6201, 0.005), 6)
BAND_TORUS = (0.62123, 1.7)  # rotation number 0.62123 + 1.7 (B - 0.40) on the torus stretch
BAND_PLATEAU = (0.45, 0.455, 0.46)  # a locked, not detected-periodic stretch at 5/7
BAND_P10 = (0.425, 0.43)  # asym P10, rotation number 7/10
BAND_P5 = 0.37  # sym P5 inside the chaotic stretch
BAND_FOLD = 0.4975  # the P1's complex multiplier reaches |rho| = 1 here (ln|rho| = -3 (B - 0.4975))


def band_cube(lyapunov_periods: int = 100) -> xr.Dataset:
    """A = 0.3, mu = 1 line: B >= 0.50 sym P1 (complex multiplier, ln|rho| = -3 (B - 0.4975)); 0.405-0.495
    a torus (lambda_1 = 0 +- 0.01, rotation converged to 1e-6) with a 5/7 plateau and an asym P10 window;
    0.35-0.40 chaotic (lambda_1 = 0.2 +- 0.02, rotation unconverged) holding a sym P5 at 0.37; 0.305-0.345
    unsettled (lambda_1 in the zero band but rotation unconverged), 0.325 unsettled below it; 0.30 failed."""
    import json

    from foilsweep.dynamics import DYNAMICS_CLASSES, FLOQUET_KINDS

    B = BAND_B
    n = B.size
    cls = np.full(n, "unsettled", dtype=object)
    period = np.zeros(n, dtype="int16")
    symmetric = np.zeros(n, dtype=bool)
    lam = np.full(n, 0.01)
    lam_err = np.full(n, 0.03)
    rho = 0.3 + 0.37 * np.sin(40 * B) ** 2
    rho_err = np.full(n, 1e-2)
    modulus = np.full(n, np.nan)
    kind = np.full(n, "undefined", dtype=object)
    status = np.ones(n, dtype="int8")
    torus = (B > 0.4001) & (B < 0.4999)
    rho[torus] = BAND_TORUS[0] + BAND_TORUS[1] * (B[torus] - 0.40)
    cls[torus], lam[torus], lam_err[torus], rho_err[torus] = "quasiperiodic", 0.002, 0.01, 1e-6
    plateau = np.isin(B, BAND_PLATEAU)
    rho[plateau] = 5 / 7
    p10 = np.isin(B, BAND_P10)
    cls[p10], period[p10], rho[p10], rho_err[p10] = "periodic", 10, 0.7, 0.0
    lam[p10] = lam_err[p10] = np.nan
    modulus[p10], kind[p10] = 0.5, "real_negative"
    p1 = B >= 0.4999
    cls[p1], period[p1], symmetric[p1], rho[p1], rho_err[p1] = "periodic", 1, True, 0.0, 0.0
    lam[p1] = lam_err[p1] = np.nan
    modulus[p1], kind[p1] = np.exp(-3 * (B[p1] - BAND_FOLD)), "complex"
    chaos = (B > 0.3499) & (B < 0.4001)
    cls[chaos], lam[chaos], lam_err[chaos] = "chaotic", 0.2, 0.02
    p5 = np.isclose(B, BAND_P5)
    cls[p5], period[p5], symmetric[p5], rho[p5], rho_err[p5] = "periodic", 5, True, 0.2, 0.0
    lam[p5] = lam_err[p5] = np.nan
    modulus[p5], kind[p5] = 0.3, "real_positive"
    negative = np.isclose(B, 0.325)
    lam[negative], lam_err[negative] = -0.2, 0.01
    failed = np.isclose(B, 0.30)
    status[failed], cls[failed] = 2, "not_classified"
    lam[failed] = lam_err[failed] = rho[failed] = rho_err[failed] = np.nan
    code = {k: i for i, k in enumerate(DYNAMICS_CLASSES)}
    kcode = {k: i for i, k in enumerate(FLOQUET_KINDS)}

    def v(x):
        return np.asarray(x)[None, :, None]

    dims = ("A", "B", "mu_t")
    data = {
        "status": (
            dims,
            v(status),
            {
                "long_name": "point status",
                "units": "1",
                "flag_values": [0, 1, 2],
                "flag_meanings": "pending converged failed",
            },
        ),
        "period": (dims, v(period), {"long_name": "period", "units": "1"}),
        "symmetric": (dims, v(symmetric), {"long_name": "symmetric", "units": "1"}),
        "dynamics": (
            dims,
            v(np.array([code[c] for c in cls], dtype="int8")),
            {
                "long_name": "state class",
                "units": "1",
                "flag_values": list(range(len(DYNAMICS_CLASSES))),
                "flag_meanings": " ".join(DYNAMICS_CLASSES),
            },
        ),
        "lyapunov": (dims, v(lam), {"long_name": "lambda_1", "units": "1/heave period"}),
        "lyapunov_error": (dims, v(lam_err), {"long_name": "its error", "units": "1/heave period"}),
        "rotation_number": (dims, v(rho), {"long_name": "rotation number", "units": "1"}),
        "rotation_error": (dims, v(rho_err), {"long_name": "its error", "units": "1"}),
        "floquet_modulus": (dims, v(modulus), {"long_name": "|rho_1|", "units": "1"}),
        "floquet_kind": (
            dims,
            v(np.array([kcode[k] for k in kind], dtype="int8")),
            {
                "long_name": "kind",
                "units": "1",
                "flag_values": list(range(len(FLOQUET_KINDS))),
                "flag_meanings": " ".join(FLOQUET_KINDS),
            },
        ),
    }
    cube = xr.Dataset(data, coords={"A": [0.3], "B": B, "mu_t": [1.0]})
    cube = cube.assign_coords(mu_f=("mu_t", [1.0]))
    cube.attrs.update(
        base="fixed",
        periods=200,
        window=50,
        initial="rest",
        config=json.dumps({"dynamics": {"floquet": True, "lyapunov_periods": lyapunov_periods}}),
    )
    return cube
