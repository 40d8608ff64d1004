"""The one parameter contract: simulate's checks, the config validator, the schema and the docs' tables are
all read from foilsweep.parameters, and a parameter added there shows up in every one of them."""

from __future__ import annotations

import ast
import copy
import importlib
import re
from pathlib import Path

import numpy as np
import pytest

import foilsweep
from foilsweep import parameters
from foilsweep.parameters import Parameter
from foilsweep.restart import RestartState
from foilsweep.sweep import config_schema as schema_module
from foilsweep.sweep import expand_grid, normalize_config, validate_config
from foilsweep.sweep.points import decode_state, encode_state, simulate_arguments

REPO = Path(__file__).resolve().parents[1]
CONFIG = {
    "name": "p",
    "base": "fixed",
    "grid": {"A": [0.1], "B": [1.0, 2.0], "mu_t": [1.0]},
    "periods": 2,
    "numerics": {"n": 8, "steps_per_period": 20},
}
#: test parameters, one per place a config holds a parameter (never simulated: simulate has no argument)
ZETA = Parameter("zeta", float, 0.5, "numerics", "a test parameter", minimum=0.0, exclusive_minimum=True)
ETA = Parameter("eta", float, 0.0, "grid", "a test axis", minimum=-1.0, maximum=1.0, units="rad")


@pytest.fixture
def extended(monkeypatch):
    """The declaration with the test parameters added, each one line, as a new parameter would be."""
    monkeypatch.setattr(parameters, "PARAMETERS", (*parameters.PARAMETERS, ZETA, ETA))
    schema_module.schema.cache_clear()
    yield parameters.PARAMETERS
    monkeypatch.undo()
    schema_module.schema.cache_clear()


@pytest.mark.parametrize("doc", parameters.DOCUMENTS)
def test_the_docs_parameter_tables_are_written_from_the_declaration(doc):
    text = (REPO / doc).read_text(encoding="utf-8")
    assert parameters.update_tables(text) == text, f"run: python -m foilsweep.parameters ({doc} is stale)"


def test_the_shipped_schema_agrees_with_the_declaration():
    shipped = schema_module.shipped_schema()
    assert schema_module.build_schema(shipped) == shipped, "run: python -m foilsweep.sweep.config_schema"
    assert shipped["properties"]["numerics"]["properties"]["n"]["minimum"] == parameters.MIN_N


def test_a_config_n_simulate_refuses_is_refused_by_the_config_validator_too():
    # the schema used to allow n >= 4 while simulate needs n >= 8: every point of such a sweep failed
    for n in (4, 6, 7):
        bad = copy.deepcopy(CONFIG)
        bad["numerics"]["n"] = n
        assert any(p.startswith("numerics.n: must be at least 8") for p in validate_config(bad))
        with pytest.raises(ValueError, match="n must be >= 8"):
            foilsweep.simulate(A=0.1, B=1.0, mu_t=1.0, n=n, steps_per_period=20, periods=1)


def test_config_defaults_are_the_declared_ones():
    numerics = normalize_config({k: v for k, v in CONFIG.items() if k != "numerics"})["numerics"]
    declared = parameters.by_name()
    for key in ("n", "steps_per_period", "friction_eps", "tol"):
        assert numerics[key] == declared[key].default
    assert numerics["save_every"] == parameters.default_save_every(numerics["steps_per_period"])


def test_a_new_parameter_is_checked_by_simulate_side_rules(extended):
    with pytest.raises(ValueError, match=r"zeta must be > 0, got -1.0"):
        parameters.check_arguments({"zeta": -1.0})
    with pytest.raises(ValueError, match=r"zeta must be a real number, got 'x'"):
        parameters.check_arguments({"zeta": "x"})
    assert parameters.check_arguments({"zeta": None}) == {"zeta": 0.5}
    with pytest.raises(ValueError, match=r"eta must be <= 1, got 2.0"):
        parameters.check_arguments({"eta": 2.0})


def test_a_new_parameter_is_checked_by_the_config_validator(extended):
    bad = copy.deepcopy(CONFIG)
    bad["numerics"]["zeta"] = 0
    bad["grid"]["eta"] = [0.5, 1.5]
    problems = validate_config(bad)
    assert "numerics.zeta: must be greater than 0, got 0" in problems, problems
    assert "grid.eta[1]: eta must be at most 1, got 1.5" in problems, problems
    bad["numerics"]["zeta"] = float("inf")
    assert "numerics.zeta: must be finite, got inf" in validate_config(bad)
    assert validate_config({**CONFIG, "continuation": {"axis": "eta"}}) == [
        "continuation.axis: grid.eta is not given; continuation needs its values"
    ]


def test_a_new_parameter_is_in_the_schema(extended):
    built = schema_module.schema()
    assert built["properties"]["numerics"]["properties"]["zeta"] == {
        "description": "a test parameter",
        "type": "number",
        "exclusiveMinimum": 0,
    }
    assert built["properties"]["grid"]["properties"]["eta"]["$ref"] == "#/$defs/axis"
    assert "eta" not in built["properties"]["grid"]["required"]  # it has a default: no axis unless given
    assert "eta" in built["properties"]["continuation"]["properties"]["axis"]["enum"]


def test_a_new_parameter_reaches_simulate_arguments_and_the_grid(extended):
    config = normalize_config(CONFIG)
    assert config["numerics"]["zeta"] == 0.5  # its default, filled in like n's
    grid = expand_grid(config)
    assert grid.dims == ("A", "B", "mu_t")  # no axis unless the config gives one: old cubes stay as they are
    point = grid.points[0]
    assert simulate_arguments(config, point.parameters)["zeta"] == 0.5
    swept = expand_grid(normalize_config({**CONFIG, "grid": {**CONFIG["grid"], "eta": [-0.5, 0.5]}}))
    assert swept.dims == ("A", "B", "mu_t", "eta")
    assert [p.parameters["eta"] for p in swept.points][:2] == [-0.5, 0.5]
    assert "eta=0.5" in swept.points[1].label()


def test_a_new_parameter_is_in_the_docs_tables(extended):
    readme = (REPO / "README.md").read_text(encoding="utf-8")
    updated = parameters.update_tables(readme)
    lines = updated.split("\n")
    zeta = "| `zeta` | 0.5 | real > 0 | a test parameter |"
    eta_row = (
        "| `grid.eta` | axis (rad), 0 (no axis); eta in [-1, 1] | a test axis; a dimension only when given |"
    )
    assert zeta in lines and "| `numerics.zeta` | number > 0, 0.5 | a test parameter |" in lines
    assert eta_row in lines
    # each goes after the row of the parameter declared before it
    assert lines[lines.index("| `numerics.zeta` | number > 0, 0.5 | a test parameter |") - 1].startswith(
        "| `numerics.tol` |"
    )
    assert parameters.update_tables(updated) == updated


def test_simulate_arguments_is_the_one_mapping_from_a_config_point():
    config = normalize_config(CONFIG)
    point = expand_grid(config).points[1]
    kwargs = simulate_arguments(config, point.parameters)
    assert kwargs == {
        "A": 0.1, "B": 2.0, "mu_t": 1.0, "mu_f": 1.0, "base": "fixed", "n": 8, "steps_per_period": 20,
        "save_every": 1, "friction_eps": 1e-3, "tol": 1e-3, "periods": 2,
    }  # fmt: skip
    # a restart brings its base and discretisation with it
    assert set(kwargs) - set(simulate_arguments(config, point.parameters, restart=True)) == {
        "base",
        "n",
        "steps_per_period",
    }


def test_the_restart_state_is_one_type_from_trajectory_to_text_and_back():
    first = foilsweep.simulate(A=0.1, B=1.0, mu_t=1.0, n=8, steps_per_period=20, periods=1)
    state = RestartState.of(first)
    assert sorted(state.dataset.data_vars) == sorted(v for v in first.data_vars if v.startswith("restart_"))
    text = encode_state(state)
    assert text.startswith("npz:") and encode_state(state.dataset) == text  # the wire format cubes hold
    back = decode_state(text)
    assert isinstance(back, RestartState) and back.encode() == text
    direct = foilsweep.simulate(restart=first, B=1.5, periods=1)
    through_text = foilsweep.simulate(restart=back, B=1.5, periods=1)
    for name in ("x", "y", "kappa", "tension"):
        np.testing.assert_array_equal(direct[name].values, through_text[name].values)
    assert decode_state("") is None and decode_state(encode_state({"k": 1})) == {"k": 1}


def test_a_state_from_an_older_trajectory_without_a_new_parameter_still_resumes(extended):
    first = foilsweep.simulate(A=0.1, B=1.0, mu_t=1.0, n=8, steps_per_period=20, periods=1)
    assert "eta" not in first.attrs
    assert RestartState.of(first).solver_state().step == 20


def test_failure_codes_are_the_kernels_names():
    from foilsweep.kernel import _broyden

    simulate_module = importlib.import_module("foilsweep.simulate")  # the module, not the function

    assert simulate_module._FAILURES == {
        _broyden.STALLED: "stalled",
        _broyden.NOT_FINITE: "met a non-finite residual",
        _broyden.SINGULAR: "met a singular Jacobian",
        _broyden.FAR_FROM_ROOT: "stopped far from a root (scaled residual above 0.01)",
        _broyden.JUMPED: "jumped to another root (the pinned edge's angle moved more than 1 rad from its "
        "prediction in one step)",
    }
    assert _broyden.OK not in simulate_module._FAILURES


def test_the_version_is_the_packages_metadata_and_simulate_does_not_import_upward():
    pyproject = (REPO / "pyproject.toml").read_text(encoding="utf-8")
    version = re.search(r'^version = "([^"]+)"', pyproject, re.MULTILINE).group(1)  # [project]'s, the one
    assert foilsweep.__version__ == version
    ds = foilsweep.simulate(A=0.1, B=1.0, mu_t=1.0, n=8, steps_per_period=20, periods=0.5)
    assert ds.attrs["source"] == f"foilsweep {version}"
    tree = ast.parse((REPO / "src" / "foilsweep" / "simulate.py").read_text(encoding="utf-8"))
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.level == 1 and node.module is None:
            for alias in node.names:  # `from . import x` only for submodules, never a name of the root
                assert (REPO / "src" / "foilsweep" / f"{alias.name}.py").exists(), alias.name
        assert not (isinstance(node, ast.Import) and any(a.name == "foilsweep" for a in node.names))


def test_the_old_names_still_import():
    from foilsweep.numerics import MIN_N, numerics_problems, trajectory_bytes
    from foilsweep.simulate import DEFAULT_N, DEFAULT_STEPS_PER_PERIOD, default_save_every
    from foilsweep.sweep.config import (
        Chains,
        _axis_values,
        _jsonable,
        axis_values,
        canonical_json,
        config_differences,
        reorder_grid,
    )
    from foilsweep.sweep.config import default_save_every as config_default_save_every

    assert MIN_N == 8 and DEFAULT_N == 64 and DEFAULT_STEPS_PER_PERIOD == 400
    assert numerics_problems(n=4) == [("n", "must be an integer >= 8, got 4")]
    assert trajectory_bytes(8, 10, False) > 0
    assert default_save_every(400) == config_default_save_every(400) == 8
    assert all(callable(f) for f in (Chains, _axis_values, _jsonable, axis_values, canonical_json))
    assert callable(config_differences) and callable(reorder_grid)


@pytest.mark.parametrize(
    ("bad", "first"),
    [
        (dict(periods=0.123, tol=-1.0), "periods * steps_per_period must be a whole number of steps"),
        (dict(periods=-1, save_every=0), "periods must be > 0, got -1.0"),
        (dict(n=3, periods=-1), "n must be >= 8, got 3"),
        (dict(save_every=3, friction_eps=-1), "save_every must divide steps_per_period (100)"),
    ],
)
def test_with_several_bad_arguments_simulate_names_the_one_it_always_named_first(bad, first):
    with pytest.raises(ValueError) as info:
        foilsweep.simulate(A=0.1, B=1.0, mu_t=1.0, steps_per_period=100, **bad)
    assert str(info.value).startswith(first)
