"""Protocol study: how the fitted mu_t exponents of -ū and P̄ depend on run length and on the mu_t range.

Free locomotion, A = 0.1, mu_f = 0.01, B in {1, 5, 10, 100} (fig:mutscaling; paper: -ū ∝ mu_t^(1/4),
P̄ ∝ mu_t^(5/12)). Each (B, mu_t) on the grid mu_t = 10^(k/4), k = 0..12 (the repo's mut_scaling sweep) is
run from rest for 300 periods at n = 64, 400 steps a period, in restarted segments ending at
T = 20, 50, 100, 200, 300; at each T, -ū and P̄ are the means over the last 10 periods (``mean_speed``,
``mean_power``) and the per-period values of the whole run are kept (``per_period``). Then:

  settling      -ū and P̄ against T, their drift per period over the last 10 periods and ``settledness``
  exponents     ``fit_power_law`` of -ū and P̄ against mu_t for each B, T and mu_t range, with the 95 %
                interval and whether it covers 1/4 and 5/12
  local         local log-log slopes between consecutive half-decade points at T = 300
  resolution    the same fits for one protocol (T = 100, window 10, mu_t in [10, 1000] by half decades) at
                n = 64 and n = 128 (400 steps a period)

Records go to JSON lines under ``--out`` (default /tmp/protocol_scaling), nothing into the repository;
``--report`` reprints the tables from them.

Run:  .venv/bin/python benchmarks/protocol_scaling.py [--quick] [--report] [--skip-resolution]
"""

from __future__ import annotations

import argparse
import json
import pathlib
import time

import numpy as np

import foilsweep
from foilsweep import analysis

A, MU_F = 0.1, 0.01
BS = [1.0, 5.0, 10.0, 100.0]
MU_T = [10 ** (k / 4) for k in range(13)]
MARKS = [20, 50, 100, 200, 300]
WINDOW = 10.0
RANGES = [(1.0, 100.0), (10.0, 100.0), (10.0, 1000.0), (1.0, 1000.0), (100.0, 1000.0)]
RESOLUTION = dict(T=100, range=(10.0, 1000.0), mu_t=[10 ** (k / 4) for k in (4, 6, 8, 10, 12)])
PAPER = analysis.PAPER_SCALING


def quarter(mu_t: float) -> int:
    """k with mu_t = 10^(k/4) (the grid index)."""
    return round(4 * np.log10(mu_t))


def run(B, mu_t, marks, n, max_wall):
    """One free run from rest with measurements at each mark. Returns a JSON-able record."""
    t0 = time.perf_counter()
    rec = dict(B=B, mu_t=mu_t, n=n, spp=400, marks={}, speed_pp=[], power_pp=[], regularised=0, substeps=0,
               status="ok")  # fmt: skip
    prev, done = None, 0
    for T in marks:
        p = T - done
        try:
            if prev is None:
                ds = foilsweep.simulate(A=A, B=B, mu_t=mu_t, mu_f=MU_F, base="free", periods=p, n=n)
            else:
                ds = foilsweep.simulate(restart=prev, periods=p)
        except foilsweep.ConvergenceError as err:
            rec["status"] = f"ConvergenceError at t={err.t:.2f}"
            break
        rec["regularised"] += int(ds.regularised.sum())
        rec["substeps"] += int(ds.substeps.sum())
        rec["speed_pp"] += [float(v) for v in analysis.per_period(ds, "speed", periods=p).values]
        rec["power_pp"] += [float(v) for v in analysis.per_period(ds, "power", periods=p).values]
        u, P = analysis.mean_speed(ds, periods=WINDOW), analysis.mean_power(ds, periods=WINDOW)
        st = analysis.settledness(ds, periods=WINDOW)
        rec["marks"][str(T)] = dict(speed=-u.value, speed_drift=-u.drift, power=P.value, power_drift=P.drift,
                                    settled=st.steady, speed_rel_drift=st.speed, power_rel_drift=st.power,
                                    wall=time.perf_counter() - t0)  # fmt: skip
        prev, done = ds, T
        if time.perf_counter() - t0 > max_wall and T != marks[-1]:
            rec["status"] = f"stopped at t={T} (wall > {max_wall:.0f} s)"
            break
    rec["wall"] = time.perf_counter() - t0
    return rec


def table_runs(recs):
    print(f"{'B':>5} {'mu_t':>7} {'n':>4} {'-u@end':>8} {'P@end':>8} {'reg':>6} {'subst':>6} "
          f"{'wall s':>7}  status")  # fmt: skip
    for r in recs:
        last = r["marks"].get(str(max(int(k) for k in r["marks"]))) if r["marks"] else None
        u = f"{last['speed']:>8.4f} {last['power']:>8.4f}" if last else f"{'':>8} {'':>8}"
        print(f"{r['B']:>5g} {r['mu_t']:>7.3g} {r['n']:>4d} {u} {r['regularised']:>6d} {r['substeps']:>6d} "
              f"{r['wall']:>7.1f}  {r['status']}")  # fmt: skip


def table_settling(recs, marks):
    print("\n-u and P (means of the last 10 periods) at run length T; 'rel drift/period' at the last T is")
    print("the drift of the one-period means over those 10 periods divided by the mean; '+% 2nd half' is")
    print("the rise from the 10 periods before mid-run to the last 10")
    head = " ".join(f"{'T=' + str(T):>8}" for T in marks)
    print("'steady10' is analysis.settledness over the last 10 periods (rtol 1e-2); 'drift100' the relative")
    print("drift per period of the last 100 one-period values (analysis.drift_per_period), 'steady100'")
    print("whether it changes by less than 1 % across those 100 periods")
    print(f"{'B':>5} {'mu_t':>7} {'qty':>5} {head} {'rel drift/period':>16} {'+% 2nd half':>11} "
          f"{'steady10':>8} {'drift100':>9} {'steady100':>9}")  # fmt: skip
    for r in recs:
        if quarter(r["mu_t"]) % 4:  # whole decades only
            continue
        for q, key in (("-u", "speed"), ("P", "power")):
            vals = " ".join(f"{r['marks'][str(T)][key]:>8.4f}" if str(T) in r["marks"] else f"{'':>8}"
                            for T in marks)  # fmt: skip
            Tl = str(max(int(k) for k in r["marks"]))
            m = r["marks"][Tl]
            rel = m[key + "_drift"] / m[key]
            pp = np.asarray(r[key + "_pp"])
            half = pp.size // 2
            rise = 100 * (np.mean(pp[-10:]) - np.mean(pp[half - 10 : half])) / np.mean(pp[-10:])
            last = pp[-100:]
            d100 = analysis.drift_per_period(last) / np.mean(last)
            print(f"{r['B']:>5g} {r['mu_t']:>7.3g} {q:>5} {vals} {rel:>16.2e} {rise:>11.1f} "
                  f"{str(m['settled']):>8} {d100:>9.2e} "
                  f"{str(bool(abs(d100) * last.size < 1e-2)):>9}")  # fmt: skip


def fits(recs, T, mu_range, key):
    out = {}
    for B in BS:
        rows = [r for r in recs if r["B"] == B and str(T) in r["marks"]]
        x = np.array([r["mu_t"] for r in rows])
        y = np.array([r["marks"][str(T)][key] for r in rows])
        try:
            out[B] = analysis.fit_power_law(x, y, x_range=(mu_range[0] * 0.999, mu_range[1] * 1.001))
        except ValueError:
            out[B] = None
    return out


def fmt_fit(f, ref):
    if f is None:
        return f"{'-':>27}"
    mark = "*" if f.covers(ref) else " "
    return f"{f.exponent:>6.3f} [{f.interval[0]:>6.3f},{f.interval[1]:>6.3f}]{mark} n={f.n:<2d}"


def table_exponents(recs, marks, ranges):
    for key, name in (("speed", "-u"), ("power", "P")):
        ref = PAPER[key]
        print(
            f"\nexponent of {name} vs mu_t (95 % interval; * = covers the paper's {ref:.4g}), "
            "window the last 10 periods of a run of T periods"
        )
        print(f"{'mu_t range':>12} {'T':>4} " + " ".join(f"{'B=' + format(B, 'g'):>29}" for B in BS))
        for rg in ranges:
            for T in marks:
                f = fits(recs, T, rg, key)
                cells = " ".join(f"{fmt_fit(f[B], ref):>29}" for B in BS)
                print(f"{f'[{rg[0]:g},{rg[1]:g}]':>12} {T:>4d} {cells}")


def table_local(recs, T):
    print(f"\nlocal exponents d log y / d log mu_t between half-decade points at T = {T}")
    for key, name in (("speed", "-u"), ("power", "P")):
        for B in BS:
            rows = [r for r in recs if r["B"] == B and str(T) in r["marks"] and quarter(r["mu_t"]) % 2 == 0]
            x = np.array([r["mu_t"] for r in rows])
            y = np.array([r["marks"][str(T)][key] for r in rows])
            if x.size < 2:
                continue
            xm, sl = analysis.local_exponents(x, y)
            cells = " ".join(f"{m:>6.3g}:{s:>6.3f}" for m, s in zip(xm, sl, strict=True))
            print(f"{name:>3} B={B:<5g} {cells}")


def table_resolution(r64, r128):
    T, rg = RESOLUTION["T"], RESOLUTION["range"]
    print(
        f"\nresolution check: T = {T}, window 10, mu_t in [{rg[0]:g}, {rg[1]:g}] by half decades, "
        "400 steps/period"
    )
    print(f"{'qty':>4} {'n':>4} " + " ".join(f"{'B=' + format(B, 'g'):>29}" for B in BS))
    for key, name in (("speed", "-u"), ("power", "P")):
        for n, recs in ((64, r64), (128, r128)):
            sub = [r for r in recs if any(abs(r["mu_t"] - m) < 1e-9 * m for m in RESOLUTION["mu_t"])]
            f = fits(sub, T, rg, key)
            print(f"{name:>4} {n:>4d} " + " ".join(f"{fmt_fit(f[B], PAPER[key]):>29}" for B in BS))
    print(f"\n{'B':>5} {'mu_t':>7} {'-u n=64':>8} {'-u n=128':>8} {'rel diff':>8} {'P n=64':>8} "
          f"{'P n=128':>8} {'rel diff':>8}")  # fmt: skip
    for r in r128:
        match = [q for q in r64 if q["B"] == r["B"] and abs(q["mu_t"] - r["mu_t"]) < 1e-9 * r["mu_t"]]
        if not match or str(T) not in r["marks"] or str(T) not in match[0]["marks"]:
            continue
        a, b = match[0]["marks"][str(T)], r["marks"][str(T)]
        print(f"{r['B']:>5g} {r['mu_t']:>7.3g} {a['speed']:>8.4f} {b['speed']:>8.4f} "
              f"{(a['speed'] - b['speed']) / b['speed']:>8.1e} {a['power']:>8.4f} {b['power']:>8.4f} "
              f"{(a['power'] - b['power']) / b['power']:>8.1e}")  # fmt: skip


def load(path: pathlib.Path):
    return [json.loads(t) for t in path.read_text().splitlines()] if path.exists() else []


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="B = 10 only, mu_t = 1, 10, 100, 1000, T <= 50")
    ap.add_argument("--report", action="store_true", help="reprint the tables from --out, run nothing")
    ap.add_argument("--skip-resolution", action="store_true", help="no n = 128 runs")
    ap.add_argument("--max-wall", type=float, default=120.0, help="stop a single run after this many s")
    ap.add_argument("--out", type=pathlib.Path, default=pathlib.Path("/tmp/protocol_scaling"))
    args = ap.parse_args()
    global BS, MU_T
    marks = MARKS
    if args.quick:
        BS, MU_T, marks = [10.0], [1.0, 10.0, 100.0, 1000.0], [20, 50]
        RESOLUTION.update(T=50, mu_t=[10.0, 100.0, 1000.0])
        args.out = args.out.with_name(args.out.name + "_quick")
    args.out.mkdir(parents=True, exist_ok=True)
    p64, p128 = args.out / "n64.jsonl", args.out / "n128.jsonl"
    t0 = time.perf_counter()
    if not args.report:
        print(
            f"A = {A}, mu_f = {MU_F}, free base, window {WINDOW:g} periods, foilsweep {foilsweep.__version__}"
        )
        for path, n, mus, mk in ((p64, 64, MU_T, marks), (p128, 128, RESOLUTION["mu_t"], None)):
            if n == 128 and args.skip_resolution:
                continue
            mk = mk or [T for T in marks if T <= RESOLUTION["T"]]
            path.write_text("")
            for B in BS:
                for mu_t in mus:
                    rec = run(B, mu_t, mk, n, args.max_wall)
                    with path.open("a") as f:
                        f.write(json.dumps(rec) + "\n")
                    last = rec["marks"].get(str(mk[-1]), {})
                    print(f"n={n} B={B:g} mu_t={mu_t:.3g}: -u={last.get('speed', float('nan')):.4f} "
                          f"P={last.get('power', float('nan')):.4f} wall {rec['wall']:.1f} s {rec['status']}",
                          flush=True)  # fmt: skip
    r64 = load(p64)
    r128 = [] if args.skip_resolution else load(p128)
    print()
    table_runs(r64 + r128)
    table_settling(r64, marks)
    table_exponents(r64, marks, RANGES if not args.quick else [(1.0, 1000.0), (10.0, 1000.0)])
    table_local(r64, marks[-1])
    if r128:
        table_resolution(r64, r128)
    if not args.report:
        print(f"\ntotal wall {time.perf_counter() - t0:.0f} s")


if __name__ == "__main__":
    main()
