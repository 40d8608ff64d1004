"""Sweep configs: the validator names every problem's key path, defaults, grid expansion, repo examples."""

from __future__ import annotations

import copy
import importlib
from pathlib import Path

import numpy as np
import pytest
import yaml

from foilsweep.sweep import ConfigError, expand_grid, load_config, normalize_config, schema, validate_config
from foilsweep.sweep.config import config_differences, config_fingerprint

REPO = Path(__file__).resolve().parents[1]
# Snakemake workflow profiles live in config/ too; they are not sweep configs.
WORKFLOW_PROFILES = {"config/config.yaml", "config/paper.yaml", "config/ci.yaml"}

MINIMAL = {
    "name": "resonance_mu",
    "base": "fixed",
    "grid": {
        "A": [0.05],
        "B": {"start": 0.5, "stop": 6.0, "num": 12, "spacing": "log"},
        "mu_t": [0.1, 0.5, 1.0],
        "mu_f": "same",
    },
    "periods": 60,
    "numerics": {"n": 64, "steps_per_period": 400},
}


def with_change(path: str, value):
    """MINIMAL with the key at dotted ``path`` set to ``value`` (or deleted when value is ...)."""
    config = copy.deepcopy(MINIMAL)
    *parents, last = path.split(".")
    node = config
    for key in parents:
        node = node.setdefault(key, {})
    if value is ...:
        del node[last]
    else:
        node[last] = value
    return config


def test_minimal_design_config_is_valid():
    assert validate_config(MINIMAL) == []


@pytest.mark.parametrize(
    ("path", "value", "expected"),
    [
        ("grid.B.num", -3, "grid.B.num: must be a positive integer, got -3"),
        ("grid.B.num", 2.5, "grid.B.num: must be an integer, got 2.5"),
        ("grid.B.spacing", "cubic", "grid.B.spacing: must be one of linear, log"),
        (
            "grid.mu_t",
            {"start": 0, "stop": 1, "num": 3, "spacing": "log"},
            "grid.mu_t.start: must be greater than 0 for spacing: log",
        ),
        ("grid.A", [], "grid.A: must not be empty"),
        ("grid.A", [0.1, "big"], "grid.A[1]: must be a number, got 'big'"),
        ("grid.A", [0.1, 0.1], "grid.A[1]: repeats the value 0.1"),
        ("grid.A", [-0.1], "grid.A[0]: A must be at least 0, got -0.1"),
        ("grid.B", [0.0, 1.0], "grid.B[0]: B must be greater than 0, got 0.0"),
        ("grid.mu_t", "3", "grid.mu_t: must be a list or a mapping or a number, got '3'"),
        ("grid.mu_t", -3, "grid.mu_t: mu_t must be at least 0, got -3"),
        ("grid.mu_t", True, "grid.mu_t: must be a list or a mapping or a number, got true"),
        ("grid.mu_t", [float("nan")], "grid.mu_t[0]: must be a finite number"),
        ("grid.mu_f", "sane", "grid.mu_f: must be 'same'"),
        ("grid.B.stop", ..., "grid.B.stop: required key is missing"),
        ("grid.A", ..., "grid.A: required key is missing"),
        ("base", "fix", "base: must be one of fixed, free; got 'fix'"),
        ("name", "my sweep", "name: must be letters"),
        ("periods", 0, "periods: must be a positive integer, got 0"),
        ("window", 0, "window: must be a positive integer, got 0"),
        ("periods", "many", "periods: must be an integer, got 'many'"),
        ("window", 61, "window: must not exceed periods (60), got 61"),
        ("numerics.n", 2, "numerics.n: must be at least 8, got 2"),
        ("numerics.save_every", 7, "numerics.save_every: must divide numerics.steps_per_period (400)"),
        ("numerics.tol", 0, "numerics.tol: must be greater than 0, got 0"),
        ("initial", "moving", "initial: must be one of rest, paper, periodic"),
        ("store.shapes", "yes", "store.shapes: must be true or false, got 'yes'"),
        ("store.phases", 0, "store.phases: must be a positive integer, got 0"),
        ("continuation", {"axis": "C"}, "continuation.axis: must be one of A, B, mu_t, mu_f"),
        ("continuation", {"axis": "mu_f"}, "continuation.axis: mu_f is not a dimension"),
        ("continuation", {"axis": "A"}, "continuation.axis: grid.A has a single value"),
        ("continuation", {"axis": "B", "directions": ["up"]}, "continuation.directions[0]: must be one of"),
        ("continuation", {"axis": "B", "directions": []}, "continuation.directions: must not be empty"),
        ("settle", {"rtol": 0}, "settle.rtol: must be greater than 0, got 0"),
        ("settle", {"fit": 2}, "settle.fit: must be at least 3, got 2"),
        ("settle", {"tolerance": 1e-3}, "settle.tolerance: unknown key; allowed: drift, fit"),
        ("settle", "yes", "settle: must be a mapping or null"),
    ],
)
def test_each_problem_names_its_key_path(path, value, expected):
    problems = validate_config(with_change(path, value))
    assert any(p.startswith(expected) for p in problems), problems


@pytest.mark.parametrize(
    ("path", "key", "expected"),
    [
        ("", "perods", "perods: unknown key; did you mean 'periods'?"),
        ("grid", "mu", "grid.mu: unknown key"),
        ("grid.B", "step", "grid.B.step: unknown key"),
        ("numerics", "dt", "numerics.dt: unknown key"),
        ("store", "everything", "store.everything: unknown key"),
    ],
)
def test_unknown_keys_are_rejected(path, key, expected):
    config = copy.deepcopy(MINIMAL)
    node = config
    for part in filter(None, path.split(".")):
        node = node.setdefault(part, {})
    node[key] = 1
    problems = validate_config(config)
    assert any(p.startswith(expected) for p in problems), problems


def test_every_problem_is_reported_at_once():
    config = with_change("grid.B.num", -3)
    config["base"] = "fix"
    config["colour"] = "red"
    problems = validate_config(config)
    assert len(problems) == 3
    with pytest.raises(ConfigError) as info:
        normalize_config(config)
    assert all(p in str(info.value) for p in problems)


def test_not_a_mapping():
    assert validate_config(None) == ["config: must be a mapping of keys to values, got nothing (null)"]
    assert validate_config([1, 2])[0].startswith("config: must be a mapping")


def test_load_config_reports_yaml_syntax_and_missing_file(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: x\ngrid: {A: [1\n")
    with pytest.raises(ConfigError, match="YAML syntax error at line"):
        load_config(bad)
    with pytest.raises(ConfigError, match="cannot read"):
        load_config(tmp_path / "absent.yaml")


def test_settle_needs_half_periods_and_a_window_and_fills_its_defaults():
    config = with_change("settle", {})
    config["numerics"] = {"steps_per_period": 400, "save_every": 400}
    assert any(p.startswith("settle: needs the state at every half period") for p in validate_config(config))
    config = with_change("settle", {"rtol": 1e-3})
    config["window"] = 1
    assert any(p.startswith("settle: needs a window of at least 2") for p in validate_config(config))
    normal = normalize_config(with_change("settle", {"rtol": 1e-3}))
    assert normal["settle"] == {"rtol": 1e-3, "drift": 1e-5, "fit": 10, "min_periods": 0}
    # null is the fixed-length protocol, as if absent: the same cube fingerprint
    from foilsweep.sweep.config import config_fingerprint

    assert config_fingerprint(normalize_config(with_change("settle", None))) == config_fingerprint(
        normalize_config(MINIMAL)
    )


def test_defaults_are_filled_in():
    config = normalize_config({**MINIMAL, "numerics": {"n": 32, "steps_per_period": 200}})
    assert config["window"] == 30
    assert config["initial"] == "rest"
    assert config["numerics"]["save_every"] == 4
    assert config["store"] == {"shapes": True, "tip": True, "spectrum": True, "phases": 10, "f_max": 5.0}
    assert config["periodicity"] == {"max_period": 20, "rtol": 1e-3}
    cont = normalize_config({**MINIMAL, "continuation": {"axis": "B"}})["continuation"]
    assert cont["directions"] == ["forward", "backward"]
    no_mu_f = copy.deepcopy(MINIMAL)
    del no_mu_f["grid"]["mu_f"]
    assert normalize_config(no_mu_f)["grid"]["mu_f"] == "same"


def test_numerics_default_to_simulate():
    simulate_module = importlib.import_module("foilsweep.simulate")

    config = normalize_config({k: v for k, v in MINIMAL.items() if k != "numerics"})
    assert config["numerics"]["n"] == simulate_module.DEFAULT_N
    assert config["numerics"]["steps_per_period"] == simulate_module.DEFAULT_STEPS_PER_PERIOD
    spp = config["numerics"]["steps_per_period"]
    assert config["numerics"]["save_every"] == simulate_module.default_save_every(spp)


def test_grid_expansion_lists_ranges_and_same():
    grid = expand_grid(normalize_config(MINIMAL))
    assert grid.dims == ("A", "B", "mu_t")
    assert grid.shape == (1, 12, 3)
    np.testing.assert_allclose(grid.coords["B"], np.geomspace(0.5, 6.0, 12))
    assert len(grid.points) == 36 and all(len(c) == 1 for c in grid.chains)
    assert all(p.mu_f == p.mu_t for p in grid.points)
    assert len({p.index for p in grid.points}) == 36
    p = grid.points[5]
    assert (p.A, p.B, p.mu_t) == (
        grid.coords["A"][p.index[0]],
        grid.coords["B"][p.index[1]],
        grid.coords["mu_t"][p.index[2]],
    )

    lin = with_change("grid.B", {"start": 1, "stop": 3, "num": 5})
    lin["grid"]["mu_f"] = [0.01, 0.1]
    grid = expand_grid(lin)
    assert grid.dims == ("A", "B", "mu_t", "mu_f")
    np.testing.assert_allclose(grid.coords["B"], [1, 1.5, 2, 2.5, 3])
    assert grid.size == 1 * 5 * 3 * 2
    assert {p.mu_f for p in grid.points} == {0.01, 0.1}
    one = expand_grid(with_change("grid.B", {"start": 2, "stop": 9, "num": 1}))
    np.testing.assert_array_equal(one.coords["B"], [2.0])
    scalar = expand_grid(with_change("grid.B", 2.5))  # a bare number is a one-value axis
    np.testing.assert_array_equal(scalar.coords["B"], [2.5])
    assert scalar.dims == ("A", "B", "mu_t")


def test_continuation_grid_has_branches_in_both_orders():
    config = with_change("grid.B", [3.0, 1.0, 2.0])
    config["continuation"] = {"axis": "B"}
    grid = expand_grid(config)
    assert grid.dims == ("branch", "A", "B", "mu_t")
    assert list(grid.coords["branch"]) == ["forward", "backward"]
    assert len(grid.chains) == 2 * 3  # two directions x three mu_t
    forward = [p.B for p in grid.chains[0]]
    backward = [p.B for p in grid.chains[3]]
    assert forward == [1.0, 2.0, 3.0] and backward == [3.0, 2.0, 1.0]
    assert {p.branch for p in grid.chains[0]} == {"forward"}
    assert len({p.index for p in grid.points}) == grid.size


def test_fingerprint_ignores_how_values_are_written_and_cosmetics():
    a = normalize_config(with_change("grid.B", [1, 2, 3]))
    b = normalize_config(with_change("grid.B", {"start": 1.0, "stop": 3.0, "num": 3}))
    b["description"] = "another text"
    assert config_fingerprint(a) == config_fingerprint(b)
    c = normalize_config(with_change("periods", 61))
    assert config_fingerprint(a) != config_fingerprint(c)
    assert "periods" in config_differences(a, c)


def test_schema_is_shipped_and_is_a_valid_json_schema():
    import jsonschema

    jsonschema.Draft202012Validator.check_schema(schema())
    assert schema()["additionalProperties"] is False


def sweep_configs():
    files = sorted((REPO / "config").rglob("*.yaml"))
    return [f for f in files if f.relative_to(REPO).as_posix() not in WORKFLOW_PROFILES]


def test_examples_are_shipped():
    examples = sorted((REPO / "config" / "examples").glob("*.yaml"))
    assert len(examples) >= 2


@pytest.mark.parametrize("path", sweep_configs(), ids=lambda p: p.relative_to(REPO).as_posix())
def test_every_repo_sweep_config_validates(path):
    raw = yaml.safe_load(path.read_text())
    assert validate_config(raw) == []
    config = load_config(path)
    assert expand_grid(config).size >= 1
