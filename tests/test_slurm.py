"""The cluster path run for real: a one-node SLURM on localhost (tests/slurm_local.py), a sweep with
``foilsweep sweep --slurm`` against the local run, the worker-job reports, and the snakemake SLURM profile on
two figures of the ci config end to end.

Marked ``slurm`` (``-m "not slurm"`` leaves them out). Skipped where SLURM cannot run here (not root, not
installed, daemons that do not start), unless FOILSWEEP_REQUIRE_SLURM=1 (``.ci/run`` sets it once it has
installed SLURM), which turns those skips into failures.
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from foilsweep.sweep import open_cube
from foilsweep.sweep.cube import TIMING
from slurm_local import LocalSlurm, SlurmStartError
from test_workflow import ROOT, check_ci_outputs, copy_workflow, paths, snakemake

pytestmark = pytest.mark.slurm

REQUIRED = os.environ.get("FOILSWEEP_REQUIRE_SLURM") == "1"
TINY = ROOT / "config" / "examples" / "tiny.yaml"


def _skip(reason: str):
    if REQUIRED:
        pytest.fail(f"FOILSWEEP_REQUIRE_SLURM=1 but {reason}")
    pytest.skip(reason)


@pytest.fixture(scope="module")
def slurm():
    """A private one-node cluster for this module; stopped (jobs cancelled, daemons ended) also on failure."""
    reason = LocalSlurm.unavailable()
    if reason:
        _skip(reason)
    cluster = LocalSlurm()
    try:
        cluster.start()
    except SlurmStartError as exc:
        _skip(f"the local SLURM cluster did not start: {exc}")
    try:
        yield cluster
    finally:
        cluster.stop()


def foilsweep(slurm: LocalSlurm, cwd: Path, *args: str, timeout: float = 300) -> subprocess.CompletedProcess:
    env = slurm.env()
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT / "src"), env.get("PYTHONPATH", "")]).rstrip(os.pathsep)
    return subprocess.run(
        [sys.executable, "-m", "foilsweep.cli", "sweep", *args, "--no-progress"],
        cwd=cwd,  # the worker jobs' slurm-<id>.out land here
        env=env,
        capture_output=True,
        text=True,
        timeout=timeout,
    )


def wait_until_no_jobs(slurm: LocalSlurm, timeout: float = 30) -> list[str]:
    deadline = time.monotonic() + timeout
    while slurm.active_jobs() and time.monotonic() < deadline:
        time.sleep(0.5)
    return slurm.active_jobs()


def test_the_local_cluster_stops_exactly_its_daemons_also_after_a_failed_start():
    reason = LocalSlurm.unavailable()
    if reason:
        _skip(reason)
    bystander = subprocess.Popen(["sleep", "60"])
    try:
        cluster = LocalSlurm(timeout=0)  # "not idle within 0 s": start fails after spawning the daemons
        with pytest.raises(SlurmStartError, match="not idle"):
            cluster.start()
        assert cluster.procs == {} and not cluster.dir.exists()
        with LocalSlurm() as cluster:
            pids = {name: proc.pid for name, proc in cluster.procs.items()}
            assert set(pids) == {"munged", "slurmctld", "slurmd"}
            job = cluster.run("sbatch", "--parsable", "-o", "/dev/null", "--wrap", "sleep 60").stdout.strip()
            assert job in cluster.jobs()
        for pid in pids.values():  # gone, or a zombie waiting for its reaper
            stat = Path(f"/proc/{pid}/stat")
            assert not stat.exists() or stat.read_text().split()[2] == "Z", pid
        assert cluster.step_daemons() == []
        assert bystander.poll() is None
    finally:
        bystander.kill()
        bystander.wait()


def test_sweep_on_slurm_equals_the_local_run_and_says_where_its_jobs_are(slurm, tmp_path):
    local, remote = tmp_path / "local.zarr", tmp_path / "slurm.zarr"
    result = foilsweep(slurm, tmp_path, str(TINY), "--out", str(local), "--scheduler", "synchronous")
    assert result.returncode == 0, result.stderr[-3000:]
    result = foilsweep(
        slurm,
        tmp_path,
        str(TINY),
        "--out",
        str(remote),
        "--slurm",
        "1",
        "--slurm-option",
        "walltime=00:10:00",
    )
    assert result.returncode == 0, result.stderr[-3000:]
    submitted = re.findall(r"SLURM worker job (\d+) submitted", result.stderr)
    assert len(submitted) == 1, result.stderr
    a, b = open_cube(local), open_cube(remote)
    assert set(a.data_vars) == set(b.data_vars)
    assert dict(a.sizes) == dict(b.sizes)
    for name in a.data_vars:
        if name in TIMING:
            continue
        x, y = a[name].values, b[name].values
        if x.dtype.kind in "fc":
            assert x.tobytes() == y.tobytes(), name  # bit for bit, NaN included
        else:
            assert np.array_equal(x, y), name
    assert (b.status.values == 1).all()
    assert wait_until_no_jobs(slurm) == []  # dask-jobqueue cancels its worker job at the end


def test_a_pending_worker_job_is_reported_with_its_reason_and_given_up_on(slurm, tmp_path):
    out = tmp_path / "pending.zarr"
    result = foilsweep(
        slurm,
        tmp_path,
        str(TINY),
        "--out",
        str(out),
        "--slurm",
        "1",
        "--slurm-option",
        'job_extra_directives=["--begin=now+1hour"]',
        "--slurm-start-timeout",
        "4",
        timeout=120,
    )
    assert result.returncode == 2, result.stderr[-3000:]
    pending = r"SLURM worker job \d+( submitted)?: PENDING \(BeginTime\)"
    assert re.search(pending, result.stderr), result.stderr
    assert "no SLURM worker joined within 4 s" in result.stderr and "BeginTime" in result.stderr
    assert "Traceback" not in result.stderr
    assert wait_until_no_jobs(slurm) == []  # given up on means cancelled


def test_a_worker_job_slurm_refuses_is_reported_before_anything_is_submitted(slurm, tmp_path):
    before = slurm.jobs()
    result = foilsweep(
        slurm,
        tmp_path,
        str(TINY),
        "--out",
        str(tmp_path / "x.zarr"),
        "--slurm",
        "1",
        "--slurm-option",
        "queue=nonesuch",
    )
    assert result.returncode == 2, result.stderr[-3000:]
    assert "SLURM refuses the worker job" in result.stderr and "partition" in result.stderr.lower()
    assert slurm.jobs() == before


# Two figures, so two cube rules go to SLURM side by side and every light rule (effective configs, figures,
# fits, report, provenance) runs on the submitting node; the full ci profile locally is test_workflow's job.
# On the full profile this test took 460-520 s of CI (26 SLURM jobs, each polled) for the same evidence.
SLURM_FIGURES = ["lincomp", "periodorbit"]


def test_ci_profile_through_the_slurm_profile_end_to_end(slurm, tmp_path):
    """The snakemake SLURM profile on the ci config, for a subset of the figures: the cube rules as SLURM
    jobs (status from squeue, no accounting here, SLURM_CONF at a non-default path), the light rules local;
    those figures, their fits, the report and the provenance (no cores: SLURM chose them)."""
    target = copy_workflow(tmp_path)
    env = slurm.env()
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT / "src"), env.get("PYTHONPATH", "")]).rstrip(os.pathsep)
    started = time.monotonic()
    result = snakemake(
        target,
        "--workflow-profile",
        "workflows/profiles/slurm",
        "--configfile",
        "config/ci.yaml",
        "--config",
        f"figures=[{','.join(SLURM_FIGURES)}]",
        "--default-resources",  # the documented partition override (docs/workflow.md)
        "slurm_partition=debug",
        timeout=600,
        env=env,
    )
    elapsed = time.monotonic() - started
    out = result.stdout + result.stderr
    assert result.returncode == 0, out[-5000:]
    check_ci_outputs(target, cores=None, figures=SLURM_FIGURES)
    submitted = re.findall(r"Job \d+ has been submitted with SLURM jobid (\d+)", out)
    cubes = {c for label in SLURM_FIGURES for c in paths.figure_cubes(label)}
    assert len(submitted) == len(cubes) == 2, out[-3000:]  # only the cube rule went to SLURM
    print(f"ci profile ({len(SLURM_FIGURES)} figures) through SLURM: {elapsed:.0f} s")
    assert wait_until_no_jobs(slurm) == []
