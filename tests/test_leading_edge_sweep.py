"""The leading edge from a YAML sweep (issue 12): a top-level ``leading_edge`` key and optional ``pitch``,
``pitch_phase`` axes, while every existing config keeps its fingerprint and main's cubes still resume."""

from __future__ import annotations

import json
import shutil
import sys
from pathlib import Path

import numpy as np
import pytest
import zarr

import foilsweep
from foilsweep.sweep import open_cube, plan_sweep, run_sweep
from foilsweep.sweep.config import ConfigError, config_fingerprint, load_config, normalize_config
from foilsweep.sweep.cube import describe_cube
from foilsweep.sweep.grid import expand_grid
from foilsweep.sweep.points import settle_options, simulate_arguments
from foilsweep.sweep.reduce import reduce_trajectory
from foilsweep.sweep.resume import ConfigMismatchError
from foilsweep.sweep.standin import synthetic_point

FIXTURES = Path(__file__).parent / "fixtures"
ROOT = Path(__file__).parents[1]

TINY = {
    "name": "edge",
    "base": "free",
    "grid": {"A": [0.1], "B": [10.0], "mu_t": [10.0], "mu_f": [0.01]},
    "periods": 2,
    "numerics": {"n": 16, "steps_per_period": 100},
}


def test_every_shipped_config_keeps_mains_fingerprint():
    stored = json.loads((FIXTURES / "config_fingerprints.json").read_text(encoding="utf-8"))
    assert len(stored) > 10
    for path, fingerprint in stored.items():
        assert config_fingerprint(load_config(ROOT / path)) == fingerprint, path
        assert "pitch" not in expand_grid(load_config(ROOT / path)).dims


def test_a_log_axis_fingerprint_does_not_see_the_last_bits_numpy_computes_it_with(monkeypatch):
    # numpy's log10 / power give log-spaced values whose last bits depend on the CPU and the numpy version;
    # the fingerprint must not: a cube would be refused on resume on another machine. Linear ranges and
    # lists are plain arithmetic and stay exact.
    import foilsweep.sweep.fingerprint as fingerprint_module

    exact = fingerprint_module._axis_values
    log_axis = {"start": 0.1, "stop": 100.0, "num": 40, "spacing": "log"}
    log_config = normalize_config({**TINY, "grid": {**TINY["grid"], "B": log_axis}})
    linear_config = normalize_config(
        {**TINY, "grid": {**TINY["grid"], "B": {"start": 0.3, "stop": 0.62, "num": 321}}}
    )
    before = {"log": config_fingerprint(log_config), "linear": config_fingerprint(linear_config)}

    def nudged(spec, direction):  # one ulp off on the computed ranges only (a list is parsed exactly)
        values = exact(spec)
        return np.nextafter(values, direction) if isinstance(spec, dict) and spec["num"] > 1 else values

    for direction in (np.inf, -np.inf):
        monkeypatch.setattr(fingerprint_module, "_axis_values", lambda spec, d=direction: nudged(spec, d))
        assert config_fingerprint(log_config) == before["log"]
        assert config_fingerprint(linear_config) != before["linear"]  # exact there: one ulp shows


def test_a_cube_under_an_older_fingerprint_of_the_same_content_resumes(tmp_path):
    # what a cube made by an older foilsweep (or on another machine) holds: the same config, another hash
    config = {**TINY, "grid": {"A": [0.1], "B": {"start": 0.5, "stop": 2.0, "num": 3, "spacing": "log"},
                               "mu_t": [1.0]}}  # fmt: skip
    out = tmp_path / "c.zarr"
    run_sweep(config, out=out, scheduler="synchronous", progress=False, point_function=synthetic_point)
    group = zarr.open_group(str(out), mode="r+")
    group.attrs["config_fingerprint"] = "0123456789abcdef"
    zarr.consolidate_metadata(str(out))
    plan = plan_sweep(config, out=out)
    assert plan["state"].startswith("resume") and plan["simulations"] == 0, plan
    # a real difference is still refused, and named
    with pytest.raises(ConfigMismatchError, match="periods"):
        run_sweep({**config, "periods": 3}, out=out, scheduler="synchronous", progress=False,
                  point_function=synthetic_point)  # fmt: skip


def test_keys_at_their_default_stay_out_of_the_fingerprint():
    plain = normalize_config(TINY)
    assert config_fingerprint(normalize_config({**TINY, "leading_edge": "clamped"})) == config_fingerprint(
        plain
    )
    assert config_fingerprint(normalize_config({**TINY, "leading_edge": "pinned"})) != config_fingerprint(
        plain
    )
    # an axis is content (it is a dimension of the cube), even at the default value
    pitched = normalize_config({**TINY, "grid": {**TINY["grid"], "pitch": [0.0]}})
    assert config_fingerprint(pitched) != config_fingerprint(plain)
    assert expand_grid(pitched).dims[-1] == "pitch" and "pitch" not in expand_grid(plain).dims


def test_a_cube_main_wrote_resumes():
    sys.path.insert(0, str(FIXTURES))
    from make_main_cube import RESUME_CONFIG

    out = Path(pytest.importorskip("tempfile").mkdtemp()) / "main_cube.zarr"
    shutil.copytree(FIXTURES / "main_cube.zarr", out)
    before = open_cube(out)
    assert "leading_edge" not in before.attrs and (before.status.values == 2).sum() == 1  # B = 2 failed
    plan = plan_sweep(RESUME_CONFIG, out=out, retry_failed=True)
    assert plan["simulations"] == 1, plan
    run_sweep(RESUME_CONFIG, out=out, scheduler="synchronous", progress=False, retry_failed=True,
              point_function=synthetic_point)  # fmt: skip
    after = open_cube(out)
    assert (after.status.values == 1).all() and after.sizes == before.sizes
    assert "leading_edge: clamped (not recorded" in describe_cube(out)
    shutil.rmtree(out.parent)


def test_the_config_refuses_a_pitched_pinned_edge_and_an_unknown_edge():
    with pytest.raises(ConfigError, match="grid.pitch"):
        normalize_config({**TINY, "leading_edge": "pinned", "grid": {**TINY["grid"], "pitch": [0.0, 0.1]}})
    with pytest.raises(ConfigError, match="leading_edge"):
        normalize_config({**TINY, "leading_edge": "hinged"})
    ok = normalize_config({**TINY, "leading_edge": "pinned", "grid": {**TINY["grid"], "pitch": [0.0]}})
    assert ok["leading_edge"] == "pinned"


def test_a_yaml_sweep_of_pitch_and_a_pinned_one_match_simulate(tmp_path):
    pitched = tmp_path / "pitched.yaml"
    pitched.write_text(
        "name: pitched\nbase: free\nleading_edge: clamped\n"
        "grid: {A: [0.1], B: [10.0], mu_t: [10.0], mu_f: [0.01], pitch: [0.0, 0.2], pitch_phase: [0.5]}\n"
        "periods: 3\nnumerics: {n: 16, steps_per_period: 100}\n",
        encoding="utf-8",
    )
    pinned = tmp_path / "pinned.yaml"
    pinned.write_text(
        "name: pinned\nbase: free\nleading_edge: pinned\n"
        "grid: {A: [0.1], B: [10.0], mu_t: [10.0], mu_f: [0.01]}\n"
        "periods: 3\nnumerics: {n: 16, steps_per_period: 100}\n",
        encoding="utf-8",
    )
    for path, edge in ((pitched, "clamped"), (pinned, "pinned")):
        out = run_sweep(
            str(path), out=tmp_path / f"{path.stem}.zarr", scheduler="synchronous", progress=False
        )
        cube = open_cube(out)
        assert cube.attrs["leading_edge"] == edge
        assert (cube.status.values == 1).all()
        config = load_config(path)
        if edge == "clamped":
            assert cube.sizes["pitch"] == 2 and cube.sizes["pitch_phase"] == 1
            select = dict(A=0.1, B=10.0, mu_t=10.0, mu_f=0.01, pitch=0.2, pitch_phase=0.5)
            values = {"A": 0.1, "B": 10.0, "mu_t": 10.0, "mu_f": 0.01, "pitch": 0.2, "pitch_phase": 0.5}
        else:
            assert "pitch" not in cube.dims
            select = dict(A=0.1, B=10.0, mu_t=10.0, mu_f=0.01)
            values = {"A": 0.1, "B": 10.0, "mu_t": 10.0, "mu_f": 0.01}
        kwargs = simulate_arguments(config, values)
        assert kwargs["leading_edge"] == edge
        ds = foilsweep.simulate(**kwargs)
        assert ds.attrs["leading_edge"] == edge
        point = cube.sel(select)
        expected = reduce_trajectory(foilsweep.simulate(**kwargs, settle=settle_options(config)), config)
        for name in ("speed", "mean_power", "amplitude"):
            assert float(point[name]) == float(expected[name]), name
        assert np.isfinite(float(point.speed)) and float(point.mean_power) > 0
