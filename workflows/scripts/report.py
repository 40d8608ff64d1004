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

    cube = xr.open_zarr(path, chunks=None)  # read whole: a dask graph costs more than the reads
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
        coarse=_coarse_cell(cube),
    )


def _coarse_cell(cube) -> str:
    """Converged points not resolved at the cube's n (analysis.cubes.under_resolved), "-" for a cube made
    before max_turning existed."""
    from foilsweep.analysis.cubes import under_resolved

    mask = under_resolved(cube)
    return "-" if mask is None else str(int(mask.values.sum()))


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


BEYOND_FIGURES = ("pinnedscaling", "pitchmap", "pinnedresonance")


def _q(record: dict, key: str) -> float:
    for q in record["quantities"]:
        if q["key"] == key:
            return q["value"] if q["value"] is not None else math.nan
    return math.nan


def _exp(record: dict, key: str) -> str:
    """ "0.25 [0.2, 0.3]" for a fitted exponent, "n/a" where the fit had too few points."""
    for q in record["quantities"]:
        if q["key"] == key and q["value"] is not None and math.isfinite(q["value"]):
            return f"{q['value']:.2f} {_interval_cell(q)}"
    return "n/a"


def _middles(record: dict, prefix: str, suffix: str, name: str) -> list[str]:
    """The ``name<value>`` parts of the keys ``prefix + name<value> + suffix`` (values may hold dots, e.g.
    A0.01), sorted by value."""
    found = {
        q["key"][len(prefix) : -len(suffix)]
        for q in record["quantities"]
        if q["key"].startswith(prefix + name) and q["key"].endswith(suffix)
    }
    return sorted(found, key=lambda k: float(k[len(name) :]))


def beyond_the_paper(record: dict, figures: list[str]) -> list[str]:
    """The paper's closing hypothesis answered from the leading_edge fit: does the pinned edge change the
    scalings, and which leading-edge motion is the most efficient at large mu_t. Every number is read from
    the fit; the wording follows the numbers' signs, not a conclusion written in advance."""
    lines = ["## Beyond the paper: the leading edge", ""]
    b_keys = _middles(record, "edges.", ".efficiency_ratio", "B")
    ratios = {b: _q(record, f"edges.{b}.efficiency_ratio") for b in b_keys}
    parts = []
    for b in b_keys:
        c, p = (f"edges.{edge}.settled.{b}" for edge in ("clamped", "pinned"))
        parts.append(
            f"at B = {b[1:]} the clamped foil's -u and P grow as mu_t^{_exp(record, c + '.speed_exponent')}"
            f" and mu_t^{_exp(record, c + '.power_exponent')}, the pinned foil's as"
            f" mu_t^{_exp(record, p + '.speed_exponent')} and mu_t^{_exp(record, p + '.power_exponent')}"
        )
    if parts:
        lines.append(
            "**Does a pinned (torque-free) leading edge change the scalings?** On settled runs over"
            f" mu_t >= {float(record.get('options', {}).get('edge_mu_t_min', 100)):g}: "
            + "; ".join(parts)
            + "."
        )
    finite = {b: r for b, r in ratios.items() if math.isfinite(r)}
    if finite:
        words = ", ".join(f"{r:.2f} x at B = {b[1:]}" for b, r in finite.items())  # b = "B<value>"
        verdict = (
            "more"
            if all(r > 1 for r in finite.values())
            else "less"
            if all(r < 1 for r in finite.values())
            else "not uniformly more or less"
        )
        lines[-1] += (
            f" At the largest mu_t the pinned foil is {verdict} efficient than the clamped one (-u / P,"
            f" pinned over clamped: {words})."
        )
    width = _exp(record, "pinned_layer.width_exponent")
    if width != "n/a":
        lines[-1] += (
            f" The pinned boundary layer's width scales as mu_t^{width} (predicted -1/3), |y_xxx| at the edge"
            f" as mu_t^{_exp(record, 'pinned_layer.third_exponent')} (predicted 1/3 if the outer wave stops"
            f" changing), |y_xxxx| as mu_t^{_exp(record, 'pinned_layer.fourth_exponent')} (predicted 2/3),"
            f" over every mu_t of the layer sweep"
        )
        thin = _exp(record, "pinned_layer.thin.width_exponent")
        if thin != "n/a":
            label = next(
                q["label"] for q in record["quantities"] if q["key"] == "pinned_layer.thin.width_exponent"
            )
            lines[-1] += (
                f"; where the layer is thin ({label.split(', ', 1)[1]}): width mu_t^{thin}, |y_xxx| mu_t^"
                f"{_exp(record, 'pinned_layer.thin.third_exponent')}, |y_xxxx| mu_t^"
                f"{_exp(record, 'pinned_layer.thin.fourth_exponent')}, and the curvature envelopes' spread on"
                f" x mu_t^(1/3) is {_q(record, 'pinned_layer.thin.collapse_ratio'):.2f} of their spread on x"
            )
        lines[-1] += ". docs/leading_edge.md derives these."
    pitch_mu = _middles(record, "pitch.", ".best_efficiency", "mu_t")
    if pitch_mu:
        top = pitch_mu[-1]
        top_mu = top[len("mu_t") :]
        best = _q(record, f"pitch.{top}.best_efficiency")
        gain = _q(record, f"pitch.{top}.gain")
        pinned = _q(record, f"pitch.{top}.pinned_efficiency")
        where = next(
            (q["note"] for q in record["quantities"] if q["key"] == f"pitch.{top}.best_efficiency"), ""
        )
        text = (
            f"**Which leading-edge motion is the most efficient at large mu_t?** On the pitch map at mu_t ="
            f" {top_mu}, the best pitching clamp ({where}) reaches -u / P = {best:.3g}, {gain:.2f} x the"
            " paper's clamp (pitch 0)"
        )
        if math.isfinite(pinned):
            rank = "above" if best > pinned else "below"
            text += f", {rank} the pinned edge's {pinned:.3g} at the same B and mu_t"
        grow_best, grow_zero = (
            _q(record, "pitch.power_exponent_best"),
            _q(record, "pitch.power_exponent_zero"),
        )
        text += "."
        if math.isfinite(grow_best) and math.isfinite(grow_zero):
            text += (
                f" Between the map's two mu_t its power grows as mu_t^{grow_best:.2f}, the paper's clamp's as"
                f" mu_t^{grow_zero:.2f} (paper: 5/12 = 0.417)."
            )
        lines += ["", text]
    amplitudes = _middles(record, "pinned_resonance.", ".with_heave", "A")
    if amplitudes:
        parts = []
        for a in amplitudes:
            share = _q(record, f"pinned_resonance.{a}.with_heave")
            shift = _q(record, f"pinned_resonance.{a}.mode1.shift")
            peak = (
                f"first peak {100 * shift:+.1f} % from the linear B_1 = 0.166"
                if math.isfinite(shift)
                else ("no first peak")
            )
            parts.append(f"A = {a[1:]}: {peak}, free end moving with the heave at {100 * share:.0f} % of B")
        bending = [a[1:] for a in amplitudes if _q(record, f"pinned_resonance.{a}.with_heave") < 0.1]
        lines += [
            "",
            "**Pinned resonances** (fixed base, mu = 0.1): "
            + "; ".join(parts)
            + ". Where the free end moves with the heave the foil has swung round towards the heave direction"
            " and slides along itself instead of bending, so the resonance picture holds "
            + (
                f"up to A = {bending[-1]} of the amplitudes swept."
                if bending
                else "at none of the amplitudes swept."
            ),
        ]
    shown = [f for f in BEYOND_FIGURES if f in figures]
    if shown:
        lines += ["", "Figures: " + ", ".join(f"[{f}](figures/{f}.png)" for f in shown) + "."]
    return lines + [""]


def _note(record: dict, key: str) -> str:
    for q in record["quantities"]:
        if q["key"] == key:
            return q.get("note") or ""
    return ""


def _band_verdict(fractions: dict[str, float], windows: int) -> str:
    """What the non-periodic points are, from their class fractions (of the non-periodic points only)."""
    q, c, u = (fractions.get(k, 0.0) for k in ("quasiperiodic", "chaotic", "unsettled"))
    if q >= 0.5:
        return (
            "quasi-periodic with locking windows" if windows else "quasi-periodic, no locking window resolved"
        )
    if c >= 0.5:
        return "chaotic"
    if u >= 0.5:
        return "not decided at this resolution: most of its non-periodic points are unsettled"
    if q < 0.25:
        return (
            "chaotic and unsettled in comparable parts, not quasi-periodic: only"
            f" {100 * q:.0f} % of its non-periodic points pass the torus test"
        )
    return "a mixture of quasi-periodic, chaotic and unsettled points, none a majority"


def transition_band(record: dict, figures: list[str]) -> list[str]:
    """Issue 13's question answered from the band fit: is the A = 0.3, mu = 1 band quasi-periodic with
    locking windows, chaotic, or something else? Every number is read from the fit; the verdict follows the
    class fractions by fixed rules (_band_verdict), not a conclusion written in advance."""
    lines = ["## Beyond the paper: the transition band (A = 0.3, mu = 1)", ""]
    points = _q(record, "band.points")
    if not (math.isfinite(points) and points > 0):
        return lines + ["No classified points.", ""]
    classes = ("periodic", "quasiperiodic", "chaotic", "unsettled")
    counts = {k: round(_q(record, f"band.fraction.{k}") * points) for k in classes}
    nonperiodic = sum(counts[k] for k in classes[1:])
    windows = int(_q(record, "band.windows")) if math.isfinite(_q(record, "band.windows")) else 0
    spacing = _q(record, "band.spacing")
    share = {k: counts[k] / nonperiodic for k in classes[1:]} if nonperiodic else {}
    verdict = _band_verdict(share, windows) if nonperiodic else "periodic throughout"
    text = (
        "**Is the paper's transition band quasi-periodic with locking windows, or chaotic?**"
        f" On {int(points)}"
        f" points from B = 0.30 to 0.62 (spacing {spacing:.2g}, each from rest;"
        f" {int(_q(record, 'band.failed'))} failed), {counts['periodic']} are periodic and {nonperiodic}"
        " non-periodic, of which "
        + ", ".join(f"{counts[k]} {k}" for k in classes[1:])
        + f". By the class's rules the non-periodic band is **{verdict}**."
    )
    parts = []
    for key in sorted(
        {q["key"].split(".")[1] for q in record["quantities"] if q["key"].startswith("band.B")}
    ):
        lo, hi = (f"{int(v) / 1000:g}" for v in key[1:].split("_"))  # thousandths
        fr = {k: _q(record, f"band.{key}.fraction.{k}") for k in classes}
        if all(math.isfinite(v) for v in fr.values()):
            parts.append(f"{lo} <= B < {hi}: " + ", ".join(f"{100 * fr[k]:.0f} % {k}" for k in classes))
    if parts:
        text += " By part: " + "; ".join(parts) + "."
    lo, hi = _q(record, "band.lyapunov.min"), _q(record, "band.lyapunov.max")
    if math.isfinite(lo):
        text += (
            f" lambda_1 of the non-periodic points runs from {lo:+.3f} ({_note(record, 'band.lyapunov.min')})"
            f" to {hi:+.3f} ({_note(record, 'band.lyapunov.max')}), median"
            f" {_q(record, 'band.lyapunov.median'):+.3f} per period over"
            f" {int(_q(record, 'band.lyapunov_periods'))} periods;"
            f" {int(_q(record, 'band.lyapunov.zero_band'))}"
            f" of {nonperiodic} lie inside the zero band 3 sigma + ln(P)/P. Of the unsettled points,"
            f" {int(_q(record, 'band.unsettled.zero'))} have lambda_1 zero within it but a rotation number"
            " whose halves differ by more than 1e-4 (no torus by the test),"
            f" {int(_q(record, 'band.unsettled.negative'))}"
            " are contracting but not periodic within 20 periods."
        )
    lines.append(text)
    found = [
        (q["key"], q["value"], q.get("note") or "")
        for q in record["quantities"]
        if q["key"].startswith("band.window.") and q["key"].endswith(".width_max")
    ]
    if found:
        items = []
        for key, width, note in found:
            pq = key.split(".")[2].replace("_", "/")
            items.append(f"{pq} ({note}; width <= {width:.2g})")
        lines += [
            "",
            f"**Locking windows** (rotation-number plateaus at p/q, q > 1): {len(found)}: "
            + "; ".join(items)
            + ".",
        ]
    else:
        lines += [
            "",
            "**Locking windows:** none at q > 1 on this grid (a window narrower than the spacing can be"
            " missed).",
        ]
    placed = []
    for q in record["quantities"]:
        if q["key"].startswith("band.paper.") and q["key"].endswith(".found"):
            paper_state = q["label"].split("(paper: ")[1].rstrip(")")
            period = q["label"].split()[3]  # "points of period N anywhere ..."
            placed.append(f"{paper_state}: period {period} found {q.get('note') or ''}")
    if placed:
        lines += ["", "**Where the paper's period-N states would sit.** " + "; ".join(placed) + "."]
    crossings = [
        f"{q['key'].split('.')[-1].replace('_', ' ')} at B = {q['value']:.4g}"
        f" ({q['label'].split(') of a ')[-1]},"
        f" {q.get('note') or ''})"
        for q in record["quantities"]
        if q["key"].startswith("band.crossing.")
    ]
    if crossings:
        lines += ["", "**Multiplier crossings** (|rho_1| = 1): " + "; ".join(crossings) + "."]
    if "bandstaircase" in figures:
        lines += ["", "Figure: [bandstaircase](figures/bandstaircase.png)."]
    return lines + [""]


def _windows_text(record: dict) -> list[str]:
    items = []
    for q in record["quantities"]:
        if q["key"].startswith("band.window.") and q["key"].endswith(".width_max"):
            pq = q["key"].split(".")[2].replace("_", "/")
            low = _q(record, q["key"].replace(".width_max", ".width_min"))
            items.append(f"{pq} ({q.get('note') or ''}; width {low:.2g} to {q['value']:.2g})")
    return items


def locking_stretch(record: dict) -> list[str]:
    """The band_fine fit: the locking windows of the finer sweep, with their widths."""
    points, spacing = _q(record, "band.points"), _q(record, "band.spacing")
    if not (math.isfinite(points) and points > 0):
        return []
    classes = ("periodic", "quasiperiodic", "chaotic", "unsettled")
    counts = ", ".join(f"{round(_q(record, f'band.fraction.{k}') * points)} {k}" for k in classes)
    items = _windows_text(record)
    text = f"**The locking stretch at spacing {spacing:.2g}** ({int(points)} points: {counts}):" + (
        f" {len(items)} windows at q > 1: " + "; ".join(items) + "." if items else " no window at q > 1."
    )
    return [text, ""]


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
    for path in args.fits:
        with open(path) as handle:
            record = json.load(handle)
        if record["fit"] == "leading_edge":
            lines += beyond_the_paper(record, args.figures)
        if record["fit"] == "band":
            lines += transition_band(record, args.figures)
        if record["fit"] == "band_fine":
            lines += locking_stretch(record)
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
        from foilsweep.analysis.cubes import UNDER_RESOLVED_TURNING

        jobs = _job_seconds(args.benchmarks)
        lines += [
            "## Cubes behind the figures",
            "",
            "| cube | points | converged | failed | settled / judged (mean periods run) "
            f"| under-resolved (max_turning > {UNDER_RESOLVED_TURNING:g} rad) "
            "| simulation s (sum over points) | job wall s | protocol |",
            "|---|---|---|---|---|---|---|---|---|",
        ]
        total = 0.0
        for path in args.cubes:
            c = _cube_summary(path)
            total += c["wall"] if math.isfinite(c["wall"]) else 0.0
            wall = jobs.get(c["name"], (float("nan"), float("nan")))[0]
            lines.append(
                f"| {c['name']} | {c['points']} | {c['converged']} | {c['failed']} | {c['settled']} | "
                f"{c['coarse']} | "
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
