"""Where a step's time goes, case by case: residual evaluations, quasi-Newton updates, and the refreshes
of the inverse Jacobian (the structured Jacobian and its Gauss-Jordan inverse), which kernel.py's residual
evaluation counts do not show (a refresh is no residual evaluation) (issue 8, item 2).

Counts: a temporary copy of this checkout's ``src/`` whose stepper counts every step's refreshes by kind
in the ``regularised`` output column (text patches, each asserted to apply, so a changed kernel stops this
script instead of being measured wrongly), run in a subprocess with a numba cache of its own, every step
saved: refreshes because the carried H had gone stale (``STALE_LIMIT``), because Broyden stalled inside a
solve, and the fresh Jacobians of the Newton fallback. Unit costs: compiled loops of ``evaluate``,
``_broyden_step``, ``jacobian`` and ``invert_in_place`` at the case's B and mu (random state of a step's
magnitudes, as kernel_parts.py), timed in this process between timed runs of the cases themselves
(uninstrumented, n = 64, 400 steps a period, every step saved).

The model, per step: evaluations x t_eval + iterations x t_update + refreshes x (t_jacobian + t_inverse);
it is printed beside the measured time per step so that what it leaves out (the predictor, the time
formulas, the saving, Newton's line search products) shows as the difference.

Run:  .venv/bin/python benchmarks/step_budget.py [--periods P] [--repeats R] [--stale-limits 10,20,80]

``--stale-limits``: the mu = 100 row counted again with each ``STALE_LIMIT`` (a patched copy each), priced
with this run's unit costs, and the refresh cost at which it would be 2x the first row: how cheap a refresh
must become for the friction target, and at which limit.

Prints tables, asserts nothing.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from _instrument import SRC, instrumented_copy
from kernel_parts import _evaluations, _updates
from numba import njit

from foilsweep.kernel._jacobian import invert_in_place, jacobian
from foilsweep.kernel._residual import N_PRM, N_ROWS, P_B, P_CA, P_CV, P_EPS2, P_H, P_MUF, P_MUT, evaluate

CASES = {  # kernel.py's friction table, and a point of the transition band (band_staircase, periodiag)
    "fixed, A = 0.1, B = 1, mu = 1": dict(A=0.1, B=1.0, mu_t=1.0),
    "free, A = 0.1, B = 10, mu_t = 100, mu_f = 0.01": dict(A=0.1, B=10.0, mu_t=100.0, mu_f=0.01, base="free"),
    "fixed, A = 0.1, B = 10, mu = 100": dict(A=0.1, B=10.0, mu_t=100.0),
    "fixed, A = 0.3, B = 0.4, mu = 1 (the band)": dict(A=0.3, B=0.4, mu_t=1.0),
}

# the stepper's regularisation count becomes the refresh count: +1 a stale refresh, +1000 a solve that
# refreshed once (Broyden stalled), +1e6 per fresh Jacobian of a solve that went on to Newton
_PATCHES = {
    "foilsweep/kernel/_stepper.py": [
        ("                acc[A_REG] += 1.0\n", "                pass\n"),
        ("            refreshed = 1\n", "            refreshed = 1\n            acc[A_REG] += 1.0\n"),
        (
            "            if info[5] > 0.0:\n                acc[A_STALE] = 0.0\n",
            "            if info[5] > 0.0:\n                acc[A_STALE] = 0.0\n"
            "                acc[A_REG] += 1000.0 if info[5] == 1.0 else 1000000.0 * info[5]\n",
        ),
    ]
}


def _counts(root: Path, cache: Path, case: dict, periods: float) -> dict:
    code = (
        "import numpy as np; from foilsweep import simulate\n"
        f"ds = simulate(**{case!r}, periods={periods}, n=64, steps_per_period=400, save_every=1)\n"
        "r = ds['regularised'].values.astype(np.int64)\n"
        "print(ds.sizes['t'], ds['iterations'].values.sum(), ds['residual_evaluations'].values.sum(),\n"
        "      (r % 1000).sum(), ((r // 1000) % 1000).sum(), (r // 1000000).sum())\n"
    )
    env = dict(os.environ, PYTHONPATH=str(root), NUMBA_CACHE_DIR=str(cache))
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, check=True)
    steps, it, nev, stale, stall, newton = (float(v) for v in out.stdout.split()[-6:])
    per_step = dict(it=it, nev=nev, stale=stale, stall=stall, newton=newton)
    return {key: value / steps for key, value in per_step.items()}


@njit
def _jacobians(calls, z, free, prm, wk, J):
    for _ in range(calls):
        jacobian(z, free, prm, wk, J)


@njit
def _inverses(calls, J0, A):
    ok = 0
    for _ in range(calls):
        A[:, :] = J0
        ok += invert_in_place(A)
    return ok


def _unit_costs(case: dict, calls: int) -> dict:
    """CPU microseconds of one evaluate, one good-Broyden update (with its H F), one structured Jacobian and
    one Gauss-Jordan inverse (its copy-in subtracted), at n = 64 and the case's B, mu."""
    free = case.get("base") == "free"
    n = 64
    m = n + 1 if free else n
    rng = np.random.default_rng(1)
    z = 0.1 * rng.standard_normal(m)
    if free:
        z[n] = 0.0
    wk = np.zeros((N_ROWS, n + 1))
    rhs = 0.3 * rng.standard_normal((4, n + 1))
    prm = np.zeros(N_PRM)
    dt = 1.0 / 400
    mu_f = case.get("mu_f", case["mu_t"])
    prm[P_B], prm[P_MUT], prm[P_MUF], prm[P_EPS2], prm[P_H] = case["B"], case["mu_t"], mu_f, 1e-7, 1.0 / n
    prm[P_CV], prm[P_CA] = 1.5 / dt, 2.25 / dt**2
    F = np.empty(m)
    evaluate(z, free, prm, rhs, wk, F)
    J = np.empty((m, m))
    jacobian(z, free, prm, wk, J)
    H0 = np.eye(m) + 1e-3 * rng.standard_normal((m, m))
    H, A = np.empty((m, m)), np.empty((m, m))
    d0 = 1e-4 * rng.standard_normal(m)
    d, p, sH = np.empty(m), np.empty(m), np.empty(m)
    loops = {  # kernel_parts.py's loops for the evaluation and the update (with and without its copies)
        "eval": (_evaluations, (z, free, prm, rhs, wk, np.empty(m))),
        "update": (_updates, (H0, H, d0, d, F, p, sH, True)),
        "copies": (_updates, (H0, H, d0, d, F, p, sH, False)),
        "jacobian": (_jacobians, (z, free, prm, wk, np.empty((m, m)))),
        "inverse": (_inverses, (J, A)),
    }
    out = {}
    for name, (loop, args) in loops.items():
        loop(2, *args)  # compile
        start = time.process_time()
        loop(calls, *args)
        out[name] = (time.process_time() - start) / calls * 1e6
    out["update"] -= out["copies"]
    out["inverse"] -= out["copies"]  # its copy-in of J, about the copies of H (and the short d)
    return out


def _time_per_step(case: dict, periods: float) -> float:
    from foilsweep import simulate

    start = time.process_time()
    ds = simulate(**case, periods=periods, n=64, steps_per_period=400, save_every=1)
    return (time.process_time() - start) / ds.sizes["t"] * 1e6


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--periods", type=float, default=10.0)
    ap.add_argument("--repeats", type=int, default=3, help="timed runs and unit-cost loops per case")
    ap.add_argument("--calls", type=int, default=2000, help="calls per unit-cost loop")
    ap.add_argument(
        "--stale-limits",
        default="",
        help="comma-separated STALE_LIMIT values: the mu = 100 row's counts with each, and the refresh cost "
        "at which that row would be 2x the first",
    )
    args = ap.parse_args()
    limits = [float(x) for x in args.stale_limits.split(",") if x.strip()]
    with tempfile.TemporaryDirectory() as tmp:
        root = instrumented_copy(Path(tmp), _PATCHES)
        cache = Path(tmp) / "numba"
        counts = {label: _counts(root, cache, case, args.periods) for label, case in CASES.items()}
    from foilsweep import simulate

    simulate(A=0.1, B=1.0, mu_t=1.0, n=64, periods=0.05)  # load the cache before timing
    step_times = {label: [] for label in CASES}
    units = {label: [] for label in CASES}
    for _ in range(args.repeats):  # interleaved, case by case
        for label, case in CASES.items():
            step_times[label].append(_time_per_step(case, args.periods))
            units[label].append(_unit_costs(case, args.calls))
    print(
        f"n = 64, 400 steps a period, {args.periods:g} periods, every step saved; CPU time, medians of "
        f"{args.repeats} interleaved runs (foilsweep from {SRC})\n"
    )
    print("Counts (every step of the run; refreshes per period) and unit costs (us, at the case's B and mu)")
    print(
        "| case | iterations/step | evaluations/step | refreshes: stale | stalled | Newton's Jacobians | "
        "t_eval | t_update | t_jacobian | t_inverse |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|")
    rows = {}
    for label in CASES:
        c = counts[label]
        u = {k: float(np.median([x[k] for x in units[label]])) for k in units[label][0]}
        refreshes = c["stale"] + c["stall"] + c["newton"]
        rows[label] = (float(np.median(step_times[label])), c, u, refreshes)
        per_period = [400 * c[k] for k in ("stale", "stall", "newton")]
        print(
            f"| {label} | {c['it']:.2f} | {c['nev']:.2f} | {per_period[0]:.1f} | {per_period[1]:.1f} | "
            f"{per_period[2]:.1f} | {u['eval']:.2f} | {u['update']:.2f} | {u['jacobian']:.1f} | "
            f"{u['inverse']:.1f} |"
        )
    print("\nTime per step (us): measured, modelled, and the refreshes' part")
    print(
        "| case | measured | model: evaluations | updates | refreshes | sum | refreshes / measured | "
        "ratio to the first row | ratio with refreshes free |"
    )
    print("|---|---|---|---|---|---|---|---|---|")
    first = None
    for label, (measured, c, u, refreshes) in rows.items():
        ev, up, rf = c["nev"] * u["eval"], c["it"] * u["update"], refreshes * (u["jacobian"] + u["inverse"])
        if first is None:
            first = (measured, measured - rf)
        print(
            f"| {label} | {measured:.1f} | {ev:.1f} | {up:.1f} | {rf:.1f} | {ev + up + rf:.1f} | "
            f"{rf / measured:.0%} | {measured / first[0]:.2f} | {(measured - rf) / first[1]:.2f} |"
        )
    print(
        "\n'with refreshes free' subtracts each row's modelled refresh time (the first row's too): what a "
        "refresh of no cost would leave"
    )
    if limits:
        _stale_limits(limits, rows, args.periods)


#: the row the --stale-limits table is about, and the stepper's line it patches
_STIFF = "fixed, A = 0.1, B = 10, mu = 100"
_LIMIT_LINE = "FRESH_ITERATIONS, STALE_LIMIT = 2.0, 80.0"


def _stale_limits(limits: list[float], rows: dict, periods: float) -> None:
    """The mu = 100 row's counts with each STALE_LIMIT (the kernel's is 80), priced with this run's unit costs
    and its part the model leaves out (predictor, time formulas, saving: measured minus modelled at 80), and
    the refresh cost (structured Jacobian plus inverse) at which the row would be 2x the first row."""
    measured, c80, u, r80 = rows[_STIFF]
    refresh = u["jacobian"] + u["inverse"]
    rest = measured - (c80["nev"] * u["eval"] + c80["it"] * u["update"] + r80 * refresh)
    target = 2.0 * next(iter(rows.values()))[0]
    print(f"\nThe {_STIFF} row with other STALE_LIMITs (the kernel's: 80; a refresh costs {refresh:.0f} us "
          f"now; 2x the first row is {target:.1f} us)")  # fmt: skip
    print("| STALE_LIMIT | iterations/step | evaluations/step | refreshes a period | modelled us/step | "
          "refresh cost for 2x (us) |")  # fmt: skip
    print("|---|---|---|---|---|---|")
    for limit in limits:
        patches = {k: list(v) for k, v in _PATCHES.items()}
        changed = _LIMIT_LINE.replace("80.0", repr(limit))
        patches["foilsweep/kernel/_stepper.py"].append((_LIMIT_LINE, changed))
        with tempfile.TemporaryDirectory() as tmp:
            root = instrumented_copy(Path(tmp), patches)
            c = _counts(root, Path(tmp) / "numba", CASES[_STIFF], periods)
        r = c["stale"] + c["stall"] + c["newton"]
        base = rest + c["nev"] * u["eval"] + c["it"] * u["update"]
        print(f"| {limit:g} | {c['it']:.2f} | {c['nev']:.2f} | {400 * r:.1f} | {base + r * refresh:.1f} | "
              f"{(target - base) / r:.0f} |")  # fmt: skip


if __name__ == "__main__":
    main()
