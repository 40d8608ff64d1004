"""Physics of the solver with friction on: convergence orders, energy and momentum balances, locomotion."""

import numpy as np
import pytest
from scipy.integrate import cumulative_trapezoid, trapezoid

import foilsweep
from foilsweep.analysis.locomotion import mean_speed

FRICTION = dict(A=0.05, B=1.0, mu_t=0.1, base="fixed")


def observed_orders(runs):
    tips = [ds.y.isel(s=-1).values for ds in runs]
    diffs = np.array([np.max(np.abs(a - b)) for a, b in zip(tips[:-1], tips[1:], strict=True)])
    return np.log2(diffs[:-1] / diffs[1:])


def test_second_order_in_dt_with_friction():
    runs = [
        foilsweep.simulate(**FRICTION, periods=1, n=32, steps_per_period=spp) for spp in (100, 200, 400, 800)
    ]
    orders = observed_orders(runs)
    assert np.all((orders > 1.7) & (orders < 2.3)), orders


def test_second_order_in_ds_with_friction():
    runs = [foilsweep.simulate(**FRICTION, periods=1, n=n, steps_per_period=800) for n in (16, 32, 64, 128)]
    orders = observed_orders(runs)
    assert np.all((orders > 1.7) & (orders < 2.3)), orders


def energy_defect(n, spp, **case):
    """(input work - change of kinetic+bending energy - dissipation) / input work over the second period."""
    ds = foilsweep.simulate(**case, periods=2, n=n, steps_per_period=spp)
    a, b = ds.sel(t=1.0), ds.sel(t=2.0)
    work = float(b.work - a.work)
    stored = float(b.kinetic_energy + b.bending_energy - a.kinetic_energy - a.bending_energy)
    dissipated = float(b.dissipation - a.dissipation)
    assert dissipated > 0 and work > 0
    return (work - stored - dissipated) / work


@pytest.mark.parametrize(
    "case", [dict(A=0.1, B=1.0, mu_t=1.0), dict(A=0.1, B=10.0, mu_t=100.0, mu_f=0.01, base="free")]
)
def test_energy_budget_closes_to_discretisation_error(case):
    coarse, fine = energy_defect(32, 200, **case), energy_defect(64, 400, **case)
    assert abs(fine) < 1e-3
    assert abs(fine) < abs(coarse) / 3  # the defect is discretisation error: it falls at second order


def momentum_defect(n, spp, mu_t, mu_f):
    """Free foil, T(0) = 0: d/dt int x_t ds = int f_x ds. Relative defect over one period."""
    case = dict(A=0.1, B=1.0, mu_t=mu_t, mu_f=mu_f, base="free", periods=2, n=n, steps_per_period=spp)
    ds = foilsweep.simulate(**case, save_every=1).sel(t=slice(1.0, 2.0))
    s = ds.s.values
    theta = cumulative_trapezoid(ds.kappa.values, s, axis=1, initial=0.0)
    tx, ty = np.cos(theta), np.sin(theta)
    vx, vy = ds.x_t.values, ds.y_t.values
    speed = np.sqrt(vx**2 + vy**2 + ds.attrs["friction_eps_absolute"] ** 2)
    along, across = (vx * tx + vy * ty) / speed, (-vx * ty + vy * tx) / speed
    fx = -mu_t * across * (-ty) - mu_f * along * tx
    force = trapezoid(fx, s, axis=1)
    momentum = trapezoid(vx, s, axis=1)
    impulse = trapezoid(force, ds.t.values)
    return (momentum[-1] - momentum[0] - impulse) / trapezoid(np.abs(force), ds.t.values)


def test_horizontal_momentum_of_a_free_foil_changes_only_by_friction():
    coarse, fine = momentum_defect(32, 200, 1.0, 0.01), momentum_defect(64, 400, 1.0, 0.01)
    assert abs(fine) < 3e-3
    assert abs(fine) < abs(coarse) / 3


@pytest.mark.parametrize("B", [30.0, 83.8])
def test_a_slow_swimmers_speed_at_the_default_tol_is_the_converged_solvers(B):
    # A slow swimmer (mu_t = 0.3, mu_f = 0.01: -u_bar ~ 1e-3 of the heave speed) at the quick profile's
    # numerics. Translation is a neutral mode, so the nonlinear errors of X0 add up into the speed: when X0
    # was judged against the curvature's truncation error (before 2026-12-20), -u_bar came out 3.5 % (B =
    # 30) and 19 % (B = 83.8) above the converged solver's (tol = 1e-8); now within 3e-4.
    speeds = {}
    for tol in (None, 1e-8):
        kw = {} if tol is None else {"tol": tol}
        ds = foilsweep.simulate(A=0.1, B=B, mu_t=0.3, mu_f=0.01, base="free", periods=20, n=32,
                                steps_per_period=200, **kw)  # fmt: skip
        speeds[tol] = float(mean_speed(ds, 10).value)
    assert speeds[1e-8] < 0  # it swims, leading edge first
    assert abs(speeds[None] / speeds[1e-8] - 1) < 2e-3


def test_a_tight_tol_solves_a_free_base_whose_x0_is_at_rest():
    # Isotropic friction (mu_t = mu_f): no swimming, X0 only recoils, and at the start its predictor is
    # exact. X0's own step test must then stop at round-off instead of asking for tol x 1e-9 = 1e-18 (the
    # first version of that test stalled at step 1; a Lyapunov or Floquet twin runs at tol 1e-9).
    ds = foilsweep.simulate(A=0.1, B=1.0, mu_t=1.0, mu_f=1.0, base="free", periods=1, n=32,
                            steps_per_period=200, tol=1e-9)  # fmt: skip
    assert float(ds.t[-1]) == pytest.approx(1.0)
    loose = foilsweep.simulate(A=0.1, B=1.0, mu_t=1.0, mu_f=1.0, base="free", periods=1, n=32,
                               steps_per_period=200)  # fmt: skip
    tip = ds.y.isel(s=-1).values
    assert np.max(np.abs(tip - loose.y.isel(s=-1).values)) < 1e-4 * np.max(np.abs(tip))


def test_large_transverse_friction_locomotes_leftward_with_a_travelling_wave():
    ds = foilsweep.simulate(A=0.1, B=10.0, mu_t=100.0, mu_f=0.01, base="free", periods=4)
    x0 = ds.x.isel(s=0)
    assert float(x0.sel(t=4.0)) < float(x0.sel(t=3.0)) < float(x0.sel(t=2.0)) < 0  # moves left, every period
    # travelling wave: over the last period the phase of the first harmonic of y(s, t) lags steadily
    # down the body (a standing wave would have a phase constant along the body, up to jumps of pi)
    last = ds.sel(t=slice(3.0, 4.0)).isel(t=slice(0, -1))
    harmonic = (last.y * np.exp(-2j * np.pi * last.t)).mean("t").values
    phase = np.unwrap(np.angle(harmonic[8:]))
    assert np.all(np.diff(phase) < 0), "phase should lag monotonically towards the free end"
    assert phase[0] - phase[-1] > 0.5
    # and without the nodes of a standing wave: the amplitude stays near the heave amplitude everywhere
    assert np.min(np.abs(harmonic)) > 0.5 * np.max(np.abs(harmonic))


def test_regularisation_changes_results_by_less_than_1e_3_of_the_amplitude():
    # fixed base, mu = 0.1: the exact Coulomb law has steps with no discrete solution at base turning points
    tips = {}
    for eps in (1e-3, 3e-4):
        ds = foilsweep.simulate(A=0.05, B=1.0, mu_t=0.1, periods=3, friction_eps=eps)
        assert int(ds.regularised.sum()) > 0  # the policy acted, and says so
        tips[eps] = ds.y.isel(s=-1).values
    amplitude = np.max(np.abs(tips[1e-3]))
    assert np.max(np.abs(tips[1e-3] - tips[3e-4])) < 1e-3 * amplitude
