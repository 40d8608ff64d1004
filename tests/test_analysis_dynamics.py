"""foilsweep.analysis.dynamics on synthetic cubes: multiplier_crossings where ln|rho| is linear in B, so the
crossing's place is known exactly (a sampled crossing, interpolated, and the three ways a sweep of attractors
meets one, extrapolated to where the state changes); band_staircase on a hand-made band (synthetic.py)."""

from __future__ import annotations

import numpy as np
import pytest
import xarray as xr

from foilsweep.analysis.dynamics import (
    ROTATION_TOL_DEFAULT,
    band_staircase,
    class_fractions,
    multiplier_crossings,
)
from foilsweep.dynamics import FLOQUET_KINDS, ROTATION_TOL
from synthetic import BAND_B, BAND_FOLD, BAND_TORUS, band_cube

B = np.round(np.linspace(0.0, 1.0, 11), 12)
KIND = {k: i for i, k in enumerate(FLOQUET_KINDS)}


def _line(log, period, kind):
    """One A line: ln|rho| (NaN where not periodic), period and kind name per B."""
    modulus = np.exp(np.asarray(log, dtype=float))
    return modulus, np.asarray(period), np.array([KIND[k] for k in kind])


def _cube(lines: dict) -> xr.Dataset:
    A = sorted(lines)
    mod = np.array([lines[a][0] for a in A])
    per = np.array([lines[a][1] for a in A], dtype="int16")
    kind = np.array([lines[a][2] for a in A], dtype="int8")
    flags = {"flag_values": list(range(len(FLOQUET_KINDS))), "flag_meanings": " ".join(FLOQUET_KINDS)}
    status = {"flag_values": [0, 1, 2], "flag_meanings": "pending converged failed"}
    return xr.Dataset(
        {
            "floquet_modulus": (("A", "B"), mod),
            "period": (("A", "B"), per),
            "floquet_kind": (("A", "B"), kind, flags),
            "status": (("A", "B"), np.ones(mod.shape, dtype="int8"), status),
        },
        coords={"A": A, "B": B},
    )


def _synthetic():
    lines = {}
    # 0.1: a P1 sampled on both sides of rho = -1 at B = 0.625 (a held branch)
    lines[0.1] = _line(2 * (B - 0.625), [1] * 11, ["real_negative"] * 11)
    # 0.2: a complex pair reaching |rho| = 1 at B = 0.43; from B = 0.5 on, not periodic
    log = np.where(B <= 0.4, 1.5 * (B - 0.43), np.nan)
    lines[0.2] = _line(log, np.where(B <= 0.4, 1, 0), np.where(B <= 0.4, "complex", "undefined"))
    # 0.3: rho -> +1 at B = 0.75 (fold); past it the state jumps to another, more stable P1
    log = np.where(B <= 0.7, 3 * (B - 0.75), -1.2)
    lines[0.3] = _line(log, [1] * 11, ["real_positive"] * 11)
    # 0.4: rho -> -1 at B = 0.55; beyond, the P2 whose multiplier leaves +1 there: marked from both sides
    log = np.where(B <= 0.5, 2 * (B - 0.55), -2 * (B - 0.55))
    lines[0.4] = _line(log, np.where(B <= 0.5, 1, 2), np.where(B <= 0.5, "real_negative", "real_positive"))
    return _cube(lines)


def test_crossings_are_where_the_synthetic_multipliers_reach_the_unit_circle():
    found = multiplier_crossings(_synthetic(), "B")
    by_line = {}
    for c in found:
        by_line.setdefault(c.where["A"], []).append(c)
    (pd,) = by_line[0.1]
    assert (pd.kind, pd.method, pd.lower, pd.upper) == ("period_doubling", "interpolated", 0.6, 0.7)
    assert pd.value == pytest.approx(0.625, abs=1e-12)
    (torus,) = by_line[0.2]
    assert (torus.kind, torus.method, torus.period) == ("torus", "extrapolated", 1)
    assert torus.value == pytest.approx(0.43, abs=1e-12) and (torus.lower, torus.upper) == (0.4, 0.5)
    (fold,) = by_line[0.3]
    assert (fold.kind, fold.method) == ("fold", "extrapolated")
    assert fold.value == pytest.approx(0.75, abs=1e-12)
    left, right = by_line[0.4]
    assert {left.period, right.period} == {1, 2}
    for c in (left, right):
        assert c.kind == "period_doubling" and c.value == pytest.approx(0.55, abs=1e-12)


def test_stable_lines_have_no_crossing_and_failed_points_do_not_count():
    stable = _cube({0.1: _line(-0.5 - 0.1 * B, [1] * 11, ["complex"] * 11)})
    assert multiplier_crossings(stable, "B") == []
    cube = _synthetic()
    cube["status"][:] = 2  # every point failed
    assert multiplier_crossings(cube, "B") == []


def test_bad_input_is_named():
    cube = _synthetic()
    with pytest.raises(ValueError, match="mu_t"):
        multiplier_crossings(cube, "mu_t")
    with pytest.raises(ValueError, match="floquet_kind"):
        multiplier_crossings(cube.drop_vars("floquet_kind"), "B")


# -- the band study (issue 13, item 6) on a hand-made band: tests/synthetic.py band_cube


def test_band_staircase_counts_fractions_and_lyapunov_range():

    r = band_staircase(band_cube())
    assert r["failed_points"] == 1 and r["total"] == BAND_B.size - 1
    # B >= 0.50: 25 P1, 2 P10, 1 P5; 0.405-0.495 torus less the P10s; 0.35-0.40 chaotic less the P5
    assert r["counts"] == dict(periodic=28, quasiperiodic=17, chaotic=10, unsettled=9, failed=0)
    assert sum(r["fractions"].values()) == pytest.approx(1.0)
    assert r["fractions"]["chaotic"] == pytest.approx(10 / 64)
    lr = r["lyapunov_range"]
    assert (lr["min"], lr["min_B"], lr["max"], lr["max_B"]) == (-0.2, 0.325, 0.2, 0.35)
    assert lr["points"] == 36 and lr["within_zero_band"] == 17 + 8
    assert r["unsettled_split"] == dict(zero=8, negative=1, positive=0)
    assert r["lyapunov_periods"] == 100
    assert r["zero_band"][np.flatnonzero(np.isclose(r["B"], 0.45))[0]] == pytest.approx(
        0.03 + np.log(100) / 100
    )


def test_band_staircase_finds_the_locking_windows_and_not_chance_matches():

    r = band_staircase(band_cube())
    windows = {(w["p"], w["q"]): w for w in r["windows"]}
    # single torus points that happen to lie within 1e-4 of some p/q (q <= 50) are labelled but no window
    assert set(windows) == {(1, 5), (7, 10), (5, 7), (0, 1)}
    assert any(lab not in ("", "1/5", "7/10", "5/7", "0/1") for lab in r["label"])
    w = windows[(5, 7)]
    assert (w["lower"], w["upper"], w["points"], w["classes"]) == (0.45, 0.46, 3, ["quasiperiodic"])
    assert w["width_min"] == pytest.approx(0.01) and w["width_max"] == pytest.approx(0.02)
    w = windows[(7, 10)]
    assert (w["periods"], w["symmetric"], w["points"]) == ([10], [False], 2)
    assert w["width_max"] == pytest.approx(0.015)
    w = windows[(1, 5)]
    assert (w["points"], w["width_min"], w["periods"]) == (1, 0.0, [5])
    assert windows[(0, 1)]["lower"] == 0.5 and windows[(0, 1)]["upper"] == 0.62
    # two points instead of three make the same plateau; min_run = 4 drops it
    assert (5, 7) not in {(w["p"], w["q"]) for w in band_staircase(band_cube(), min_run=4)["windows"]}


def test_band_staircase_places_the_paper_states_on_our_rotation_number():

    r = band_staircase(band_cube())
    placed = {s["paper_B"]: s for s in r["paper_states"]}
    assert sorted(placed) == [0.33, 0.4, 0.45, 0.48]  # 0.30's P9: the failed point leaves it outside
    p13 = placed[0.48]
    assert p13["ours_class"] == "quasiperiodic" and p13["found_at"] == []
    c = p13["rotation_crossing"]
    assert (c["p"], c["q"]) == (10, 13)  # 9/13 is crossed too, further away
    assert c["B"] == pytest.approx(0.40 + (10 / 13 - BAND_TORUS[0]) / BAND_TORUS[1], abs=1e-12)
    assert placed[0.45]["found_at"] == [0.425, 0.43]
    assert placed[0.45]["rotation_crossing"]["p"] == 7
    # P5: our rotation number crosses no p/5 where it is known (chaotic / unsettled points' is not: 1e-2)
    assert placed[0.4]["rotation_crossing"] is None and placed[0.4]["found_at"] == [0.37]
    # P3: not at 0.33 (unsettled), but 2/3 is crossed on the torus, between 0.42 and the P10 (7/10)
    c = placed[0.33]["rotation_crossing"]
    assert (c["p"], c["q"]) == (2, 3) and 0.42 < c["B"] < 0.425 and c["rotation_error"] == 1e-6
    (torus,) = r["crossings"]
    assert torus["kind"] == "torus" and torus["value"] == pytest.approx(BAND_FOLD)


def test_band_staircase_refuses_what_it_cannot_read():

    assert ROTATION_TOL_DEFAULT == ROTATION_TOL
    with pytest.raises(ValueError, match="rotation_number"):
        band_staircase(band_cube().drop_vars("rotation_number"))
    two = xr.concat([band_cube(), band_cube().assign_coords(A=[0.4])], dim="A")
    with pytest.raises(ValueError, match="one line"):
        band_staircase(two)


def test_class_fractions_over_a_sub_range():
    r = band_staircase(band_cube())
    part = class_fractions(r, 0.35, 0.40)  # 0.35 ... 0.395: nine chaotic and the P5
    assert part["points"] == 10 and part["counts"]["chaotic"] == 9 and part["counts"]["periodic"] == 1
    assert part["fractions"]["chaotic"] == pytest.approx(0.9)
    assert np.isnan(class_fractions(r, 0.9, 1.0)["fractions"]["chaotic"])
