"""The foilsweep command: dry run, validate, show, exit codes, SLURM recipe, and a SIGKILL-and-resume run."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
import yaml
import zarr

from foilsweep.cli import main
from foilsweep.sweep import open_cube, run_sweep
from foilsweep.sweep.cube import TIMING
from foilsweep.sweep.standin import synthetic_point

HOOK = ["--point-function", "foilsweep.sweep.standin:synthetic_point"]
CONFIG = {
    "name": "cli",
    "base": "fixed",
    "grid": {"A": [0.1, 0.2], "B": [0.5, 2.0], "mu_t": [1.0]},
    "periods": 4,
    "numerics": {"n": 8, "steps_per_period": 20},
}


def write_config(tmp_path: Path, config=None, name="sweep.yaml") -> Path:
    path = tmp_path / name
    path.write_text(yaml.safe_dump(config or CONFIG))
    return path


def test_dry_run_prints_grid_and_cost_and_writes_nothing(tmp_path, capsys):
    config = write_config(tmp_path)
    out = tmp_path / "c.zarr"
    assert main(["sweep", str(config), "--out", str(out), "--dry-run", "--workers", "2"]) == 0
    text = capsys.readouterr().out
    assert "A 2 x B 2 x mu_t 1 = 4 points" in text
    assert "4 periods x 20 steps at n = 8 = 80 steps" in text
    assert "estimated cost" in text and "core-hours" in text and "on 2 workers" in text
    assert "us per step measured here over one period" in text
    assert not out.exists()
    assert main(["sweep", str(config), "--out", str(out), "--dry-run", "--no-measure"]) == 0
    text = capsys.readouterr().out
    # priced from the shipped cost table of measured points, or the model when none is shipped
    assert "cell of (A, mu_t) at n = 64" in text or "model: 45 us per step" in text
    assert "measured here" not in text


def test_validate_lists_problems_with_key_paths(tmp_path, capsys):
    good = write_config(tmp_path)
    bad = write_config(
        tmp_path,
        {**CONFIG, "grid": {**CONFIG["grid"], "B": {"start": 1, "stop": 2, "num": -3}}, "colour": "red"},
        name="bad.yaml",
    )
    assert main(["validate", str(good)]) == 0
    assert main(["validate", str(good), str(bad)]) == 2
    err = capsys.readouterr().err
    assert "grid.B.num: must be a positive integer, got -3" in err
    assert "colour: unknown key" in err


def test_bad_config_exits_2_with_a_message_not_a_traceback(tmp_path, capsys):
    bad = write_config(tmp_path, {**CONFIG, "base": "wobbly"})
    out = tmp_path / "c.zarr"
    assert main(["sweep", str(bad), "--out", str(out), "--scheduler", "synchronous", *HOOK]) == 2
    err = capsys.readouterr().err
    assert "base: must be one of fixed, free; got 'wobbly'" in err and "Traceback" not in err
    assert not out.exists()
    assert main(["sweep", str(tmp_path / "missing.yaml")]) == 2
    assert "cannot read" in capsys.readouterr().err


def test_strict_exit_code_and_show(tmp_path, capsys, monkeypatch):
    config = write_config(tmp_path)
    out = tmp_path / "c.zarr"
    monkeypatch.setenv("FOILSWEEP_STANDIN_FAIL_B", "1.0")
    args = ["sweep", str(config), "--out", str(out), "--scheduler", "synchronous", "--no-progress", *HOOK]
    assert main(args) == 0  # failed points are recorded, not fatal
    assert main([*args, "--strict"]) == 1  # resumed (nothing to do) but the cube holds failures
    assert "2 of 4 points failed" in capsys.readouterr().err
    assert main(["show", str(out)]) == 0
    text = capsys.readouterr().out
    assert "dim A: 2" in text and "dim B: 2" in text
    assert "status: 0 pending, 2 converged, 2 failed of 4" in text
    assert "ConvergenceError" in text and "source: foilsweep" in text
    assert main(["show", str(tmp_path / "nowhere.zarr")]) == 2
    monkeypatch.delenv("FOILSWEEP_STANDIN_FAIL_B")  # "the solver was fixed"
    assert main([*args, "--strict"]) == 1  # failed points are finished: not retried by default
    assert main([*args, "--strict", "--retry-failed"]) == 0
    assert (open_cube(out).status.values == 1).all()


def test_no_progress_is_silent_and_summary_brings_back_the_closing_lines(tmp_path, capsys):
    # --no-progress --summary (how benchmarks/startup.py times a cube job): no progress line, but the counts
    # and the predicted-beside-measured cost line at the end
    config = write_config(tmp_path)
    base = ["sweep", str(config), "--scheduler", "synchronous", "--no-progress", *HOOK]
    assert main([*base, "--out", str(tmp_path / "quiet.zarr")]) == 0
    assert "converged" not in capsys.readouterr().err
    assert main([*base, "--summary", "--out", str(tmp_path / "told.zarr")]) == 0
    err = capsys.readouterr().err
    assert "sweep cli: 4 points, 4 converged, 0 failed" in err and "cost: predicted" in err
    assert "\r" not in err  # no progress line


def test_progress_every_sets_how_often_a_log_gets_a_progress_line(tmp_path, capsys):
    # the workflow's cube jobs log with --progress-every 60: on a stream that is no terminal the line is
    # printed as a new line at most that often, plus the first and the last, and the summary still closes
    config = write_config(tmp_path)
    base = ["sweep", str(config), "--scheduler", "synchronous", *HOOK]

    def progress_lines(err):
        return [line for line in err.splitlines() if line.startswith("[")]

    assert main([*base, "--progress-every", "1e-9", "--out", str(tmp_path / "often.zarr")]) == 0
    err = capsys.readouterr().err
    lines = progress_lines(err)
    assert len(lines) == 5  # 0/4, then after each of the 4 points
    assert lines[0].split("]")[1].startswith(" 0/4 done") and lines[-1].split("]")[1].startswith(" 4/4 done")
    assert "sweep cli: 4 points, 4 converged, 0 failed" in err and "\r" not in err
    assert main([*base, "--progress-every", "3600", "--out", str(tmp_path / "rarely.zarr")]) == 0
    assert len(progress_lines(capsys.readouterr().err)) == 2  # the first and the last only
    # the command's default is the sweep layer's (written out in the CLI so that it imports nothing)
    from foilsweep.cli import _parser
    from foilsweep.sweep.progress import EVERY

    assert _parser().parse_args(["sweep", str(config)]).progress_every == EVERY


@pytest.mark.parametrize("value", ["0", "-5", "inf", "nan", "soon"])
def test_progress_every_refuses_what_is_not_a_positive_number_of_seconds(tmp_path, capsys, value):
    out = tmp_path / "c.zarr"
    with pytest.raises(SystemExit) as exc:
        main(["sweep", str(write_config(tmp_path)), "--out", str(out), "--progress-every", value, *HOOK])
    assert exc.value.code == 2
    assert "argument --progress-every: must be a" in capsys.readouterr().err
    assert not out.exists()
    with pytest.raises(ValueError, match="progress_every must be a positive number of seconds"):
        run_sweep(CONFIG, out=out, scheduler="synchronous", progress_every=0, point_function=synthetic_point)
    assert not out.exists()


def test_mismatched_config_is_refused_on_the_command_line(tmp_path, capsys):
    out = tmp_path / "c.zarr"
    args = ["--out", str(out), "--scheduler", "synchronous", "--no-progress", *HOOK]
    assert main(["sweep", str(write_config(tmp_path)), *args]) == 0
    other = write_config(tmp_path, {**CONFIG, "periods": 8}, name="other.yaml")
    assert main(["sweep", str(other), *args]) == 2
    assert "different config (differs in: periods, window)" in capsys.readouterr().err
    assert main(["sweep", str(other), *args, "--overwrite"]) == 0
    assert open_cube(out).attrs["periods"] == 8


def test_slurm_recipe_builds_a_job_script():
    pytest.importorskip("dask_jobqueue")
    from foilsweep.cli import _slurm_options
    from foilsweep.sweep.slurm import slurm_cluster

    options = _slurm_options(["queue=short", "account=proj", "walltime=01:00:00"])
    cluster = slurm_cluster(jobs=0, **options)
    try:
        script = cluster.job_script()
    finally:
        cluster.close()
    assert "#SBATCH -p short" in script and "#SBATCH -A proj" in script and "#SBATCH -t 01:00:00" in script
    assert "--nthreads 1" in script and "NUMBA_NUM_THREADS=1" in script
    with pytest.raises(ValueError, match="KEY=VALUE"):
        _slurm_options(["queue"])


def _finished(out: Path) -> int:
    try:
        return int(np.count_nonzero(zarr.open_array(str(out / "status"), mode="r")[...]))
    except Exception:  # noqa: BLE001 - the template may not exist yet
        return 0


def test_sigkill_mid_sweep_loses_only_points_in_flight_and_resumes(tmp_path, monkeypatch):
    config = {**CONFIG, "grid": {"A": [0.1, 0.2, 0.3, 0.4], "B": [0.5, 1.0, 2.0, 4.0, 8.0], "mu_t": [1.0]}}
    path = write_config(tmp_path, config)
    out, reference = tmp_path / "killed.zarr", tmp_path / "reference.zarr"
    first_log, second_log = tmp_path / "first.log", tmp_path / "second.log"
    env = {**os.environ, "FOILSWEEP_STANDIN_SECONDS": "0.3", "FOILSWEEP_STANDIN_LOG": str(first_log)}
    with open(tmp_path / "stderr.txt", "w") as err:
        proc = subprocess.Popen(
            [
                sys.executable,
                "-m",
                "foilsweep.cli",
                "sweep",
                str(path),
                "--out",
                str(out),
                "--workers",
                "2",
                *HOOK,
            ],
            env=env,
            stdout=subprocess.DEVNULL,
            stderr=err,
            start_new_session=True,
        )
        deadline = time.monotonic() + 90
        while _finished(out) < 5 and proc.poll() is None and time.monotonic() < deadline:
            time.sleep(0.05)
        assert proc.poll() is None, (tmp_path / "stderr.txt").read_text()
        os.killpg(proc.pid, signal.SIGKILL)  # the client and its worker processes, mid-sweep
        proc.wait(timeout=30)
    status = np.asarray(zarr.open_array(str(out / "status"), mode="r")[...])
    done = int(np.count_nonzero(status))
    assert 5 <= done < 20
    simulated = len(first_log.read_text().splitlines())
    assert simulated - done <= 2 + 2  # lost: at most the points in flight on the 2 workers (+ queued ones)

    monkeypatch.setenv("FOILSWEEP_STANDIN_LOG", str(second_log))
    run_sweep(path, out=out, scheduler="synchronous", progress=False, point_function=synthetic_point)
    rerun = [tuple(map(float, line.split()[:2])) for line in second_log.read_text().splitlines()]
    resumed = open_cube(out).load()
    pending = {(float(resumed.A[i]), float(resumed.B[j])) for i, j, _ in np.argwhere(status == 0)}
    assert len(rerun) == len(set(rerun)) == 20 - done  # no point run twice, none skipped
    assert set(rerun) == pending
    assert (resumed.status.values == 1).all()

    monkeypatch.delenv("FOILSWEEP_STANDIN_LOG")
    run_sweep(path, out=reference, scheduler="synchronous", progress=False, point_function=synthetic_point)
    expected = open_cube(reference).load()
    xr.testing.assert_identical(
        resumed.drop_vars(list(TIMING)).drop_attrs(), expected.drop_vars(list(TIMING)).drop_attrs()
    )
    assert resumed.attrs["config"] == expected.attrs["config"]


def test_the_tiny_example_runs_with_the_solver(tmp_path, capsys):
    example = Path(__file__).resolve().parents[1] / "config" / "examples" / "tiny.yaml"
    out = tmp_path / "tiny.zarr"
    assert main(["sweep", str(example), "--out", str(out), "--scheduler", "synchronous", "--strict"]) == 0
    err = capsys.readouterr().err
    assert "4/4 done, 0 failed" in err and "4 converged, 0 failed" in err
    ds = xr.open_zarr(out)
    assert (ds.status.values == 1).all() and np.isfinite(ds.amplitude.values).all()


def test_dry_run_on_an_existing_cube_says_what_a_run_would_do(tmp_path, capsys):
    from foilsweep.sweep import plan_sweep

    config = write_config(tmp_path)
    out = tmp_path / "c.zarr"
    assert (
        main(["sweep", str(config), "--out", str(out), "--scheduler", "synchronous", "--no-progress", *HOOK])
        == 0
    )
    zarr.open_array(str(out / "status"), mode="r+")[1, 1, 0] = 0
    plan = plan_sweep(config, out=out)
    assert plan["pending"] == 1 and plan["simulations"] == 1
    assert plan["state"] == "resume: 3 of 4 points already finished"
    other = write_config(tmp_path, {**CONFIG, "periods": 8}, name="other.yaml")
    assert plan_sweep(other, out=out)["state"].startswith("refused: ")
    assert main(["sweep", str(other), "--out", str(out), "--dry-run", "--no-measure"]) == 0
    assert "differs in periods, window" in capsys.readouterr().out
