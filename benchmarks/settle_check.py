"""Is the settled stop safe? Settled-stop vs full-length results on points drawn from the paper's sweeps.

Each drawn point is simulated once for its sweep's full ``periods`` at the sweep's numerics with the settle
criterion monitoring (``stop: false``). The run is deterministic and chunking does not change it, so the
trajectory up to the period where the criterion first held *is* the settled-stop run; both it and the full
run are reduced exactly as the sweep reduces them, and their (period, symmetric) class, amplitude, -u_bar
and P_bar are compared. Prints every point that differs, with the criterion's numbers, and a summary.

    python benchmarks/settle_check.py [--points 120] [--jobs 2] [--seed 1] [--json out.json]
    python benchmarks/settle_check.py --sweeps swim_A=0.6 swim_mu_t=0.4 --points 50   # other sources

``--sweeps NAME=SHARE ...`` draws from those sweeps instead of the default ``SOURCES`` (any sweep of
``config/sweeps/`` that is not a continuation; a sweep without a ``settle`` key is checked with the default
tolerances, the ones a ``settle: {}`` would give it).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np
import yaml

ROOT = Path(__file__).resolve().parents[1]
# sweep -> share of the drawn points (non-continuation sweeps of the periodicity, resonance and swimming
# figures; the continuation sweeps start each point from its neighbour, which a single draw cannot redo)
SOURCES = {
    "periodiag": 0.3,
    "periodiagA": 0.2,
    "resonance_mu": 0.25,
    "bifurcation_mu1": 0.1,
    "swim_mu_t": 0.15,
}
RTOL = 1e-3


def draw(total: int, seed: int, sources: dict[str, float] = SOURCES) -> list[tuple[str, dict]]:
    from foilsweep.sweep import expand_grid, load_config

    rng = np.random.default_rng(seed)
    out = []
    for sweep, share in sources.items():
        config = load_config(ROOT / "config" / "sweeps" / f"{sweep}.yaml")
        points = expand_grid(config).points
        count = max(1, round(share * total))
        for i in rng.choice(len(points), size=min(count, len(points)), replace=False):
            out.append((sweep, points[int(i)].parameters))
    return out


def check(job: tuple[str, dict]) -> dict:
    from foilsweep import simulate
    from foilsweep.sweep import load_config
    from foilsweep.sweep.points import _initial_state, settle_options, simulate_arguments
    from foilsweep.sweep.reduce import reduce_trajectory

    sweep, parameters = job
    config = load_config(ROOT / "config" / "sweeps" / f"{sweep}.yaml")
    settle = dict(settle_options(config), stop=False)
    start = time.perf_counter()
    try:
        ds = simulate(
            **simulate_arguments(config, parameters),
            settle=settle,
            **_initial_state(config, parameters["A"], parameters["B"], config["numerics"]["n"]),
        )
    except Exception as exc:  # noqa: BLE001 - a failed point is reported, not fatal
        return {"sweep": sweep, "parameters": parameters, "error": f"{type(exc).__name__}: {exc}"}
    seconds = time.perf_counter() - start
    full = reduce_trajectory(ds, config)
    at = ds.attrs["settled_after"]
    row = {
        "sweep": sweep,
        "parameters": parameters,
        "periods": config["periods"],
        "settled_after": at,
        "contraction": ds.attrs["contraction"],
        "seconds": seconds,
        "full": _summary(full),
    }
    if math.isfinite(at):
        stopped = ds.isel(t=slice(0, int(np.searchsorted(ds.t.values, at + 1e-9))))
        row["stopped"] = _summary(reduce_trajectory(stopped, config))
    else:
        row["stopped"] = row["full"]
    return row


def _summary(values: dict) -> dict:
    return {
        "period": int(values["period"]),
        "symmetric": bool(values["symmetric"]),
        "amplitude": float(values["amplitude"]),
        "speed": float(values["speed"]),
        "mean_power": float(values["mean_power"]),
    }


def _rel(a: float, b: float) -> float:
    if not (math.isfinite(a) and math.isfinite(b)):
        return 0.0 if (math.isnan(a) and math.isnan(b)) else math.inf
    return abs(a - b) / max(abs(b), 1e-12)


def _sources(parser: argparse.ArgumentParser, items: list[str]) -> dict[str, float]:
    out = {}
    for item in items:
        name, _, share = item.partition("=")
        path = ROOT / "config" / "sweeps" / f"{name}.yaml"
        if not path.exists():
            parser.error(f"--sweeps: no sweep {name!r} ({path} does not exist)")
        if "continuation" in yaml.safe_load(path.read_text()):
            parser.error(f"--sweeps: {name!r} is a continuation sweep: a single draw cannot redo its points")
        try:
            out[name] = float(share) if share else 1.0 / len(items)
        except ValueError:
            parser.error(f"--sweeps: the share of {name!r} must be a number, got {share!r}")
        if not 0.0 < out[name] <= 1.0:
            parser.error(f"--sweeps: the share of {name!r} must be in (0, 1], got {share!r}")
    return out


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--points", type=int, default=120)
    parser.add_argument("--jobs", type=int, default=max(1, min(2, os.cpu_count() or 1)))
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--json", type=Path)
    parser.add_argument("--sweeps", nargs="+", metavar="NAME=SHARE", help="draw from these sweeps instead")
    args = parser.parse_args(argv)
    sources = _sources(parser, args.sweeps) if args.sweeps else SOURCES

    from foilsweep.sweep.points import warm_up

    warm_up({"base": "fixed"})
    warm_up({"base": "free"})
    jobs = draw(args.points, args.seed, sources)
    print(f"{len(jobs)} points from {', '.join(sources)}; {args.jobs} processes", flush=True)
    start = time.perf_counter()
    rows = []
    with ProcessPoolExecutor(args.jobs) as pool:
        for i, row in enumerate(pool.map(check, jobs), 1):
            rows.append(row)
            if i % 10 == 0:
                print(f"  {i}/{len(jobs)} done, {time.perf_counter() - start:.0f} s", flush=True)
    wall = time.perf_counter() - start

    failed = [r for r in rows if "error" in r]
    ok = [r for r in rows if "error" not in r]
    differ = []
    for r in ok:
        f, s = r["full"], r["stopped"]
        same_class = (f["period"], f["symmetric"]) == (s["period"], s["symmetric"])
        worst = max(_rel(s[k], f[k]) for k in ("amplitude", "speed", "mean_power"))
        r["same_class"], r["worst_relative"] = same_class, worst
        if not same_class or worst > RTOL:
            differ.append(r)
    settled = [r for r in ok if math.isfinite(r["settled_after"])]
    run = sum(r["settled_after"] if math.isfinite(r["settled_after"]) else r["periods"] for r in ok)
    cap = sum(r["periods"] for r in ok)
    print(f"\n{len(ok)} points compared ({len(failed)} failed to run), wall {wall:.0f} s")
    share = run / cap
    print(f"settled: {len(settled)} of {len(ok)}; periods run with the stop {run:.0f} of {cap} ({share:.1%})")
    same = sum(r["same_class"] for r in ok)
    print(f"same (period, symmetric) class: {same} of {len(ok)} ({same / max(1, len(ok)):.1%})")
    within = sum(r["worst_relative"] <= RTOL for r in ok)
    print(f"amplitude, -u_bar, P_bar within {RTOL:g} relative: {within} of {len(ok)}")
    worst_settled = max((r["worst_relative"] for r in settled), default=0.0)
    print(f"largest relative difference among settled points: {worst_settled:.2e}")
    for sweep in sources:
        mine = [r for r in ok if r["sweep"] == sweep]
        stopped = [r for r in mine if math.isfinite(r["settled_after"])]
        if mine:
            mean_at = np.mean([r["settled_after"] for r in stopped]) if stopped else float("nan")
            print(
                f"  {sweep:16s} {len(mine):3d} points, {len(stopped):3d} settled "
                f"(mean stop {mean_at:.0f} of {mine[0]['periods']} periods)"
            )
    if differ:
        print("\npoints that differ (sweep, parameters, stop, class full -> stopped, worst relative):")
        for r in differ:
            f, s = r["full"], r["stopped"]
            full_class = f"P{f['period']}{'s' if f['symmetric'] else 'a'}"
            stop_class = f"P{s['period']}{'s' if s['symmetric'] else 'a'}"
            print(
                f"  {r['sweep']:16s} {r['parameters']} stop {r['settled_after']:.0f}: {full_class} -> "
                f"{stop_class}, {r['worst_relative']:.2e}, contraction {r['contraction']:.3g}"
            )
    for r in failed:
        print(f"  failed: {r['sweep']} {r['parameters']}: {r['error']}")
    if args.json:
        args.json.write_text(json.dumps(rows, indent=1, default=float))
    return 0


if __name__ == "__main__":
    sys.exit(main())
