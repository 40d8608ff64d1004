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


def test_a_restart_state_from_before_the_stale_jacobian_counter_still_continues():
    # states written before the kernel counted the stale inverse Jacobian's excess iterations (cubes of
    # continuation sweeps store them) have one accumulator fewer; that counter then starts at zero
    from foilsweep.kernel import _stepper as stepper
    from foilsweep.restart import RestartState

    first = foilsweep.simulate(**SMALL, periods=1)
    old_layout = RestartState.of(first).dataset.isel(accumulator=slice(0, stepper.A_STALE))
    assert old_layout["restart_accumulators"].size == stepper.N_ACC - 1
    zeroed = first.copy(deep=True)
    zeroed["restart_accumulators"].values[stepper.A_STALE] = 0.0
    from_old = foilsweep.simulate(restart=RestartState.decode(RestartState(old_layout).encode()), periods=1)
    from_zeroed = foilsweep.simulate(restart=zeroed, periods=1)
    np.testing.assert_array_equal(from_old.y, from_zeroed.y)
    with pytest.raises(ValueError, match="restart_accumulators"):
        foilsweep.simulate(restart=first.isel(accumulator=slice(0, 3)), periods=1)


def test_a_restart_state_from_before_the_cubic_predictor_still_continues():
    # states written before the cubic predictor (continuation cubes store them) keep three levels of
    # unknowns: they resume with the quadratic predictor until the run has made a fourth level, i.e. as a
    # four-level state whose levels say three (its fourth row unused), and close to the uninterrupted run
    from foilsweep.restart import RestartState

    first = foilsweep.simulate(**SMALL, periods=1)
    assert first.restart_unknowns.shape[0] == 4 and first.restart_levels.values[1] == 4
    old_layout = RestartState.of(first).dataset.isel(zhistory=slice(0, 3)).copy(deep=True)
    old_layout["restart_levels"].values[1] = 3
    three = first.copy(deep=True)
    three["restart_levels"].values[1] = 3
    three["restart_unknowns"].values[3] = 1e300  # never read while the levels say three
    from_old = foilsweep.simulate(restart=RestartState.decode(RestartState(old_layout).encode()), periods=1)
    from_three = foilsweep.simulate(restart=three, periods=1)
    np.testing.assert_array_equal(from_old.y, from_three.y)
    assert from_old.restart_unknowns.shape[0] == 4 and from_old.restart_levels.values[1] == 4
    whole = foilsweep.simulate(**SMALL, periods=2)
    np.testing.assert_array_equal(whole.t.values[-from_old.sizes["t"] :], from_old.t.values)
    gap = np.abs(from_old.y.values - whole.y.values[-from_old.sizes["t"] :]).max()
    assert 0 < gap < 1e-4 * np.abs(whole.y.values).max()
    old_layout["restart_levels"].values[1] = 4  # three levels cannot say four
    with pytest.raises(ValueError, match=r"restart_levels must be within \[1, 2\] and \[1, 3\]"):
        foilsweep.simulate(restart=RestartState(old_layout), periods=1)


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


def test_a_tight_tolerance_converges_to_it_without_subdividing():
    # The step test asks for tol times the distance from the (cubic, O(dt^4)) predictor; at the Lyapunov
    # and Floquet twins' tol 1e-9 and below that fell under round-off, and steps stalled (tol 1e-11 raised
    # ConvergenceError here) or were subdivided, jumping by the truncation error (1e-4 of y at one
    # subdivided step): kernel._broyden.KAPPA_ROUND_OFF. Tight runs now converge, and to each other
    case = dict(A=0.1, B=10.0, mu_t=100.0, n=32, steps_per_period=200, periods=20)
    runs = {tol: foilsweep.simulate(**case, tol=tol) for tol in (1e-6, 1e-9, 1e-11)}
    tightest = runs[1e-11].y.values
    scale = np.abs(tightest).max()
    for tol, ds in runs.items():
        assert int(ds.substeps.sum()) == 0, tol
    assert np.abs(runs[1e-9].y.values - tightest).max() < 1e-10 * scale
    assert np.abs(runs[1e-6].y.values - tightest).max() < 1e-7 * scale


def test_unconvergeable_step_raises_convergence_error_with_location(monkeypatch):
    # A solve that cannot converge: one Newton iteration allowed, no Broyden budget, no subdivision (an
    # unreachable tol, the old way to make one, now meets the round-off floor KAPPA_ROUND_OFF and converges)
    import importlib

    module = importlib.import_module("foilsweep.simulate")
    for name, value in (("MAX_ITERATIONS", 1), ("STALL_AFTER", 0), ("MAX_SUBDIVISION", 0)):
        monkeypatch.setattr(module, name, value)
    with pytest.raises(ConvergenceError) as info:
        foilsweep.simulate(**SMALL, periods=1)
    err = info.value
    assert "stalled" in str(err)
    assert err.step == 1 and err.t == pytest.approx(0.01)
    assert err.parameters["B"] == 1.0 and err.parameters["n"] == 16
    assert "t=0.01" in str(err) and "B=1.0" in str(err)
    assert np.isfinite(err.residual)


def test_a_step_whose_solve_fails_is_subdivided_and_recorded():
    # A full step's predictor extrapolates the last four levels of unknowns, a substep's only the last two.
    # Set the oldest level of a restart state to 1.7e308 (finite, so the restart is accepted): the full
    # step's predictor then makes kappa_{j-1} + kappa_j overflow, its residual is not finite whatever the
    # solver does, and the step must be redone as substeps, so the run goes on and says so. (It used to
    # rely on the whip of A = 0.3, B = 0.2 at t ~ 6.17 failing at 400 steps a period, which any change
    # of the solver could make converge.)
    base = foilsweep.simulate(A=0.1, B=1.0, mu_t=1.0, periods=1)
    broken = base.copy(deep=True)
    broken["restart_unknowns"][3] = 1.7e308  # the oldest of the four levels: only the first step uses it
    ds = foilsweep.simulate(restart=broken, periods=0.5, save_every=1)
    subdivided = ds.substeps.values > 0
    assert subdivided[0] and int(ds.substeps.sum()) >= 2
    assert subdivided.sum() == 1  # only the broken step: the history after it is the substeps' own
    # the subdivided step is no rougher than the regular ones after it: its energy defect
    # (work in - stored - dissipated over the step; the budget is cumulative across the restart, so the
    # first step's starts from the restart state's last snapshot) stays within the largest of theirs
    budget = lambda d: (d.work - d.dissipation - d.kinetic_energy - d.bending_energy).values  # noqa: E731
    defect = np.diff(np.concatenate([budget(base)[-1:], budget(ds)]))
    assert np.abs(defect[0]) <= np.abs(defect[1:]).max()
    assert np.all(np.isfinite(ds.y.values))
    # and half a period later it is where the unbroken run is, to the time step's accuracy (the substeps
    # resolve that step better than the full step did: about 1e-6 apart, 1e-5 of the heave)
    smooth = foilsweep.simulate(restart=base, periods=0.5, save_every=1)
    np.testing.assert_allclose(ds.y.values[-1], smooth.y.values[-1], rtol=0, atol=1e-4)


def test_a_start_that_sticks_at_once_converges_and_balances_energy():
    # the whole foil starts at the heave velocity and mu_t = 100 stops it inside the first step: that step
    # is steep in the curvature unknowns and needs the affine-invariant damped Newton
    ds = foilsweep.simulate(A=0.03, B=0.1, mu_t=100.0, mu_f=0.01, base="free", n=32, steps_per_period=200,
                            periods=0.5)  # fmt: skip
    a, b = ds.isel(t=1), ds.isel(t=-1)
    work = float(b.work - a.work)
    stored = float(b.kinetic_energy + b.bending_energy - a.kinetic_energy - a.bending_energy)
    assert abs(work - stored - float(b.dissipation - a.dissipation)) < 0.02 * abs(work)


def test_a_solve_that_passes_the_step_test_far_from_a_root_is_not_accepted():
    # The step test is relative to the distance from the predictor, so an iterate that wandered far off can
    # pass it. The stiff start of a pinned free foil at mu_t = 1e4 (n = 32, 200 steps a period) did: its
    # first step was accepted with a scaled residual of 1e10 and the base was at x0 = -1e13 by step 17.
    # The residual limit sends that step to substeps, which solve it; the run then stays physical.
    from foilsweep.kernel._broyden import RESIDUAL_LIMIT

    ds = foilsweep.simulate(A=0.1, B=1.0, mu_t=1e4, mu_f=0.01, base="free", leading_edge="pinned", n=32,
                            steps_per_period=200, periods=2, save_every=1)  # fmt: skip
    assert float(ds.residual[1:].max()) <= RESIDUAL_LIMIT
    assert int(ds.substeps.sum()) >= 1
    assert float(np.abs(ds.x.isel(s=0)).max()) < 10.0  # the base crawls a few lengths, it does not fly off
    # the same run at the paper's numerics, which never needed the limit, is where this one is
    fine = foilsweep.simulate(A=0.1, B=1.0, mu_t=1e4, mu_f=0.01, base="free", leading_edge="pinned",
                              periods=2)  # fmt: skip
    x0, x0_fine = float(ds.x.isel(s=0, t=-1)), float(fine.x.isel(s=0, t=-1))
    assert abs(x0 - x0_fine) < 0.05 * abs(x0_fine)


def test_violent_small_B_free_run_converges():
    # A = 0.1, B = 0.1, mu_t = 0.3 whips (curvature ~ 40 on 32 intervals); it stalled at t = 7.97 before the
    # damped Newton; the motion is not resolved at this n (energy budget off), but every step must converge
    ds = foilsweep.simulate(
        A=0.1, B=0.1, mu_t=0.3, mu_f=0.01, base="free", n=32, steps_per_period=200, periods=10
    )
    assert np.all(np.isfinite(ds.y.values)) and ds.t.values[-1] == 10.0


def test_the_kernel_runs_on_one_blas_thread_and_the_caller_keeps_its_own():
    # The kernel's small LAPACK calls stall under a multithreaded BLAS on a busy machine (simulate.py). The
    # libraries are found once per process now, so check that the limit still reaches them on every call.
    threadpoolctl = pytest.importorskip("threadpoolctl")
    inside = []

    def blas_threads():
        return [lib["num_threads"] for lib in threadpoolctl.threadpool_info() if lib["user_api"] == "blas"]

    with threadpoolctl.threadpool_limits(limits=2, user_api="blas"):
        outside = blas_threads()
        for _ in range(2):
            foilsweep.simulate(A=0.1, B=1.0, mu_t=1.0, mu_f=1.0, n=16, steps_per_period=40, periods=2,
                               progress=lambda t, t_end: inside.append(blas_threads()))  # fmt: skip
        after = blas_threads()
    assert outside and all(count == 2 for count in outside + after), (outside, after)
    assert len(inside) >= 4 and all(counts and set(counts) == {1} for counts in inside), inside
