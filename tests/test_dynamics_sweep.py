"""A sweep config's ``dynamics`` key: the Lyapunov exponent of every point as cube variables, equal to a
direct foilsweep.dynamics.lyapunov from the point's own final state; absent, the cube is as before."""

from __future__ import annotations

import numpy as np
import pytest

import foilsweep
from foilsweep.dynamics import lyapunov
from foilsweep.sweep import ConfigError, normalize_config, open_cube, run_sweep, validate_config

CONFIG = {
    "name": "dyn",
    "base": "fixed",
    "grid": {"A": [0.1], "B": [1.0, 2.0], "mu_t": [1.0]},
    "periods": 6,
    "window": 3,
    "numerics": {"n": 16, "steps_per_period": 100},
    "dynamics": {"lyapunov": True, "lyapunov_periods": 6},
}


def test_a_lyapunov_sweep_stores_what_a_direct_call_gives(tmp_path):
    out = run_sweep(CONFIG, out=tmp_path / "c.zarr", scheduler="synchronous", progress=False)
    cube = open_cube(out)
    assert (cube.status.values == 1).all()
    assert cube["lyapunov"].attrs["units"] == "1/heave period" and "lyapunov_error" in cube
    config = normalize_config(CONFIG)
    for B in (1.0, 2.0):
        every = config["numerics"]["save_every"]
        ds = foilsweep.simulate(A=0.1, B=B, mu_t=1.0, mu_f=1.0, base="fixed", periods=6, n=16,
                                steps_per_period=100, save_every=every)  # fmt: skip
        direct = lyapunov(restart=ds, transient=0, periods=6, blocks=5)
        stored = cube.sel(A=0.1, B=B, mu_t=1.0).squeeze()
        assert float(stored.lyapunov) == direct.lyapunov  # bit for bit: the same computation
        assert float(stored.lyapunov_error) == direct.lyapunov_error
        assert direct.lyapunov < 0  # a damped periodic state (tests/test_dynamics.py checks it against |rho|)


def test_the_point_s_own_results_do_not_change_with_dynamics(tmp_path):
    plain = {k: v for k, v in CONFIG.items() if k != "dynamics"}
    a = open_cube(run_sweep(CONFIG, out=tmp_path / "a.zarr", scheduler="synchronous", progress=False))
    b = open_cube(run_sweep(plain, out=tmp_path / "b.zarr", scheduler="synchronous", progress=False))
    assert "lyapunov" not in b and "dynamics" not in normalize_config(plain)
    for name in ("amplitude", "period", "mean_power", "contraction", "shape_y"):
        np.testing.assert_array_equal(a[name].values, b[name].values)


@pytest.mark.parametrize(
    "dynamics, words",
    [
        ({"lyapunov": "yes"}, "dynamics.lyapunov"),
        ({"lyapunov": True, "lyapunov_periods": 1}, "dynamics.lyapunov_periods"),
        ({"lyapunov_steps": 3}, "dynamics"),
        ({"floquet": True}, "dynamics.floquet: Floquet multipliers are not implemented yet"),
    ],
)
def test_bad_dynamics_keys_are_named(dynamics, words):
    problems = validate_config({**CONFIG, "dynamics": dynamics})
    assert any(words in p for p in problems), problems
    with pytest.raises(ConfigError):
        normalize_config({**CONFIG, "dynamics": dynamics})


def test_dynamics_defaults():
    assert normalize_config({**CONFIG, "dynamics": {}})["dynamics"] == {
        "lyapunov": False,
        "lyapunov_periods": 50,
        "floquet": False,
    }
