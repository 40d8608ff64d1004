"""Tests of the Snakemake workflow: config schema, profiles, effective sweep configs, dry and real runs."""

from __future__ import annotations

import hashlib
import json
import math
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from foilsweep.analysis.cubes import UNDER_RESOLVED_TURNING
from foilsweep.sweep import open_cube

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "workflows" / "lib"))

import paths  # noqa: E402
import profiles  # noqa: E402

SCHEMA = ROOT / "workflows" / "schemas" / "config.schema.yaml"
PROFILE_FILES = [None, "config/paper.yaml", "config/ci.yaml"]


def load(name: str) -> dict:
    with open(ROOT / name) as handle:
        return yaml.safe_load(handle)


def merged(extra: str | None) -> dict:
    """config/config.yaml with a --configfile merged on, as snakemake merges (nested mappings update)."""
    from snakemake.utils import update_config

    config = load("config/config.yaml")
    if extra:
        update_config(config, load(extra))
    return config


def validate(config: dict) -> dict:
    from snakemake.utils import validate as snakemake_validate

    snakemake_validate(config, str(SCHEMA), set_default=True)
    return config


@pytest.mark.parametrize("extra", PROFILE_FILES)
def test_schema_accepts_each_profile(extra):
    config = validate(merged(extra))
    assert config["profile"] == {None: "quick", "config/paper.yaml": "paper", "config/ci.yaml": "ci"}[extra]
    assert profiles.check_profile(config, paths.all_sweeps()) == []


def test_config_yaml_repeats_every_schema_default():
    schema = yaml.safe_load(SCHEMA.read_text())
    config = load("config/config.yaml")
    for key, spec in schema["properties"].items():
        if "default" in spec:
            assert key in config, key
            if isinstance(spec["default"], dict):
                for sub in spec["default"]:
                    assert sub in config[key], f"{key}.{sub}"


@pytest.mark.parametrize(
    "bad",
    [
        {"dask": {"workers": 0}},
        {"dask": {"scheduler": 5}},
        {"figures": ["not_a_figure"]},
        {"unknown_key": 1},
        {"profiles": {"quick": {"defaults": {}, "extra": 1}}},
        {"fits": {"mu_t_min": -1}},
    ],
)
def test_schema_rejects_a_bad_config(bad):
    from snakemake.exceptions import WorkflowError

    config = merged(None)
    profiles_before = config["profiles"]
    config = profiles.deep_merge(config, bad)
    if "profiles" in bad:
        config["profiles"] = {**profiles_before, **bad["profiles"]}
    with pytest.raises(WorkflowError):
        validate(config)


def test_unknown_profile_and_unknown_sweep_are_reported():
    config = merged(None)
    config["profile"] = "nonesuch"
    assert "nonesuch" in profiles.check_profile(config, paths.all_sweeps())[0]
    config = merged(None)
    config["profiles"]["quick"]["sweeps"]["no_such_sweep"] = {"periods": 3}
    problems = profiles.check_profile(config, paths.all_sweeps())
    assert problems and "no_such_sweep" in problems[0]


@pytest.mark.parametrize("extra", PROFILE_FILES)
def test_every_effective_sweep_config_is_valid(extra):
    from foilsweep.sweep import validate_config

    config = merged(extra)
    for sweep in paths.all_sweeps():
        effective = profiles.effective_sweep(config, sweep, ROOT / paths.sweep_source(sweep))
        assert effective["name"] == sweep
        assert validate_config(effective) == [], (extra, sweep)


def test_paper_profile_runs_the_sweep_files_unchanged():
    config = merged("config/paper.yaml")
    for sweep in paths.all_sweeps():
        source = load(paths.sweep_source(sweep))
        assert profiles.effective_sweep(config, sweep, ROOT / paths.sweep_source(sweep)) == source


def test_periodicity_diagrams_run_200_periods_at_paper_resolution():
    for sweep in ("periodiag", "periodiagA"):
        assert load(paths.sweep_source(sweep))["periods"] == 200


def test_deep_merge_semantics():
    base = {"grid": {"B": {"start": 0.1, "stop": 3.0, "num": 24, "spacing": "log"}, "A": [0.3]}, "window": 5}
    out = profiles.deep_merge(base, {"grid": {"B": {"num": 8}, "A": [0.1, 0.2]}, "window": None})
    assert out == {"grid": {"B": {"start": 0.1, "stop": 3.0, "num": 8, "spacing": "log"}, "A": [0.1, 0.2]}}
    assert base["grid"]["B"]["num"] == 24  # the base is not modified


def test_paths_cover_every_figure_sweep_and_claim():
    from foilsweep import figures

    assert set(paths.FIGURE_INPUTS) == set(figures.FIGURES)
    claims = load(paths.CLAIMS)
    assert set(claims) == set(paths.FIGURE_INPUTS)
    on_disk = {p.stem for p in (ROOT / paths.SWEEP_SOURCES).glob("*.yaml")}
    assert set(paths.all_sweeps()) == on_disk
    for sweep in on_disk:
        assert load(paths.sweep_source(sweep))["name"] == sweep
    assert paths.figure("periodiag", "png") == "results/figures/periodiag.png"


def _package_file(module) -> str:
    """A module's file as a path inside the foilsweep package (figures/fixed.py)."""
    import foilsweep

    return Path(module.__file__).relative_to(Path(foilsweep.__file__).parent).as_posix()


def test_each_figure_rule_has_its_plotting_code_among_its_inputs():
    """paths.figure_code(label) are the figure rule's code inputs: the plotting function's module, and every
    module of foilsweep.figures / foilsweep.analysis it draws with, must be among them, or an edit there
    would not redraw the figure."""
    import importlib
    import inspect

    import foilsweep
    from foilsweep import figures

    package = Path(foilsweep.__file__).parent
    assert set(paths.FIGURE_CODE) == set(figures.FIGURES)
    for label, function in figures.FIGURES.items():
        inputs = paths.figure_code(label)
        assert all((package / p).exists() for p in inputs), (label, inputs)
        module = importlib.import_module(inspect.unwrap(function).__module__)
        assert _package_file(module) in inputs, (label, _package_file(module), inputs)
        used = {getattr(v, "__module__", None) for v in vars(module).values() if callable(v)}
        used |= {v.__name__ for v in vars(module).values() if inspect.ismodule(v)}
        tracked = ("foilsweep.figures", "foilsweep.analysis.cubes", "foilsweep.analysis.derived")
        for name in sorted(n for n in used if n and n.startswith(tracked)):
            assert _package_file(importlib.import_module(name)) in inputs, (label, name)
    # one figure's module is not an input of the others: editing it redraws only its own figures
    assert "figures/free.py" not in paths.figure_code("periodiag")


def test_fit_script_reads_cubes_through_the_analysis_layer_and_the_paper_module():
    """fit.py imports nothing from foilsweep.figures, and types no paper value or tolerance itself."""
    import ast

    tree = ast.parse((ROOT / "workflows" / "scripts" / "fit.py").read_text())
    imported = [n.module for n in ast.walk(tree) if isinstance(n, ast.ImportFrom) and n.module]
    imported += [a.name for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names]
    assert not [m for m in imported if m.startswith("foilsweep.figures")], imported
    for call in ast.walk(tree):
        if isinstance(call, ast.Call) and getattr(call.func, "id", None) == "quantity":
            typed = [k.arg for k in call.keywords if k.arg in ("paper", "check", "tolerance", "paper_text")]
            assert not typed, (call.lineno, typed)
    for module in ("analysis/cubes.py", "analysis/derived.py", "analysis/paper.py"):
        assert module in paths.FIT_CODE


def copy_workflow(target: Path) -> Path:
    """A copy of the workflow's files (not results/ or .snakemake/) to run in isolation."""
    shutil.copy(ROOT / "Snakefile", target / "Snakefile")
    shutil.copytree(ROOT / "workflows", target / "workflows", ignore=shutil.ignore_patterns("__pycache__"))
    shutil.copytree(ROOT / "config", target / "config")
    return target


def snakemake(
    target: Path, *args: str, timeout: float, env: dict | None = None
) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "snakemake", *args],
        cwd=target,
        capture_output=True,
        text=True,
        timeout=timeout,
        env=env,
    )


def test_dry_run_on_the_ci_profile(tmp_path):
    target = copy_workflow(tmp_path)
    result = snakemake(target, "-n", "--cores", "2", "--configfile", "config/ci.yaml", timeout=120)
    assert result.returncode == 0, result.stderr[-3000:]
    out = result.stdout + result.stderr
    for rule, count in (
        ("cube", len(paths.all_sweeps())),
        ("figure", len(paths.FIGURE_INPUTS)),
        ("fit", len(paths.FIT_INPUTS)),
        ("report", 1),
    ):
        assert any(line.split()[:2] == [rule, str(count)] for line in out.splitlines()), (rule, out[-2000:])


def test_a_figure_subset_builds_and_reports_only_its_cubes(tmp_path):
    """`figures: [...]` limits the cubes, fits, report and provenance to those figures (a partial gallery
    says which figures it leaves out)."""
    target = copy_workflow(tmp_path)
    result = snakemake(
        target, "-n", "-p", "--cores", "2", "--configfile", "config/ci.yaml", "--config", "figures=[lincomp]",
        timeout=120,
    )  # fmt: skip
    assert result.returncode == 0, result.stderr[-3000:]
    out = result.stdout + result.stderr
    counts = {line.split()[0]: line.split()[1] for line in out.splitlines() if len(line.split()) == 2}
    assert counts.get("cube") == "1" and counts.get("fit") == "1" and counts.get("figure") == "1", counts
    assert "--left-out lmcompA" in out and "resonance_mu" not in out


def test_dry_run_prints_the_paper_profile_cost(tmp_path):
    target = copy_workflow(tmp_path)
    result = snakemake(target, "-n", "--cores", "2", "--configfile", "config/paper.yaml", timeout=120)
    assert result.returncode == 0, result.stderr[-3000:]
    assert "foilsweep profile 'paper'" in result.stderr and "core-hours" in result.stderr


def test_a_stale_effective_config_is_written_again_and_its_cube_rebuilt(tmp_path):
    """An effective config on disk that no longer says what its source says under the profile must not feed a
    cube. snakemake alone would keep it: a fresh clone has no metadata to see the change by, and the paper
    gallery's configs are committed (the 091316e gallery ran its swimming sweeps without their settle)."""
    target = copy_workflow(tmp_path)
    config = validate(merged("config/ci.yaml"))
    effective = {
        s: profiles.effective_sweep(config, s, target / paths.sweep_source(s))
        for s in ("swim_A", "swim_mu_t")
    }
    assert "settle" in effective["swim_A"]
    stale = {k: v for k, v in effective["swim_A"].items() if k != "settle"}
    for sweep, text in (
        ("swim_A", yaml.safe_dump(stale)),
        ("swim_mu_t", yaml.safe_dump(effective["swim_mu_t"])),
    ):
        (target / paths.sweep_config(sweep)).parent.mkdir(parents=True, exist_ok=True)
        (target / paths.sweep_config(sweep)).write_text(text)
    for sweep in ("swim_A", "swim_mu_t"):  # each cube newer than its config: up to date by the files' times
        (target / paths.cube(sweep)).mkdir(parents=True)
        os.utime(target / paths.cube(sweep), (os.path.getmtime(target / paths.sweep_config(sweep)) + 5,) * 2)
    cubes = [paths.cube("swim_A"), paths.cube("swim_mu_t")]
    result = snakemake(target, *cubes, "-n", "--cores", "2", "--configfile", "config/ci.yaml", timeout=120)
    assert result.returncode == 0, result.stderr[-3000:]
    out = result.stdout + result.stderr
    tail = out[-3000:]
    assert f"{paths.sweep_config('swim_A')} is not" in out and "differs in settle" in out, tail
    assert f"output: {paths.sweep_config('swim_A')}" in out and f"output: {paths.cube('swim_A')}" in out, tail
    # the config that says what its source says (only formatted differently) rebuilds nothing
    assert "swim_mu_t.yaml is not" not in out and f"output: {paths.cube('swim_mu_t')}" not in out, tail


def fitted_numbers(report: str) -> list[float]:
    """The 'fitted' column of every fitted-number table of the report."""
    numbers, in_table = [], False
    for line in report.splitlines():
        if line.startswith("| quantity | fitted |"):
            in_table = True
            continue
        if in_table and line.startswith("|---"):
            continue
        if in_table and line.startswith("|"):
            cells = [c.strip() for c in line.replace("\\|", "/").strip("|").split("|")]
            numbers.append(float(cells[1]))
        else:
            in_table = False
    return numbers


def test_fitted_numbers_parser():
    text = "| quantity | fitted | x |\n|---|---|---|\n| a \\| b | 0.5 | - |\n| c | nan | - |\n\nafter"
    assert fitted_numbers(text)[0] == 0.5 and math.isnan(fitted_numbers(text)[1])


@pytest.mark.slow
@pytest.mark.skipif(os.environ.get("FOILSWEEP_SKIP_E2E") == "1", reason="FOILSWEEP_SKIP_E2E=1")
def test_ci_profile_end_to_end(tmp_path):
    """The whole workflow on the tiny ci profile: every figure, every fit and the report (CI runs this;
    skip locally with -m 'not slow' or FOILSWEEP_SKIP_E2E=1)."""
    target = copy_workflow(tmp_path)
    # a guard against a hang, not a speed test: 280 s alone in CI, 480+ s beside the other tests' worker on a
    # loaded 2-core machine
    result = snakemake(target, "--cores", "2", "--configfile", "config/ci.yaml", timeout=1500)
    assert result.returncode == 0, result.stderr[-5000:]
    check_ci_outputs(target, cores=2)


def check_ci_outputs(target: Path, cores: int | None, figures: list[str] | None = None) -> None:
    """Every figure, fit, the report and the provenance of a finished ci-profile run in ``target``; with
    ``figures``, the run of that subset (``--config figures=[...]``): those figures, the fits their cubes
    alone feed, provenance of exactly those cubes, and none of the other figures."""
    labels = list(figures or paths.FIGURE_INPUTS)
    cubes = {c for label in labels for c in paths.figure_cubes(label)}
    fits = [f for f, inputs in paths.FIT_INPUTS.items() if figures is None or set(inputs.values()) <= cubes]
    sweeps = cubes | {c for f in fits for c in paths.FIT_INPUTS[f].values()}
    for label in paths.FIGURE_INPUTS:
        for ext in paths.FIGURE_EXTENSIONS:
            path = target / paths.figure(label, ext)
            if label in labels:
                assert path.exists() and path.stat().st_size > 1000, path
            else:
                assert not path.exists(), path
    for name in paths.FIT_INPUTS:
        assert (target / paths.fit(name)).exists() == (name in fits), name
    report = (target / paths.REPORT).read_text()
    for label in paths.FIGURE_INPUTS:
        assert (f"figures/{label}.png" in report) == (label in labels), label
    if figures is not None:
        assert f"This report covers {len(labels)} of {len(paths.FIGURE_INPUTS)} figures" in report
    numbers = fitted_numbers(report)
    assert len(numbers) >= len(fits)
    assert all(math.isfinite(v) for v in numbers), numbers
    # provenance: every sweep, its config's hash, the cores, and the counts of the cube itself
    provenance = json.loads((target / paths.PROVENANCE).read_text())
    assert provenance["cores"] == cores and provenance["profile"] == "ci"
    assert set(provenance["sweeps"]) == sweeps  # all_sweeps() when figures is None
    for sweep, record in provenance["sweeps"].items():
        config_bytes = (target / paths.sweep_config(sweep)).read_bytes()
        assert record["config_sha256"] == hashlib.sha256(config_bytes).hexdigest(), sweep
        cube = open_cube(target / paths.cube(sweep))
        status = cube.status.values
        assert record["points"] == status.size and record["converged"] == int((status == 1).sum()), sweep
        coarse = (status == 1) & (cube.max_turning.values > UNDER_RESOLVED_TURNING)  # by hand
        assert record["under_resolved"] == int(coarse.sum()), sweep
        table = report.split("## Cubes behind the figures", 1)[1].splitlines()
        row = next(line for line in table if line.startswith(f"| {sweep} |"))
        assert row.split(" | ")[5] == str(int(coarse.sum())), row  # the report's under-resolved column
    assert provenance["core_hours"] > 0 and provenance["wall_seconds"] > 0


@pytest.mark.parametrize(
    "dask, expected, sweep, profile",
    [
        (
            "dask: {scheduler: 'tcp://10.0.0.1:8786', workers: 1}",
            "--scheduler tcp://10.0.0.1:8786",
            "periodiag",
            "ci",
        ),
        (
            "dask: {slurm_jobs: 3, workers: 1, slurm_options: {queue: short}}",
            "--slurm 3 --slurm-option queue=short",
            "periodiag",
            "ci",
        ),
        ("dask: {scheduler: null, workers: 2, slurm_jobs: null}", "--workers 2", "periodiag", "paper"),
        ("dask: {scheduler: threads, workers: 2}", "--scheduler threads --workers 2", "periodiag", "paper"),
        # a one-point sweep, and a small one (ci: seconds; the quick profile's: under 2 core-minutes), runs on
        # one thread: the other core for another job
        ("dask: {scheduler: threads, workers: 2}", "--scheduler threads --workers 1", "lincomp", "config"),
        ("dask: {scheduler: threads, workers: 2}", "--scheduler threads --workers 1", "periodiag", "config"),
        ("dask: {scheduler: null, workers: 2}", "--workers 1", "lincomp", "config"),
        ("dask: {scheduler: threads, workers: 2}", "--scheduler threads --workers 1", "periodiag", "ci"),
        # a client of a scheduler keeps dask.workers threads whatever the sweep's size
        (
            "dask: {scheduler: 'tcp://10.0.0.1:8786', workers: 2}",
            "--scheduler tcp://10.0.0.1:8786",
            "lincomp",
            "ci",
        ),
    ],
)
def test_sweep_jobs_pass_the_dask_execution_options(tmp_path, dask, expected, sweep, profile):
    target = copy_workflow(tmp_path)
    (target / "mine.yaml").write_text(dask + "\n")
    cube = paths.cube(sweep) if profile != "paper" else f"results/paper/cubes/{sweep}.zarr"
    result = snakemake(
        target,
        cube,
        "-n",
        "-p",
        "--cores",
        "2",
        "--configfile",
        f"config/{profile}.yaml",
        "mine.yaml",
        timeout=120,
    )
    assert result.returncode == 0, result.stderr[-3000:]
    shell = [line for line in (result.stdout + result.stderr).splitlines() if "foilsweep.cli sweep" in line]
    assert shell and expected in shell[0], shell


def test_a_profile_override_that_breaks_a_sweep_stops_the_workflow(tmp_path):
    target = copy_workflow(tmp_path)
    (target / "bad.yaml").write_text("profiles: {ci: {sweeps: {periodiag: {window: 50}}}}\n")
    result = snakemake(
        target, "-n", "--cores", "1", "--configfile", "config/ci.yaml", "bad.yaml", timeout=120
    )
    assert result.returncode != 0
    out = result.stdout + result.stderr
    assert "periodiag" in out and "window: must not exceed periods" in out


def _script(name):
    import importlib.util

    spec = importlib.util.spec_from_file_location(name, ROOT / "workflows" / "scripts" / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _edge_record(ratio_B1: float, with_heave: dict[str, float]) -> dict:
    q = [
        {"key": "edges.B1.efficiency_ratio", "value": ratio_B1},
        {"key": "edges.B10.efficiency_ratio", "value": 2.0},
        {"key": "edges.clamped.settled.B1.speed_exponent", "value": 0.3, "interval": [0.2, 0.4]},
        {"key": "pitch.mu_t1e+03.best_efficiency", "value": 50.0, "note": "pitch 0.05 rad, phase -1.57 rad"},
        {"key": "pitch.mu_t1e+03.gain", "value": 3.0},
        {"key": "pitch.mu_t1e+03.pinned_efficiency", "value": 60.0},
        {"key": "pitch.mu_t100.best_efficiency", "value": 20.0, "note": ""},
    ]
    for a, share in with_heave.items():
        q.append({"key": f"pinned_resonance.A{a}.with_heave", "value": share})
        q.append({"key": f"pinned_resonance.A{a}.mode1.shift", "value": 0.05})
    return {"fit": "leading_edge", "quantities": q}


def test_beyond_the_paper_wording_follows_the_numbers():
    report = _script("report")
    text = "\n".join(report.beyond_the_paper(_edge_record(2.5, {"0.01": 0.0, "0.03": 0.05, "0.1": 0.5}), []))
    assert "pinned foil is more efficient" in text and "2.50 x at B = 1" in text
    assert "at mu_t = 1e+03" in text and "below the pinned edge's 60" in text  # the largest mu_t, compared
    assert "holds up to A = 0.03 of the amplitudes swept" in text  # A keys with decimal points
    mixed = "\n".join(report.beyond_the_paper(_edge_record(0.5, {"0.01": 0.5}), []))
    assert "not uniformly more or less efficient" in mixed and "at none of the amplitudes swept" in mixed


def test_band_fit_and_its_report_section_read_the_synthetic_band():
    """fit band on tests/synthetic.py's hand-made band, and the report's verdict by its fixed rules."""
    from synthetic import band_cube

    fit, report = _script("fit"), _script("report")
    quantities = fit.fit_band(band_cube(), {})
    by_key = {q["key"]: q for q in quantities}
    assert by_key["band.points"]["value"] == 64 and by_key["band.windows"]["value"] == 3
    assert by_key["band.B400_500.fraction.quasiperiodic"]["value"] == pytest.approx(17 / 20)
    assert by_key["band.window.5_7.B0.4500.width_max"]["value"] == pytest.approx(0.02)
    # no p/5 crossing: said in the note, no NaN in the table (the report's numbers must all be finite)
    assert (
        "band.paper.B0.4.crossing_B" not in by_key
        and "passes no p/N" in by_key["band.paper.B0.4.found"]["note"]
    )
    assert all(math.isfinite(q["value"]) for q in quantities)
    json.dumps(quantities)  # what fit.py writes
    text = "\n".join(report.transition_band({"fit": "band", "quantities": quantities}, ["bandstaircase"]))
    # 17 quasi-periodic, 10 chaotic, 9 unsettled of 36: none a majority
    assert "**a mixture of quasi-periodic, chaotic and unsettled points, none a majority**" in text
    assert "5/7 (B 0.45-0.46" in text and "10/13" in text
    assert report._band_verdict({"quasiperiodic": 0.6, "chaotic": 0.1, "unsettled": 0.3}, 2) == (
        "quasi-periodic with locking windows"
    )
    assert report._band_verdict({"quasiperiodic": 0.1, "chaotic": 0.7, "unsettled": 0.2}, 2) == "chaotic"
    assert report._band_verdict({"quasiperiodic": 0.1, "chaotic": 0.2, "unsettled": 0.7}, 0).startswith(
        "not decided at this resolution"
    )
    fine = fit.FITS["band_fine"](band_cube(), {})
    assert not [q for q in fine if q["key"].startswith("band.B")]  # no fixed sub-ranges on the fine grid
    text = "\n".join(report.locking_stretch({"fit": "band_fine", "quantities": fine}))
    assert "3 windows at q > 1" in text and "5/7 (B 0.45-0.46, 3 point(s), quasiperiodic" in text
    assert "width 0.01 to 0.02" in text
    assert report._band_verdict({"quasiperiodic": 0.05, "chaotic": 0.47, "unsettled": 0.48}, 3).startswith(
        "chaotic and unsettled in comparable parts, not quasi-periodic: only 5 %"
    )


def _two_branch_cube(bands: dict[float, tuple[int, int]]):
    """A continuation cube on the zoom grid (B = 2.5 ... 4 in steps of 0.05) whose branches differ in
    amplitude exactly on the grid points ``bands[A] = (first, last)``."""
    import numpy as np
    import xarray as xr

    B = np.linspace(2.5, 4.0, 31)
    A = sorted(bands)
    amp = np.ones((2, len(A), B.size, 1))
    for k, a in enumerate(A):
        first, last = bands[a]
        amp[1, k, first : last + 1, 0] = 2.0
    status = xr.DataArray(
        np.ones(amp.shape, dtype=np.int8),
        dims=("branch", "A", "B", "mu_t"),
        attrs={"flag_values": [0, 1, 2], "flag_meanings": "pending converged failed"},
    )
    coords = {"branch": ["forward", "backward"], "A": A, "B": B, "mu_t": [0.1]}
    return xr.Dataset({"status": status, "amplitude": (status.dims, amp)}, coords=coords)


def test_bistability_widening_is_counted_in_grid_steps():
    # two bands of 7 grid steps each are equally wide: B[max] - B[min] + step in floating point made them
    # 0.35 and 0.35 - 4e-16 and the widening 'pass' (the paper gallery of 2026-12-20 before the fix)
    fit, report = _script("fit"), _script("report")
    same = {q["key"]: q for q in fit.fit_bistability(_two_branch_cube({0.3: (10, 16), 0.5: (6, 12)}), {})}
    assert same["bistability.A0.3.width"]["value"] == same["bistability.A0.5.width"]["value"]
    assert same["bistability.width_ratio"]["value"] == 1.0
    assert report.mark(same["bistability.width_ratio"]) == "differs"
    wider = {q["key"]: q for q in fit.fit_bistability(_two_branch_cube({0.3: (10, 16), 0.5: (6, 14)}), {})}
    assert wider["bistability.width_ratio"]["value"] == pytest.approx(9 / 7)
    assert wider["bistability.A0.5.width"]["value"] == pytest.approx(0.45)
    assert report.mark(wider["bistability.width_ratio"]) == "pass"
