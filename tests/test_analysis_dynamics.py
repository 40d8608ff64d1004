"""foilsweep.analysis.dynamics.multiplier_crossings on synthetic cubes whose ln|rho| is linear in B, so the
crossing's place is known exactly: a sampled crossing (interpolated) and the three ways a sweep of
attractors meets one (extrapolated to where the state changes)."""

from __future__ import annotations

import numpy as np
import pytest
import xarray as xr

from foilsweep.analysis.dynamics import multiplier_crossings
from foilsweep.dynamics import FLOQUET_KINDS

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
