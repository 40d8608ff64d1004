"""Why the carried quasi-Newton matrix needs more iterations where friction is stiff (issue 8, item 2).

Copies this checkout's ``src/`` to a temporary directory, instruments the step solve there (text patches
of ``kernel/_broyden.py``, each asserted to apply, so a changed kernel stops this script instead of being
measured wrongly) and runs it in subprocesses with a numba cache of their own. Two kinds of run:

- statistics: at every step, the error of the carried inverse Jacobian at the predictor, E = H J - I with J
  the exact (structured) Jacobian there: its leading singular values against the step's iterations, and
  where its leading right singular vector v1 points (its overlap with the step's own correction, with the
  previous step's v1 and with v1's mean over the run);
- oracle: the same runs with H corrected before each step by one good-Broyden update along v1 with the
  exact J (H <- H + (v - H J v)(v^T H)/(v^T H J v)): the current step's v1, its first two right vectors,
  or the previous step's v1; and H refreshed from the exact Jacobian at every predictor (Newton's start).
  This is what knowing the stale direction, or the whole Jacobian, would buy; it is no solver (it needs J
  at every step).

Run:  .venv/bin/python benchmarks/broyden_staleness.py [--periods P] [--friction-eps EPS]

n = 64, 400 steps a period; prints tables, asserts nothing. Iterations are deterministic, so one run per
variant is enough (3-7 minutes for all of them on the 2-vCPU machine).
"""

from __future__ import annotations

import argparse
import os
import re
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
from _instrument import instrumented_copy

CASES = {
    "fixed, A = 0.1, B = 1, mu = 1": "dict(A=0.1, B=1.0, mu_t=1.0)",
    "free, A = 0.1, B = 10, mu_t = 100, mu_f = 0.01": (
        "dict(A=0.1, B=10.0, mu_t=100.0, mu_f=0.01, base='free')"
    ),
    "fixed, A = 0.1, B = 10, mu = 100": "dict(A=0.1, B=10.0, mu_t=100.0)",
}

_START = """    for i in range(m):
        zpred[i] = z[i]
    g0 = evaluate(z, free, prm, rhs, wk, F)
    nev = 1
"""
_INSTRUMENT = """    for i in range(m):
        zpred[i] = z[i]
    g0 = evaluate(z, free, prm, rhs, wk, F)
    nev = 1
    sv_ = np.zeros(m)
    vt_ = np.zeros((m, m))
    if MODE == 3:
        inverse_jacobian(z, free, prm, rhs, wk, F, H, scratch[4])
    else:
        Jx = np.empty((m, m))
        jacobian(z, free, prm, wk, Jx)
        u_, sv_, vt_ = np.linalg.svd(H @ Jx - np.eye(m))
    if MODE == 0:
        print('V', np.ascontiguousarray(vt_[0]))
    elif MODE != 3:
        for k in range(MODE_K):
            if MODE == 1:
                v = np.ascontiguousarray(vt_[k])
            else:
                v = scratch[6].copy()
                if k == 0:
                    for i in range(m):
                        scratch[6, i] = vt_[0, i]
                if _max_abs(v) == 0.0:
                    break
            y = Jx @ v
            Hy = H @ y
            vH = v @ H
            den = vH @ y
            if den != 0.0:
                H += np.outer(v - Hy, vH) / den
"""
_END = """    out[0] = it
    out[1] = nev
    out[2] = dn
    out[4] = g0
    if code != OK:"""
_REPORT = """    out[0] = it
    out[1] = nev
    out[2] = dn
    out[4] = g0
    if MODE == 0:
        corr = z - zpred
        cn = corr / (np.sqrt(np.sum(corr ** 2)) + 1e-300)
        print('S', it, sv_[0], sv_[1], sv_[2], np.abs(np.dot(np.ascontiguousarray(vt_[0]), cn)), code)
    if code != OK:"""
_HEADER = "X0_ROUND_OFF = 1e-13\n"
_SETTINGS = """X0_ROUND_OFF = 1e-13
# benchmarks/broyden_staleness.py: 0 statistics, 1 oracle along this step's vectors, 2 along the last step's,
# 3 H refreshed from the exact Jacobian at every predictor
import os as _os
MODE = int(_os.environ['STALENESS_MODE'])
MODE_K = int(_os.environ['STALENESS_K'])
"""


# the stepper's scratch gets a seventh row, which carries the previous step's v1
_PATCHES = {
    "foilsweep/kernel/_stepper.py": [("scratch = np.empty((6, m))", "scratch = np.zeros((7, m))")],
    "foilsweep/kernel/_broyden.py": [
        ("from ._jacobian import inverse_jacobian\n", "from ._jacobian import inverse_jacobian, jacobian\n"),
        (_HEADER, _SETTINGS),
        (_START, _INSTRUMENT),
        (_END, _REPORT),
    ],
}


def _run(root: Path, cache: Path, case: str, periods: float, mode: int, k: int = 1, eps: float = 1e-3):
    code = (
        "import numpy as np; from foilsweep import simulate\n"
        f"ds = simulate(**{CASES[case]}, periods={periods}, n=64, steps_per_period=400, save_every=1,\n"
        f"              friction_eps={eps!r})\n"
        "print('ITER', float(np.mean(ds['iterations'].values)))\n"
    )
    env = dict(
        os.environ,
        PYTHONPATH=str(root),
        NUMBA_CACHE_DIR=str(cache / f"mode{mode}-{k}"),  # MODE, MODE_K are compile-time constants
        STALENESS_MODE=str(mode),
        STALENESS_K=str(k),
    )
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, env=env, check=True
    ).stdout
    iterations = float(re.search(r"^ITER (\S+)", out, re.M).group(1))
    return iterations, out


def _parse(out: str):
    rows, vectors = [], []
    for match in re.finditer(r"^(S|V) (.*?)(?=^(?:S|V|ITER) |\Z)", out, re.S | re.M):
        values = [float(x) for x in match.group(2).replace("[", " ").replace("]", " ").split()]
        (rows if match.group(1) == "S" else vectors).append(values)
    # one V and one S line a solve (substeps included); keep the steps the quasi-Newton loop solved (code OK)
    rows, vectors = np.array(rows), np.array(vectors)
    ok = rows[:, 5] == 0
    return rows[ok], vectors[ok]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--periods", type=float, default=3.0)
    ap.add_argument(
        "--friction-eps", type=float, default=1e-3, help="the friction regularisation (default 1e-3)"
    )
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        root = instrumented_copy(Path(tmp), _PATCHES)
        cache = Path(tmp) / "numba"
        print(
            f"n = 64, 400 steps a period, {args.periods:g} periods, friction_eps {args.friction_eps:g}; "
            "E = H J - I at each step's predictor\n"
        )
        print(
            "| case | iterations/step | sigma_1 of E: median (p90) | sigma_2 | sigma_3 | |v1 . correction| | "
            "|v1 . previous v1| (p10) | |v1 . mean v1| (p10) |"
        )
        print("|---|---|---|---|---|---|---|---|")
        detail = {}
        for case in CASES:
            iterations, out = _run(root, cache, case, args.periods, 0, eps=args.friction_eps)
            rows, vectors = _parse(out)
            s1, s2, s3, ov = rows[:, 1], rows[:, 2], rows[:, 3], rows[:, 4]
            big = s1 > 3.0  # where H is stale enough to matter
            lag = np.abs(np.sum(vectors[1:] * vectors[:-1], axis=1))
            sel = vectors[big] if big.any() else vectors
            ref = sel[0]
            mean = np.mean([v * np.sign(v @ ref) for v in sel], axis=0)
            mean /= np.linalg.norm(mean)
            to_mean = np.abs(sel @ mean)
            lag_big = lag[big[1:]] if big[1:].any() else lag
            print(
                f"| {case} | {iterations:.2f} | {np.median(s1):.3g} ({np.percentile(s1, 90):.3g}) | "
                f"{np.median(s2):.3g} | {np.median(s3):.3g} | {np.median(ov):.3f} | "
                f"{np.median(lag_big):.4f} ({np.percentile(lag_big, 10):.3f}) | "
                f"{np.median(to_mean):.3f} ({np.percentile(to_mean, 10):.3f}) |"
            )
            detail[case] = (rows, mean, iterations)
        case = "fixed, A = 0.1, B = 10, mu = 100"
        rows, mean, _ = detail[case]
        print(f"\n{case}: steps by iterations, and sigma_1 of E at their start")
        print("| iterations | steps | sigma_1 median |")
        print("|---|---|---|")
        for it in range(1, 13):
            sel = rows[:, 0] == it
            if sel.any():
                print(f"| {it} | {int(sel.sum())} | {np.median(rows[sel, 1]):.3g} |")
        shown = np.round(mean[::4] * np.sign(mean[1]), 3)
        print(f"\nits mean v1 (the curvature unknowns at nodes 0, 4, 8, ...): {shown}")
        print(f"overlap with kappa ~ 1 - s (node 0 halved): {abs(mean @ _tip_load(mean.size)):.4f}")
        print("\noracle: iterations per step with H corrected before each step along v1 (exact J)")
        print(
            "| case | carried H | this step's v1 | this step's v1, v2 | the previous step's v1 | "
            "H exact at the predictor |"
        )
        print("|---|---|---|---|---|---|")
        for case in CASES:
            base = detail[case][2]  # the statistics run: the carried H, unchanged by its diagnostics
            one = _run(root, cache, case, args.periods, 1, 1, eps=args.friction_eps)[0]
            two = _run(root, cache, case, args.periods, 1, 2, eps=args.friction_eps)[0]
            prev = _run(root, cache, case, args.periods, 2, 1, eps=args.friction_eps)[0]
            exact = _run(root, cache, case, args.periods, 3, 0, eps=args.friction_eps)[0]
            print(f"| {case} | {base:.2f} | {one:.2f} | {two:.2f} | {prev:.2f} | {exact:.2f} |")


def _tip_load(m: int) -> np.ndarray:
    """kappa ~ 1 - s on the nodes (the static shape of a cantilever under a tip load), node 0 halved."""
    v = 1.0 - np.arange(m) / m
    v[0] *= 0.5
    return v / np.linalg.norm(v)


if __name__ == "__main__":
    main()
