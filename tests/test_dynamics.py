"""foilsweep.dynamics.lyapunov: the largest Lyapunov exponent of the period-1 map by a renormalised twin.

Small numerics (n = 16-24, 100-150 steps a period). The periodic point (A = 0.1, B = 1, mu = 1, fixed base)
is checked against settle's independent contraction estimate |rho| (lambda_1 = ln|rho| for a period-1
orbit); the band point (A = 0.3, B = 0.45, mu = 1) is not periodic at these numerics.

Runtime: about 25 s for the file on one free core (numba compile included).
"""

from __future__ import annotations

import math
from functools import cache

import numpy as np
import pytest

import foilsweep
from foilsweep.dynamics import lyapunov, renormalise, separation
from foilsweep.restart import RESTART_FIELDS, RestartState

PERIODIC = dict(A=0.1, B=1.0, mu_t=1.0, base="fixed")
BAND = dict(A=0.3, B=0.45, mu_t=1.0, base="fixed")
SMALL = dict(n=16, steps_per_period=100)


@cache
def _periodic(d0=1e-6, n=16, steps_per_period=100, periods=60, friction_eps=1e-3):
    return lyapunov(**PERIODIC, n=n, steps_per_period=steps_per_period, periods=periods, transient=20, d0=d0,
                    blocks=6, friction_eps=friction_eps)  # fmt: skip


@cache
def _band(d0=1e-6, n=16, steps_per_period=150, friction_eps=1e-3):
    return lyapunov(
        friction_eps=friction_eps,
        **BAND,
        n=n,
        steps_per_period=steps_per_period,
        periods=40,
        transient=40,
        d0=d0,
        blocks=5,
    )


def _agree(a, b, sigmas=3.0):
    return abs(a.lyapunov - b.lyapunov) < sigmas * math.hypot(a.lyapunov_error, b.lyapunov_error)


def test_periodic_point_is_stable_and_agrees_with_settles_contraction():
    ds = foilsweep.simulate(**PERIODIC, **SMALL, periods=60, settle={"stop": False})
    assert ds.attrs["settle_period"] == 1 and 0 < ds.attrs["contraction"] < 1
    r = _periodic()
    assert r.lyapunov < 0 and r.lyapunov + 3 * r.lyapunov_error < 0
    assert abs(r.lyapunov - math.log(ds.attrs["contraction"])) < 3 * r.lyapunov_error


def test_estimate_converges_with_the_number_of_periods():
    r = _periodic()
    running = r.running_mean()
    # the estimate over the second half does not drift away from the whole run's, within its error
    assert abs(running[29] - running[-1]) < 3 * r.lyapunov_error
    assert abs(float(np.mean(r.growth[30:])) - r.lyapunov) < 3 * r.lyapunov_error
    shorter = lyapunov(**PERIODIC, **SMALL, periods=30, transient=20, blocks=5)
    assert np.array_equal(shorter.growth, r.growth[:30])  # deterministic: the same periods, bit for bit
    assert r.lyapunov_error < shorter.lyapunov_error * 1.5


def test_reference_is_the_plain_run_bit_for_bit():
    r = lyapunov(**PERIODIC, **SMALL, periods=2, transient=3, align=1, blocks=2)
    plain = foilsweep.simulate(**PERIODIC, **SMALL, periods=6, tol=1e-9)
    for name in ("restart_position", "restart_velocity", "restart_unknowns"):
        assert np.array_equal(r.reference[name].values, plain[name].values)


@pytest.mark.parametrize(
    "case",
    [
        dict(BAND),
        dict(A=0.1, B=1.0, mu_t=1.0, mu_f=0.5, base="free"),
        dict(A=0.1, B=0.05, mu_t=0.1, leading_edge="pinned"),
    ],
    ids=["band", "free", "pinned"],
)
def test_lyapunov_is_the_simulate_loop_bit_for_bit(case):
    # lyapunov runs all but its last period on the kernel's states (simulate._advance), not through
    # simulate: the Benettin loop of the public pieces (simulate, renormalise, separation) must give the
    # same growth, section and final states to the last bit
    from foilsweep.dynamics import _perturbed, benettin

    kw = dict(SMALL, tol=1e-9, save_every=SMALL["steps_per_period"])
    r = lyapunov(**case, **SMALL, periods=4, transient=2, align=1, blocks=2)
    ref = foilsweep.simulate(**case, periods=2, **kw)
    section = []

    def step_reference(state):
        out = foilsweep.simulate(restart=state, periods=1, **kw)
        section.append([float(out.y.values[-1, -1]), float(out.y_t.values[-1, -1])])
        return out

    def step_twin(state):
        return foilsweep.simulate(restart=state, periods=1, **kw)

    twin = _perturbed(ref, 1e-6)
    growth, ref, twin = benettin(step_reference, step_twin, ref, twin, separation, renormalise, 1e-6, 5)
    np.testing.assert_array_equal(np.concatenate([r.aligning, r.growth]), growth)
    np.testing.assert_array_equal(r.section, np.array(section))
    for name in RestartState.of(ref).dataset.data_vars:
        np.testing.assert_array_equal(r.reference[name].values, ref[name].values)
        np.testing.assert_array_equal(r.twin[name].values, twin[name].values)
    np.testing.assert_array_equal(r.twin.kappa.values, twin.kappa.values)
    assert r.reference.attrs["restart_step"] == ref.attrs["restart_step"]


def test_lyapunov_passes_progress_to_every_period_of_both_trajectories():
    # progress= goes to every simulate call, as before the kernel-state loop: the transient's, then each
    # period's of reference and twin (simulate calls it at the end of each chunk, here one period)
    calls = []
    lyapunov(**PERIODIC, n=16, steps_per_period=50, periods=3, transient=1, align=1, blocks=2,
             progress=lambda t, t_end: calls.append((t, t_end)))  # fmt: skip
    assert len(calls) == 1 + 2 * 4
    assert calls[0] == (1.0, 1.0) and calls[1:3] == [(2.0, 2.0), (2.0, 2.0)] and calls[-1] == (5.0, 5.0)


def test_advance_is_simulate_bit_for_bit_and_fails_like_it():
    from foilsweep.simulate import _advance, _plan, _state_dataset

    start = foilsweep.simulate(**BAND, **SMALL, periods=1.5)
    values, nsteps = _plan(start, periods=0.75)
    state = _advance(values, nsteps, RestartState.of(start).solver_state())
    plain = foilsweep.simulate(restart=start, periods=0.75)
    assert (state.step, state.t) == (plain.attrs["restart_step"], plain.attrs["restart_t"])
    again = RestartState(_state_dataset(state)).solver_state()  # a valid restart state, the same arrays
    for name in RESTART_FIELDS:
        np.testing.assert_array_equal(getattr(again, name.removeprefix("restart_")), plain[name].values)
    # a run that fails (the whip of A = 0.3, B = 0.05 stalls at t = 1.34 at these numerics): the same error
    whip = dict(A=0.3, B=0.05, mu_t=1.0, n=32, steps_per_period=100)
    start = foilsweep.simulate(**whip, periods=1)
    values, nsteps = _plan(start, periods=1)
    with pytest.raises(foilsweep.ConvergenceError) as fast:
        _advance(values, nsteps, RestartState.of(start).solver_state())
    with pytest.raises(foilsweep.ConvergenceError) as slow:
        foilsweep.simulate(restart=start, periods=1)
    assert str(fast.value) == str(slow.value) and fast.value.step == slow.value.step > 100


def test_renormalisation_is_exact():
    ref = foilsweep.simulate(**PERIODIC, **SMALL, periods=3)
    twin = foilsweep.simulate(**PERIODIC, **SMALL, periods=3, kappa0=lambda s: 1e-3 * s * (1 - s))
    ref1 = foilsweep.simulate(restart=ref, periods=1)
    twin1 = foilsweep.simulate(restart=twin, periods=1)
    d = separation(ref1, twin1)
    assert d > 1e-8
    for d0 in (1e-6, 1e-8):
        out = renormalise(ref1, twin1, d0)
        assert separation(ref1, out) == pytest.approx(d0, rel=1e-8)
        for name in ("restart_position", "restart_velocity", "restart_unknowns"):
            before = twin1[name].values - ref1[name].values
            after = out[name].values - ref1[name].values
            np.testing.assert_allclose(after, before * (d0 / d), rtol=1e-6, atol=1e-15)
        np.testing.assert_array_equal(
            out["restart_inverse_jacobian"].values, ref1["restart_inverse_jacobian"].values
        )
        RestartState(out).solver_state()  # a valid restart state
        foilsweep.simulate(restart=out, periods=0.02)


@pytest.mark.parametrize(
    "kwargs, name",
    [
        (dict(d0=0.0), "d0"),
        (dict(d0=-1e-6), "d0"),
        (dict(d0=math.nan), "d0"),
        (dict(periods=1), "periods"),
        (dict(periods=0), "periods"),
        (dict(transient=-1), "transient"),
        (dict(periods=4, blocks=5), "blocks"),
        (dict(kappa0=0.0), "kappa0"),
    ],
)
def test_bad_input_names_the_argument(kwargs, name):
    with pytest.raises(ValueError, match=name):
        lyapunov(**PERIODIC, **SMALL, **kwargs)


def test_starts_from_a_settled_trajectory():
    settled = foilsweep.simulate(**PERIODIC, **SMALL, periods=23, tol=1e-9)
    r = lyapunov(restart=settled, transient=0, periods=60, blocks=6)
    assert _agree(r, _periodic())


@pytest.mark.parametrize(
    "change", [dict(d0=1e-5), dict(n=24), dict(steps_per_period=150), dict(friction_eps=3e-4)]
)
def test_periodic_point_is_stable_under_d0_n_and_dt(change):
    assert _agree(_periodic(**change), _periodic())


# at 100 steps a period this point sits on another attractor (lambda_1 = -0.01 +- 0.07 at n = 16): the
# band is under-resolved there, so its check starts at 150
@pytest.mark.parametrize(
    "change", [dict(d0=1e-5), dict(n=24), dict(steps_per_period=200), dict(friction_eps=3e-4)]
)
def test_band_point_is_stable_under_d0_n_and_dt(change):
    assert _agree(_band(**change), _band())
