"""Protocol study: which start, sticking treatment and numerics give the paper's A = 0.3, mu = 1 band.

Fixed base, A = 0.3, mu = 1 (fig:periodorbit, fig:FreqMu1A0.3). Every point is classified as the paper
does: after 200 periods, over the last 50 (``analysis.periodicity``, rtol 1e-3, max period 20). Studies:

  rest          from rest, default numerics, the paper's ten B plus the window B = 0.4925, 0.49, 0.4875
  curvature     small asymmetric initial curvature kappa0 = c (1 - s)^2, c = +-1e-3, +-1e-2
  continuation  B stepped down from 0.6 and up from the lowest B that runs from rest, each point continued
                (``restart=`` with the new B) for 200 periods; also downward at friction_eps 1e-4 and 1e-2
  eps           from rest, friction_eps 1e-4 ... 3e-2 and the exact law 0
  numerics      from rest, (n, steps per period) = (128, 400), (64, 800), (128, 800)
  refine        the downward continuation through the window 0.5 ... 0.48 at (128, 800) and (64, 800)
  length        from rest, the classification after 200, 400 and 600 periods (window always the last 50)
  scan          from rest, B every 0.005 in [0.38, 0.5] and every 0.01 in [0.3, 0.37]: is the band shifted?
  long          the nearly periodic scan points run 600 periods, window 100, periods up to 50
  longrefine    the B = 0.37 run of 'long' at (128, 400) and (64, 800)

Each run prints: the classification (period, symmetric, mismatch), the symmetry mismatch of the half-period
map y -> -y(t + 1/2) for N = 1 ("sym1": 0 for a symmetric P1, O(1) for a one-sided state), the mean free-end
y over the window (its sign is the side of an asymmetric state), A_v, the steps where the regularisation
acted (whole run and the fraction in the window), subdivided substeps, wall time, and how a failed run
failed. Runs go in 25-period segments (``restart=``, seamless) so that a run can be stopped after
``--max-wall`` seconds. Records are appended to JSON lines under ``--out`` (default /tmp/protocol_band),
nothing is written into the repository; ``--report`` reprints the tables from those files.

Run:  .venv/bin/python benchmarks/protocol_band.py [--study rest,curvature,...|all] [--quick] [--report]
"""

from __future__ import annotations

import argparse
import json
import math
import pathlib
import time

import numpy as np
import xarray as xr

import foilsweep
from foilsweep import analysis

A, MU = 0.3, 1.0
B_PAPER = [0.6, 0.5, 0.48, 0.45, 0.4, 0.35, 0.33, 0.31, 0.3, 0.2]
PAPER_STATE = {
    0.6: "sym P1", 0.5: "asym P1", 0.48: "asym P13", 0.45: "asym P10", 0.4: "asym P5",
    0.35: "sym P1", 0.33: "sym P3", 0.31: "non-periodic", 0.3: "sym P9", 0.2: "non-periodic",
}  # fmt: skip
B_WINDOW = [0.4925, 0.49, 0.4875]
B_BAND = [0.5, 0.49, 0.48, 0.45, 0.4, 0.35, 0.33]
B_CONT = [0.6, 0.55, 0.5, 0.4925, 0.49, 0.4875, 0.48, 0.45, 0.4, 0.35, 0.33, 0.31, 0.3, 0.2]
DEFAULT = dict(n=64, steps_per_period=400, friction_eps=1e-3)
SEGMENT = 25
STUDIES = [
    "rest",
    "curvature",
    "continuation",
    "eps",
    "numerics",
    "refine",
    "length",
    "scan",
    "long",
    "longrefine",
]
B_SCAN = [round(0.38 + 0.005 * k, 4) for k in range(25)] + [round(0.30 + 0.01 * k, 4) for k in range(8)]
LENGTH_MARKS = [200, 400, 600]


def classify(ds: xr.Dataset, window: float, max_period: int = 20) -> dict:
    per = analysis.periodicity(ds, periods=window, max_period=max_period)
    sym1 = float(np.nanmin(analysis.symmetry_mismatch(ds, 1, periods=window)))
    # the same over the two halves of the window: a decaying asymmetry shrinks from the first to the second
    t_end = float(ds.t[-1])
    first = ds.sel(t=slice(None, t_end - window / 2 + 1e-9))
    sym1_first = float(np.nanmin(analysis.symmetry_mismatch(first, 1, periods=window / 2)))
    sym1_second = float(np.nanmin(analysis.symmetry_mismatch(ds, 1, periods=window / 2)))
    va = analysis.vibration_amplitude(ds, periods=window)
    mism = analysis.return_mismatch(ds, periods=window, max_period=max_period)
    tip = analysis.trailing(ds, window).y.isel(s=-1).values
    paper_N = {str(N): float(mism[N - 1]) for N in (1, 3, 5, 9, 10, 13) if N <= mism.size}
    return dict(period=per.period, symmetric=per.symmetric, mismatch=per.mismatch, sym1=sym1, mism_N=paper_N,
                best_N=int(np.nanargmin(mism)) + 1, A_v=va.amplitude, sym1_first=sym1_first,
                sym1_second=sym1_second,
                tip_mean=float(np.mean(tip)))  # fmt: skip


def run(B, periods, window, max_wall, *, restart=None, kappa0=None, n=64, steps_per_period=400,
        friction_eps=1e-3, max_period=20):  # fmt: skip
    """One point in SEGMENT-period pieces. Returns (record, last dataset or None)."""
    t0 = time.perf_counter()
    rec = dict(B=B, n=n, spp=steps_per_period, eps=friction_eps, periods=periods, regularised=0, substeps=0)
    segs: list[xr.Dataset] = []
    done, prev = 0.0, restart
    try:
        while done < periods - 1e-9:
            p = min(SEGMENT, periods - done)
            if prev is None:
                ds = foilsweep.simulate(A=A, B=B, mu_t=MU, periods=p, n=n, steps_per_period=steps_per_period,
                                        friction_eps=friction_eps, kappa0=kappa0)  # fmt: skip
            else:
                ds = foilsweep.simulate(restart=prev, A=A, B=B, mu_t=MU, periods=p,
                                        friction_eps=friction_eps)  # fmt: skip
            rec["regularised"] += int(ds.regularised.sum())
            rec["substeps"] += int(ds.substeps.sum())
            segs.append(ds)
            prev = ds
            done += p
            kept = sum(float(s.t[-1] - s.t[0]) for s in segs[1:])
            while len(segs) > 1 and kept > window + 1:
                segs.pop(0)
                kept = sum(float(s.t[-1] - s.t[0]) for s in segs[1:])
            if time.perf_counter() - t0 > max_wall and done < periods - 1e-9:
                rec.update(status=f"stopped at t={float(ds.t[-1]):.1f} (wall > {max_wall:.0f} s)")
                rec["wall"] = time.perf_counter() - t0
                return rec, None
    except foilsweep.ConvergenceError as err:
        rec.update(status=f"ConvergenceError at t={err.t:.2f}", wall=time.perf_counter() - t0)
        return rec, None
    whole = xr.concat(segs, "t", data_vars="minimal", coords="minimal", compat="override") \
        if len(segs) > 1 else segs[0]  # fmt: skip
    w = analysis.trailing(whole, window)
    in_window = int(w.regularised.sum())
    rec.update(classify(whole, window, max_period), status="ok", wall=time.perf_counter() - t0,
               regularised_window_fraction=in_window / (window * steps_per_period))  # fmt: skip
    return rec, segs[-1]


def label(rec: dict) -> str:
    if rec["status"] != "ok":
        return "failed"
    if rec["period"] == 0:
        return "non-periodic"
    return f"{'sym' if rec['symmetric'] else 'asym'} P{rec['period']}"


HEADER = (f"{'study':<14} {'start':<16} {'B':>6} {'n':>4} {'spp':>4} {'eps':>7} {'state':<13} {'paper':<13} "
          f"{'mismatch':>9} {'sym1':>8} {'sym1 1st':>8} {'sym1 2nd':>8} {'bestN':>5} "
          f"{'tip mean':>9} {'A_v':>7} {'reg steps':>9} {'reg win':>7} {'substeps':>8} "
          f"{'wall s':>7}  status")  # fmt: skip


def line(rec: dict) -> str:
    paper = PAPER_STATE.get(rec["B"], "-")
    if rec["status"] != "ok":
        nums = f"{'':>9} {'':>8} {'':>8} {'':>8} {'':>5} {'':>9} {'':>7}"
        win = f"{'':>7}"
    else:
        nums = (f"{rec['mismatch']:>9.2e} {rec['sym1']:>8.2e} {rec['sym1_first']:>8.2e} "
                f"{rec['sym1_second']:>8.2e} {rec['best_N']:>5d} {rec['tip_mean']:>+9.4f} "
                f"{rec['A_v']:>7.4f}")  # fmt: skip
        win = f"{rec['regularised_window_fraction']:>7.3f}"
    return (f"{rec['study']:<14} {rec['start']:<16} {rec['B']:>6.4g} {rec['n']:>4d} {rec['spp']:>4d} "
            f"{rec['eps']:>7.0e} {label(rec):<13} {paper:<13} {nums} {rec['regularised']:>9d} {win} "
            f"{rec['substeps']:>8d} {rec['wall']:>7.1f}  {rec['status']}")  # fmt: skip


class Log:
    def __init__(self, out: pathlib.Path, study: str):
        out.mkdir(parents=True, exist_ok=True)
        self.path = out / f"{study}.jsonl"
        self.path.write_text("")

    def add(self, rec: dict) -> None:
        with self.path.open("a") as f:
            f.write(json.dumps(rec) + "\n")
        print(line(rec), flush=True)


def study_rest(log, args):
    for B in B_PAPER + B_WINDOW if not args.quick else [0.6, 0.5, 0.49]:
        rec, _ = run(B, args.periods, args.window, args.max_wall, **DEFAULT)
        log.add(dict(rec, study="rest", start="rest"))


def study_curvature(log, args):
    Bs = B_BAND if not args.quick else [0.5, 0.49]
    for c in (1e-3, -1e-3, 1e-2, -1e-2):
        for B in Bs:
            rec, _ = run(B, args.periods, args.window, args.max_wall, kappa0=lambda s, c=c: c * (1 - s) ** 2,
                         **DEFAULT)  # fmt: skip
            log.add(dict(rec, study="curvature", start=f"kappa0 {c:+.0e}"))


def continuation(log, args, Bs, direction, name, **numerics):
    prev = None
    for B in Bs:
        rec, ds = run(B, args.periods, args.window, args.max_wall, restart=prev, **numerics)
        start = "rest" if prev is None else f"cont {direction} {prev.attrs['B']:.4g}"
        log.add(dict(rec, study=name, start=start))
        if ds is not None:
            prev = ds
        elif prev is None:
            continue  # the first point failed from rest: try to start from the next one


def study_continuation(log, args):
    down = B_CONT if not args.quick else [0.6, 0.5, 0.49]
    continuation(log, args, down, "down", "continuation", **DEFAULT)
    continuation(log, args, down[::-1], "up", "continuation", **DEFAULT)
    if not args.quick:
        for eps in (1e-4, 1e-2):
            continuation(log, args, down[: down.index(0.33) + 1], "down", "continuation",
                         **dict(DEFAULT, friction_eps=eps))  # fmt: skip


def study_eps(log, args):
    epss = (1e-4, 3e-4, 3e-3, 1e-2, 3e-2, 0.0) if not args.quick else (1e-2, 0.0)
    for eps in epss:
        for B in B_BAND if not args.quick else [0.5]:
            rec, _ = run(B, args.periods, args.window, args.max_wall, **dict(DEFAULT, friction_eps=eps))
            log.add(dict(rec, study="eps", start="rest"))


def study_numerics(log, args):
    Bs = [0.6, 0.5, *B_WINDOW, 0.48, 0.45, 0.4, 0.35, 0.33] if not args.quick else [0.5]
    for n, spp in ((128, 400), (64, 800), (128, 800)):
        for B in Bs:
            rec, _ = run(B, args.periods, args.window, args.max_wall, n=n, steps_per_period=spp)
            log.add(dict(rec, study="numerics", start="rest"))


def study_refine(log, args):
    chain = [0.6, 0.55, 0.5, 0.4925, 0.49, 0.4875, 0.48] if not args.quick else [0.6, 0.5, 0.49]
    for n, spp in ((64, 800), (128, 800)):
        continuation(log, args, chain, "down", "refine", n=n, steps_per_period=spp, friction_eps=1e-3)


def study_length(log, args):
    """Does the classification after 200 periods hold after 400 and 600? (from rest, default numerics)"""
    marks = LENGTH_MARKS if not args.quick else [60, 90]
    for B in [0.5, 0.49, 0.48, 0.45, 0.4, 0.35, 0.33, 0.3] if not args.quick else [0.49]:
        prev, done = None, 0.0
        for T in marks:
            rec, ds = run(B, T - done, args.window, args.max_wall, restart=prev, **DEFAULT)
            rec["periods"] = T
            log.add(dict(rec, study="length", start="rest" if prev is None else f"rest, to t={T}"))
            if ds is None:
                break
            prev, done = ds, T


def study_scan(log, args):
    """Is the band only shifted in B? From rest, default numerics, a finer B grid (B_SCAN)."""
    for B in B_SCAN if not args.quick else [0.485, 0.495]:
        rec, _ = run(B, args.periods, args.window, args.max_wall, **DEFAULT)
        log.add(dict(rec, study="scan", start="rest"))


def study_long(log, args):
    """Nearly periodic states of the scan: 600 periods, window 100, periods up to 50."""
    for B in [0.47, 0.455, 0.41, 0.38, 0.37] if not args.quick else [0.47]:
        T = 600 if not args.quick else 120
        rec, _ = run(B, T, 2 * args.window, args.max_wall, max_period=50, **DEFAULT)
        log.add(dict(rec, study="long", start="rest, window 100"))


def study_longrefine(log, args):
    """The symmetric P5 that study 'long' finds at B = 0.37, at (128, 400) and (64, 800)."""
    for n, spp in ((128, 400), (64, 800)):
        T = 600 if not args.quick else 120
        rec, _ = run(0.37, T, 2 * args.window, args.max_wall, max_period=50, n=n, steps_per_period=spp)
        log.add(dict(rec, study="longrefine", start="rest, window 100"))


def length_table(out: pathlib.Path) -> None:
    path = out / "length.jsonl"
    if not path.exists():
        return
    print("\nlength study: return mismatch max|P_(k+N) - P_k| over the last 50 periods at t = 200, 400, 600")
    Ns = ("1", "3", "5", "9", "10", "13")
    print(f"{'B':>6} {'t':>5} {'state':<13} " + " ".join(f"{'N=' + N:>9}" for N in Ns))
    for text in path.read_text().splitlines():
        r = json.loads(text)
        if r["status"] != "ok":
            print(f"{r['B']:>6.4g} {r['periods']:>5g} {'failed':<13} {r['status']}")
            continue
        cells = " ".join(f"{r['mism_N'].get(N, float('nan')):>9.2e}" for N in Ns)
        print(f"{r['B']:>6.4g} {r['periods']:>5g} {label(r):<13} {cells}")


def report(out: pathlib.Path, studies) -> None:
    print(HEADER)
    for study in studies:
        path = out / f"{study}.jsonl"
        if path.exists():
            for text in path.read_text().splitlines():
                print(line(json.loads(text)))
    if "length" in studies:
        length_table(out)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--study", default="all", help="comma-separated: " + ",".join(STUDIES) + " or all")
    ap.add_argument("--periods", type=float, default=200.0, help="run length per point (paper: 200)")
    ap.add_argument("--window", type=float, default=50.0, help="classification window (paper: 50)")
    ap.add_argument("--max-wall", type=float, default=120.0, help="stop a single run after this many s")
    ap.add_argument("--quick", action="store_true", help="a few points per study, 60 periods, window 30")
    ap.add_argument("--out", type=pathlib.Path, default=pathlib.Path("/tmp/protocol_band"))
    ap.add_argument("--report", action="store_true", help="reprint the tables from --out, run nothing")
    args = ap.parse_args()
    studies = STUDIES if args.study == "all" else args.study.split(",")
    for s in studies:
        if s not in STUDIES:
            ap.error(f"unknown study {s!r}")
    if args.quick:
        args.periods, args.window = min(args.periods, 60.0), min(args.window, 30.0)
        args.out = args.out.with_name(args.out.name + "_quick")
    if args.report:
        report(args.out, studies)
        return
    print(f"A = {A}, mu = {MU}, {args.periods:g} periods, window {args.window:g}, foilsweep "
          f"{foilsweep.__version__}; paper states in the 'paper' column")  # fmt: skip
    print(HEADER, flush=True)
    t0 = time.perf_counter()
    for s in studies:
        globals()[f"study_{s}"](Log(args.out, s), args)
    if "length" in studies:
        length_table(args.out)
    print(f"total wall {time.perf_counter() - t0:.0f} s ({math.ceil((time.perf_counter() - t0) / 60)} min)")


if __name__ == "__main__":
    main()
