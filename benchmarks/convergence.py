"""Convergence study behind simulate()'s defaults (n=64, 400 steps per period).

For representative cases of every figure family, compares a run at the defaults with one at twice the
resolution in both h and dt (with second-order convergence the default's own error is about 4/3 of the
difference): the whole free-end trajectory relative to its amplitude (meaningful while the motion is not
chaotic), and what the figures use, the free-end amplitude and mean leading-edge speed over the last
five periods.
Run:  .venv/bin/python benchmarks/convergence.py [--periods P]
"""

import argparse
import time

import numpy as np

import foilsweep

CASES = [
    ("resonance, mu=0.1", dict(A=0.05, B=1.0, mu_t=0.1)),
    ("resonance, first peak", dict(A=0.05, B=3.0, mu_t=0.1)),
    ("periodicity, A=0.3 mu=1 B=0.6", dict(A=0.3, B=0.6, mu_t=1.0)),
    ("periodicity, A=0.3 mu=1 B=0.4", dict(A=0.3, B=0.4, mu_t=1.0)),
    ("periodicity, A=0.3 mu=10 B=1", dict(A=0.3, B=1.0, mu_t=10.0)),
    ("free, mu_t=1", dict(A=0.1, B=2.5, mu_t=1.0, mu_f=0.01, base="free")),
    ("free, mu_t=100", dict(A=0.1, B=10.0, mu_t=100.0, mu_f=0.01, base="free")),
]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--periods", type=float, default=10)
    args = ap.parse_args()
    print(f"{'case':<34} {'traj diff':>10} {'A_v':>8} {'A_v diff':>9} {'speed':>8} {'speed diff':>10} "
          f"{'s default':>9} {'s fine':>7}")  # fmt: skip
    for name, case in CASES:
        t0 = time.perf_counter()
        a = foilsweep.simulate(**case, periods=args.periods)
        t1 = time.perf_counter()
        b = foilsweep.simulate(**case, periods=args.periods, n=128, steps_per_period=800)
        t2 = time.perf_counter()
        ya, yb = a.y.isel(s=-1).values, b.y.isel(s=-1).values
        traj = np.max(np.abs(ya - yb)) / np.max(np.abs(yb))
        last = slice(args.periods - 5, None)
        amp = [float(np.abs(d.y.isel(s=-1).sel(t=last)).max()) for d in (a, b)]
        speed = [float(-(d.x.isel(s=0)[-1] - d.x.isel(s=0).sel(t=args.periods - 5))) / 5 for d in (a, b)]
        amp_err = abs(amp[0] - amp[1]) / amp[1]
        speed_err = abs(speed[0] - speed[1]) / max(abs(speed[1]), 1e-300)
        print(f"{name:<34} {traj:>10.2e} {amp[1]:>8.4f} {amp_err:>9.2e} {speed[1]:>8.4f} {speed_err:>10.2e} "
              f"{t1 - t0:>9.2f} {t2 - t1:>7.2f}", flush=True)  # fmt: skip


if __name__ == "__main__":
    main()
