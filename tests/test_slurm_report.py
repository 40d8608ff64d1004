"""The worker-job reports of ``foilsweep sweep --slurm`` without a scheduler: squeue's answers stubbed.

The same paths against a real one-node SLURM are in tests/test_slurm.py (marker ``slurm``)."""

from __future__ import annotations

import subprocess
from types import SimpleNamespace

import pytest

from foilsweep.sweep import slurm


class FakeCluster:
    def __init__(self, *job_ids):
        self.workers = {f"w{i}": SimpleNamespace(job_id=job) for i, job in enumerate(job_ids)}


class FakeClient:
    def __init__(self, workers_after: int):
        self.calls, self.workers_after = 0, workers_after

    def scheduler_info(self):
        self.calls += 1
        return {"workers": {"tcp://w": {}} if self.calls > self.workers_after else {}}


def test_poll_reports_each_job_once_and_then_only_its_changes(monkeypatch):
    answers = iter(
        [
            {"7": ("PENDING", "Priority"), "8": ("PENDING", "Resources")},
            {"7": ("PENDING", "Priority"), "8": ("RUNNING", "None")},
            {"7": ("RUNNING", "None")},
        ]
    )
    monkeypatch.setattr(slurm, "squeue_states", lambda ids: next(answers))
    lines = []
    jobs = slurm.WorkerJobs(FakeCluster("7", "8"), report=lines.append)
    for _ in range(3):
        jobs.poll()
    assert lines == [
        "SLURM worker job 7 submitted: PENDING (Priority)",
        "SLURM worker job 8 submitted: PENDING (Resources)",
        "SLURM worker job 8: RUNNING",
        "SLURM worker job 7: RUNNING",
        "SLURM worker job 8: gone from squeue",
    ]


def test_wait_for_worker_returns_when_one_joins_and_gives_up_with_the_reasons(monkeypatch):
    monkeypatch.setattr(slurm, "squeue_states", lambda ids: {"7": ("PENDING", "QOSMaxJobsPerUserLimit")})
    jobs = slurm.WorkerJobs(FakeCluster("7"), report=lambda line: None)
    jobs.wait_for_worker(FakeClient(workers_after=2), timeout=5, interval=0)
    with pytest.raises(slurm.SlurmStartError, match=r"job 7 PENDING \(QOSMaxJobsPerUserLimit\)"):
        jobs.wait_for_worker(FakeClient(workers_after=10**9), timeout=0, interval=0)


def test_a_failing_squeue_is_reported_not_taken_for_finished_jobs(monkeypatch):
    def broken(ids):
        raise subprocess.SubprocessError("slurm_load_jobs error: Unable to contact slurm controller")

    monkeypatch.setattr(slurm, "squeue_states", broken)
    lines = []
    jobs = slurm.WorkerJobs(FakeCluster("7"), report=lines.append)
    jobs.poll()
    assert lines == ["squeue failed: slurm_load_jobs error: Unable to contact slurm controller"]
    assert jobs.describe() == "job 7, state unknown"
    assert slurm.WorkerJobs(FakeCluster()).describe() == "no job id yet (sbatch has not answered)"
