"""What ``dynamics: {floquet: true}`` costs and measures: Floquet multiplier against lambda_1 at a periodic
point, the class and rotation number of a non-periodic one, and a small sweep with and without it.

Prints numbers (no assertion; tests/test_dynamics_floquet.py checks the values at small numerics):

1. periodic point A = 0.1, B = 1, mu = 1 (fixed base): a plain run of ``--periods`` (the point's run), then
   dynamics.floquet from its final state, and dynamics.lyapunov from the same state for comparison:
   ln|rho_1| / N against lambda_1 +- its error, and the seconds of each against the plain run's;
2. non-periodic point A = 0.3, B = ``--band-B``: plain run, then dynamics.characterise (lambda_1 over
   ``--lyapunov-periods``, class, rotation number); seconds against the plain run's;
3. with ``--sweep``: a 2 x 2 sweep (A = 0.1, 0.3; B = 0.2, 1.0) at n = 16 with and without the key.

    python benchmarks/dynamics.py [--n 64] [--steps 400] [--periods 60] [--lyapunov-periods 50] [--sweep]
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path


def _timed(fn, *args, **kwargs):
    start = time.perf_counter()
    out = fn(*args, **kwargs)
    return out, time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--n", type=int, default=64)
    parser.add_argument("--steps", type=int, default=400)
    parser.add_argument("--periods", type=int, default=60)
    parser.add_argument("--lyapunov-periods", type=int, default=50)
    parser.add_argument("--band-B", type=float, default=0.45)
    parser.add_argument("--sweep", action="store_true")
    args = parser.parse_args()

    import foilsweep
    from foilsweep import analysis
    from foilsweep.dynamics import characterise, floquet, lyapunov

    numerics = dict(n=args.n, steps_per_period=args.steps)
    foilsweep.simulate(A=0.1, B=1.0, mu_t=1.0, n=16, steps_per_period=16, periods=0.25)  # compile
    print(f"numerics: n = {args.n}, {args.steps} steps a period; point runs of {args.periods} periods")

    ds, plain = _timed(foilsweep.simulate, A=0.1, B=1.0, mu_t=1.0, base="fixed", periods=args.periods,
                       **numerics)  # fmt: skip
    period = analysis.periodicity(ds, periods=min(50, args.periods // 2)).period
    fl, t_fl = _timed(floquet, restart=ds, period=max(period, 1), transient=0)
    ly, t_ly = _timed(lyapunov, restart=ds, transient=0, periods=args.lyapunov_periods,
                      blocks=min(5, args.lyapunov_periods))  # fmt: skip
    print("periodic point A = 0.1, B = 1, mu = 1:")
    print(f"  period {period}; leading multiplier {complex(fl.multipliers[0]):.5f} ({fl.kind}), "
          f"|rho| = {fl.modulus:.5f}, residual {fl.residuals[0]:.1e}")  # fmt: skip
    print(f"  ln|rho|/N = {fl.exponent:+.4f}   lambda_1 = {ly.lyapunov:+.4f} +- {ly.lyapunov_error:.4f} "
          f"(difference {abs(fl.exponent - ly.lyapunov) / ly.lyapunov_error:.2f} errors)")  # fmt: skip
    print(f"  seconds: plain run {plain:.2f}, floquet {t_fl:.2f} ({t_fl / plain:.2f}x), "
          f"lyapunov {t_ly:.2f} ({t_ly / plain:.2f}x)")  # fmt: skip

    ds, plain = _timed(foilsweep.simulate, A=0.3, B=args.band_B, mu_t=1.0, base="fixed", periods=args.periods,
                       **numerics)  # fmt: skip
    window = min(50, args.periods // 2)
    period = analysis.periodicity(ds, periods=window).period
    summary, t_ch = _timed(characterise, ds, period=period, window=window,
                           lyapunov_periods=args.lyapunov_periods)  # fmt: skip
    lam = summary.lyapunov
    rot = summary.rotation
    print(f"point A = 0.3, B = {args.band_B}, mu = 1: period {period}, class {summary.dynamics}")
    if lam is not None:
        print(f"  lambda_1 = {lam.lyapunov:+.4f} +- {lam.lyapunov_error:.4f}")
    print(
        f"  rotation number {rot.rotation_number:.6f}, halves differ by {rot.error:.2e} "
        f"({rot.samples} points)"
    )
    print(f"  seconds: plain run {plain:.2f}, characterise {t_ch:.2f} ({t_ch / plain:.2f}x)")

    if args.sweep:
        from foilsweep.sweep import open_cube, run_sweep

        config = {
            "name": "dyn-bench",
            "base": "fixed",
            "grid": {"A": [0.1, 0.3], "B": [0.2, 1.0], "mu_t": [1.0]},
            "periods": 40,
            "window": 20,
            "numerics": {"n": 16, "steps_per_period": 100},
        }
        with tempfile.TemporaryDirectory() as tmp:
            times = {}
            for label, extra in (("plain", {}), ("floquet", {"dynamics": {"floquet": True}})):
                out = Path(tmp) / f"{label}.zarr"
                _, seconds = _timed(run_sweep, {**config, **extra}, out=out, scheduler="synchronous",
                                    progress=False)  # fmt: skip
                cube = open_cube(out)
                times[label] = (seconds, float(cube["wall_time"].sum()))
                if label == "floquet":
                    print("  sweep classes:", cube["dynamics"].values.ravel().tolist(),
                          cube["dynamics"].attrs["flag_meanings"])  # fmt: skip
            (ps, pw), (fs, fw) = times["plain"], times["floquet"]
            print(f"2 x 2 sweep at n = 16: points' wall time {pw:.2f} s plain, {fw:.2f} s with floquet "
                  f"({fw / pw:.2f}x); whole run {ps:.1f} s / {fs:.1f} s")  # fmt: skip
    print("(a machine shared with other jobs: seconds are noisy, +-50 %)")


if __name__ == "__main__":
    main()
