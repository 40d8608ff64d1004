"""What a Lyapunov run costs beyond its steps: ``dynamics.lyapunov`` (every period but the last on the
kernel's states, ``simulate._advance``) against the same Benettin loop through ``simulate`` (one call a
period each for reference and twin: what lyapunov did before), side by side, alternating, with the steps
alone (one plain run as long as reference and twin together, at the same tol) as the floor.

The three give the same numbers bit for bit (checked here, and in tests/test_dynamics.py); only the wall
time differs. A band point (A = 0.3, B = 0.4, mu = 1, fixed base), from a transient of ``--transient``
periods, ``--periods`` counted ones; at the quick profile's numerics (n = 32, 200 steps a period) and the
paper's (n = 64, 400).

Usage: ``python benchmarks/lyapunov_loop.py [--periods 20] [--transient 5] [--repeats 3]``.
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

import foilsweep
from foilsweep.dynamics import _perturbed, benettin, lyapunov, renormalise, separation

BAND = dict(A=0.3, B=0.4, mu_t=1.0, base="fixed")


def _simulate_loop(n, spp, periods, transient, align=3):
    kw = dict(n=n, steps_per_period=spp, tol=1e-9, save_every=spp)
    ref = foilsweep.simulate(**BAND, periods=transient, **kw)

    def step(state):
        return foilsweep.simulate(restart=state, periods=1, **kw)

    twin = _perturbed(ref, 1e-6)
    growth, _, _ = benettin(step, step, ref, twin, separation, renormalise, 1e-6, align + periods)
    return growth


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--periods", type=int, default=20)
    parser.add_argument("--transient", type=int, default=5)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    p, tr = args.periods, args.transient
    print(f"band point {BAND}, transient {tr} + 3 aligning + {p} counted periods, tol 1e-9; median of "
          f"{args.repeats} alternating runs, wall seconds")  # fmt: skip
    print("| numerics | lyapunov | the simulate loop | steps alone | lyapunov / steps | loop / steps |")
    print("|---|---|---|---|---|---|")
    for n, spp in ((32, 200), (64, 400)):
        lyapunov(**BAND, n=n, steps_per_period=spp, periods=2, transient=1, align=1, blocks=2)  # warm up
        times = {"fast": [], "loop": [], "steps": []}
        for _ in range(args.repeats):
            t0 = time.perf_counter()
            fast = lyapunov(**BAND, n=n, steps_per_period=spp, periods=p, transient=tr, blocks=min(5, p))
            t1 = time.perf_counter()
            loop = _simulate_loop(n, spp, p, tr)
            t2 = time.perf_counter()
            foilsweep.simulate(**BAND, n=n, steps_per_period=spp, periods=tr + 2 * (p + 3), tol=1e-9,
                               save_every=spp)  # fmt: skip
            t3 = time.perf_counter()
            if not np.array_equal(np.concatenate([fast.aligning, fast.growth]), loop):
                raise SystemExit("lyapunov and the simulate loop differ: the fast path is broken")
            times["fast"].append(t1 - t0)
            times["loop"].append(t2 - t1)
            times["steps"].append(t3 - t2)
        f, lo, st = (statistics.median(times[k]) for k in ("fast", "loop", "steps"))
        print(f"| n = {n}, {spp} steps | {f:.2f} | {lo:.2f} | {st:.2f} | {f / st:.2f} | {lo / st:.2f} |")


if __name__ == "__main__":
    main()
