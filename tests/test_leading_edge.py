"""The pinned and the pitching leading edge (issue 12): linear theory, convergence orders, energy and momentum
balances, the paper's clamp bit for bit, and the contract's checks.

The linear references are modal solutions derived here from the default initial state (the foil straight,
translating with the heave velocity and turning rigidly at the clamp's rate), as tests/test_appendix_b.py
does for the paper's clamp: friction off (mu_t = 0, which the kernel takes as is), A = 0.001, B = 1.
"""

from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import cumulative_trapezoid, trapezoid

import foilsweep
from foilsweep import linear
from foilsweep.restart import RestartState

FIXTURE = Path(__file__).parent / "fixtures" / "clamped_pitch0.npz"
TWO_PI = 2.0 * np.pi
_X = np.linspace(0.0, 1.0, 20001)  # quadrature grid of the modal projections


# ---------------------------------------------------------------------------------------- linear theory


def pinned_beta(k: int) -> np.ndarray:
    """The first ``k`` roots of tan b = tanh b (the elastic modes of the pinned-free beam)."""
    return linear.pinned_omega(k)


def pinned_mode(beta: float, x: np.ndarray) -> np.ndarray:
    # phi(0) = phi''(0) = 0; phi''(1) = phi'''(1) = 0 by tan b = tanh b. sinh(bx)/sinh(b) without overflow
    return np.sin(beta * x) + np.sin(beta) * np.exp(beta * (x - 1.0)) * (1.0 - np.exp(-2.0 * beta * x)) / (
        1.0 - np.exp(-2.0 * beta)
    )


def linear_tip(t, A, B, modes, pitch=0.0, phase=0.0):
    """Free-end y(1, t) of y_tt = -B y_xxxx from rest relative to the edge's motion.

    With y(0, t) = A sin 2 pi t and y_x(0, t) = pitch sin(2 pi t + phase) (clamped) or y_xx(0, t) = 0
    (pinned, pitch = 0), y = w + u with w = A sin 2 pi t + pitch sin(2 pi t + phase) x (w_xxxx = 0, the
    edge's rigid motion) and u in the homogeneous modes (omega, phi): u_tt + B u_xxxx = -w_tt, the
    forcing 4 pi^2 Im(c_i e^{2 pi i t}) on mode i with c_i = (A <1, phi_i> + pitch e^{i phase} <x, phi_i>)
    / <phi_i, phi_i>. The default initial state is u = u_t = 0 (straight, moving with the edge), so each
    elastic mode is its forced response plus the free oscillation that cancels it at t = 0, and a zero-
    frequency mode (the pinned foil's rigid rotation about the pin) grows as 4 pi^2 c (t/(2pi) - sin(2 pi t)
    /(4 pi^2))... i.e. integrates the forcing twice: q0 = c0 (2 pi t - sin 2 pi t) for real c0.
    """
    t = np.asarray(t, dtype=float)
    tip = A * np.sin(TWO_PI * t) + pitch * np.sin(TWO_PI * t + phase)
    for frequency, shape in modes:
        norm = trapezoid(shape**2, _X)
        c = (A * trapezoid(shape, _X) + pitch * np.exp(1j * phase) * trapezoid(_X * shape, _X)) / norm
        if frequency == 0.0:
            # q'' = 4 pi^2 Im(c e^{2 pi i t}), q(0) = q'(0) = 0
            q = -np.imag(c * np.exp(1j * TWO_PI * t)) + np.imag(c) + TWO_PI * np.real(c) * t
        else:
            w2 = B * frequency**4
            w = np.sqrt(w2)
            gain = 4.0 * np.pi**2 / (w2 - 4.0 * np.pi**2)
            q = gain * (
                np.imag(c * np.exp(1j * TWO_PI * t))
                - np.imag(c) * np.cos(w * t)
                - TWO_PI / w * np.real(c) * np.sin(w * t)
            )
        tip = tip + q * shape[-1]
    return tip


def pinned_modes(k=14):
    return [(0.0, _X.copy())] + [(b, pinned_mode(b, _X)) for b in pinned_beta(k)]


def clamped_modes(k=14):
    return [(w, linear.phi(i, _X)) for i, w in enumerate(linear.omega(k), start=1)]


def test_pinned_free_beam_roots():
    beta = pinned_beta(3)
    assert beta[0] == pytest.approx(3.9266, abs=1e-4)
    assert 4 * np.pi**2 / beta[0] ** 4 == pytest.approx(0.166, abs=1e-3)  # the first heave resonance
    x = np.linspace(0, 1, 2001)
    phi = pinned_mode(beta[1], x)
    d2 = np.gradient(np.gradient(phi, x), x)
    assert abs(phi[0]) < 1e-12 and abs(d2[-3]) < 1e-2 * np.max(np.abs(d2))


def tip_error(n, spp, periods, tol=None, **edge):
    """Largest free-end error against linear theory, relative to the largest excursion of the tip from the
    pinned foil's rigid drift (its elastic response and the heave; for the clamp simply the tip's)."""
    A = 0.001
    ds = foilsweep.simulate(A=A, B=1.0, mu_t=0.0, periods=periods, n=n, steps_per_period=spp, tol=tol, **edge)
    t = ds.t.values
    pinned = edge.get("leading_edge") == "pinned"
    exact = linear_tip(t, A, 1.0, pinned_modes() if pinned else clamped_modes(), edge.get("pitch", 0.0),
                       edge.get("pitch_phase", 0.0))  # fmt: skip
    drift = 1.5 * A * (TWO_PI * t - np.sin(TWO_PI * t)) if pinned else 0.0  # <x, 1>/<x, x> = 3/2
    return np.max(np.abs(ds.y.isel(s=-1).values - exact)) / np.max(np.abs(exact - drift)), ds


def test_pinned_free_end_follows_linear_theory_with_the_rigid_drift():
    # 3 periods: the rigid rotation about the pin drifts the slope to 1.5 A 2 pi t, 0.03 at t = 3
    default, ds = tip_error(64, 400, 3, leading_edge="pinned")
    assert default < 0.01
    # The rigid mode has no stiffness: the quasi-Newton tolerance's error accumulates in it (a floor near
    # 1e-4 of the elastic response at the default tol, below the discretisation error at n = 64), so the
    # order is shown with the nonlinear solve tightened
    coarse, _ = tip_error(32, 200, 3, tol=1e-6, leading_edge="pinned")
    fine, _ = tip_error(64, 400, 3, tol=1e-6, leading_edge="pinned")
    assert fine < coarse / 3
    # the drift is there: the angle at the pin grows like the rigid mode's 1.5 A (2 pi t - sin 2 pi t)
    angle = ds.leading_edge_angle.values
    assert angle[-1] == pytest.approx(1.5 * 0.001 * TWO_PI * 3, rel=0.1)


def test_pitching_clamp_follows_linear_theory():
    edge = dict(pitch=0.001, pitch_phase=0.7)
    coarse, _ = tip_error(32, 200, 10, **edge)
    default, ds = tip_error(64, 400, 10, **edge)
    assert default < 0.01
    assert default < coarse / 3
    assert np.allclose(ds.leading_edge_angle.values, 0.001 * np.sin(TWO_PI * ds.t.values + 0.7), atol=1e-15)


# ---------------------------------------------------------------------------------- physics with friction

PITCHED = dict(A=0.05, B=1.0, mu_t=0.1, base="fixed", pitch=0.2, pitch_phase=0.5)
PINNED = dict(A=0.05, B=1.0, mu_t=0.1, base="fixed", leading_edge="pinned")


def observed_orders(runs):
    tips = [ds.y.isel(s=-1).values for ds in runs]
    diffs = np.array([np.max(np.abs(a - b)) for a, b in zip(tips[:-1], tips[1:], strict=True)])
    return np.log2(diffs[:-1] / diffs[1:])


def test_second_order_in_dt_pitched():
    runs = [
        foilsweep.simulate(**PITCHED, periods=1, n=32, steps_per_period=spp) for spp in (100, 200, 400, 800)
    ]
    orders = observed_orders(runs)
    assert np.all((orders > 1.7) & (orders < 2.3)), orders


def test_second_order_in_dt_pinned():
    # The pinned foil's rotation about the pin has no stiffness, so what a step leaves unsolved stays in
    # it: at the default tol the solve's error floors the differences by 1600 steps a period (observed
    # orders 1.2, 1.8, 0.9 from 100 steps), and mu = 0.1's regularised Coulomb law is pre-asymptotic below
    # 800 (1.4, 1.4, 2.0 at tol 1e-6). The time discretisation itself, frictionless, at tol 1e-6:
    case = dict(PINNED, mu_t=0.0, tol=1e-6)
    runs = [
        foilsweep.simulate(**case, periods=1, n=32, steps_per_period=spp) for spp in (400, 800, 1600, 3200)
    ]
    orders = observed_orders(runs)
    assert np.all((orders > 1.7) & (orders < 2.3)), orders


# The pinned foil's free rotation also lets the solve's error (a fraction tol of each step's truncation
# error) into the finest difference: at the default tol 1e-3 the n = 64 -> 128 order was 1.76 with the
# finite-difference Jacobian and 1.40 with the structured one (both 2.0-2.06 at tol 1e-4 and 1e-6), so the
# space order is measured at tol 1e-4, where it is the discretisation's.
@pytest.mark.parametrize("case", [PITCHED, dict(PINNED, tol=1e-4)], ids=["pitched", "pinned"])
def test_second_order_in_ds(case):
    runs = [foilsweep.simulate(**case, periods=1, n=n, steps_per_period=800) for n in (16, 32, 64, 128)]
    orders = observed_orders(runs)
    assert np.all((orders > 1.7) & (orders < 2.3)), orders


def budget(n, spp, **case):
    """(input work - stored - dissipated) / input work over the second period, and the torque's share of
    the input work (its moment -B kappa(0) times the clamp's rate theta_t(0))."""
    ds = foilsweep.simulate(**case, periods=2, n=n, steps_per_period=spp, save_every=1)
    a, b = ds.sel(t=1.0), ds.sel(t=2.0)
    work = float(b.work - a.work)
    stored = float(b.kinetic_energy + b.bending_energy - a.kinetic_energy - a.bending_energy)
    dissipated = float(b.dissipation - a.dissipation)
    assert dissipated > 0
    last = ds.sel(t=slice(1.0, 2.0))
    pitch, phase = case.get("pitch", 0.0), case.get("pitch_phase", 0.0)
    rate = TWO_PI * pitch * np.cos(TWO_PI * last.t.values + phase)
    torque_work = trapezoid(-case["B"] * last.kappa.isel(s=0).values * rate, last.t.values)
    return (work - stored - dissipated) / abs(work), torque_work / abs(work)


@pytest.mark.parametrize(
    "case",
    [
        dict(A=0.1, B=1.0, mu_t=1.0, pitch=0.2, pitch_phase=-1.0),
        dict(A=0.1, B=10.0, mu_t=100.0, mu_f=0.01, base="free", pitch=0.3, pitch_phase=1.0),
        dict(A=0.1, B=1.0, mu_t=1.0, leading_edge="pinned"),
        dict(A=0.1, B=10.0, mu_t=100.0, mu_f=0.01, base="free", leading_edge="pinned"),
    ],
    ids=["pitched-fixed", "pitched-free", "pinned-fixed", "pinned-free"],
)
def test_energy_budget_with_the_torques_work_closes_to_discretisation_error(case):
    (coarse, _), (fine, torque) = budget(32, 200, **case), budget(64, 400, **case)
    assert abs(fine) < 1e-3
    assert abs(fine) < abs(coarse) / 3
    if case.get("pitch"):
        assert abs(torque) > 0.1  # the torque's work is a real part of the budget that closes


def momentum_defect(n, spp, **edge):
    """Free foil, zero horizontal force at the edge: d/dt int x_t ds = int f_x ds; relative defect."""
    case = dict(A=0.1, B=1.0, mu_t=1.0, mu_f=0.01, base="free", periods=2, n=n, steps_per_period=spp)
    ds = foilsweep.simulate(**case, **edge, save_every=1).sel(t=slice(1.0, 2.0))
    s = ds.s.values
    theta = ds.leading_edge_angle.values[:, None] + cumulative_trapezoid(
        ds.kappa.values, s, axis=1, initial=0
    )
    tx, ty = np.cos(theta), np.sin(theta)
    vx, vy = ds.x_t.values, ds.y_t.values
    speed = np.sqrt(vx**2 + vy**2 + ds.attrs["friction_eps_absolute"] ** 2)
    along, across = (vx * tx + vy * ty) / speed, (-vx * ty + vy * tx) / speed
    fx = -1.0 * across * (-ty) - 0.01 * along * tx
    force = trapezoid(fx, s, axis=1)
    momentum = trapezoid(vx, s, axis=1)
    impulse = trapezoid(force, ds.t.values)
    return (momentum[-1] - momentum[0] - impulse) / trapezoid(np.abs(force), ds.t.values)


def test_horizontal_momentum_of_a_free_pitched_foil_changes_only_by_friction():
    # (pitch 0.1: defects 7.8e-3, 1.7e-3, 3.7e-4 at n = 32, 64, 128; the clamp's are 7.0e-3, 1.8e-3)
    coarse, fine = (
        momentum_defect(32, 200, pitch=0.1, pitch_phase=1.0),
        momentum_defect(64, 400, pitch=0.1, pitch_phase=1.0),
    )
    assert abs(fine) < 3e-3
    assert abs(fine) < abs(coarse) / 3


def test_horizontal_momentum_of_a_free_pinned_foil_changes_only_by_friction():
    # the pinned foil's defect is ten times the clamp's smaller (3.7e-4, 1.8e-4), and halves per halving.
    # Its free rotation keeps what each step's solve leaves (a fraction tol of the step's truncation error):
    # at the default tol that is 1e-5 to 5e-5 of the defect, depending on which iterate each solve stops
    # at (the ratio was 2.02 with the finite-difference Jacobian, 1.52-1.83 with the structured one at
    # stale limits 40-160), so the halving is checked at tol 1e-4 (ratio 2.02 with either Jacobian)
    assert abs(momentum_defect(64, 400, leading_edge="pinned")) < 5e-4
    coarse, fine = (
        momentum_defect(32, 200, leading_edge="pinned", tol=1e-4),
        momentum_defect(64, 400, leading_edge="pinned", tol=1e-4),
    )
    assert abs(fine) < 5e-4
    assert abs(fine) < abs(coarse) / 1.6


# ------------------------------------------------------------------------------------------ the contract


def test_the_paper_clamp_is_the_default_bit_for_bit_and_mains_old_solver_within_its_tolerance():
    # The fixture is main's solver before the leading-edge change (tests/fixtures/make_clamped_fixture.py),
    # which refreshed its inverse Jacobian by finite differences. The structured Jacobian since changes
    # which iterate a solve stops at, within the tolerance: at tol 1e-7 the two solvers agree to 3e-9 of
    # every field on the free case, and at the default tol each is 1e-4 to 1e-3 from that converged
    # solution (y_t 9.5e-4 before, 8.9e-4 now). Measured against the fixture: 1e-10 to 3e-8 (fixed base),
    # up to 2.6e-4 (y_t) and 4.5e-3 (the power's spikes) at mu_t = 100. Since 2026-12-20 a free base's X0
    # is judged on its own in the step test (kernel/_broyden.py, _converged), and the free case is measured
    # against the converged solution (tol 1e-9) instead: 1.1e-7 (x) to 1.3e-4 (y_t), 2.0e-3 in the power's
    # spikes, where the fixture (the old solver) is 1.6e-4 to 9.5e-4 and 2.4e-2 from it.
    import sys

    sys.path.insert(0, str(FIXTURE.parent))
    from make_clamped_fixture import CASES, VARIABLES

    reference = np.load(FIXTURE)
    for label, case in CASES.items():
        default = foilsweep.simulate(**case)
        explicit = foilsweep.simulate(**case, leading_edge="clamped", pitch=0.0, pitch_phase=0.0)
        for name in VARIABLES:
            assert np.array_equal(default[name].values, explicit[name].values, equal_nan=True), (label, name)
        # (branch cubic-start: the fixed case too is measured against its converged solution, since the
        # cubic start moves it from the fixture by up to 1e-5; measured: 2.9e-7 (x) to 2.6e-5 (tension),
        # 4.0e-5 (work), 1.3e-4 (power), where the fixture is 6.5e-7 to 3.0e-5, 1.9e-5 and 4.8e-4)
        converged = foilsweep.simulate(**case, tol=1e-9)
        for name in ("x", "y", "x_t", "y_t", "kappa", "tension", "power", "work", "dissipation"):
            old = reference[f"{label}/{name}"]
            truth = converged[name].values
            error = np.nanmax(np.abs(default[name].values - truth)) / np.nanmax(np.abs(truth))
            if label == "fixed":
                assert error < (1e-3 if name == "power" else 1e-4), (label, name, error)
                continue
            assert error < (5e-3 if name == "power" else 3e-4), (label, name, error)
            # and the old solver's answer is within its own (larger) error of it
            assert np.nanmax(np.abs(old - truth)) / np.nanmax(np.abs(truth)) < 3e-2, (label, name)


def test_a_tumbling_pinned_foil_never_jumps_to_another_root():
    # The pinned edge's angle theta(0) is the foil's free rigid orientation, and the step's equations have
    # other roots with the foil turned and reshaped. Before the guard (kernel._broyden.THETA_JUMP) this
    # tumbling foil (A = 0.1, B = 0.05, mu = 0.1, the quick profile's numerics) landed on one at t = 6.47
    # (theta(0) 10.9 rad off, the largest curvature from 11.2 to 1.7 in one step) and every step after it
    # "converged", theta(0) running off to -2.1e6 rad by t = 150; steps that jump are now redone in
    # substeps. Tumbling itself is physical: theta(0) turns at most about 3 rad
    # between these samples (1/20 period) and a few tens of rad over the run.
    ds = foilsweep.simulate(A=0.1, B=0.05, mu_t=0.1, leading_edge="pinned", periods=150, n=32,
                            steps_per_period=200, save_every=10)  # fmt: skip
    theta = ds.leading_edge_angle.values
    assert np.abs(theta).max() < 1e3
    assert np.abs(np.diff(theta)).max() < 2 * np.pi
    # (With the quadratic start two steps of this run jumped and were subdivided; the cubic start with
    # its final correction lands near enough that none does.) A step that would jump is redone in
    # substeps: the oldest of the four levels of unknowns turned by 1.5 rad turns the first full step's
    # predictor by -1.5 rad (substeps extrapolate the last two levels only); its solve converges back to
    # the physical root, 1.5 rad from its prediction (tests/test_kernel.py), and is refused
    state = foilsweep.simulate(A=0.1, B=0.05, mu_t=0.1, leading_edge="pinned", periods=3.3, n=16)
    turned = state.copy(deep=True)
    turned["restart_unknowns"][3, 0] += 1.5
    undisturbed = foilsweep.simulate(restart=state, periods=0.05, save_every=1)
    redone = foilsweep.simulate(restart=turned, periods=0.05, save_every=1)
    assert redone.substeps.values[0] > 0 and undisturbed.substeps.values[0] == 0
    angle = redone.leading_edge_angle.values
    assert np.abs(angle - undisturbed.leading_edge_angle.values).max() < 1e-3


def test_pinned_refuses_a_pitch_naming_it():
    with pytest.raises(ValueError, match="pitch"):
        foilsweep.simulate(A=0.1, B=1.0, mu_t=1.0, periods=0.1, leading_edge="pinned", pitch=0.1)
    with pytest.raises(ValueError, match="leading_edge"):
        foilsweep.simulate(A=0.1, B=1.0, mu_t=1.0, periods=0.1, leading_edge="hinged")
    with pytest.raises(ValueError, match="kappa0"):
        foilsweep.simulate(A=0.1, B=1.0, mu_t=1.0, periods=0.1, leading_edge="pinned", kappa0=lambda s: 1 - s)


def test_default_initial_states_are_at_the_edges_own_angle():
    pitched = foilsweep.simulate(A=0.1, B=1.0, mu_t=1.0, periods=0.1, pitch=0.3, pitch_phase=0.4)
    first = pitched.isel(t=0)
    theta = 0.3 * np.sin(0.4)
    assert float(first.leading_edge_angle) == theta
    assert np.allclose(first.y.values, np.sin(theta) * first.s.values, atol=1e-12)  # straight at the angle
    rate = TWO_PI * 0.3 * np.cos(0.4)  # turning rigidly at the clamp's rate, heaving at 2 pi A
    assert np.allclose(first.y_t.values, TWO_PI * 0.1 + rate * np.cos(theta) * first.s.values, atol=1e-12)
    pinned = foilsweep.simulate(A=0.1, B=1.0, mu_t=1.0, periods=0.1, leading_edge="pinned")
    assert float(pinned.leading_edge_angle[0]) == 0.0 and np.all(pinned.y_t.values[0] == TWO_PI * 0.1)
    assert np.all(pinned.kappa.isel(s=0).values == 0.0)
    assert pinned.attrs["leading_edge"] == "pinned" and pitched.attrs["pitch"] == 0.3


def test_restarts_continue_a_pinned_and_a_pitched_run_seamlessly():
    for edge in (dict(leading_edge="pinned"), dict(pitch=0.2, pitch_phase=0.3)):
        case = dict(A=0.1, B=1.0, mu_t=1.0, n=16, steps_per_period=100, **edge)
        whole = foilsweep.simulate(**case, periods=2)
        first = foilsweep.simulate(**case, periods=1)
        second = foilsweep.simulate(restart=first, periods=1)  # the edge comes with the state
        assert second.attrs["leading_edge"] == whole.attrs["leading_edge"]
        assert np.array_equal(second.y.values[-1], whole.y.values[-1])
        state = RestartState.decode(RestartState.of(first).encode())
        assert np.array_equal(foilsweep.simulate(restart=state, periods=1).y.values, second.y.values)
    pinned = foilsweep.simulate(A=0.1, B=1.0, mu_t=1.0, n=16, steps_per_period=100, periods=0.5,
                                leading_edge="pinned")  # fmt: skip
    with pytest.raises(ValueError, match="leading_edge"):
        foilsweep.simulate(restart=pinned, periods=0.5, leading_edge="clamped")


def test_a_clamped_restart_state_from_before_the_leading_edge_still_continues():
    ds = foilsweep.simulate(A=0.1, B=1.0, mu_t=1.0, n=16, steps_per_period=100, periods=1)
    state = RestartState.of(ds).dataset.copy()
    for key in ("leading_edge", "pitch", "pitch_phase"):
        del state.attrs[key]  # as main wrote them
    again = foilsweep.simulate(restart=RestartState(state), periods=1)
    assert again.attrs["leading_edge"] == "clamped" and again.attrs["pitch"] == 0.0
    assert np.array_equal(again.y.values, foilsweep.simulate(restart=ds, periods=1).y.values)
