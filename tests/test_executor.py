"""The executor context (foilsweep.sweep.executor): what it starts it stops, on every way out.

Clusters, clients and SLURM are stand-ins here (no scheduler, no SLURM); the real ones are exercised by
tests/test_cli.py (local cluster) and tests/test_slurm.py (a one-node SLURM).
"""

from __future__ import annotations

from types import SimpleNamespace

import pytest
import yaml

from foilsweep.cli import EXIT_BAD_INPUT, EXIT_INTERRUPTED, EXIT_OK, main
from foilsweep.sweep import SweepError
from foilsweep.sweep import run as run_module
from foilsweep.sweep import slurm as slurm_module
from foilsweep.sweep.cube import TIMING
from foilsweep.sweep.executor import Executor, SlurmJobs
from foilsweep.sweep.lock import lock_path

HOOK = ["--point-function", "foilsweep.sweep.standin:synthetic_point"]
CONFIG = {
    "name": "ex",
    "base": "fixed",
    "grid": {"A": [0.1, 0.2], "B": [0.5, 2.0], "mu_t": [1.0]},
    "periods": 4,
    "numerics": {"n": 8, "steps_per_period": 20},
}


class Closable:
    """A stand-in cluster or client that records being closed."""

    instances: list = []

    def __init__(self, *args, **kwargs):
        self.args, self.kwargs, self.closed = args, kwargs, 0
        self.workers: dict = {}
        Closable.instances.append(self)

    def close(self):
        self.closed += 1

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def scheduler_info(self):
        return {"workers": {}}


@pytest.fixture(autouse=True)
def fresh_instances():
    Closable.instances = []


@pytest.fixture
def fake_dask(monkeypatch):
    import dask.distributed

    monkeypatch.setattr(dask.distributed, "LocalCluster", type("LocalCluster", (Closable,), {}))
    monkeypatch.setattr(dask.distributed, "Client", type("Client", (Closable,), {}))


class FakeSlurmCluster(Closable):
    def __init__(self, **options):
        super().__init__(**options)
        self.scaled = []

    def scale(self, jobs):
        self.scaled.append(jobs)
        self.workers = {f"w{i}": SimpleNamespace(job_id=str(7 + i)) for i in range(jobs)}


@pytest.fixture
def fake_slurm(monkeypatch, fake_dask):
    """SLURM whose jobs pend forever (BeginTime); returns the clusters made."""
    made = []

    def cluster(jobs=0, **options):
        made.append(FakeSlurmCluster(**options))
        return made[-1]

    monkeypatch.setattr(slurm_module, "slurm_cluster", cluster)
    monkeypatch.setattr(slurm_module, "check_job_script", lambda cluster: None)
    monkeypatch.setattr(slurm_module, "squeue_states", lambda ids: {i: ("PENDING", "BeginTime") for i in ids})
    return made


@pytest.mark.parametrize("leave", ["normally", "error", "interrupt"])
def test_a_local_cluster_and_its_client_are_closed_on_every_exit(fake_dask, leave):
    def body():
        with Executor(workers=3).start() as client:
            assert type(client).__name__ == "Client"
            if leave == "error":
                raise RuntimeError("a point went wrong")
            if leave == "interrupt":
                raise KeyboardInterrupt

    if leave == "normally":
        body()
    else:
        with pytest.raises(RuntimeError if leave == "error" else KeyboardInterrupt):
            body()
    cluster, client = Closable.instances
    assert cluster.kwargs["n_workers"] == 3 and cluster.kwargs["threads_per_worker"] == 1
    assert cluster.closed == client.closed == 1


def test_an_address_client_is_closed_and_a_given_client_is_left_open(fake_dask):
    with pytest.raises(KeyboardInterrupt), Executor(scheduler="tcp://host:8786").start() as client:
        assert client.args == ("tcp://host:8786",)
        raise KeyboardInterrupt
    assert client.closed == 1
    mine = Closable()
    with Executor(workers=2, scheduler="tcp://elsewhere", client=mine).start() as client:
        assert client is mine
    assert mine.closed == 0
    with Executor(scheduler="synchronous").start() as client:
        assert client is None
    assert Executor(scheduler="synchronous").synchronous and not Executor().synchronous


def test_workers_must_be_a_positive_integer():
    for bad in (0, -1, 1.5, True):
        with pytest.raises(SweepError, match="workers must be a positive integer"):
            Executor(workers=bad)
    assert Executor(workers=5).cores == 5


def test_a_slurm_start_timeout_cancels_the_jobs_with_their_states(fake_slurm):
    lines = []
    executor = Executor(slurm=SlurmJobs(1, {"queue": "debug"}, start_timeout=0, report=lines.append))
    with pytest.raises(slurm_module.SlurmStartError, match=r"within 0 s \(job 7 PENDING \(BeginTime\)\)"):
        with executor.start():
            pytest.fail("no worker joined: the body must not run")
    (cluster,) = fake_slurm
    assert cluster.kwargs == {"queue": "debug"} and cluster.scaled == [1] and cluster.closed == 1
    assert lines == ["SLURM worker job 7 submitted: PENDING (BeginTime)"]


def test_an_interrupted_slurm_run_cancels_its_jobs(fake_slurm, monkeypatch):
    monkeypatch.setattr(slurm_module.WorkerJobs, "wait_for_worker", lambda self, client, timeout: None)
    with pytest.raises(KeyboardInterrupt), Executor(slurm=SlurmJobs(2, report=lambda line: None)).start():
        raise KeyboardInterrupt
    (cluster,) = fake_slurm
    assert cluster.scaled == [2] and cluster.closed == 1


def write_config(tmp_path, config=None):
    path = tmp_path / "sweep.yaml"
    path.write_text(yaml.safe_dump(config or CONFIG))
    return path


def test_ctrl_c_mid_run_exits_130_closing_the_cluster_and_releasing_the_lock(
    tmp_path, fake_dask, monkeypatch, capsys
):
    def interrupted(client, pf, grid, config, status, writer):
        assert type(client).__name__ == "Client"
        yield from ()
        raise KeyboardInterrupt

    monkeypatch.setattr(run_module, "_run_distributed", interrupted)
    path, out = write_config(tmp_path), tmp_path / "c.zarr"
    assert main(["sweep", str(path), "--out", str(out), "--workers", "2", "--no-progress", *HOOK]) == 130
    assert EXIT_INTERRUPTED == 130
    assert "interrupted; run the same command again to resume" in capsys.readouterr().err
    cluster, client = Closable.instances
    assert cluster.closed == client.closed == 1 and not lock_path(out).exists()
    monkeypatch.undo()
    args = ["sweep", str(path), "--out", str(out), "--scheduler", "synchronous", "--no-progress", *HOOK]
    assert main(args) == EXIT_OK


def test_slurm_jobs_are_submitted_only_when_the_run_has_points_to_compute(tmp_path, fake_slurm, capsys):
    path, out = write_config(tmp_path), tmp_path / "c.zarr"
    slurm = ["--slurm", "1", "--slurm-start-timeout", "0"]
    args = ["sweep", str(path), "--out", str(out), "--no-progress", *HOOK]
    assert main([*args, *slurm]) == EXIT_BAD_INPUT  # the jobs pend: given up on, cancelled
    err = capsys.readouterr().err
    assert "no SLURM worker joined within 0 s (job 7 PENDING (BeginTime)); jobs cancelled" in err
    assert "Traceback" not in err and fake_slurm[-1].closed == 1
    assert not out.exists() and not lock_path(out).exists()  # nothing written before a worker joined
    assert main([*args, "--scheduler", "synchronous"]) == EXIT_OK
    assert main([*args, *slurm]) == EXIT_OK and len(fake_slurm) == 1  # finished: no job submitted
    other = write_config(tmp_path, {**CONFIG, "periods": 8})
    assert main(["sweep", str(other), "--out", str(out), "--no-progress", *HOOK, *slurm]) == EXIT_BAD_INPUT
    assert "different config" in capsys.readouterr().err and len(fake_slurm) == 1  # refused first


# --- the threaded executor (scheduler="threads"): points on threads of this process, no dask ---

REAL = {
    "name": "threads_real",
    "base": "fixed",
    "grid": {"A": [0.1, 0.3], "B": [0.5, 1.0, 2.0], "mu_t": [1.0]},
    "periods": 4,
    "window": 2,
    "numerics": {"n": 16, "steps_per_period": 100},
    "store": {"phases": 5, "f_max": 3.0, "tip": True},
}


def cube_values(path):
    """Every variable and attribute of a cube but the wall times and the run's dates, loaded (the bits to
    compare, as benchmarks/compare_cubes.py does)."""
    from foilsweep.sweep import open_cube

    ds = open_cube(path).drop_vars(list(TIMING)).load()
    for key in ("history", "created", "foilsweep_commit", "wall_seconds"):
        ds.attrs.pop(key, None)
    return ds


def test_the_threads_executor_yields_its_threads_and_stops_them_on_every_exit():
    from foilsweep.sweep.executor import LocalThreads

    executor = Executor(workers=3, scheduler="threads")
    assert executor.threaded and not executor.synchronous and executor.cores == 3
    assert not Executor().threaded and not Executor(scheduler="threads", client=object()).threaded
    with executor.start() as pool:
        assert isinstance(pool, LocalThreads) and pool.workers == 3
    assert pool._stopped.is_set()
    with pytest.raises(KeyboardInterrupt), executor.start() as pool:
        raise KeyboardInterrupt
    assert pool._stopped.is_set()


def test_local_threads_run_every_item_and_raise_a_thread_error_here():
    import threading

    from foilsweep.sweep.executor import LocalThreads

    names = set()

    def work(item):
        names.add(threading.current_thread().name)
        for k in range(item):
            yield (item, k)

    got = list(LocalThreads(2).imap(work, iter(range(1, 30))))
    assert sorted(got) == [(i, k) for i in range(1, 30) for k in range(i)]
    assert (
        names <= {"foilsweep-worker-0", "foilsweep-worker-1"} and threading.current_thread().name not in names
    )

    def broken(item):
        if item == 3:
            raise OSError("disk gone")
        yield item

    pool = LocalThreads(2)
    with pytest.raises(OSError, match="disk gone"):
        list(pool.imap(broken, range(10**6)))  # lazily consumed: the error stops the rest
    assert pool._stopped.is_set()


def test_the_kernel_releases_the_gil_in_every_compiled_function():
    """What makes the threads executor parallel: every numba entry point is compiled with nogil=True."""
    import numba

    from foilsweep.kernel import _broyden, _friction, _residual, _stepper

    dispatchers = [
        (module.__name__, name, obj)
        for module in (_broyden, _friction, _residual, _stepper)
        for name, obj in vars(module).items()
        if isinstance(obj, numba.core.registry.CPUDispatcher)
    ]
    assert len(dispatchers) >= 10
    assert [(m, n) for m, n, d in dispatchers if not d.targetoptions.get("nogil")] == []


def test_threads_give_the_same_bits_as_worker_processes_and_synchronous(tmp_path):
    """Real solver points (independent ones and a continuation branch each way): the threaded run equals a
    local cluster of worker processes and the synchronous run bit for bit."""
    import xarray as xr

    from foilsweep.sweep import run_sweep

    continuation = {
        **REAL,
        "name": "threads_branch",
        "grid": {"A": [0.1], "B": [0.5, 1.0, 2.0], "mu_t": [1.0]},
        "continuation": {"axis": "B", "directions": ["forward", "backward"]},
    }
    for config in (REAL, continuation):
        cubes = {}
        for how, executor in [
            ("threads", Executor(workers=2, scheduler="threads")),
            ("processes", Executor(workers=2)),
            ("synchronous", Executor(scheduler="synchronous")),
        ]:
            out = run_sweep(
                config, out=tmp_path / f"{config['name']}-{how}.zarr", progress=False, executor=executor
            )
            cubes[how] = cube_values(out)
        assert (cubes["threads"].status.values == 1).all(), cubes["threads"].message.values
        xr.testing.assert_identical(cubes["threads"], cubes["processes"])
        xr.testing.assert_identical(cubes["threads"], cubes["synchronous"])


def test_threads_record_failed_points_like_the_synchronous_run(tmp_path):
    import functools

    from foilsweep.sweep import run_sweep
    from foilsweep.sweep.standin import synthetic_point

    config = {**CONFIG, "grid": {"A": [0.1, 0.2], "B": [0.5, 1.0, 2.0, 4.0], "mu_t": [1.0, 3.0]}}
    failing = functools.partial(synthetic_point, fail_B_above=1.5)
    runs = {}
    for how, executor in [("threads", Executor(workers=2, scheduler="threads")), ("synchronous", None)]:
        out = tmp_path / f"{how}.zarr"
        scheduler = "synchronous" if executor is None else None
        run_sweep(
            config, out=out, scheduler=scheduler, executor=executor, progress=False, point_function=failing
        )
        runs[how] = cube_values(out)
    ds = runs["threads"]
    assert bool(((ds.status == 2) == (ds.B > 1.5)).all())
    assert "stand-in failure on purpose" in str(ds.message.sel(B=4.0, A=0.1, mu_t=1.0).values)
    assert ds.identical(runs["synchronous"])


def test_ctrl_c_in_a_thread_exits_130_releases_the_lock_and_the_run_resumes(tmp_path, monkeypatch, capsys):
    from foilsweep.sweep import open_cube

    log = tmp_path / "calls.log"
    monkeypatch.setenv("FOILSWEEP_STANDIN_LOG", str(log))
    monkeypatch.setenv("FOILSWEEP_STANDIN_SECONDS", "0.05")
    calls = {"n": 0}
    import foilsweep.sweep.standin as standin

    real = standin.synthetic_point

    def interrupted(parameters, config, restart=None):
        calls["n"] += 1
        if calls["n"] == 3:
            raise KeyboardInterrupt
        return real(parameters, config, restart)

    monkeypatch.setattr(standin, "synthetic_point", interrupted)
    path, out = write_config(tmp_path), tmp_path / "c.zarr"
    threads = ["--scheduler", "threads", "--workers", "2"]
    assert main(["sweep", str(path), "--out", str(out), "--no-progress", *threads, *HOOK]) == EXIT_INTERRUPTED
    assert "interrupted; run the same command again to resume" in capsys.readouterr().err
    assert not lock_path(out).exists()
    done = int((open_cube(out).status.values != 0).sum())
    assert done < 4
    monkeypatch.setattr(standin, "synthetic_point", real)
    assert main(["sweep", str(path), "--out", str(out), "--no-progress", *threads, *HOOK]) == EXIT_OK
    assert (open_cube(out).status.values == 1).all()


def test_an_interrupted_continuation_resumed_on_threads_equals_one_synchronous_run(tmp_path, monkeypatch):
    """A branch resumed on threads starts from the state stored with its last finished point (the stand-in's
    t_end counts the steps carried), so the cube equals an uninterrupted run."""
    import foilsweep.sweep.standin as standin
    from foilsweep.sweep import run_sweep

    config = {
        **CONFIG,
        "name": "branch",
        "grid": {"A": [0.1, 0.2], "B": [0.5, 1.0, 2.0, 4.0], "mu_t": [1.0]},
        "continuation": {"axis": "B", "directions": ["forward", "backward"]},
    }
    reference = run_sweep(
        config,
        out=tmp_path / "ref.zarr",
        scheduler="synchronous",
        progress=False,
        point_function=standin.synthetic_point,
    )
    calls = {"n": 0}

    def interrupted(parameters, config, restart=None):
        calls["n"] += 1
        if calls["n"] == 7:
            raise KeyboardInterrupt
        return standin.synthetic_point(parameters, config, restart)

    out, threads = tmp_path / "t.zarr", Executor(workers=2, scheduler="threads")
    with pytest.raises(KeyboardInterrupt):
        run_sweep(config, out=out, progress=False, point_function=interrupted, executor=threads)
    assert 0 < int((cube_values(out).status.values != 0).sum()) < 16
    run_sweep(config, out=out, progress=False, point_function=standin.synthetic_point, executor=threads)
    a, b = cube_values(out), cube_values(reference)
    assert (a.status.values == 1).all()
    assert a.identical(b)
