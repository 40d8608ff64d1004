"""The dry run's plan and the run agree, case by case: both make one decision (foilsweep.sweep.resume.decide).

Each case plans, then runs, on stand-in points that log every simulation: the plan's ``simulations`` is what
the run simulated, its ``pending`` what the run wrote, and a plan that says ``refused`` is a run that raises.
"""

from __future__ import annotations

import copy

import numpy as np
import pytest
import zarr

from foilsweep.sweep import CubeDamagedError, SweepError, open_cube, plan_sweep, run_sweep
from foilsweep.sweep.resume import ConfigMismatchError
from foilsweep.sweep.standin import synthetic_point

CONFIG = {
    "name": "resume",
    "base": "fixed",
    "grid": {"A": [0.1, 0.2], "B": [0.5, 2.0], "mu_t": [1.0]},
    "periods": 4,
    "numerics": {"n": 8, "steps_per_period": 20},
}


@pytest.fixture
def log(tmp_path, monkeypatch):
    path = tmp_path / "calls.log"
    monkeypatch.setenv("FOILSWEEP_STANDIN_LOG", str(path))
    return path


def simulated(log) -> int:
    return len(log.read_text().splitlines()) if log.exists() else 0


def run(config, out, **kwargs):
    return run_sweep(
        config, out=out, scheduler="synchronous", progress=False, point_function=synthetic_point, **kwargs
    )


def agree(config, out, log, **flags) -> dict:
    """Plan, then run with the same flags: the plan's counts are what the run did. Returns the plan."""
    plan = plan_sweep(config, out=out, **flags)
    calls = simulated(log)
    run(config, out, **flags)
    assert simulated(log) - calls == plan["simulations"], plan
    assert (np.asarray(zarr.open_array(str(out / "status"), mode="r")[...]) != 0).all()
    return plan


def finished(tmp_path, log, config=CONFIG):
    out = tmp_path / "c.zarr"
    run(config, out)
    return out


def test_fresh(tmp_path, log):
    plan = agree(CONFIG, tmp_path / "c.zarr", log)
    assert plan["state"] == "new" and plan["pending"] == plan["simulations"] == 4


def test_an_empty_directory_is_a_fresh_cube_in_the_plan_too(tmp_path, log):
    (tmp_path / "c.zarr").mkdir()
    plan = agree(CONFIG, tmp_path / "c.zarr", log)
    assert plan["state"] == "new" and plan["simulations"] == 4


def test_resumable(tmp_path, log):
    out = finished(tmp_path, log)
    zarr.open_array(str(out / "status"), mode="r+")[1, 0, 0] = 0
    plan = agree(CONFIG, out, log)
    assert plan["state"] == "resume: 3 of 4 points already finished"
    assert plan["pending"] == plan["simulations"] == 1
    plan = agree(CONFIG, out, log)  # nothing left
    assert plan["pending"] == plan["simulations"] == 0


def test_a_different_config_is_refused_by_both(tmp_path, log):
    out = finished(tmp_path, log)
    other = {**CONFIG, "periods": 8}
    plan = plan_sweep(other, out=out)
    assert plan["state"].startswith("refused: ") and "differs in periods, window" in plan["state"]
    with pytest.raises(ConfigMismatchError, match=r"different config \(differs in: periods, window\)"):
        run(other, out)


def test_overwrite(tmp_path, log):
    out = finished(tmp_path, log)
    other = {**CONFIG, "periods": 8}
    plan = agree(other, out, log, overwrite=True)
    assert plan["state"] == f"overwrite: the cube at {out} is replaced"
    assert plan["pending"] == plan["simulations"] == 4
    assert open_cube(out).attrs["periods"] == 8


@pytest.mark.parametrize("variable", ["amplitude", "status"])
def test_damaged_points_are_pending_in_the_plan_as_in_the_run(tmp_path, log, variable):
    out = finished(tmp_path, log)
    chunk = out / variable / "c" / "1" / "1" / "0"
    chunk.write_bytes(chunk.read_bytes()[:3])
    plan = agree(CONFIG, out, log)
    assert plan["state"] == "resume: 3 of 4 points already finished; 1 damaged points recomputed"
    assert plan["pending"] == plan["simulations"] == 1


def test_retry_failed(tmp_path, log, monkeypatch):
    monkeypatch.setenv("FOILSWEEP_STANDIN_FAIL_B", "1.0")
    out = finished(tmp_path, log)
    monkeypatch.delenv("FOILSWEEP_STANDIN_FAIL_B")
    assert plan_sweep(CONFIG, out=out)["pending"] == 0  # failed points are finished
    plan = agree(CONFIG, out, log, retry_failed=True)
    assert plan["state"] == "resume: 2 of 4 points already finished; 2 failed points run again"
    assert plan["pending"] == plan["simulations"] == 2
    assert (open_cube(out).status.values == 1).all()


def test_damage_a_run_cannot_repair_is_refused_by_both(tmp_path, log):
    out = finished(tmp_path, log)
    coordinate = out / "B" / "c" / "0"
    coordinate.write_bytes(bytes([coordinate.read_bytes()[0] ^ 0xFF]) + coordinate.read_bytes()[1:])
    state = plan_sweep(CONFIG, out=out)["state"]
    assert state.startswith("refused: ") and "re-create the cube (--overwrite)" in state
    with pytest.raises(CubeDamagedError):
        run(CONFIG, out)


def test_a_directory_that_is_not_a_cube_is_refused_by_both(tmp_path, log):
    out = tmp_path / "mine"
    out.mkdir()
    (out / "precious.txt").write_text("keep me")
    for overwrite in (False, True):
        assert "not a foilsweep cube" in plan_sweep(CONFIG, out=out, overwrite=overwrite)["state"]
        with pytest.raises(SweepError, match="not a foilsweep cube"):
            run(CONFIG, out, overwrite=overwrite)
    assert simulated(log) == 0


@pytest.mark.parametrize("stored_states", [True, False])
def test_a_continuation_resume_simulates_what_the_plan_says(tmp_path, log, stored_states):
    config = copy.deepcopy(CONFIG)
    config["grid"]["B"] = [0.5, 1.0, 2.0]
    config["continuation"] = {"axis": "B", "directions": ["forward"]}
    out = finished(tmp_path, log, config)
    group = zarr.open_group(str(out), mode="r+")
    if not stored_states:
        del group["restart_state"]  # an older cube: the finished points before are re-run to rebuild it
    group["status"][0, 1, 2, 0] = 0
    plan = agree(config, out, log)
    assert plan["pending"] == 1 and plan["simulations"] == (1 if stored_states else 3)
