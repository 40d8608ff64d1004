"""The settling criterion: synthetic stroboscopic sequences with known answers, and real runs."""

from __future__ import annotations

import math

import numpy as np
import pytest

import foilsweep
from foilsweep.settle import SettleMonitor, check_settle

N_NODES = 8  # n; state vectors have 2 (n + 1) entries for a fixed base


def feed(states, halves=None, settle=None, free=False):
    """Push a sequence of whole-body states through a monitor; the verdict after each push."""
    settle = check_settle(settle or {"window": 20})
    monitor = SettleMonitor(settle, free=free, n=N_NODES, heave_speed=1.0)
    verdicts = []
    m = N_NODES + 1
    for k, x in enumerate(states):
        h = None if halves is None or k == 0 else halves[k]
        end = np.array([x[m - 1], x[2 * m - 1]])
        monitor.push(x, h, end, math.nan, math.nan, np.ones(2))
        verdicts.append(monitor.verdict() if k else None)
    return monitor, verdicts


def converging(rho, periods, noise=1e-6, seed=0, offset=0.0):
    """X_k = X* + rho^k v + noise: a period-1 orbit approached at |multiplier| rho; halves -X (symmetric)."""
    rng = np.random.default_rng(seed)
    m = N_NODES + 1
    star = np.concatenate([np.linspace(0, 1, m), np.linspace(1, 0.5, m)])
    v = rng.standard_normal(2 * m)
    v /= np.max(np.abs(v))
    states = [star + offset + rho**k * v + noise * rng.standard_normal(2 * m) for k in range(periods)]
    halves = [-s for s in states]
    return states, halves


def test_check_settle_names_the_bad_key():
    assert check_settle(None) is None and check_settle(False) is None
    assert check_settle(True)["rtol"] == 5e-4
    with pytest.raises(ValueError, match="settle.rtol"):
        check_settle({"rtol": 2.0})
    with pytest.raises(ValueError, match="settle.fit"):
        check_settle({"fit": -1})
    with pytest.raises(ValueError, match="unknown key"):
        check_settle({"tolerance": 1e-3})
    with pytest.raises(ValueError, match="settle.window"):
        check_settle({"window": 1})


@pytest.mark.parametrize("rho", [0.5, 0.8, 0.9])
def test_geometric_approach_recovers_the_multiplier_and_stops_once_the_bound_holds(rho):
    states, halves = converging(rho, 200)
    monitor, verdicts = feed(states, halves)
    first = next(k for k, v in enumerate(verdicts) if v is not None and v.settled)
    v = verdicts[first]
    assert v.period == 1 and v.symmetric
    assert abs(v.contraction - rho) < 0.03 * rho + 0.02, v
    # at the stop the whole window (20 periods back) is within rtol of the orbit: the deviation rho^k
    assert rho ** (first - 20) < 2 * 5e-4 * (1 + 1 / (1 - rho))
    # and not before: one period earlier the window's largest return was still above the bound
    assert not verdicts[first - 1].settled


def test_slow_contraction_does_not_stop_where_a_window_test_would():
    # rho = 0.995: returns (1 - rho) rho^k fall below 1e-3 long before the state is within 5e-4 of the orbit
    states, halves = converging(0.995, 600, noise=1e-8)
    _, verdicts = feed(states, halves)
    returns_small = next(k for k in range(1, 600) if (1 - 0.995) * 0.995**k < 1e-3)
    first = next((k for k, v in enumerate(verdicts) if v is not None and v.settled), None)
    assert first is None or 0.995 ** (first - 20) / (1 - 0.995) < 1e-2  # within a few rtol when it stops
    assert first is None or first > returns_small + 200


def test_quasi_periodic_never_settles():
    # a small torus: the state turns around the orbit at an irrational rotation number, radius 3e-4
    m = N_NODES + 1
    star = np.concatenate([np.linspace(0, 1, m), np.linspace(1, 0.5, m)])
    a, b = np.random.default_rng(1).standard_normal((2, 2 * m))
    omega = 2 * math.pi * (math.sqrt(5) - 1) / 2
    states = [star + 3e-4 * (math.cos(omega * k) * a + math.sin(omega * k) * b) for k in range(300)]
    _, verdicts = feed(states, [-s for s in states])
    assert not any(v.settled for v in verdicts if v is not None)


def test_period_two_orbit_is_found_and_is_not_symmetric():
    m = N_NODES + 1
    p = np.concatenate([np.linspace(0, 1, m), np.linspace(1, 0.5, m)])
    q = p + 0.3
    states = [(p if k % 2 else q) + 0.7**k * 0.1 for k in range(120)]
    _, verdicts = feed(states, [s + 5.0 for s in states])
    last = verdicts[-1]
    assert last.settled and last.period == 2 and not last.symmetric


def test_growing_returns_do_not_settle():
    # leaving an unstable orbit: returns grow by 1.2 a period from 1e-9
    m = N_NODES + 1
    star = np.concatenate([np.linspace(0, 1, m), np.linspace(1, 0.5, m)])
    v = np.linspace(-1, 1, 2 * m)
    states = [star + 1e-9 * 1.2**k * v for k in range(60)]
    _, verdicts = feed(states, [-s for s in states])
    assert not any(x.settled for x in verdicts if x is not None)


def test_real_run_stops_settled_and_is_the_full_runs_prefix():
    kw = dict(A=0.3, B=1.0, mu_t=1.0, n=16, steps_per_period=100)
    settle = {"window": 10, "fit": 5}
    stopped = foilsweep.simulate(**kw, periods=80, settle=settle)
    full = foilsweep.simulate(**kw, periods=80, settle=dict(settle, stop=False))
    a = stopped.attrs
    assert a["settled"] == 1 and a["periods_run"] < 80 and a["settle_period"] == 1
    assert 0 < a["contraction"] < 1
    assert full.attrs["periods_run"] == 80 and full.attrs["settled_after"] == a["periods_run"]
    assert float(stopped.t[-1]) == a["periods_run"]
    prefix = full.sel(t=slice(None, a["periods_run"]))
    np.testing.assert_array_equal(stopped.y.values, prefix.y.values)
    # the stop is a whole period: a restart from it continues with settle as well
    later = foilsweep.simulate(restart=stopped, periods=2)
    assert float(later.t[-1]) == a["periods_run"] + 2


def test_settle_argument_errors_name_the_argument():
    with pytest.raises(ValueError, match="save_every"):
        foilsweep.simulate(A=0.1, B=1.0, mu_t=1.0, n=8, steps_per_period=10, save_every=10, settle=True)
    with pytest.raises(ValueError, match="settle.drift"):
        foilsweep.simulate(A=0.1, B=1.0, mu_t=1.0, n=8, periods=1, settle={"drift": 0})


def test_fixed_length_run_without_settle_records_only_the_run_length():
    ds = foilsweep.simulate(A=0.1, B=1.0, mu_t=1.0, n=8, steps_per_period=20, periods=1)
    assert ds.attrs["settle"] == "" and ds.attrs["periods_run"] == 1.0 and "settled" not in ds.attrs


def test_a_period_one_orbit_approached_through_a_flip_does_not_settle_as_period_two():
    # X_k = X* + rho^k v with rho = -0.94 (near a period doubling): the period-1 returns (1 + |rho|) |rho|^k
    # stay above class_rtol while the period-2 returns (1 - rho^2) |rho|^k already pass, and the period-2 map
    # contracts. The state is converging onto the period-1 orbit; a stop must not call it period 2.
    states, halves = converging(-0.94, 400, noise=1e-9)
    _, verdicts = feed(states, halves, settle={"window": 20, "class_rtol": 1e-4})
    settled = [(k, v) for k, v in enumerate(verdicts) if v is not None and v.settled]
    assert settled, "never settled"
    k, first = settled[0]
    assert first.period == 1, (k, first)
    assert all(v.period == 1 for _, v in settled)


def feed_free(states, speeds, settle):
    """A free base's monitor fed body states (x - x0, y, x_t, y_t on every node) and -u_bar a period."""
    settle = check_settle(settle)
    monitor = SettleMonitor(settle, free=True, n=N_NODES, heave_speed=1.0)
    m = N_NODES + 1
    verdicts = []
    for k, (x, speed) in enumerate(zip(states, speeds, strict=True)):
        monitor.push(x, None, np.array([x[2 * m - 1], x[4 * m - 1]]), speed, 1.0, np.ones(2))
        verdicts.append(monitor.verdict() if k else None)
    return verdicts


def _body(periods, period=1, seed=0):
    m = N_NODES + 1
    rng = np.random.default_rng(seed)
    p = np.concatenate(
        [np.linspace(0, 1, m), np.linspace(0, 0.3, m), np.linspace(1, 0, m), np.linspace(0.5, 1, m)]
    )
    q = p + 0.2
    return [(p if k % period == 0 else q) + 1e-9 * rng.standard_normal(4 * m) for k in range(periods)]


def test_a_swimmer_still_creeping_under_scatter_does_not_settle_on_a_lucky_slope():
    # -u_bar creeps at 2e-5 of itself a period (twice the default drift) under a period-to-period scatter of
    # 4e-4 (a slow swimmer at mu_t = 0.3, docs/settle.md): a slope fitted through the scatter dips below 1e-5
    # now and then (with this seed at period 220; in 8 of 20 seeds within 400 periods), unless its error
    # counts. The body itself is periodic to round-off.
    rng = np.random.default_rng(3)
    k = np.arange(400)
    speeds = 0.01 * (1.0 + 2e-5 * k + 4e-4 * rng.standard_normal(k.size))
    verdicts = feed_free(_body(400), speeds, {"window": 50})
    assert not any(v.settled for v in verdicts if v is not None)
    # without the creep it settles, and says the drift it measured
    steady = 0.01 * (1.0 + 4e-4 * rng.standard_normal(k.size))
    settled = [v for v in feed_free(_body(400), steady, {"window": 50}) if v is not None and v.settled]
    assert settled and settled[0].drift < 1e-5


def test_a_period_two_swimmer_settles_though_its_per_period_speed_alternates():
    # a period-2 orbit's per-period -u_bar alternates by 10 %: the drift is measured on 2-period means
    speeds = [0.01 * (1.1 if k % 2 else 0.9) for k in range(200)]
    settled = [
        v for v in feed_free(_body(200, period=2), speeds, {"window": 50}) if v is not None and v.settled
    ]
    assert settled and settled[0].period == 2
