"""What the cube's ``max_turning`` says about a point's resolution: the same points at n, 2n and 4n.

For each case (smooth states, the A = 0.3, mu = 1 band, the whipping regime of fig:periodiag and
fig:resonanceA) it prints, at each n, the largest angle the foil turns through over one interval in the
analysed window (h max|kappa|, as the sweep's reduction computes it) beside the free end's vibration
amplitude and the mean input power, and each value's relative change from the previous n. Where the
observables agree between n and 2n the first n's turning is small; where they do not, it is large: that is
the evidence behind ``foilsweep.analysis.cubes.UNDER_RESOLVED_TURNING`` (docs/sweeps.md, "Is a point
resolved?").

Usage: ``python benchmarks/resolution.py [--periods 30] [--window 10] [--steps 800]`` (about 2 CPU-minutes
at the defaults). Nothing is asserted.
"""

from __future__ import annotations

import argparse

import numpy as np

import foilsweep
from foilsweep import analysis

CASES = [  # (A, B, mu): fixed base, mu_f = mu_t
    (0.1, 1.0, 1.0),
    (0.3, 1.0, 1.0),
    (0.3, 0.6, 1.0),
    (0.3, 0.3, 1.0),
    (0.3, 0.15, 1.0),
    (0.1, 0.03, 0.1),
]
NS = (32, 64, 128)


def measure(A, B, mu, n, periods, window, steps):
    try:
        ds = foilsweep.simulate(A=A, B=B, mu_t=mu, n=n, steps_per_period=steps, periods=periods)
    except foilsweep.ConvergenceError as exc:
        return None, str(exc).split(":")[0]
    late = analysis.trailing(ds, window)
    turning = float(np.abs(late["kappa"].values).max()) / n
    amplitude = analysis.vibration_amplitude(ds, periods=window).amplitude
    power = analysis.mean_power(ds, periods=window).value
    return (turning, amplitude, power), ""


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--periods", type=int, default=30)
    parser.add_argument("--window", type=int, default=10)
    parser.add_argument("--steps", type=int, default=800, help="steps per period (all n alike)")
    args = parser.parse_args()
    print(
        f"fixed base, {args.periods} periods from rest at {args.steps} steps a period, analysed over the last"
        f" {args.window}; change: relative to the previous n"
    )
    header = ("case", "n", "max_turning", "amplitude", "change", "power", "change")
    print("{:24s} {:>4s} {:>11s} {:>10s} {:>7s} {:>9s} {:>7s}".format(*header))
    for A, B, mu in CASES:
        previous = None
        for n in NS:
            values, failure = measure(A, B, mu, n, args.periods, args.window, args.steps)
            case = f"A={A} B={B} mu={mu}" if n == NS[0] else ""
            if values is None:
                print(f"{case:24s} {n:4d}  failed: {failure}")
                previous = None
                continue
            turning, amplitude, power = values
            da = f"{abs(amplitude / previous[1] - 1):7.1%}" if previous else f"{'':7s}"
            dp = f"{abs(power / previous[2] - 1):7.1%}" if previous else f"{'':7s}"
            print(f"{case:24s} {n:4d} {turning:11.3f} {amplitude:10.5f} {da} {power:9.5f} {dp}", flush=True)
            previous = values


if __name__ == "__main__":
    main()
