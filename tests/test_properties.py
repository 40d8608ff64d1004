"""Property-based: generated bad values for simulate's arguments and the config's keys are refused with a
ValueError (or problem) naming the argument, never a crash or a run."""

from __future__ import annotations

import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import foilsweep
from foilsweep.sweep import validate_config

GOOD = dict(A=0.1, B=1.0, mu_t=1.0, n=8, steps_per_period=20, periods=1)
junk = st.one_of(
    st.text(max_size=5),
    st.lists(st.integers(), max_size=3),
    st.dictionaries(st.text(max_size=2), st.integers(), max_size=2),
    st.just(object()),
)
non_finite = st.sampled_from([math.nan, math.inf, -math.inf])
negative = st.floats(max_value=-1e-12, allow_nan=False, allow_infinity=False, min_value=-1e12)
BAD = {
    "A": st.one_of(junk, non_finite, negative, st.booleans()),
    "B": st.one_of(junk, non_finite, negative, st.just(0.0)),
    "mu_t": st.one_of(junk, non_finite, negative),
    "mu_f": st.one_of(junk, non_finite, negative),
    "n": st.one_of(junk, st.integers(max_value=7), st.floats(allow_nan=True), st.booleans()),
    "steps_per_period": st.one_of(junk, st.integers(max_value=0), st.floats(min_value=1.5, max_value=9.5)),
    "save_every": st.one_of(st.integers(max_value=0), st.sampled_from([3, 7, 11, 40, 400]), junk),
    "periods": st.one_of(junk, non_finite, negative, st.just(0), st.just(1e12)),
    "friction_eps": st.one_of(junk, non_finite, negative),
    "tol": st.one_of(junk, non_finite, negative, st.just(0.0)),
    "base": st.one_of(st.text(max_size=6).filter(lambda s: s not in ("fixed", "free")), st.integers()),
    "kappa0": st.one_of(st.text(max_size=5), st.lists(st.floats(), min_size=1, max_size=4), non_finite),
}


@pytest.mark.parametrize("argument", sorted(BAD))
@settings(max_examples=15, deadline=None)
@given(data=st.data())
def test_simulate_refuses_a_bad_value_naming_the_argument(argument, data):
    value = data.draw(BAD[argument])
    with pytest.raises(ValueError) as info:
        foilsweep.simulate(**{**GOOD, argument: value})
    assert argument in str(info.value)


CONFIG = {
    "name": "p",
    "base": "fixed",
    "grid": {"A": [0.1], "B": [1.0], "mu_t": [1.0]},
    "periods": 4,
    "numerics": {"n": 8, "steps_per_period": 20},
}
KEYS = {
    ("periods",): st.one_of(junk, st.integers(max_value=0), non_finite),
    ("base",): st.one_of(st.text(max_size=6).filter(lambda s: s not in ("fixed", "free")), st.integers()),
    ("grid", "A"): st.one_of(st.text(max_size=4), st.lists(negative, min_size=1, max_size=3), non_finite),
    ("grid", "B"): st.one_of(st.lists(st.just(0.0), min_size=1, max_size=1), st.just([]), non_finite),
    ("numerics", "n"): st.one_of(junk, st.integers(max_value=7)),
    ("numerics", "save_every"): st.one_of(st.integers(max_value=0), st.sampled_from([3, 7, 30])),
    ("numerics", "tol"): st.one_of(junk, negative, st.just(0.0), non_finite),
    ("window",): st.one_of(st.integers(min_value=5, max_value=100), st.integers(max_value=0)),
}


@pytest.mark.parametrize("path", sorted(KEYS), ids=".".join)
@settings(max_examples=25, deadline=None)
@given(data=st.data())
def test_the_config_validator_names_the_key_of_a_bad_value(path, data):
    import copy

    config = copy.deepcopy(CONFIG)
    target = config
    for key in path[:-1]:
        target = target[key]
    target[path[-1]] = data.draw(KEYS[path])
    problems = validate_config(config)
    assert any(p.startswith(".".join(path)) for p in problems), problems
