"""Sweeps end to end on stand-in points: cube layout, attributes, failures, resume, refusal, continuation."""

from __future__ import annotations

import copy
import functools
import json
import shutil
import time
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
import zarr

import foilsweep
from foilsweep.sweep import ConfigError, FailedPointsError, SweepError, open_cube, run_sweep
from foilsweep.sweep.cube import TIMING
from foilsweep.sweep.standin import expected_amplitude, synthetic_point

CONFIG = {
    "name": "standin",
    "base": "fixed",
    "grid": {"A": [0.1, 0.2], "B": [0.5, 2.0], "mu_t": [1.0]},
    "periods": 4,
    "numerics": {"n": 8, "steps_per_period": 20},
    "store": {"phases": 4, "f_max": 2.0},
}


def run(config, out, **kwargs):
    kwargs.setdefault("point_function", synthetic_point)
    return run_sweep(config, out=out, scheduler="synchronous", progress=False, **kwargs)


def log_lines(path: Path) -> list[str]:
    return path.read_text().splitlines() if path.exists() else []


def test_two_by_two_cube_layout_values_and_attributes(tmp_path):
    out = run(CONFIG, tmp_path / "c.zarr")
    ds = open_cube(out)
    assert foilsweep.open_cube is open_cube
    assert ds["status"].dims == ("A", "B", "mu_t")
    assert ds["status"].shape == (2, 2, 1)
    assert (ds.status.values == 1).all()
    np.testing.assert_array_equal(ds["mu_f"].values, ds["mu_t"].values)
    assert ds["mu_f"].dims == ("mu_t",)
    for a in ds.A.values:
        for b in ds.B.values:
            got = float(ds.amplitude.sel(A=a, B=b, mu_t=1.0))
            assert got == pytest.approx(expected_amplitude(a, b, 1.0, 1.0), rel=1e-12)
    assert ds.amplitude_positive.dims == ("A", "B", "mu_t", "window_period")
    assert ds.sizes["window_period"] == 2 and ds.sizes["phase"] == 4 and ds.sizes["s"] == 9
    # window 2 periods x (20 / 1 saved samples per period) + 1 (closed window)
    assert ds.sizes["sample"] == 2 * 20 + 1
    np.testing.assert_allclose(ds.frequency.values, np.arange(5) / 2)
    for name, var in ds.variables.items():
        assert "long_name" in var.attrs and "units" in var.attrs, name
    assert ds.status.attrs["flag_meanings"] == "pending converged failed"
    for key in ("title", "source", "history", "references", "config", "config_yaml", "numerics", "protocol"):
        assert key in ds.attrs, key
    assert ds.attrs["source"] == f"foilsweep {foilsweep.__version__}"
    assert json.loads(ds.attrs["config"])["periods"] == 4
    import yaml

    assert yaml.safe_load(ds.attrs["config_yaml"]) == CONFIG  # a dict config is kept as YAML too
    assert "last 2 periods" in ds.attrs["protocol"]
    # chunk 1 along the swept dims, whole along the others; explicit zarr v3; consolidated at the end
    group = zarr.open_group(str(out), mode="r")
    assert group.metadata.zarr_format == 3
    assert group["shape_x"].chunks == (1, 1, 1, 4, 9)
    assert "consolidated_metadata" in (out / "zarr.json").read_text()
    plain = xr.open_zarr(out)
    xr.testing.assert_identical(plain.load(), ds.load())
    # the everyday idiom works on the whole cube, strings included
    ok = ds.where(ds.status == 1).load()
    assert int(ok.amplitude.notnull().sum()) == int((ds.status == 1).sum()) > 0


def test_open_cube_without_dask_reads_the_same_cube(tmp_path):
    # chunks=None (what the workflow's figures and fits use) must be the same Dataset, only not dask-backed
    out = run(dict(CONFIG, grid={**CONFIG["grid"], "mu_t": [1.0, 3.0]}), tmp_path / "c.zarr")
    lazy, whole = open_cube(out), open_cube(out, chunks=None)
    assert lazy["amplitude"].chunks is not None and whole["amplitude"].chunks is None
    assert set(whole.variables) == set(lazy.variables)
    xr.testing.assert_identical(whole.load(), lazy.load())
    ok = whole.where(whole.status == 1)  # the idiom docs/sweeps.md gives works without dask too
    assert int(ok.amplitude.notnull().sum()) == 8


def test_mu_f_axis_is_a_dimension(tmp_path):
    config = copy.deepcopy(CONFIG)
    config["grid"]["mu_f"] = [0.01, 0.1, 1.0]
    ds = open_cube(run(config, tmp_path / "c.zarr"))
    assert ds.status.dims == ("A", "B", "mu_t", "mu_f")
    got = float(ds.amplitude.sel(A=0.2, B=0.5, mu_t=1.0, mu_f=0.1))
    assert got == pytest.approx(expected_amplitude(0.2, 0.5, 1.0, 0.1))


def test_failed_point_is_recorded_and_the_sweep_goes_on(tmp_path):
    failing = functools.partial(synthetic_point, fail_B_above=1.0)
    out = run(CONFIG, tmp_path / "c.zarr", point_function=failing)
    ds = open_cube(out)
    failed = ds.sel(B=2.0)
    assert (failed.status.values == 2).all()
    assert all("ConvergenceError: stand-in failure on purpose" in m for m in failed.message.values.ravel())
    assert "t=1.5" in str(failed.message.values.ravel()[0])
    assert np.isnan(failed.amplitude.values).all()
    assert (ds.sel(B=0.5).status.values == 1).all()
    assert (ds.sel(B=0.5).message.values == "").all()
    with pytest.raises(FailedPointsError, match="2 of 4 points failed"):
        run(CONFIG, tmp_path / "strict.zarr", point_function=failing, strict=True)
    # strict still leaves a complete cube behind
    assert (open_cube(tmp_path / "strict.zarr").status.values != 0).all()


def test_a_point_of_the_wrong_shape_fails_that_point_only(tmp_path):
    def bad_shape(parameters, config, restart=None):
        values, state = synthetic_point(parameters, config, restart)
        if parameters["A"] > 0.15:
            values["tip_y"] = np.zeros(3)
        return values, state

    ds = open_cube(run(CONFIG, tmp_path / "c.zarr", point_function=bad_shape))
    assert (ds.sel(A=0.2).status.values == 2).all()
    assert "cannot store the point" in str(ds.sel(A=0.2).message.values.ravel()[0])
    assert (ds.sel(A=0.1).status.values == 1).all()


def test_resume_runs_only_unfinished_points(tmp_path, monkeypatch):
    log = tmp_path / "calls.log"
    monkeypatch.setenv("FOILSWEEP_STANDIN_LOG", str(log))
    out = run(CONFIG, tmp_path / "c.zarr")
    complete = open_cube(out).load()
    assert len(log_lines(log)) == 4
    status = zarr.open_array(str(out / "status"), mode="r+")
    status[0, 1, 0] = 0  # as if the run had died with this point in flight
    run(CONFIG, out)
    lines = log_lines(log)
    assert len(lines) == 5 and lines[-1].split()[:2] == ["0.1", "2.0"]
    again = open_cube(out).load()
    xr.testing.assert_equal(again.drop_vars(list(TIMING)), complete.drop_vars(list(TIMING)))
    assert "resumed" in again.attrs["history"]
    run(CONFIG, out)  # nothing left to do
    assert len(log_lines(log)) == 5


def test_a_different_config_is_refused_unless_overwrite(tmp_path):
    out = run(CONFIG, tmp_path / "c.zarr")
    changed = copy.deepcopy(CONFIG)
    changed["periods"] = 6
    changed["grid"]["B"] = [0.5, 3.0]
    with pytest.raises(SweepError, match=r"different config \(differs in: grid.B, periods"):
        run(changed, out)
    assert json.loads(open_cube(out).attrs["config"])["periods"] == 4  # untouched
    run(changed, out, overwrite=True)
    ds = open_cube(out)
    assert json.loads(ds.attrs["config"])["periods"] == 6
    np.testing.assert_array_equal(ds.B.values, [0.5, 3.0])
    # the description does not change the content: resuming with another one is fine
    run({**changed, "description": "new words"}, out)

    other = tmp_path / "not_a_cube"
    other.mkdir()
    (other / "precious.txt").write_text("keep me")
    for overwrite in (False, True):
        with pytest.raises(SweepError, match="not a foilsweep cube"):
            run(CONFIG, other, overwrite=overwrite)
    assert (other / "precious.txt").exists()
    (tmp_path / "empty").mkdir()
    assert (open_cube(run(CONFIG, tmp_path / "empty")).status.values == 1).all()


def test_invalid_config_writes_nothing(tmp_path):
    bad = copy.deepcopy(CONFIG)
    bad["grid"]["B"] = {"start": 0.5, "stop": 2.0, "num": -3}
    with pytest.raises(ConfigError, match=r"grid.B.num: must be a positive integer, got -3"):
        run(bad, tmp_path / "c.zarr")
    assert not (tmp_path / "c.zarr").exists()
    with pytest.raises(SweepError, match="workers must be a positive integer"):
        run_sweep(CONFIG, out=tmp_path / "w.zarr", workers=0, progress=False)


def test_continuation_carries_state_along_two_branches(tmp_path):
    config = copy.deepcopy(CONFIG)
    config["grid"]["B"] = [0.5, 1.0, 2.0]
    config["continuation"] = {"axis": "B"}
    ds = open_cube(run(config, tmp_path / "c.zarr"))
    assert ds.status.dims == ("branch", "A", "B", "mu_t")
    assert list(ds.branch.values) == ["forward", "backward"]
    # t_end counts the steps taken in the branch: forward climbs with B, backward with falling B
    np.testing.assert_array_equal(ds.t_end.sel(branch="forward", A=0.1, mu_t=1.0).values, [4, 8, 12])
    np.testing.assert_array_equal(ds.t_end.sel(branch="backward", A=0.1, mu_t=1.0).values, [12, 8, 4])
    assert "continuation along B" in ds.attrs["protocol"]


def forward_branch(tmp_path, monkeypatch):
    """A forward continuation in B over three values, and the log file counting its simulations."""
    config = copy.deepcopy(CONFIG)
    config["grid"]["B"] = [0.5, 1.0, 2.0]
    config["continuation"] = {"axis": "B", "directions": ["forward"]}
    log = tmp_path / "calls.log"
    monkeypatch.setenv("FOILSWEEP_STANDIN_LOG", str(log))
    return config, log


def test_continuation_resume_starts_from_the_stored_state(tmp_path, monkeypatch):
    config, log = forward_branch(tmp_path, monkeypatch)
    out = run(config, tmp_path / "c.zarr")
    complete = open_cube(out).load()
    assert str(complete.restart_state.values[0, 1, 1, 0]).startswith("json:")
    status = zarr.open_array(str(out / "status"), mode="r+")
    status[0, 1, 2, 0] = 0  # the last point of the A = 0.2 branch is lost
    before = len(log_lines(log))
    run(config, out)
    assert len(log_lines(log)) - before == 1  # only the lost point, from its neighbour's stored state
    xr.testing.assert_equal(open_cube(out).load().drop_vars(list(TIMING)), complete.drop_vars(list(TIMING)))


def test_continuation_resume_without_stored_states_rebuilds_them(tmp_path, monkeypatch):
    config, log = forward_branch(tmp_path, monkeypatch)
    out = run(config, tmp_path / "c.zarr")
    complete = open_cube(out).load()
    group = zarr.open_group(str(out), mode="r+")
    del group["restart_state"]  # a cube written before states were stored
    group["status"][0, 1, 2, 0] = 0
    before = len(log_lines(log))
    run(config, out)
    assert len(log_lines(log)) - before == 3  # two re-run (not re-written) to rebuild the state, one new
    again = open_cube(out).load()
    xr.testing.assert_equal(again.drop_vars(list(TIMING)), complete.drop_vars([*TIMING, "restart_state"]))


def test_a_continuation_branch_goes_on_from_its_last_converged_state(tmp_path):
    config = copy.deepcopy(CONFIG)
    config["grid"]["B"] = [0.5, 1.0, 2.0, 3.0]
    config["continuation"] = {"axis": "B", "directions": ["forward"]}

    def fails_at_two(parameters, config, restart=None):
        if parameters["B"] == 2.0:
            raise ValueError("B = 2 is out of reach")
        return synthetic_point(parameters, config, restart)

    ds = open_cube(run(config, tmp_path / "c.zarr", point_function=fails_at_two))
    branch = ds.sel(branch="forward", A=0.1, mu_t=1.0)
    np.testing.assert_array_equal(branch.status.values, [1, 1, 2, 1])
    assert np.isnan(float(branch.t_end.sel(B=2.0)))
    assert float(branch.t_end.sel(B=3.0)) == 12  # third step of the branch, from B = 1's state
    assert "ValueError: B = 2 is out of reach" in str(branch.message.sel(B=2.0).values)


def test_open_cube_refuses_what_is_not_a_cube(tmp_path):
    with pytest.raises(FileNotFoundError):
        open_cube(tmp_path / "nothing.zarr")
    (tmp_path / "dir").mkdir()
    with pytest.raises(ValueError, match="not a foilsweep cube"):
        open_cube(tmp_path / "dir")


def test_status_is_written_after_the_data_so_it_commits_the_point(tmp_path, monkeypatch):
    out = run(CONFIG, tmp_path / "c.zarr")
    order = []
    original = zarr.Array.__setitem__
    original_async = zarr.AsyncArray.setitem

    def recording(self, selection, value):
        order.append(self.basename)
        return original(self, selection, value)

    async def recording_async(self, selection, value, *args, **kwargs):
        # the data goes in as one batch of asynchronous writes: recorded once each write has landed
        result = await original_async(self, selection, value, *args, **kwargs)
        order.append(self.basename)
        return result

    monkeypatch.setattr(zarr.Array, "__setitem__", recording)
    monkeypatch.setattr(zarr.AsyncArray, "setitem", recording_async)
    from foilsweep.sweep import expand_grid, normalize_config
    from foilsweep.sweep.cube import CubeWriter

    config = normalize_config(CONFIG)
    values, _ = synthetic_point({"A": 0.1, "B": 0.5, "mu_t": 1.0, "mu_f": 1.0}, config)
    CubeWriter(out, config, expand_grid(config)).write((0, 0, 0), 1, {**values, "message": ""})
    assert order[-1] == "status" and order.count("status") == 1
    assert {"amplitude", "shape_x", "message"} <= set(order[:-1])


def test_progress_line_counts_done_failed_and_gives_an_eta():
    import io

    from foilsweep.sweep.progress import Progress, format_duration

    stream = io.StringIO()
    bar = Progress(10, skipped=4, failed=1, stream=stream, every=0.0)
    bar.update()
    bar.update(failed=True)
    line = bar.line()
    assert "6/10 done, 2 failed" in line and "pt/s" in line and "ETA 0:00:0" in line
    assert stream.getvalue().count("\n") == 3  # not a terminal: one line per redraw
    assert format_duration(3725) == "1:02:05" and format_duration(float("nan")) == "?"
    quiet = io.StringIO()
    Progress(3, stream=quiet, enabled=False).update()
    assert quiet.getvalue() == ""


def _spin(iterations: int) -> float:
    x = 0.0
    for _ in range(iterations):
        x = x * 0.999 + 1.0
    return x


def _computing_point(parameters, config, restart=None, *, iterations: int):
    _spin(iterations)  # a fixed amount of computing, however long the machine makes it wait
    return synthetic_point(parameters, config, restart)


@pytest.mark.parametrize("scheduler", ["synchronous", "threads"])
def test_cpu_time_is_the_points_own_computing_not_its_waiting(tmp_path, scheduler):
    """cpu_time counts what the point's thread computed, not how long it took: a point that sleeps 0.3 s
    costs almost nothing; one that does a fixed amount of computing costs what that computing costs in this
    thread, also when two such points run side by side on threads (each thread counts only its own point,
    and sharing the GIL lengthens only their wall times) and whatever else loads the machine."""
    iterations = 1_000_000
    reference = time.thread_time()
    _spin(iterations)
    reference = time.thread_time() - reference
    config = {**CONFIG, "grid": {"A": [0.1], "B": [0.5, 2.0], "mu_t": [1.0]}}
    functions = {
        "sleeping": functools.partial(synthetic_point, seconds=0.3, busy=False),
        "computing": functools.partial(_computing_point, iterations=iterations),
    }
    times = {}
    for label, point_function in functions.items():
        out = run_sweep(
            config, out=tmp_path / f"{label}.zarr", scheduler=scheduler, workers=2, progress=False,
            point_function=point_function,
        )  # fmt: skip
        ds = open_cube(out)
        assert ds.cpu_time.attrs["units"] == "s" and "thread" in ds.cpu_time.attrs["long_name"].lower()
        times[label] = (ds.cpu_time.values.ravel(), ds.wall_time.values.ravel())
    cpu, wall = times["sleeping"]
    assert (wall >= 0.3).all() and (cpu < 0.05).all(), (cpu, wall)
    cpu, wall = times["computing"]
    assert (cpu <= wall + 0.01).all(), (cpu, wall)
    assert (cpu > 0.5 * reference).all() and (cpu < 2.0 * reference + 0.05).all(), (cpu, reference)


def test_a_cube_from_before_cpu_time_resumes_without_it(tmp_path):
    """A cube written before ``cpu_time`` existed (here: the array removed) resumes: the pending point is
    computed and written, and the cube still has no cpu_time (the writer writes what the store holds)."""
    out = run(CONFIG, tmp_path / "old.zarr")
    complete = open_cube(out).load()
    shutil.rmtree(out / "cpu_time")
    zarr.open_group(str(out), mode="r+", use_consolidated=False)["status"][0, 1, 0] = np.int8(0)
    zarr.consolidate_metadata(str(out))
    run(CONFIG, out)
    again = open_cube(out).load()
    assert "cpu_time" not in again and (again.status.values == 1).all()
    assert "resumed" in again.attrs["history"] and "(1 points)" in again.attrs["history"]
    xr.testing.assert_equal(again.drop_vars("wall_time"), complete.drop_vars(list(TIMING)))
