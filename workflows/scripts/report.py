"""Write results/report.md: every figure beside the paper's claim, every fitted number beside the paper's.

Usage: report.py --claims CLAIMS.yaml --profile NAME --figures LABEL ... --fits FIT.json ... --cubes CUBE ...
--out results/report.md. Figures are linked relative to the report (figures/<label>.png).
"""

from __future__ import annotations

import argparse
import datetime as dt
import json
import math
import os
from pathlib import Path

import numpy as np
import yaml

FITTED_TABLE_HEADER = "| quantity | fitted | 95 % interval | paper | mark | note |"


def cell(text) -> str:
    """Text safe inside a markdown table cell (a literal | would split the cell)."""
    return str(text).replace("|", "\\|")


def mark(q: dict) -> str:
    """pass / differs / - (no paper value) for one fitted quantity."""
    value, paper, check = q["value"], q.get("paper"), q.get("check")
    if paper is None or check is None:
        return "-"
    if value is None or not math.isfinite(value):
        return "differs"
    tolerance = q.get("tolerance") or 0.0
    ok = {
        "within": abs(value - paper) <= tolerance,
        "within_relative": abs(value - paper) <= tolerance * abs(paper),
        "below": value < paper,
        "above": value > paper,
    }[check]
    return "pass" if ok else "differs"


def _paper_cell(q: dict) -> str:
    paper, check, tol = q.get("paper"), q.get("check"), q.get("tolerance")
    if paper is None:
        return "-"
    if check == "within":
        rule = f"{paper:.4g} +/- {tol:g}"
    elif check == "within_relative":
        rule = f"{paper:.4g} +/- {100 * tol:g} %"
    elif check == "below":
        rule = f"< {paper:.4g}"
    elif check == "above":
        rule = f"> {paper:.4g}"
    else:
        rule = f"{paper:.4g}"
    return f"{rule} ({q['paper_text']})" if q.get("paper_text") else rule


def _interval_cell(q: dict) -> str:
    interval = q.get("interval")
    if not interval or not all(math.isfinite(v) for v in interval):
        return "-"
    return f"[{interval[0]:.4g}, {interval[1]:.4g}]"


def _cube_summary(path: str) -> dict:
    import xarray as xr

    from foilsweep.analysis.cubes import status_counts

    cube = xr.open_zarr(path)
    counts = status_counts(cube)
    wall = float(np.nansum(cube["wall_time"].values)) if "wall_time" in cube else float("nan")
    return dict(
        name=Path(path).stem,
        points=int(cube["status"].size),
        converged=counts["converged"],
        failed=counts["failed"],
        protocol=cube.attrs.get("protocol", ""),
        numerics=cube.attrs.get("numerics", ""),
        wall=wall,
        settled=_settled_cell(cube),
    )


def _settled_cell(cube) -> str:
    """ "settled / judged (mean periods run)" over the converged points, "-" for a cube without the flag."""
    from foilsweep.analysis.cubes import settled_summary

    summary = settled_summary(cube)
    if summary is None:
        return "-"
    return f"{summary['settled']} / {summary['judged']} ({summary['mean_periods_run']:.0f} periods)"


def _job_seconds(paths: list[str]) -> dict[str, tuple[float, float]]:
    """Wall and CPU seconds of each job from snakemake benchmark files (name = file stem)."""
    out = {}
    for path in paths:
        rows = Path(path).read_text().splitlines()
        if len(rows) < 2:
            continue
        header, last = rows[0].split("\t"), rows[-1].split("\t")
        record = dict(zip(header, last, strict=False))
        out[Path(path).stem] = (float(record.get("s", "nan")), float(record.get("cpu_time", "nan")))
    return out


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--claims", required=True)
    parser.add_argument("--profile", required=True)
    parser.add_argument("--figures", nargs="+", required=True)
    parser.add_argument(
        "--left-out", nargs="*", default=[], help="figures of the paper this report does not cover"
    )
    parser.add_argument("--fits", nargs="*", default=[])
    parser.add_argument("--cubes", nargs="*", default=[])
    parser.add_argument(
        "--benchmarks", nargs="*", default=[], help="snakemake benchmark TSVs of the cube jobs"
    )
    parser.add_argument("--out", required=True)
    args = parser.parse_args(argv)
    with open(args.claims) as handle:
        claims = yaml.safe_load(handle)
    out = Path(args.out)
    now = dt.datetime.now(dt.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    lines = [
        "# foilsweep: reproduction report",
        "",
        f"Profile **{args.profile}**, written {now}. Each figure is shown beside what the paper says it"
        " shows; each fitted number beside the paper's value, marked *pass* or *differs* by the stated"
        " comparison."
        " Nothing is tuned to reach the paper's numbers.",
        "",
    ]
    if args.left_out:
        lines += [
            f"**This report covers {len(args.figures)} of {len(args.figures) + len(args.left_out)} figures.**"
            f" Not in it: {', '.join(args.left_out)} (not selected in the workflow config's `figures`, e.g."
            " because their sweeps had not finished when this report was written).",
            "",
        ]
    lines += [
        "## Fitted numbers",
        "",
    ]
    for path in args.fits:
        with open(path) as handle:
            record = json.load(handle)
        lines += [f"### {record['fit']}", ""]
        for name, protocol in record.get("protocol", {}).items():
            lines.append(f"- cube `{record['cubes'][name]}`: {protocol}; numerics {record['numerics'][name]}")
        lines += ["", FITTED_TABLE_HEADER, "|---|---|---|---|---|---|"]
        for q in record["quantities"]:
            lines.append(
                f"| {cell(q['label'])} (`{q['key']}`) | {q['value']:.4g} | {_interval_cell(q)} | "
                f"{cell(_paper_cell(q))} | {mark(q)} | {cell(q.get('note') or '')} |"
            )
        lines.append("")
    lines += ["## Figures", ""]
    for label in args.figures:
        claim = claims.get(label, {})
        image = os.path.relpath(Path(out.parent, "figures", f"{label}.png"), out.parent)
        lines += [
            f"### {claim.get('title', label)}",
            "",
            "| ours | the paper |",
            "|---|---|",
            f"| ![{label}]({image}) | **Panels:** {claim.get('panels', '')}"
            f"<br>**Case:** {claim.get('case', '')}"
            f"<br>**Paper:** {' '.join(str(claim.get('claim', '')).split())} |",
            "",
            f"PDF: [{label}.pdf]({image[:-4]}.pdf)",
            "",
        ]
    if args.cubes:
        jobs = _job_seconds(args.benchmarks)
        lines += [
            "## Cubes behind the figures",
            "",
            "| cube | points | converged | failed | settled / judged (mean periods run) "
            "| simulation s (sum over points) | job wall s | protocol |",
            "|---|---|---|---|---|---|---|---|",
        ]
        total = 0.0
        for path in args.cubes:
            c = _cube_summary(path)
            total += c["wall"] if math.isfinite(c["wall"]) else 0.0
            wall = jobs.get(c["name"], (float("nan"), float("nan")))[0]
            lines.append(
                f"| {c['name']} | {c['points']} | {c['converged']} | {c['failed']} | {c['settled']} | "
                f"{c['wall']:.1f} | "
                f"{wall:.1f} | {c['protocol']} |"
            )
        job_total = sum(v[0] for v in jobs.values() if math.isfinite(v[0]))
        lines += [
            "",
            f"Simulation time summed over all points: {total:.1f} single-core s; the sweep jobs' wall times"
            f" summed: {job_total:.1f} s (jobs run side by side up to --cores).",
            "",
        ]
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text("\n".join(lines))
    print(out)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
