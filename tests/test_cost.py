"""The sweep cost model: priced from a table of measured per-step costs, nearest cell, n scaling, settle."""

from __future__ import annotations

import pytest

from foilsweep.sweep import cost

TABLE = {
    "source": "synthetic",
    "A_bins": [0.1, 0.3],
    "mu_t_bins": [1.0, 100.0],
    "cells": {"fixed": [[10e-6, 50e-6], [20e-6, None]], "free": [[30e-6, 30e-6], [30e-6, 30e-6]]},
    "settle_fraction": {"fixed": 0.5, "free": 1.0},
}


@pytest.fixture
def table(monkeypatch):
    monkeypatch.setattr(cost, "cost_table", lambda: TABLE)


def test_nearest_cell_in_A_and_log_mu_t(table):
    assert cost.seconds_per_step("fixed", 0.12, 0.7, 64) == pytest.approx(10e-6)
    assert cost.seconds_per_step("fixed", 0.05, 40.0, 64) == pytest.approx(50e-6)  # log-nearest: 100
    assert cost.seconds_per_step("fixed", 0.4, 2.0, 64) == pytest.approx(20e-6)
    # an empty cell falls back to the base's median over its filled cells
    assert cost.seconds_per_step("fixed", 0.3, 100.0, 64) == pytest.approx(20e-6)


def test_n_scaling_is_linear_plus_quadratic(table):
    per64 = cost.seconds_per_step("free", 0.1, 1.0, 64)
    assert cost.seconds_per_step("free", 0.1, 1.0, 128) == pytest.approx(per64 * (0.75 * 2 + 0.25 * 4))
    assert cost.seconds_per_step("free", 0.1, 1.0, 32) == pytest.approx(per64 * (0.75 * 0.5 + 0.25 * 0.25))


def test_estimate_has_a_cap_and_an_expected_cost_with_settle(table):
    config = {"base": "fixed", "periods": 10, "numerics": {"n": 64, "steps_per_period": 100}}
    points = [{"A": 0.1, "mu_t": 1.0}, {"A": 0.1, "mu_t": 100.0}]
    fixed_length = cost.estimate_points(config, points)
    assert fixed_length["cap"] == pytest.approx((10e-6 + 50e-6) * 1000)
    assert fixed_length["expected"] == fixed_length["cap"]
    settled = cost.estimate_points(dict(config, settle={"rtol": 5e-4}), points)
    assert settled["expected"] == pytest.approx(0.5 * settled["cap"]) and "settle" in settled["basis"]


def test_without_a_table_the_model_is_used(monkeypatch):
    monkeypatch.setattr(cost, "cost_table", lambda: {})
    assert cost.seconds_per_step("fixed", 0.1, 1.0, 64) == pytest.approx(45e-6)
    config = {"base": "fixed", "periods": 1, "numerics": {"n": 64, "steps_per_period": 10}}
    assert "model" in cost.estimate_points(config, [{"A": 0.1, "mu_t": 1.0}])["basis"]


EXPECTED = {
    **TABLE,
    # mean seconds per capped step of every point (failed ones included), per base and kind
    "expected_cells": {
        "fixed/settle": [[4e-6, None], [None, None]],
        "fixed/fixed_length": [[9e-6, 70e-6], [None, None]],
    },
    "dynamics_factor": {"fixed": 3.0},
}


@pytest.fixture
def expected_table(monkeypatch):
    monkeypatch.setattr(cost, "cost_table", lambda: EXPECTED)


def test_expected_cost_is_the_cells_mean_per_capped_step_and_the_cap_stays_the_median(expected_table):
    config = {"base": "fixed", "periods": 10, "numerics": {"n": 64, "steps_per_period": 100}}
    points = [{"A": 0.1, "mu_t": 1.0}, {"A": 0.1, "mu_t": 1.0}, {"A": 0.1, "mu_t": 100.0}]
    fixed_length = cost.estimate_points(config, points)
    assert fixed_length["cap"] == pytest.approx((2 * 10e-6 + 50e-6) * 1000)
    # the expected cost may exceed the cap: failed and slow points raise a cell's mean above its median
    assert fixed_length["expected"] == pytest.approx((2 * 9e-6 + 70e-6) * 1000)
    settled = cost.estimate_points(dict(config, settle={}), points)
    # (A 0.1, mu_t 100) has no settled points in the table: the cap's cell times the settle fraction
    assert settled["expected"] == pytest.approx((2 * 4e-6 + 0.5 * 50e-6) * 1000)
    assert "mean cost per capped step" in settled["basis"] and "settle: 50%" in settled["basis"]


def test_expected_cells_scale_with_n_like_the_cap(expected_table):
    at64 = cost.expected_seconds_per_capped_step("fixed", "settle", 0.1, 1.0, 64)
    assert cost.expected_seconds_per_capped_step("fixed", "settle", 0.1, 1.0, 128) == pytest.approx(
        at64 * (0.75 * 2 + 0.25 * 4)
    )
    assert cost.expected_seconds_per_capped_step("free", "settle", 0.1, 1.0, 64) is None


def test_sweeps_with_dynamics_are_priced_with_the_measured_factor(expected_table):
    config = {"base": "fixed", "periods": 10, "numerics": {"n": 64, "steps_per_period": 100}, "settle": {}}
    plain = cost.estimate_points(config, [{"A": 0.1, "mu_t": 1.0}])
    # an empty mapping asks for the default dynamics: priced like any other
    with_dynamics = cost.estimate_points(dict(config, dynamics={}), [{"A": 0.1, "mu_t": 1.0}])
    assert with_dynamics["expected"] == pytest.approx(3.0 * plain["expected"])
    assert with_dynamics["cap"] == pytest.approx(3.0 * plain["cap"])
    assert "dynamics: x3.00" in with_dynamics["basis"]


def test_a_table_can_be_passed_instead_of_the_shipped_one(monkeypatch):
    monkeypatch.setattr(cost, "cost_table", lambda: {})
    config = {"base": "fixed", "periods": 10, "numerics": {"n": 64, "steps_per_period": 100}}
    assert cost.estimate_points(config, [{"A": 0.1, "mu_t": 1.0}], EXPECTED)["expected"] == pytest.approx(
        9e-3
    )
