"""simulate(): argument checking, the Dataset it returns, restarts and continuation, solver failures."""

import numpy as np
import pytest
import xarray as xr

import foilsweep
from foilsweep import ConvergenceError

SMALL = dict(A=0.1, B=1.0, mu_t=1.0, n=16, steps_per_period=100)


@pytest.mark.parametrize(
    "bad, name",
    [
        (dict(A=float("nan")), "A"),
        (dict(A=-0.1), "A"),
        (dict(B=0.0), "B"),
        (dict(B=-1.0), "B"),
        (dict(mu_t=-1.0), "mu_t"),
        (dict(mu_f=-0.5), "mu_f"),
        (dict(mu_t=float("inf")), "mu_t"),
        (dict(n=3), "n"),
        (dict(n=16.5), "n"),
        (dict(steps_per_period=0), "steps_per_period"),
        (dict(base="floating"), "base"),
        (dict(periods=-1), "periods"),
        (dict(periods=0.123), "periods"),
        (dict(save_every=0), "save_every"),
        (dict(kappa0=np.zeros(5)), "kappa0"),
        (dict(kappa_t0=np.full(17, np.nan)), "kappa_t0"),
        (dict(friction_eps=-1.0), "friction_eps"),
    ],
)
def test_bad_arguments_raise_value_error_naming_them(bad, name):
    with pytest.raises(ValueError, match=name):
        foilsweep.simulate(**{**SMALL, "periods": 1, **bad})


def test_dataset_is_labelled_and_carries_its_provenance():
    ds = foilsweep.simulate(**SMALL, periods=1)
    for var in ("x", "y", "x_t", "y_t", "kappa", "tension"):
        assert ds[var].dims == ("t", "s")
    for var in ("power", "iterations", "residual_evaluations", "regularised", "work", "dissipation"):
        assert ds[var].dims == ("t",)
    for var in ds.variables:
        assert "long_name" in ds[var].attrs and "units" in ds[var].attrs, var
    for key in (
        "A",
        "B",
        "mu_t",
        "mu_f",
        "base",
        "n",
        "steps_per_period",
        "dt",
        "save_every",
        "tol",
        "source",
    ):
        assert key in ds.attrs, key
    assert ds.attrs["mu_f"] == ds.attrs["mu_t"]  # mu_f=None means mu_f = mu_t
    assert ds.sizes["s"] == 17 and ds.t.values[0] == 0.0 and ds.t.values[-1] == 1.0
    assert np.all(ds.x.isel(s=0) == 0.0)  # fixed base
    np.testing.assert_allclose(ds.y.isel(s=0), 0.1 * np.sin(2 * np.pi * ds.t), atol=1e-14)
    # inextensible and clamped: each segment has length h to second order, theta(0) = 0
    seg = np.hypot(ds.x.diff("s"), ds.y.diff("s"))
    assert float(np.max(np.abs(seg - 1 / 16))) < 1e-3
    # the tension vanishes at the free end, by construction
    assert float(np.max(np.abs(ds.tension.isel(t=slice(1, None), s=-1)))) < 1e-12


def test_save_every_default_gives_whole_periods():
    ds = foilsweep.simulate(A=0.1, B=1.0, mu_t=1.0, n=16, steps_per_period=300, periods=2)
    assert ds.attrs["save_every"] == 6
    assert 1.0 in ds.t.values and 2.0 in ds.t.values and 0.5 in ds.t.values


@pytest.mark.parametrize("base", ["fixed", "free"])
def test_restart_continues_seamlessly(base):
    whole = foilsweep.simulate(**SMALL, base=base, periods=2)
    first = foilsweep.simulate(**SMALL, base=base, periods=1)
    second = foilsweep.simulate(restart=first, periods=1)
    joined = xr.concat([first[["x", "y", "power"]], second[["x", "y", "power"]]], "t")
    np.testing.assert_array_equal(joined.t, whole.t)
    # bitwise: the whole solver state travels (chaotic runs amplify any round-off difference)
    np.testing.assert_array_equal(joined.x, whole.x)
    np.testing.assert_array_equal(joined.y, whole.y)
    assert second.attrs["t_start"] == 1.0 and second.attrs["base"] == base


def test_restart_with_new_parameters_is_a_continuation_step():
    first = foilsweep.simulate(**SMALL, periods=1)
    cont = foilsweep.simulate(restart=first, B=1.2, periods=1)
    assert cont.attrs["B"] == 1.2 and cont.attrs["A"] == 0.1
    # continuity of the state: the first new save moves about as far as one saved interval did before
    gap = float(np.max(np.abs(cont.y.isel(t=0) - first.y.isel(t=-1))))
    assert gap < 2 * float(np.max(np.abs(first.y.isel(t=-1) - first.y.isel(t=-2))))
    same = foilsweep.simulate(restart=first, periods=1)
    assert float(np.max(np.abs(cont.y - same.y))) > 0  # the new B is in effect
    with pytest.raises(ValueError, match="n=32"):
        foilsweep.simulate(restart=first, n=32, periods=1)
    with pytest.raises(ValueError, match="restart"):
        foilsweep.simulate(restart=first.drop_vars("restart_position"), periods=1)


def test_unconvergeable_step_raises_convergence_error_with_location():
    with pytest.raises(ConvergenceError) as info:
        foilsweep.simulate(**SMALL, periods=1, tol=1e-300)
    err = info.value
    assert err.step == 1 and err.t == pytest.approx(0.01)
    assert err.parameters["B"] == 1.0 and err.parameters["n"] == 16
    assert "t=0.01" in str(err) and "B=1.0" in str(err)
    assert np.isfinite(err.residual)


def test_a_step_too_fast_for_the_time_step_is_subdivided_and_recorded():
    # A = 0.3, B = 0.2, mu = 1: the foil whips over at t ~ 6.17 faster than 400 steps a period resolve;
    # the full-size step fails there and is redone as substeps, so the run goes on and says so
    ds = foilsweep.simulate(A=0.3, B=0.2, mu_t=1.0, periods=7, save_every=1).sel(t=slice(6.0, 7.0))
    subdivided = ds.substeps.values > 0
    assert subdivided.sum() >= 1 and int(ds.substeps.sum()) >= 2
    # the subdivided step is no rougher than the regular ones around it: its energy defect
    # (work in - stored - dissipated over the step) stays within the largest of the regular steps'
    defect = np.diff((ds.work - ds.dissipation - ds.kinetic_energy - ds.bending_energy).values)
    regular = np.abs(defect[~subdivided[1:]])
    assert np.all(np.abs(defect[subdivided[1:]]) <= regular.max())
    assert np.all(np.isfinite(ds.y.values))


def test_a_start_that_sticks_at_once_converges_and_balances_energy():
    # the whole foil starts at the heave velocity and mu_t = 100 stops it inside the first step: that step
    # is steep in the curvature unknowns and needs the affine-invariant damped Newton
    ds = foilsweep.simulate(A=0.03, B=0.1, mu_t=100.0, mu_f=0.01, base="free", n=32, steps_per_period=200,
                            periods=0.5)  # fmt: skip
    a, b = ds.isel(t=1), ds.isel(t=-1)
    work = float(b.work - a.work)
    stored = float(b.kinetic_energy + b.bending_energy - a.kinetic_energy - a.bending_energy)
    assert abs(work - stored - float(b.dissipation - a.dissipation)) < 0.02 * abs(work)


def test_violent_small_B_free_run_converges():
    # A = 0.1, B = 0.1, mu_t = 0.3 whips (curvature ~ 40 on 32 intervals); it stalled at t = 7.97 before the
    # damped Newton; the motion is not resolved at this n (energy budget off), but every step must converge
    ds = foilsweep.simulate(
        A=0.1, B=0.1, mu_t=0.3, mu_f=0.01, base="free", n=32, steps_per_period=200, periods=10
    )
    assert np.all(np.isfinite(ds.y.values)) and ds.t.values[-1] == 10.0
