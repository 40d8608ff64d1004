"""Kernel speed: time per step, residual evaluations and iterations per step, compile time, memory,
and the same steps done by a plain-numpy residual with scipy.optimize.root(method="broyden1").

Run:  .venv/bin/python benchmarks/kernel.py [--periods P] [--repeats R]
      .venv/bin/python benchmarks/kernel.py --compare ../main/src [--periods P] [--repeats R]
      .venv/bin/python benchmarks/kernel.py --scaling [--periods P] [--case fixed|free]
      .venv/bin/python benchmarks/kernel.py --edges [--periods P] [--repeats R]
The default prints the friction table of issue 8 (smooth, free-base and friction-dominated cases at n = 64,
400 steps a period, every step saved): median time per step over ``--repeats`` runs interleaved case by
case in this one process, residual evaluations per step and the steps needing more than 20 of them (a
refresh of the inverse Jacobian is no residual evaluation since the structured Jacobian; with the
finite-difference one it was m = 64, so an older checkout's counts include them).
``--compare SRC`` prints the table for this checkout and for the package under SRC, side by side under the
same load (fresh processes alternating version by version), with the speed-up per row.
``--scaling`` prints the n = 32, 64, 128 table against scipy and the compile time and memory.
``--edges`` prints issue 12's leading-edge table: a pitching clamp and a pinned edge beside the paper's
clamp, time per step and per residual evaluation relative to the clamp's (target: within 1.2x).
Nothing is asserted (timings belong here, not in the tests).
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "tests"))  # the plain-numpy oracle lives with the tests

CASES = {
    "fixed": dict(A=0.1, B=1.0, mu_t=1.0, base="fixed"),
    "free": dict(A=0.1, B=10.0, mu_t=100.0, mu_f=0.01, base="free"),
}
# issue 8's table: the smooth case, the free base, and the friction-dominated fixed base
FRICTION_TABLE = [
    ("fixed, A = 0.1, B = 1, mu = 1", dict(A=0.1, B=1.0, mu_t=1.0, base="fixed")),
    (
        "free, A = 0.1, B = 10, mu_t = 100, mu_f = 0.01",
        dict(A=0.1, B=10.0, mu_t=100.0, mu_f=0.01, base="free"),
    ),
    ("fixed, A = 0.1, B = 10, mu = 100", dict(A=0.1, B=10.0, mu_t=100.0, base="fixed")),
]
# issue 8's per-period target (default numerics and saving)
PER_PERIOD = dict(A=0.05, B=1.0, mu_t=0.1, base="fixed")
PER_PERIOD_LABEL = "fixed, A = 0.05, B = 1, mu = 0.1, n = 64, defaults"


def compile_time() -> float:
    """Seconds for import + first call with an empty numba cache, in a fresh process."""
    with tempfile.TemporaryDirectory() as cache:
        code = (
            "import time; t0 = time.perf_counter(); import foilsweep; "
            "foilsweep.simulate(A=0.1, B=1.0, mu_t=1.0, n=16, steps_per_period=50, periods=0.02); "
            "print(time.perf_counter() - t0)"
        )
        env = dict(os.environ, NUMBA_CACHE_DIR=cache)  # an empty cache: everything compiles
        out = subprocess.run(
            [sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True
        )
        return float(out.stdout.strip().splitlines()[-1])


def peak_memory_mb(periods: int, n: int):
    """Peak memory (MB) numpy allocates during a long run (tracemalloc), and the Dataset's size."""
    code = (
        "import tracemalloc, foilsweep; foilsweep.simulate(A=0.1, B=1.0, mu_t=1.0, n=16, periods=0.1); "
        "tracemalloc.start(); "
        f"ds = foilsweep.simulate(A=0.1, B=1.0, mu_t=1.0, n={n}, periods={periods}); "
        "print(tracemalloc.get_traced_memory()[1] / 2**20, ds.nbytes / 2**20)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    return tuple(float(v) for v in out.stdout.split())


def compiled(case: dict, n: int, periods: float):
    import foilsweep

    foilsweep.simulate(**case, n=n, periods=0.05)  # compile / load cache
    t0 = time.perf_counter()
    ds = foilsweep.simulate(**case, n=n, periods=periods, save_every=1)
    elapsed = time.perf_counter() - t0
    steps = ds.sizes["t"] - 1
    return ds, elapsed / steps, float(ds.iterations[1:].mean()), float(ds.residual_evaluations[1:].mean())


def scipy_path(case: dict, ds, steps: int):
    """Continue ``ds`` by ``steps`` BDF2 steps, each solved by scipy's broyden1 on the numpy residual."""
    from scipy.optimize import root

    import naive

    free = case["base"] == "free"
    dt = ds.attrs["dt"]
    n = ds.attrs["n"]
    pos = ds["restart_position"].values  # [level, x|y, node]
    vel = ds["restart_velocity"].values
    pos_hist = [pos[0, 0] + 1j * pos[0, 1], pos[1, 0] + 1j * pos[1, 1]]
    vel_hist = [vel[0, 0] + 1j * vel[0, 1], vel[1, 0] + 1j * vel[1, 1]]
    z_hist = [ds["restart_unknowns"].values[i] for i in range(3)]
    t = ds.attrs["restart_t"]
    mu_f = case.get("mu_f", case["mu_t"])
    eps = ds.attrs["friction_eps_absolute"]
    nev = 0
    t0 = time.perf_counter()
    for _ in range(steps):
        t += dt
        guess = 3 * z_hist[0] - 3 * z_hist[1] + z_hist[2]

        def fun(z, t=t, pos_hist=pos_hist, vel_hist=vel_hist):
            nonlocal nev
            nev += 1
            return naive.residual(
                z, free, case["A"], case["B"], case["mu_t"], mu_f, eps, t, pos_hist, vel_hist, dt
            )[0]

        try:
            sol = root(fun, guess, method="broyden1", options={"fatol": 1e-9 * n, "maxiter": 200})
        except (OverflowError, FloatingPointError, ValueError):
            return float("nan"), float("nan")  # scipy's line search blew up: no figure for this case
        F, fields = naive.residual(
            sol.x, free, case["A"], case["B"], case["mu_t"], mu_f, eps, t, pos_hist, vel_hist, dt
        )
        pos_hist = [fields["zeta"], pos_hist[0]]
        vel_hist = [fields["v"], vel_hist[0]]
        z_hist = [sol.x, z_hist[0], z_hist[1]]
    return (time.perf_counter() - t0) / steps, nev / steps


def friction_runs(periods: float, repeats: int, n: int = 64) -> dict:
    """Time issue 8's cases ``repeats`` times, interleaved case by case, in this process.

    Returns {label: {"times": [CPU s/step per repeat], "wall": [wall-clock s/step per repeat],
    "evaluations": [residual evaluations of every step]}}, and under PER_PERIOD_LABEL the CPU and wall
    seconds per period of the issue's per-period target (default numerics and saving).
    CPU time (the process's, which runs one BLAS thread) is what the table reports: on a machine whose
    cores are shared it barely sees the other jobs, while the wall-clock time swings by 2-3x.
    """
    import foilsweep

    for _, case in FRICTION_TABLE:
        foilsweep.simulate(**case, n=n, periods=0.05)  # compile / load cache
    runs = {label: {"times": [], "wall": [], "evaluations": []} for label, _ in FRICTION_TABLE}
    runs[PER_PERIOD_LABEL] = {"times": [], "wall": []}
    for _ in range(repeats):
        for label, case in FRICTION_TABLE:
            t0, c0 = time.perf_counter(), time.process_time()
            ds = foilsweep.simulate(**case, n=n, periods=periods, save_every=1)
            steps = ds.sizes["t"] - 1
            runs[label]["times"].append((time.process_time() - c0) / steps)
            runs[label]["wall"].append((time.perf_counter() - t0) / steps)
            # deterministic: the same every repeat
            runs[label]["evaluations"] = ds.residual_evaluations.values[1:].tolist()
        t0, c0 = time.perf_counter(), time.process_time()
        foilsweep.simulate(**PER_PERIOD, periods=periods)
        runs[PER_PERIOD_LABEL]["times"].append((time.process_time() - c0) / periods)
        runs[PER_PERIOD_LABEL]["wall"].append((time.perf_counter() - t0) / periods)
    return runs


def print_friction_table(runs: dict, title: str) -> None:
    import numpy as np

    table = {label: run for label, run in runs.items() if label != PER_PERIOD_LABEL}
    print(title)
    print(f"| {'case':<48} | {'us/step':>8} | {'wall us/step':>12} | {'residual evaluations/step':>25} | "
          f"{'steps with > 20 evaluations (max)':>33} |")  # fmt: skip
    print(f"|{'-' * 50}|{'-' * 10}|{'-' * 14}|{'-' * 27}|{'-' * 35}|")
    first = None
    for label, run in table.items():
        nev = np.asarray(run["evaluations"])
        many = f"{int((nev > 20).sum())} of {nev.size} ({int(nev.max())})"
        per_step = np.median(run["times"])
        first = per_step if first is None else first
        print(f"| {label:<48} | {per_step * 1e6:>8.1f} | {np.median(run['wall']) * 1e6:>12.1f} | "
              f"{nev.mean():>25.1f} | {many:>33} |")  # fmt: skip
    ratios = ", ".join(f"{np.median(run['times']) / first:.2f}" for run in table.values())
    spread = ", ".join(
        f"{min(run['times']) * 1e6:.0f}-{max(run['times']) * 1e6:.0f}" for run in table.values()
    )  # the noise of a shared machine
    repeats = len(next(iter(table.values()))["times"])
    print(f"us/step is CPU time; time per step / first row's: {ratios}; range of the {repeats} CPU timings "
          f"(us/step): {spread}")  # fmt: skip
    if PER_PERIOD_LABEL in runs:
        run = runs[PER_PERIOD_LABEL]
        print(f"{PER_PERIOD_LABEL}: {np.median(run['times']) * 1e3:.2f} ms CPU "
              f"({np.median(run['wall']) * 1e3:.2f} ms wall) per period")  # fmt: skip


def friction_table(periods: float, repeats: int, n: int = 64) -> None:
    """Issue 8's table, every case timed ``repeats`` times, interleaved, in this process; medians."""
    import foilsweep

    runs = friction_runs(periods, repeats, n)
    print_friction_table(
        runs,
        f"n = {n}, 400 steps a period, {periods:g} periods, every step saved; median of {repeats} "
        f"interleaved runs (foilsweep from {foilsweep.__file__})",
    )


def compare_friction_table(other_src: str, periods: float, repeats: int) -> None:
    """The table for this checkout and for the package under ``other_src`` (e.g. main's src), each repeat
    a fresh process per version, the two alternating so that both see the same load; medians."""
    import json

    here = str(HERE.parent / "src")
    versions = {"this checkout": here, "other": str(Path(other_src).resolve())}
    code = (
        "import json, sys; sys.path.insert(0, sys.argv[1]); import kernel; "
        "print(json.dumps(kernel.friction_runs(float(sys.argv[2]), 1)))"
    )
    runs = {name: None for name in versions}
    for _ in range(repeats):
        for name, src in versions.items():
            env = dict(os.environ, PYTHONPATH=src)
            out = subprocess.run(
                [sys.executable, "-c", code, str(HERE), str(periods)],
                env=env, capture_output=True, text=True, check=True,
            )  # fmt: skip
            one = json.loads(out.stdout.strip().splitlines()[-1])
            if runs[name] is None:
                runs[name] = one
            else:
                for label, run in one.items():
                    runs[name][label]["times"] += run["times"]
                    runs[name][label]["wall"] += run["wall"]
    for name, src in versions.items():
        print_friction_table(
            runs[name],
            f"{name} ({src}): n = 64, 400 steps a period, {periods:g} periods, every step saved; median of "
            f"{repeats} runs alternating with the other version",
        )
        print()
    import numpy as np

    speedups = ", ".join(
        f"{np.median(runs['other'][label]['times']) / np.median(runs['this checkout'][label]['times']):.2f}"
        for label in runs["other"]
    )
    print(f"speed-up (CPU time) of this checkout over the other, per row and per period: {speedups}")


#: issue 12: each case with the paper's clamp, a pitching clamp and a pinned edge
#: (0.2, 0.5) is a large, power-hungry motion (fig pitchmap); (0.05, -pi/2) is near the map's most efficient
#: point, a gentle one: both are shown, since per step the motion, not the edge code, sets the iterations
EDGES = [("clamped", {}), ("pitched 0.2 rad, phase 0.5", dict(pitch=0.2, pitch_phase=0.5)),
         ("pitched 0.05 rad, phase -pi/2", dict(pitch=0.05, pitch_phase=-1.5707963267948966)),
         ("pinned", dict(leading_edge="pinned"))]  # fmt: skip


def edge_table(periods: float, repeats: int, n: int = 64) -> None:
    """CPU time per step and per residual evaluation of each leading edge, interleaved, medians; the
    ratios are to the clamp's in the same case (the edge changes the motion, so the evaluations a step
    takes change too: per evaluation is the kernel's own cost)."""
    import numpy as np

    import foilsweep

    cases = [(case_label, case, edge_label, edge) for case_label, case in FRICTION_TABLE[:2]
             for edge_label, edge in EDGES]  # fmt: skip
    for _, case, _, edge in cases:
        foilsweep.simulate(**case, **edge, n=n, periods=0.05)  # compile / load cache
    times = {i: [] for i in range(len(cases))}
    evaluations = {}
    for _ in range(repeats):
        for i, (_, case, _, edge) in enumerate(cases):
            c0 = time.process_time()
            ds = foilsweep.simulate(**case, **edge, n=n, periods=periods, save_every=1)
            times[i].append((time.process_time() - c0) / (ds.sizes["t"] - 1))
            evaluations[i] = float(ds.residual_evaluations.values[1:].mean())
    print(
        f"n = {n}, 400 steps a period, {periods:g} periods, every step saved; CPU time, median of {repeats}"
    )
    print(f"| {'case':<48} | {'edge':<30} | {'us/step':>8} | {'evaluations/step':>16} | "
          f"{'x clamp (step)':>14} | {'x clamp (evaluation)':>20} |")  # fmt: skip
    print(f"|{'-' * 50}|{'-' * 32}|{'-' * 10}|{'-' * 18}|{'-' * 16}|{'-' * 22}|")
    for i, (case_label, _, edge_label, _) in enumerate(cases):
        ref = i - i % len(EDGES)
        step, ref_step = np.median(times[i]), np.median(times[ref])
        per_eval = (step / evaluations[i]) / (ref_step / evaluations[ref])
        print(f"| {case_label:<48} | {edge_label:<30} | {step * 1e6:>8.1f} | {evaluations[i]:>16.2f} | "
              f"{step / ref_step:>14.2f} | {per_eval:>20.2f} |")  # fmt: skip


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scaling", action="store_true", help="the n = 32, 64, 128 table against scipy")
    ap.add_argument("--periods", type=float, default=None, help="periods timed (default 10; --scaling: 5)")
    ap.add_argument("--repeats", type=int, default=5, help="interleaved repeats of the friction table")
    ap.add_argument("--case", choices=CASES, default="fixed")
    ap.add_argument("--scipy-steps", type=int, default=20)
    ap.add_argument("--compare", metavar="SRC", help="also time the package under SRC (e.g. main's src/), "
                    "alternating fresh processes, and print both tables")  # fmt: skip
    ap.add_argument(
        "--edges", action="store_true", help="issue 12: pitched and pinned edges beside the clamp"
    )
    args = ap.parse_args()
    if args.edges:
        edge_table(10.0 if args.periods is None else args.periods, args.repeats)
        return
    if args.compare:
        compare_friction_table(args.compare, 10.0 if args.periods is None else args.periods, args.repeats)
        return
    if not args.scaling:
        friction_table(10.0 if args.periods is None else args.periods, args.repeats)
        return
    args.periods = 5.0 if args.periods is None else args.periods
    case = CASES[args.case]
    print(f"case: {case}, steps_per_period=400 (defaults otherwise)")
    print(f"numba compile + import, empty cache: {compile_time():.1f} s")
    print(f"{'n':>4} {'us/step':>9} {'iter/step':>9} {'eval/step':>9} {'s/period':>9} {'scipy us/step':>13} "
          f"{'scipy eval/step':>15} {'speed-up':>9}")  # fmt: skip
    for n in (32, 64, 128):
        ds, per_step, iters, nev = compiled(case, n, args.periods)
        scipy_step, scipy_nev = scipy_path(case, ds, args.scipy_steps)
        print(f"{n:>4} {per_step * 1e6:>9.1f} {iters:>9.2f} {nev:>9.2f} {per_step * 400:>9.4f} "
              f"{scipy_step * 1e6:>13.0f} {scipy_nev:>15.1f} {scipy_step / per_step:>9.0f}")  # fmt: skip
    peak, nbytes = peak_memory_mb(200, 64)
    print(f"200 periods at n=64, default save_every: peak traced allocation {peak:.0f} MB "
          f"(Dataset {nbytes:.0f} MB)")  # fmt: skip


if __name__ == "__main__":
    main()
