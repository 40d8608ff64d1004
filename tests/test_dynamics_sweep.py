"""A sweep config's ``dynamics`` key: the Lyapunov exponent of every point as cube variables, equal to a
direct foilsweep.dynamics.lyapunov from the point's own final state; with ``floquet`` the class, rotation
number and Floquet multiplier, equal to a direct foilsweep.dynamics.characterise; absent, the cube is as
before."""

from __future__ import annotations

import numpy as np
import pytest

import foilsweep
from foilsweep import analysis
from foilsweep.dynamics import DYNAMICS_CLASSES, FLOQUET_KINDS, characterise, lyapunov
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
        ({"floquet": 1}, "dynamics.floquet"),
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


# a damped P1 (A = 0.1, B = 1) and a chaotic point (A = 0.3, B = 0.2, tests/test_dynamics_floquet.py)
FLOQUET = {
    **CONFIG,
    "grid": {"A": [0.1, 0.3], "B": [0.2, 1.0], "mu_t": [1.0]},
    "periods": 40,
    "window": 20,
    "dynamics": {"floquet": True, "lyapunov_periods": 40},
}


@pytest.mark.parametrize("settle, with_lyapunov", [(False, False), (True, False), (False, True)])
def test_a_floquet_sweep_stores_what_characterise_gives(tmp_path, settle, with_lyapunov):
    config = {**FLOQUET, "settle": {}} if settle else dict(FLOQUET)
    if with_lyapunov:
        config["dynamics"] = {**FLOQUET["dynamics"], "lyapunov": True}
    cube = open_cube(run_sweep(config, out=tmp_path / "f.zarr", scheduler="synchronous", progress=False))
    assert (cube.status.values == 1).all()
    classes = cube["dynamics"].attrs["flag_meanings"].split()
    assert {"periodic", "quasiperiodic", "chaotic", "unsettled"} <= set(classes)
    assert cube["dynamics"].attrs["flag_values"] == list(range(len(classes)))
    for name in ("lyapunov", "lyapunov_error", "dynamics", "rotation_number", "floquet_modulus"):
        assert cube[name].attrs["long_name"] and cube[name].attrs["units"]
    assert cube["lyapunov"].attrs["units"] == "1/heave period"
    assert cube["rotation_number"].attrs["units"] == "1"
    normal = normalize_config(config)
    every = normal["numerics"]["save_every"]
    for A, B in ((0.1, 1.0), (0.3, 0.2)):
        ds = foilsweep.simulate(A=A, B=B, mu_t=1.0, mu_f=1.0, base="fixed", periods=40, n=16,
                                steps_per_period=100, save_every=every,
                                settle=dict(window=20, max_period=20, class_rtol=1e-3, stop=True)
                                if settle else None)  # fmt: skip
        period = analysis.periodicity(ds, periods=20).period
        direct = characterise(ds, period=period, window=20, lyapunov_periods=40, with_lyapunov=with_lyapunov)
        stored = cube.sel(A=A, B=B, mu_t=1.0).squeeze()
        assert classes[int(stored.dynamics)] == direct.dynamics
        assert int(stored.period) == period
        same = np.testing.assert_array_equal  # bit for bit: the same computation
        same(float(stored.rotation_number), direct.rotation.rotation_number)
        if direct.floquet is not None:
            same(float(stored.floquet_modulus), direct.floquet.modulus)
            assert FLOQUET_KINDS[int(stored.floquet_kind)] == direct.floquet.kind
            if with_lyapunov:  # the lyapunov: true sweep's own value, and the multiplier agrees with it
                plain = lyapunov(restart=ds, transient=0, periods=40, blocks=5)
                same(float(stored.lyapunov), plain.lyapunov)
                assert abs(direct.floquet.exponent - plain.lyapunov) < 3 * plain.lyapunov_error
            else:
                assert np.isnan(float(stored.lyapunov))  # floquet only: lambda_1 of non-periodic points
        else:
            assert np.isnan(float(stored.floquet_modulus)) and int(stored.floquet_kind) == 0
            same(float(stored.lyapunov), direct.lyapunov.lyapunov)
    periodic = cube.sel(A=0.1, B=1.0, mu_t=1.0).squeeze()
    assert DYNAMICS_CLASSES[int(periodic.dynamics)] == "periodic" and 0 < float(periodic.floquet_modulus) < 1
    assert float(periodic.rotation_number) == 0.0  # P1: locked at 0 / 1
    chaotic = cube.sel(A=0.3, B=0.2, mu_t=1.0).squeeze()
    assert DYNAMICS_CLASSES[int(chaotic.dynamics)] == "chaotic" and int(chaotic.period) == 0


def test_floquet_leaves_the_points_own_results_alone(tmp_path):
    plain = {k: v for k, v in FLOQUET.items() if k != "dynamics"}
    a = open_cube(run_sweep(FLOQUET, out=tmp_path / "a.zarr", scheduler="synchronous", progress=False))
    b = open_cube(run_sweep(plain, out=tmp_path / "b.zarr", scheduler="synchronous", progress=False))
    assert "floquet_modulus" not in b and "dynamics" not in b
    for name in ("amplitude", "period", "symmetric", "mean_power", "contraction", "shape_y"):
        np.testing.assert_array_equal(a[name].values, b[name].values)
