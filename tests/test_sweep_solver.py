"""Sweeps with the real solver: each point equals a direct simulate + reduction, also on 2 dask workers."""

from __future__ import annotations

import copy
import functools

import numpy as np
import pytest
import xarray as xr
import zarr

import foilsweep
from foilsweep.sweep import normalize_config, open_cube, run_sweep
from foilsweep.sweep.cube import TIMING
from foilsweep.sweep.points import settle_options
from foilsweep.sweep.reduce import reduce_trajectory
from foilsweep.sweep.standin import synthetic_point

CONFIG = {
    "name": "tiny_real",
    "base": "fixed",
    "grid": {"A": [0.1, 0.2], "B": [0.5, 2.0], "mu_t": [1.0]},
    "periods": 4,
    "window": 2,
    "numerics": {"n": 16, "steps_per_period": 100},
    "store": {"phases": 5, "f_max": 3.0},
}


@pytest.fixture(scope="module")
def client():
    distributed = pytest.importorskip("distributed")
    cluster = distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0"
    )
    with distributed.Client(cluster) as c:
        yield c
    cluster.close()


def direct(config, **parameters):
    """The per-point values computed by hand: simulate, then the reduction."""
    config = normalize_config(config)
    num = config["numerics"]
    ds = foilsweep.simulate(
        **parameters,
        base=config["base"],
        periods=config["periods"],
        n=num["n"],
        steps_per_period=num["steps_per_period"],
        save_every=num["save_every"],
        settle=settle_options(config),
    )
    return ds, reduce_trajectory(ds, config)


def test_two_by_two_real_sweep_on_two_workers(tmp_path, client):
    out = run_sweep(CONFIG, out=tmp_path / "c.zarr", client=client, progress=False)
    ds = open_cube(out).load()
    assert (ds.status.values == 1).all(), ds.message.values
    _, expected = direct(CONFIG, A=0.2, B=0.5, mu_t=1.0, mu_f=1.0)
    point = ds.sel(A=0.2, B=0.5, mu_t=1.0)
    for name, value in expected.items():
        np.testing.assert_allclose(point[name].values, value, rtol=1e-12, atol=0, err_msg=name)
    assert np.isnan(ds.speed.values).all()  # fixed base: no locomotion speed
    assert (ds.amplitude.values > 0).all() and np.isfinite(ds.mean_power.values).all()
    # a larger heave gives a larger tip motion at every B
    assert (ds.amplitude.sel(A=0.2).values > ds.amplitude.sel(A=0.1).values).all()
    assert (ds.wall_time.values > 0).all()
    assert ds.attrs["numerics_n"] == 16


def test_failures_on_the_cluster_are_recorded(tmp_path, client):
    failing = functools.partial(synthetic_point, fail_B_above=1.0)
    ds = open_cube(
        run_sweep(CONFIG, out=tmp_path / "c.zarr", client=client, progress=False, point_function=failing)
    )
    np.testing.assert_array_equal(ds.status.sel(mu_t=1.0).values, [[1, 2], [1, 2]])


def test_continuation_with_the_solver_restarts_from_the_neighbour(tmp_path):
    config = copy.deepcopy(CONFIG)
    config["grid"] = {"A": [0.1], "B": [1.0, 2.0], "mu_t": [1.0]}
    config["periods"] = 3
    config["continuation"] = {"axis": "B"}
    ds = open_cube(run_sweep(config, out=tmp_path / "c.zarr", scheduler="synchronous", progress=False)).load()
    assert (ds.status.values == 1).all(), ds.message.values
    forward = ds.sel(branch="forward", A=0.1, mu_t=1.0)
    backward = ds.sel(branch="backward", A=0.1, mu_t=1.0)
    np.testing.assert_allclose(forward.t_end.values, [3.0, 6.0])
    np.testing.assert_allclose(backward.t_end.values, [6.0, 3.0])
    # the second forward point is simulate(restart=first) at the new B
    first, _ = direct(config, A=0.1, B=1.0, mu_t=1.0, mu_f=1.0)
    second = foilsweep.simulate(
        A=0.1,
        B=2.0,
        mu_t=1.0,
        mu_f=1.0,
        periods=3,
        restart=first,
        save_every=normalize_config(config)["numerics"]["save_every"],
    )
    expected = reduce_trajectory(second, normalize_config(config))
    np.testing.assert_allclose(float(forward.amplitude.sel(B=2.0)), expected["amplitude"], rtol=1e-12)
    # the two branches reach B = 2 by different histories, so they differ there (state was carried)
    assert float(forward.amplitude.sel(B=2.0)) != float(backward.amplitude.sel(B=2.0))
    # lose the second forward point; the resumed run starts from the first one's stored state, exactly
    out = tmp_path / "c.zarr"
    zarr.open_array(str(out / "status"), mode="r+")[0, 0, 1, 0] = 0
    run_sweep(config, out=out, scheduler="synchronous", progress=False)
    again = open_cube(out).load()
    xr.testing.assert_identical(
        again.drop_vars(list(TIMING)).drop_attrs(), ds.drop_vars(list(TIMING)).drop_attrs()
    )


def test_initial_states_from_the_linear_model(tmp_path):
    config = copy.deepcopy(CONFIG)
    config["grid"] = {"A": [0.05], "B": [1.0], "mu_t": [0.0]}
    config["store"] = {"shapes": False, "tip": False, "spectrum": False}
    cubes = {}
    for initial in ("rest", "paper", "periodic"):
        cfg = {**config, "name": initial, "initial": initial}
        cubes[initial] = open_cube(
            run_sweep(cfg, out=tmp_path / f"{initial}.zarr", scheduler="synchronous", progress=False)
        ).load()
        assert (cubes[initial].status.values == 1).all(), cubes[initial].message.values
    assert "shape_x" not in cubes["rest"] and "tip_y" not in cubes["rest"] and "spectrum" not in cubes["rest"]
    amplitudes = {k: float(v.amplitude.squeeze()) for k, v in cubes.items()}
    assert len(set(amplitudes.values())) == 3, amplitudes  # three different starts, three answers
    from foilsweep import linear

    # from the periodic state the tip amplitude is the linear one from the first period on (mu = 0)
    assert amplitudes["periodic"] == pytest.approx(linear.periodic_tip_amplitude(0.05, 1.0), rel=0.05)
    xr.testing.assert_equal(cubes["rest"].A, cubes["paper"].A)


def test_attaching_to_a_running_scheduler_by_address(tmp_path, client):
    address = client.scheduler.address
    out = run_sweep(
        CONFIG, out=tmp_path / "c.zarr", scheduler=address, progress=False, point_function=synthetic_point
    )
    assert (open_cube(out).status.values == 1).all()


def test_a_failing_reduction_is_recorded_as_such(tmp_path, monkeypatch):
    import foilsweep.sweep.reduce as reduce_module

    def broken(ds, config):
        raise ValueError("window too short")

    monkeypatch.setattr(reduce_module, "reduce_trajectory", broken)
    config = {**CONFIG, "grid": {"A": [0.1], "B": [1.0], "mu_t": [1.0]}}
    ds = open_cube(run_sweep(config, out=tmp_path / "c.zarr", scheduler="synchronous", progress=False))
    assert int(ds.status.squeeze()) == 2
    message = str(ds.message.values.squeeze())
    assert message.startswith("ReductionError: the simulation converged but its reduction failed")
    assert "ValueError: window too short" in message


def test_a_state_the_grid_cannot_represent_is_recorded_failed_not_converged(tmp_path, monkeypatch):
    # a "converged" solve of a foil that turns more than pi over one interval (the whip regime at tiny B
    # once produced max_turning 1e22 and mean power 4e66) must not be stored as a result
    import foilsweep.sweep.reduce as reduce_module
    from foilsweep.sweep.points import UNREPRESENTABLE_TURNING

    real = reduce_module.reduce_trajectory
    turning = {"value": None}

    def exploded(ds, config):
        values = real(ds, config)
        if turning["value"] is not None:
            values["max_turning"] = turning["value"]
        return values

    monkeypatch.setattr(reduce_module, "reduce_trajectory", exploded)
    config = {**CONFIG, "grid": {"A": [0.1], "B": [1.0], "mu_t": [1.0]}}
    for value, status in ((None, 1), (0.9 * UNREPRESENTABLE_TURNING, 1), (2.3e22, 2)):
        turning["value"] = value
        out = tmp_path / f"c{status}{value}.zarr"
        ds = open_cube(run_sweep(config, out=out, scheduler="synchronous", progress=False))
        assert int(ds.status.squeeze()) == status, value
        if status == 2:
            message = str(ds.message.values.squeeze())
            assert message.startswith("ReductionError: the simulation converged to a state its grid cannot")
            assert "2.3e+22 rad" in message and f"n = {CONFIG['numerics']['n']}" in message
            assert np.isnan(float(ds.amplitude.squeeze()))  # nothing of it stored


def test_a_worker_dying_under_a_point_fails_that_point_only(tmp_path, monkeypatch):
    import dask
    import distributed

    from foilsweep.sweep.standin import crashing_point

    log = tmp_path / "calls"
    monkeypatch.setenv("FOILSWEEP_STANDIN_LOG", str(log))  # the workers inherit it
    config = {**CONFIG, "grid": {"A": [0.1], "B": [0.5, 1.0, 2.0], "mu_t": [1.0]}}
    # one task at a time per worker (as run_sweep's own clusters do), one retry: the crasher dies alone
    settings = {"distributed.scheduler.allowed-failures": 1, "distributed.scheduler.worker-saturation": 1.0}
    with dask.config.set(settings):
        with (
            distributed.LocalCluster(
                n_workers=1, threads_per_worker=1, processes=True, dashboard_address=":0"
            ) as cluster,
            distributed.Client(cluster) as c,
        ):
            out = run_sweep(
                config, out=tmp_path / "c.zarr", client=c, progress=False, point_function=crashing_point
            )
    ds = open_cube(out).load().sel(A=0.1, mu_t=1.0)
    np.testing.assert_array_equal(ds.status.values, [1, 1, 2])
    assert "KilledWorker" in str(ds.message.sel(B=2.0).values)
    # Each finished point ran once: the worker that dies under B = 2 may still hold B = 1's result, and
    # fetching it from there made the scheduler run B = 1 again (or, under load, hang; see run.py).
    calls = [float(line.split()[1]) for line in log.read_text().splitlines()]
    assert sorted(calls) == [0.5, 1.0], calls
    assert float(ds.wall_time.sel(B=1.0)) > 0 and ds.message.sel(B=1.0).item() == ""


def test_a_one_period_window_skips_only_the_periodicity_test(tmp_path):
    config = {**CONFIG, "grid": {"A": [0.1], "B": [1.0], "mu_t": [1.0]}, "periods": 2, "window": 1}
    ds = open_cube(run_sweep(config, out=tmp_path / "c.zarr", scheduler="synchronous", progress=False)).load()
    point = ds.squeeze()
    assert int(point.status) == 1, str(point.message.values)
    assert int(point.period) == 0 and np.isnan(float(point.periodicity_mismatch))
    assert float(point.amplitude) > 0 and np.isfinite(point.spectrum.values).all()


def test_settled_sweep_stops_points_early_and_records_it(tmp_path, capsys):
    config = dict(copy.deepcopy(CONFIG), periods=60, window=10, settle={"fit": 5})
    out = run_sweep(config, out=tmp_path / "s.zarr", scheduler="synchronous", progress=True)
    # the end of a run prints the predicted cost beside the measured one
    assert "cost: predicted" in capsys.readouterr().err
    ds = open_cube(out).load()
    assert (ds.status.values == 1).all(), ds.message.values
    assert ds.settled.attrs["flag_meanings"] == "not_settled settled not_judged"
    settled = ds.settled.values == 1
    assert settled.any()
    # a settled point stopped before the cap, at least window + fit periods in, with its contraction
    assert (ds.periods_run.values[settled] < 60).all() and (ds.periods_run.values[settled] >= 15).all()
    assert ((ds.contraction.values[settled] > 0) & (ds.contraction.values[settled] < 1)).all()
    assert (ds.periods_run.values[~settled] == 60).all()
    np.testing.assert_array_equal(ds.t_end.values, ds.periods_run.values)
    # each point is what simulate with the same settle options and the reduction give
    _, expected = direct(config, A=0.2, B=2.0, mu_t=1.0, mu_f=1.0)
    point = ds.sel(A=0.2, B=2.0, mu_t=1.0)
    for name in ("amplitude", "period", "periods_run", "settled", "contraction", "mean_power"):
        np.testing.assert_allclose(point[name].values, expected[name], rtol=1e-12, err_msg=name)


def test_max_turning_is_the_largest_turn_over_one_interval_and_marks_the_violent_point(tmp_path):
    from foilsweep.analysis.cubes import UNDER_RESOLVED_TURNING, under_resolved

    config = {**CONFIG, "name": "turning", "grid": {"A": [0.1, 0.3], "B": [0.15, 1.0], "mu_t": [1.0]}}
    ds = open_cube(run_sweep(config, out=tmp_path / "c.zarr", scheduler="synchronous", progress=False))
    attrs = ds["max_turning"].attrs
    assert attrs["units"] == "rad"
    assert f"under_resolved marks the points above {UNDER_RESOLVED_TURNING:g} rad" in attrs["comment"]
    window = CONFIG["window"]
    for A in (0.1, 0.3):
        for B in (0.15, 1.0):
            trajectory, _ = direct(config, A=A, B=B, mu_t=1.0)
            # by hand: |kappa| at every node and saved time of the last `window` periods, times h = 1/n
            late = trajectory["t"].values >= trajectory["t"].values[-1] - window - 1e-9
            expected = np.abs(trajectory["kappa"].values[late]).max() / CONFIG["numerics"]["n"]
            got = float(ds["max_turning"].sel(A=A, B=B, mu_t=1.0))
            assert got == pytest.approx(expected, rel=1e-12), (A, B)
    smooth = float(ds["max_turning"].sel(A=0.1, B=1.0, mu_t=1.0))
    violent = float(ds["max_turning"].sel(A=0.3, B=0.15, mu_t=1.0))
    assert smooth < 0.1 < 1.0 < violent  # the foil whipping over kinks at n = 16 (about 2.9 rad an interval)
    marked = under_resolved(ds).sel(mu_t=1.0)
    assert bool(marked.sel(A=0.3, B=0.15)) and not bool(marked.sel(A=0.1, B=1.0))
    # foilsweep show says how many, counted here by hand from the values
    from foilsweep.sweep.cube import describe_cube

    coarse = int(((ds.status.values == 1) & (ds.max_turning.values > 0.2)).sum())
    assert 1 <= coarse <= 3
    expected = f"under-resolved: {coarse} of 4 converged points turn more than 0.2 rad over one interval"
    assert expected in describe_cube(tmp_path / "c.zarr")
