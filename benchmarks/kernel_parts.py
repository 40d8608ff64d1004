"""Where a step's time goes: the CPU time of one residual evaluation, one good-Broyden update and one
H F product at n = 64 (m = 64 unknowns), each called in a compiled loop, so that the per-step figures of
benchmarks/kernel.py can be split into residual work and quasi-Newton linear algebra.

Run:  .venv/bin/python benchmarks/kernel_parts.py [--calls N] [--repeats R]

A smooth step at the default numerics takes about 3.0 evaluations, 2.0 updates and one H F (the first
step of its solve); compare their sum with kernel.py's time per step measured in the same minute.
The inputs are random, of the magnitudes of a smooth step; the cost of these loops does not depend on the
values except through the friction means' branches. Nothing is asserted.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from numba import njit

from foilsweep.kernel._broyden import _broyden_step, _rows_times
from foilsweep.kernel._residual import N_PRM, N_ROWS, P_B, P_CA, P_CV, P_EPS2, P_H, P_MUF, P_MUT, evaluate


@njit
def _evaluations(calls, z, free, prm, rhs, wk, F):
    g = 0.0
    for _ in range(calls):
        g += evaluate(z, free, prm, rhs, wk, F)
    return g


@njit
def _updates(calls, H0, H, d0, d, F, p, sH, update):
    """Each call from the same H and step (copied in first: ``update=False`` times the copies alone);
    returns how many updates were rejected (a non-finite or zero denominator skips the work)."""
    rejected = 0
    for _ in range(calls):
        H[:, :] = H0
        d[:] = d0
        if update and not _broyden_step(H, d, F, p, sH):
            rejected += 1
    return rejected


@njit
def _products(calls, H, F, p):
    for _ in range(calls):
        _rows_times(H, F, p)


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--calls", type=int, default=20000)
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args(argv)
    n = 64
    rng = np.random.default_rng(1)
    z = 0.1 * rng.standard_normal(n)
    wk = np.zeros((N_ROWS, n + 1))
    rhs = 0.3 * rng.standard_normal((4, n + 1))
    prm = np.zeros(N_PRM)
    dt = 1.0 / 400
    prm[P_B], prm[P_MUT], prm[P_MUF], prm[P_EPS2], prm[P_H] = 1.0, 1.0, 1.0, 1e-7, 1.0 / n
    prm[P_CV], prm[P_CA] = 1.5 / dt, 2.25 / dt**2  # the BDF2 coefficients of a step of 1/400
    H = np.eye(n) + 1e-3 * rng.standard_normal((n, n))
    F = 1e-3 * rng.standard_normal(n)
    d0 = 1e-4 * rng.standard_normal(n)
    scratch = (np.empty((n, n)), np.empty(n), F, np.empty(n), np.empty(n))
    parts = [
        ("residual evaluation", _evaluations, (z, False, prm, rhs, wk, np.empty(n))),
        ("good-Broyden update + copies of H and s", _updates, (H, scratch[0], d0, *scratch[1:], True)),
        ("  the copies alone", _updates, (H, scratch[0], d0, *scratch[1:], False)),
        ("H F alone", _products, (H, F, np.empty(n))),
    ]
    print(f"n = 64, CPU time per call, min and median of {args.repeats} loops of {args.calls} calls")
    best = {}
    for label, loop, loop_args in parts:
        loop(10, *loop_args)  # compile
        times = []
        for _ in range(args.repeats):
            start = time.process_time()
            out = loop(args.calls, *loop_args)
            times.append((time.process_time() - start) / args.calls * 1e6)
        times.sort()
        note = f"  ({out} of {args.calls} updates rejected)" if loop is _updates and loop_args[-1] else ""
        print(f"  {label:45s} {times[0]:6.2f} us  (median {times[len(times) // 2]:.2f}){note}")
        best[label.strip()] = times[0]
    update = best["good-Broyden update + copies of H and s"] - best["the copies alone"]
    step = 3 * best["residual evaluation"] + 2 * update + best["H F alone"]
    print(
        f"  an update alone, about {update:.2f} us; a smooth step's 3 evaluations + 2 updates + 1 H F:"
        f" {step:.1f} us ({3 * best['residual evaluation'] / step:.0%} of it residual evaluations)"
    )


if __name__ == "__main__":
    main()
