"""Issue 10, case by case: the lock, restart validation, integrity (verify, repair), size, the small ones,
and fault injection (kills in a row, concurrent runs, every kind of chunk damage, oversize grids)."""

from __future__ import annotations

import os
import random
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
import yaml
import zarr

import foilsweep
from foilsweep.cli import EXIT_BAD_INPUT, EXIT_DAMAGED, EXIT_INTERNAL, EXIT_LOCKED, main
from foilsweep.sweep import (
    ConfigError,
    CubeLockedError,
    TooLargeError,
    load_config,
    open_cube,
    run_sweep,
    verify_cube,
)
from foilsweep.sweep.cube import TIMING
from foilsweep.sweep.lock import CubeLock, _start_time, lock_path
from foilsweep.sweep.standin import synthetic_point

HOOK = ["--point-function", "foilsweep.sweep.standin:synthetic_point"]
CONFIG = {
    "name": "rel",
    "base": "fixed",
    "grid": {"A": [0.1, 0.2], "B": [0.5, 2.0], "mu_t": [1.0]},
    "periods": 4,
    "numerics": {"n": 8, "steps_per_period": 20},
}
SRC = str(Path(foilsweep.__file__).resolve().parents[1])


def write_config(tmp_path: Path, config=None, name="sweep.yaml") -> Path:
    path = tmp_path / name
    path.write_text(yaml.safe_dump(config or CONFIG))
    return path


def sweep_args(config: Path, out: Path, *extra) -> list[str]:
    return [
        "sweep",
        str(config),
        "--out",
        str(out),
        "--scheduler",
        "synchronous",
        "--no-progress",
        *HOOK,
        *extra,
    ]


def cli(*args, env=None, **kw) -> subprocess.Popen:
    env = {**os.environ, "PYTHONPATH": SRC, **(env or {})}
    return subprocess.Popen([sys.executable, "-m", "foilsweep.cli", *args], env=env, **kw)


def finished_cube(tmp_path: Path, config=None, name="c.zarr") -> tuple[Path, Path]:
    path = write_config(tmp_path, config)
    out = tmp_path / name
    assert main(sweep_args(path, out)) == 0
    return path, out


def data(out: Path) -> xr.Dataset:
    return open_cube(out).load().drop_vars(list(TIMING)).drop_attrs()


# ------------------------------------------------------------------------------------------------ 1. lock


def test_a_locked_cube_refuses_a_second_run_and_overwrite_naming_the_holder(tmp_path, capsys):
    path, out = finished_cube(tmp_path)
    before = data(out)
    with CubeLock(out):
        with pytest.raises(CubeLockedError, match=f"pid {os.getpid()} on "):
            run_sweep(path, out=out, scheduler="synchronous", progress=False, point_function=synthetic_point)
        assert main(sweep_args(path, out, "--overwrite")) == EXIT_LOCKED
        assert f"in use by another foilsweep run (pid {os.getpid()}" in capsys.readouterr().err
    xr.testing.assert_identical(data(out), before)
    assert not lock_path(out).exists()  # released: no file left on a clean exit
    assert main(sweep_args(path, out, "--overwrite")) == 0


def test_two_concurrent_runs_on_one_out_one_computes_the_other_refuses(tmp_path):
    # The issue's case: configs differing only in periods, started together on the same --out.
    a = write_config(tmp_path, {**CONFIG, "periods": 6}, name="a.yaml")
    b = write_config(tmp_path, {**CONFIG, "periods": 4}, name="b.yaml")
    out = tmp_path / "c.zarr"
    # each point takes 1.5 s, so the first run holds the lock for 6 s: longer than the other's start-up
    # (imports) takes on a loaded machine, where 0.5 s let one run finish before the other got there
    env = {"FOILSWEEP_STANDIN_SECONDS": "1.5", "FOILSWEEP_STANDIN_LOG": str(tmp_path / "log")}
    procs = [cli(*sweep_args(c, out), env=env, stderr=subprocess.PIPE, text=True) for c in (a, b)]
    results = [(p.wait(timeout=120), p.stderr.read()) for p in procs]
    codes = sorted(code for code, _ in results)
    assert codes == [0, EXIT_LOCKED], results
    winner = [c for (code, _), c in zip(results, (6, 4), strict=True) if code == 0][0]
    ds = open_cube(out)
    assert ds.attrs["periods"] == winner and (ds.t_end.values == winner).all()
    assert len((tmp_path / "log").read_text().splitlines()) == 4  # every point computed once, by one run
    loser = [err for code, err in results if code == EXIT_LOCKED][0]
    assert "in use by another foilsweep run (pid" in loser and "Traceback" not in loser


@pytest.mark.parametrize("record", ["none yet", "a dead holder's"])
def test_a_run_refused_while_the_holder_writes_its_record_still_names_the_holder(tmp_path, record):
    # The winner of a race takes the flock, then writes its record: a run refused in between must wait
    # for the record rather than say "another process" (or name the dead holder being taken over).
    import fcntl
    import json
    import threading

    from foilsweep.sweep.lock import _me

    out = tmp_path / "c.zarr"
    path = lock_path(out)
    fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o644)
    if record == "a dead holder's":
        os.pwrite(fd, json.dumps({**_me(), "pid": 2**22 + 12345}).encode(), 0)  # above pid_max: dead
    fcntl.flock(fd, fcntl.LOCK_EX)

    def write_record():
        time.sleep(0.3)
        os.ftruncate(fd, 0)
        os.pwrite(fd, json.dumps(_me()).encode(), 0)

    writer = threading.Thread(target=write_record)
    writer.start()
    try:
        with pytest.raises(CubeLockedError, match=f"pid {os.getpid()} on "):
            CubeLock(out).acquire()
    finally:
        writer.join()
        os.close(fd)


def test_the_lock_of_a_killed_run_is_taken_over(tmp_path, capsys):
    path = write_config(tmp_path)
    out = tmp_path / "c.zarr"
    code = (
        "import os, signal; from foilsweep.sweep.lock import CubeLock; "
        f"CubeLock({str(out)!r}).acquire(); os.kill(os.getpid(), signal.SIGKILL)"
    )
    subprocess.run([sys.executable, "-c", code], env={**os.environ, "PYTHONPATH": SRC}, check=False)
    assert lock_path(out).read_text()  # the dead run's record is still there
    assert main(["sweep", str(path), "--out", str(out), "--scheduler", "synchronous", *HOOK]) == 0
    assert "took over the lock of a run that is gone" in capsys.readouterr().err


def test_a_record_of_a_live_process_is_believed_even_when_flock_is_free(tmp_path):
    # A file system whose flock does not reach other clients: the record (pid, host, boot id, start) decides.
    import json
    import socket

    from foilsweep.sweep.lock import _boot_id

    out = tmp_path / "c.zarr"
    ppid = os.getppid()
    record = {
        "pid": ppid,
        "host": socket.gethostname(),
        "boot_id": _boot_id(),
        "start_time": _start_time(ppid),
    }
    lock_path(out).write_text(json.dumps(record))
    with pytest.raises(CubeLockedError, match=f"pid {ppid}"):
        CubeLock(out).acquire()
    record["start_time"] = "1"  # the pid now belongs to another process: stale
    lock_path(out).write_text(json.dumps(record))
    with CubeLock(out) as lock:
        assert lock.taken_over["pid"] == ppid


# ------------------------------------------------------------------------------------------ 2. restarts


@pytest.fixture(scope="module")
def trajectory():
    return foilsweep.simulate(A=0.1, B=1.0, mu_t=1.0, n=16, steps_per_period=100, periods=1)


def test_the_issue_abort_is_a_value_error_now(tmp_path):
    script = textwrap.dedent(
        """
        import foilsweep
        ds = foilsweep.simulate(A=.1, B=1, mu_t=1, n=16, steps_per_period=100, periods=1)
        ds.attrs["n"] = 8
        try:
            foilsweep.simulate(restart=ds, periods=1)
        except ValueError as exc:
            print("refused:", exc)
        """
    )
    done = subprocess.run(
        [sys.executable, "-c", script], env={**os.environ, "PYTHONPATH": SRC}, capture_output=True, text=True
    )
    assert done.returncode == 0, done.stderr  # was 134: free(): invalid next size
    assert "refused: restart.restart_position has shape (2, 2, 17), but n = 8" in done.stdout


def _edited(ds, *, attrs=None, drop_attr=None, field=None, value=None):
    out = ds.copy(deep=True)
    out.attrs = dict(ds.attrs, **(attrs or {}))
    if drop_attr:
        del out.attrs[drop_attr]
    if field:
        out[field] = value(out[field])
    return out


@pytest.mark.parametrize(
    "edit, expected",
    [
        (dict(attrs={"n": 8}), "restart.restart_position has shape"),
        (dict(attrs={"base": "free"}), "restart.restart_unknowns has shape"),
        (dict(attrs={"n": 8.0}), "restart.attrs['n'] must be an integer"),
        (dict(attrs={"steps_per_period": 50}), "restart_t"),
        (dict(attrs={"restart_step": -3}), "restart_step"),
        (dict(drop_attr="restart_step"), "restart.attrs['restart_step'] is missing"),
        (dict(drop_attr="restart_t"), "restart.attrs['restart_t'] is missing"),
        (dict(drop_attr="base"), "restart.attrs['base'] is missing"),
        (dict(attrs={"B": float("nan")}), "B"),
        (
            dict(field="restart_inverse_jacobian", value=lambda v: v * np.nan),
            "restart_inverse_jacobian holds non",
        ),
        (dict(field="restart_levels", value=lambda v: v * 0 + 7), "restart_levels must be within"),
        (dict(field="restart_levels", value=lambda v: v.astype(float)), "restart_levels must hold integers"),
        (
            dict(
                field="restart_position", value=lambda v: (("history", "component", "s5"), v.values[..., :5])
            ),
            "restart_position has shape",
        ),
        (dict(field="restart_accumulators", value=lambda v: v.astype(str)), "restart_accumulators must hold"),
    ],
)
def test_every_restart_field_is_checked_before_the_kernel(trajectory, edit, expected):
    with pytest.raises(ValueError) as info:
        foilsweep.simulate(restart=_edited(trajectory, **edit), periods=0.1)
    assert expected in str(info.value)


def test_a_concatenated_trajectory_is_refused_saying_what_to_pass(trajectory):
    b = foilsweep.simulate(restart=trajectory, periods=1)
    joined = xr.concat([trajectory, b], "t")
    with pytest.raises(ValueError, match=r"xr.concat.*Pass the Dataset the last simulate\(\) call returned"):
        foilsweep.simulate(restart=joined, periods=1)
    # joined without stacking the state: the first piece's state, which the saved times go past
    minimal = xr.concat([trajectory, b], "t", data_vars="minimal", coords="minimal", compat="override")
    with pytest.raises(ValueError, match="saved times go past its restart state"):
        foilsweep.simulate(restart=minimal, periods=1)
    assert float(foilsweep.simulate(restart=b, periods=1).t[-1]) == 3.0


# ----------------------------------------------------------------------------------------- 3. integrity


def _chunk(out: Path, name: str, index=(1, 1, 0)) -> Path:
    arr = zarr.open_array(str(out / name), mode="r")
    tail = (0,) * (arr.ndim - len(index))
    return out / name / "c" / "/".join(map(str, (*index, *tail)))


DAMAGE = {
    "truncated": lambda f: f.write_bytes(f.read_bytes()[:3]),
    "emptied": lambda f: f.write_bytes(b""),
    "flipped byte": lambda f: f.write_bytes(bytes([f.read_bytes()[0] ^ 0xFF]) + f.read_bytes()[1:]),
    "garbage": lambda f: f.write_bytes(os.urandom(40)),
    "deleted": lambda f: f.unlink(),
}


@pytest.mark.parametrize("variable", ["amplitude", "tip_y", "status", "message"])
@pytest.mark.parametrize("kind", list(DAMAGE))
def test_each_kind_of_chunk_damage_is_named_and_recomputed(tmp_path, capsys, monkeypatch, variable, kind):
    path, out = finished_cube(tmp_path)
    reference = data(out)
    chunk = _chunk(out, variable)
    DAMAGE[kind](chunk)
    report = verify_cube(out)
    if kind == "deleted" and variable == "status":
        assert report.ok  # a point without status is pending: resume simply runs it
    else:
        assert report.points == [(1, 1, 0)], report.describe()
        assert main(["verify", str(out)]) == EXIT_DAMAGED
        text = capsys.readouterr().out
        assert "damaged A=0.2, B=2, mu_t=1:" in text and f"{variable}/c/1/1/0" in text
    log = tmp_path / "log"
    monkeypatch.setenv("FOILSWEEP_STANDIN_LOG", str(log))
    assert main(sweep_args(path, out)) == 0
    assert log.read_text().split()[:2] == ["0.2", "2.0"] and len(log.read_text().splitlines()) == 1
    assert verify_cube(out).ok and main(["verify", str(out)]) == 0
    xr.testing.assert_identical(data(out), reference)


def test_retry_failed_also_recomputes_damaged_points(tmp_path, monkeypatch):
    monkeypatch.setenv("FOILSWEEP_STANDIN_FAIL_B", "1.0")
    path, out = finished_cube(tmp_path)
    DAMAGE["truncated"](_chunk(out, "amplitude", (0, 0, 0)))
    monkeypatch.delenv("FOILSWEEP_STANDIN_FAIL_B")
    assert main(sweep_args(path, out, "--retry-failed", "--strict")) == 0
    assert (open_cube(out).status.values == 1).all() and verify_cube(out).ok


def test_damaged_coordinates_are_refused_not_recomputed(tmp_path, capsys):
    path, out = finished_cube(tmp_path)
    DAMAGE["flipped byte"](out / "B" / "c" / "0")
    assert main(["verify", str(out)]) == EXIT_DAMAGED
    assert main(sweep_args(path, out)) == EXIT_DAMAGED
    assert "re-create the cube (--overwrite)" in capsys.readouterr().err


def test_show_says_damaged_instead_of_converged(tmp_path, capsys):
    _, out = finished_cube(tmp_path)
    DAMAGE["truncated"](_chunk(out, "status"))
    assert main(["show", str(out)]) == 0
    assert "status: DAMAGED" in capsys.readouterr().out
    assert main(["show", str(out), "--verify"]) == EXIT_DAMAGED
    assert "damaged A=0.2, B=2, mu_t=1: status/c/1/1/0: unreadable" in capsys.readouterr().out


def test_show_says_a_damaged_max_turning_and_still_describes_the_rest(tmp_path, capsys):
    _, out = finished_cube(tmp_path)
    DAMAGE["truncated"](_chunk(out, "max_turning"))
    assert main(["show", str(out)]) == 0
    text = capsys.readouterr().out
    assert "under-resolved: max_turning DAMAGED" in text and "status: 0 pending, 4 converged" in text


def test_an_old_cube_without_checksums_still_opens_and_resumes(tmp_path, monkeypatch):
    from foilsweep.sweep import cube

    monkeypatch.setattr(
        cube, "checksum_codecs", lambda compress: [zarr.codecs.ZstdCodec()] if compress else []
    )
    monkeypatch.setattr(cube, "INTEGRITY", "none")
    path, out = finished_cube(tmp_path)
    monkeypatch.undo()
    assert "crc32c" not in (out / "amplitude" / "zarr.json").read_text()
    assert verify_cube(out).ok and not verify_cube(out).checksums
    DAMAGE["truncated"](_chunk(out, "tip_y"))  # compressed: still found
    DAMAGE["emptied"](_chunk(out, "status", (0, 0, 0)))  # raw bytes: the issue's "cannot reshape"
    assert verify_cube(out).points == [(0, 0, 0), (1, 1, 0)]
    assert main(sweep_args(path, out)) == 0
    assert verify_cube(out).ok and (open_cube(out).status.values == 1).all()


# -------------------------------------------------------------------------------------- 4. fault injection


def test_killed_at_random_moments_three_times_then_resumed_equals_one_run(tmp_path):
    config = {**CONFIG, "grid": {"A": [0.1, 0.2, 0.3], "B": [0.5, 1.0, 2.0, 4.0], "mu_t": [1.0]}}
    path = write_config(tmp_path, config)
    out, reference = tmp_path / "killed.zarr", tmp_path / "reference.zarr"
    rng = random.Random(10)
    env = {"FOILSWEEP_STANDIN_SECONDS": "0.15"}
    for _ in range(3):
        proc = cli(*sweep_args(path, out), env=env, stderr=subprocess.DEVNULL, start_new_session=True)
        time.sleep(rng.uniform(1.0, 3.0))  # start-up, template, or mid-point writes
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait(timeout=30)
    assert main(sweep_args(path, out)) == 0
    assert not list(tmp_path.glob(".killed.zarr.template-*"))
    assert main(sweep_args(path, reference)) == 0
    xr.testing.assert_identical(data(out), data(reference))
    assert verify_cube(out).ok


def test_a_million_point_grid_plans_and_writes_its_template_in_seconds(tmp_path):
    config = {
        **CONFIG,
        "grid": {k: {"start": 0.1, "stop": 1.0, "num": 100} for k in ("A", "B", "mu_t")},
    }
    path = write_config(tmp_path, config)
    script = textwrap.dedent(
        f"""
        import resource, sys, time
        from foilsweep.cli import main
        from foilsweep.sweep import expand_grid, load_config
        from foilsweep.sweep.cube import write_template
        start = time.perf_counter()
        assert main(["sweep", {str(path)!r}, "--out", {str(tmp_path / "big.zarr")!r}, "--dry-run",
                     "--no-measure"]) in (0, 2)  # 2: refused, e.g. for inodes, with the numbers
        config = load_config({str(path)!r})
        write_template({str(tmp_path / "big.zarr")!r}, config, expand_grid(config))
        print("seconds", time.perf_counter() - start)
        print("megabytes", resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024)
        """
    )
    done = subprocess.run(
        [sys.executable, "-c", script], env={**os.environ, "PYTHONPATH": SRC}, capture_output=True, text=True
    )
    assert done.returncode == 0, done.stderr
    numbers = dict(
        line.split() for line in done.stdout.splitlines() if line.split()[0] in ("seconds", "megabytes")
    )
    assert "1000000 points" in done.stdout
    # "in seconds", not minutes: a per-point Python cost would take minutes at 1e6 points. 30 s, not 10: it
    # took 11 s once with four jobs on the 2 cores (a CI rehearsal beside tests and a sweep)
    assert float(numbers["seconds"]) < 30 and float(numbers["megabytes"]) < 1024
    assert open_cube(tmp_path / "big.zarr").status.shape == (100, 100, 100)


def test_oversize_grids_are_refused_before_work_with_the_numbers(tmp_path, monkeypatch, capsys):
    from foilsweep.sweep import size

    path = write_config(tmp_path)
    out = tmp_path / "c.zarr"
    monkeypatch.setattr(size, "free_disk", lambda p: (10_000, None, 4096))
    with pytest.raises(TooLargeError, match=r"the cube needs about .* for 4 points .* has 9.77 KiB free"):
        run_sweep(path, out=out, scheduler="synchronous", progress=False, point_function=synthetic_point)
    assert not out.exists() and not lock_path(out).exists()
    monkeypatch.setattr(size, "free_disk", lambda p: (10**12, 10, 4096))
    assert main(sweep_args(path, out)) == EXIT_BAD_INPUT
    assert "free inodes" in capsys.readouterr().err
    monkeypatch.undo()
    huge = write_config(
        tmp_path, {**CONFIG, "numerics": {"n": 100000, "steps_per_period": 20}}, name="h.yaml"
    )
    assert main(sweep_args(huge, out)) == EXIT_BAD_INPUT
    assert "of memory" in capsys.readouterr().err and not out.exists()
    assert main(["sweep", str(huge), "--out", str(out), "--dry-run", "--no-measure"]) == EXIT_BAD_INPUT
    assert "refused: sweep rel would not fit" in capsys.readouterr().out


def test_an_unexpected_error_is_one_line_its_own_code_and_leaves_no_temporary(tmp_path, monkeypatch, capsys):
    from foilsweep.sweep import cube

    def boom(*a, **k):
        raise MemoryError("Unable to allocate 74.5 GiB")

    monkeypatch.setattr(cube, "consolidate", boom)  # inside the template's temporary directory
    path = write_config(tmp_path)
    assert main(sweep_args(path, tmp_path / "c.zarr")) == EXIT_INTERNAL
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "internal error: MemoryError: Unable to allocate" in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["sweep.yaml"]


# ------------------------------------------------------------------------------------- 5. the smaller ones


def test_simulate_and_the_config_share_the_numerics_contract(tmp_path):
    with pytest.raises(ValueError, match=r"save_every must divide steps_per_period \(100\)"):
        foilsweep.simulate(A=0.1, B=1.0, mu_t=1.0, n=8, steps_per_period=100, save_every=3, periods=1)
    with pytest.raises(ValueError, match=r"save_every \(100\) exceeds the run's 50 steps"):
        foilsweep.simulate(A=0.1, B=1.0, mu_t=1.0, n=8, steps_per_period=100, save_every=100, periods=0.5)
    with pytest.raises(ConfigError, match=r"numerics.n: must be at least 8, got 4"):
        load_config(write_config(tmp_path, {**CONFIG, "numerics": {"n": 4}}))


def test_kappa0_errors_name_kappa0():
    def raising(s):
        raise ZeroDivisionError("my bug")

    with pytest.raises(ValueError, match="kappa0: the callable raised ZeroDivisionError: my bug"):
        foilsweep.simulate(A=0.1, B=1.0, mu_t=1.0, n=8, steps_per_period=20, periods=1, kappa0=raising)
    with pytest.raises(ValueError, match="kappa0 must be a callable of s or numbers"):
        foilsweep.simulate(A=0.1, B=1.0, mu_t=1.0, n=8, steps_per_period=20, periods=1, kappa0="abc")
    with pytest.raises(ValueError, match="kappa_t0 must be"):
        foilsweep.simulate(A=0.1, B=1.0, mu_t=1.0, n=8, steps_per_period=20, periods=1, kappa_t0=[object()])


def test_unsorted_axes_are_stored_sorted_so_slices_select(tmp_path):
    config = {
        **CONFIG,
        "grid": {"A": [0.3, 0.1, 0.2], "B": {"start": 2.0, "stop": 0.5, "num": 2}, "mu_t": [1.0]},
    }
    _, out = finished_cube(tmp_path, config)
    ds = open_cube(out)
    assert ds.A.values.tolist() == [0.1, 0.2, 0.3] and ds.B.values.tolist() == [0.5, 2.0]
    assert ds.sel(A=slice(0.1, 0.2)).sizes["A"] == 2
    assert float(ds.amplitude.sel(A=0.3, B=0.5, mu_t=1.0)) == pytest.approx(0.3 * 3 / 2 + 0.01)


def test_a_duplicate_yaml_key_is_refused(tmp_path):
    path = tmp_path / "dup.yaml"
    path.write_text(yaml.safe_dump(CONFIG) + "periods: 8\n")
    with pytest.raises(ConfigError, match=r"duplicate key 'periods' \(first given on line \d+\)"):
        load_config(path)


def test_an_old_cube_with_unsorted_axes_resumes_into_the_right_places(tmp_path, monkeypatch):
    from foilsweep.sweep import grid as grid_module
    from foilsweep.sweep.standin import expected_amplitude

    config = {**CONFIG, "grid": {"A": [0.2, 0.1], "B": [2.0, 0.5], "mu_t": [1.0]}}
    monkeypatch.setattr(grid_module, "axis_values", grid_module._axis_values)  # as before sorting
    path, out = finished_cube(tmp_path, config)
    monkeypatch.undo()
    assert open_cube(out).A.values.tolist() == [0.2, 0.1]
    zarr.open_array(str(out / "status"), mode="r+")[0, 1, 0] = 0  # A = 0.2, B = 0.5 pending again
    zarr.open_array(str(out / "amplitude"), mode="r+")[0, 1, 0] = -1.0
    assert main(sweep_args(path, out)) == 0
    ds = open_cube(out)
    for a in (0.1, 0.2):
        for b in (0.5, 2.0):
            value = float(ds.amplitude.sel(A=a, B=b, mu_t=1.0))
            assert value == pytest.approx(expected_amplitude(a, b, 1.0, 1.0))
