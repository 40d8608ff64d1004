"""The paper's claimed values and the tolerances we judge them by, each with where FrictionFlag.tex says it.

One place for every number of Wang & Alben that a fit, figure, test or the report compares with. A
:class:`Claim` carries the value, how a fitted number is compared with it (``within`` a tolerance,
``within_relative``, ``below`` or ``above`` it), the words the report prints beside it, and the source
(equation, figure caption or section of ``paper/FrictionFlag.tex``; sections numbered as the paper: 3 Fixed
Base, 3.2 Nonzero Friction, 3.3 Resonance, 4 Free Locomotion, 5 Conclusion, Appendix B Zero Friction Model).
Where the paper only makes a qualitative statement, the number is our threshold for it and ``ours`` says so.

``Claim.stated`` names the entries of ``workflows/report/claims.yaml`` that state the same number and the
phrase they use (``{:frac}`` is the value as a fraction, ``{:nfrac}`` its negative, ``{:g}`` a decimal); a
test fails when claims.yaml and this module disagree.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from fractions import Fraction

__all__ = [
    "Claim",
    "CLAIMS",
    "LINCOMP_ERROR",
    "ORBIT_STATES",
    "ORBIT_MATCHES",
    "RESONANCE_B_TOLERANCE",
    "resonance_B",
    "FIRST_RESONANCE_SHIFT",
    "HIGHER_RESONANCE_SHIFT",
    "BISTABLE_WIDTH",
    "BISTABLE_CENTRE",
    "BISTABLE_WIDENING",
    "SMALL_MU_T",
    "POWER_PEAK_B",
    "POWER_PEAK_SEARCH_FACTOR",
    "LARGE_MU_T",
    "LARGE_B_SPEED",
    "SPEED_EXPONENT",
    "POWER_EXPONENT",
    "SCALING_MU_T_RANGE",
    "WIDTH_EXPONENT",
    "SLOPE_EXPONENT",
    "FOURTH_EXPONENT",
    "COLLAPSE",
    "DIRECT_TRANSITION_MU",
    "BAND_END_MU",
    "fraction",
]


def fraction(value: float) -> str:
    """A value as the paper writes it: 1/4, 5/12, -1/3, 3 (small denominators only)."""
    f = Fraction(value).limit_denominator(24)
    return str(f.numerator) if f.denominator == 1 else f"{f.numerator}/{f.denominator}"


class _Stated(float):
    """A claim's value in a claims.yaml phrase: ``{:frac}``, ``{:nfrac}`` (its negative), any float spec."""

    def __format__(self, spec: str) -> str:
        if spec == "frac":
            return fraction(self)
        if spec == "nfrac":
            return fraction(-self)
        return format(float(self), spec)


@dataclass(frozen=True)
class Claim:
    """One number of the paper (or our threshold for one of its statements) and how a fit is judged by it."""

    value: float
    text: str  # the paper's statement as the report prints it beside the fitted number
    where: str  # where FrictionFlag.tex says it
    check: str | None = None  # within | within_relative | below | above; None: not checked by a fit
    tolerance: float | None = None  # ours, for within / within_relative
    ours: bool = False  # the value is our threshold for a qualitative statement, not a number of the paper
    stated: tuple[tuple[str, str], ...] = field(default=())  # (claims.yaml label, phrase with the value)

    def comparison(self) -> dict:
        """The paper value, check, tolerance and text as the keyword arguments of a fitted quantity."""
        return dict(paper=self.value, check=self.check, tolerance=self.tolerance, paper_text=self.text)

    def phrases(self) -> list[tuple[str, str]]:
        """(claims.yaml label, the phrase it must contain) with the value filled in."""
        return [(label, phrase.format(_Stated(self.value))) for label, phrase in self.stated]


# --- Fixed base -------------------------------------------------------------------------------------------

#: fig:lincomp (Appendix B): "The simulation and the analytical results agree well" -- no number in the
#: paper; 3 % of the tip amplitude is our bound for "agree well" at A = 0.01.
LINCOMP_ERROR = Claim(
    0.03,
    "agrees with the linear solution (about 1 % nonlinear departure at A = 0.01)",
    "Appendix B, fig:lincomp: 'The simulation and the analytical results agree well'",
    check="below",
    ours=True,
)

#: fig:periodorbit caption (panels (a)-(t)) and fig:FreqMu1A0.3 regions (1)-(10), A = 0.3, mu = 1: the
#: state at each B as (period, symmetric); period 0 = non-periodic.
ORBIT_STATES: dict[float, tuple[int, bool | None]] = {
    0.6: (1, True),
    0.5: (1, False),
    0.48: (13, False),
    0.45: (10, False),
    0.4: (5, False),
    0.35: (1, True),
    0.33: (3, True),
    0.31: (0, None),
    0.3: (9, True),
    0.2: (0, None),
}

_ORBIT_TEXT = (
    "sym P1, asym P1, asym P13, asym P10, asym P5, sym P1, sym P3, non-periodic, sym P9, non-periodic"
)

#: all ten B of fig:periodorbit in the paper's state; within 0.5 = every one matches
ORBIT_MATCHES = Claim(
    float(len(ORBIT_STATES)),
    _ORBIT_TEXT,
    "fig:periodorbit caption; fig:FreqMu1A0.3 caption, regions (1)-(10)",
    check="within",
    tolerance=0.5,
    stated=(("periodorbit", _ORBIT_TEXT), ("FreqMu1A0.3", _ORBIT_TEXT)),
)

#: eq:resonanceB, B_i = 4 pi^2 / omega_i^4 with cosh omega cos omega + 1 = 0 (Sec. 3.3, Appendix B; the
#: values come from foilsweep.linear.resonant_B): a fitted peak within 30 % (ours) of B_i
RESONANCE_B_TOLERANCE = 0.3


def resonance_B(mode: int, linear_B: float) -> Claim:
    """The paper's resonance B_i of ``mode`` (its value ``linear_B`` from eq:resonanceB) as a claim."""
    return Claim(
        float(linear_B),
        f"near the linear B_{mode} = 4 pi^2 / omega_{mode}^4 = {linear_B:.4g}",
        "eq:resonanceB (Sec. 3.3), omega_i from Appendix B",
        check="within_relative",
        tolerance=RESONANCE_B_TOLERANCE,
    )


_SHIFT_WHERE = (
    "Sec. 3.3, fig:resonancemu(a): 'The resonant B values shift to the right as mu increases except for "
    "the first resonance'"
)
#: ratio B_peak(largest mu) / B_peak(smallest mu) of the first resonance: no shift right (5 % slack, ours)
FIRST_RESONANCE_SHIFT = Claim(
    1.05, "the first resonance does not shift right with mu", _SHIFT_WHERE, check="below", ours=True
)
#: the same ratio for the higher resonances: above 1
HIGHER_RESONANCE_SHIFT = Claim(
    1.0, "higher resonances shift right as mu grows", _SHIFT_WHERE, check="above", ours=True
)

#: width in B of the two-branch band at mu = 0.1: nonzero for A >= 0.3
BISTABLE_WIDTH = Claim(
    0.0,
    "bistability near B = 3 for A >= 0.3",
    "Sec. 3.3, fig:resonanceA(b): 'When A becomes larger, we observe bistability near the first resonant "
    "value (B ~ 3)'; 'observed for both A = 0.3 and A = 0.5'",
    check="above",
    ours=True,
    stated=(("resonanceA", "bistability near B = 3 for A >= 0.3"),),
)
#: centre of that band: B = 3 within 0.5 (ours)
BISTABLE_CENTRE = Claim(
    3.0,
    "near B = 3",
    "Sec. 3.3: 'bistability near the first resonant value (B ~ 3)'",
    check="within",
    tolerance=0.5,
    stated=(("resonanceA", "near B = {:g}"),),
)
#: band width at the largest A / at the smallest: above 1
BISTABLE_WIDENING = Claim(
    1.0,
    "the bistable band widens as A grows",
    "Sec. 3.3: 'as A increases, the bistability region becomes larger'",
    check="above",
    ours=True,
    stated=(("resonanceA", "wider as A grows"),),
)

#: Sec. 3.2, fig:periodiag: below mu = 0.7 the state goes directly from period 1 to chaos as B falls ...
DIRECT_TRANSITION_MU = Claim(
    0.7,
    "mu < 0.7: direct period-1 -> chaos as B falls",
    "Sec. 3.2, fig:periodiag: 'When mu is relatively small (< 0.7 in this case)'",
    stated=(("periodiag", "mu < {:g}: direct period-1 -> chaos"),),
)
#: ... and above mu = 7 again (the N-periodic band lies between)
BAND_END_MU = Claim(
    7.0,
    "mu > 7: direct again, asymmetric at large B",
    "Sec. 3.2, fig:periodiag(b): 'When mu becomes even larger (> 7 for A = 0.3)'",
    stated=(("periodiag", "mu > {:g}: direct again"), ("periodiag", "0.7 < mu < {:g}")),
)

# --- Free locomotion --------------------------------------------------------------------------------------

#: Sec. 4, fig:SwimBvsMut: the resonant power peak is seen for mu_t "less than 5"
SMALL_MU_T = Claim(
    5.0,
    "mu_t < 5",
    "Sec. 4, fig:SwimBvsMut: 'When mu_t is small (less than 5)'",
    stated=(("SwimBvsMut", "for mu_t < {:g}"),),
)
#: B of that power peak: 2 within 35 % (ours)
POWER_PEAK_B = Claim(
    2.0,
    "a resonant power peak near B = 2 for mu_t < 5",
    "Sec. 4, fig:SwimBvsMut(b): 'When mu_t is small (less than 5), a resonant peak is obtained in P near "
    "B ~ 2'",
    check="within_relative",
    tolerance=0.35,
    stated=(("SwimBvsMut", "power peak near B = {:g}"),),
)
#: how far in B (a factor) a peak may lie from B = 2 to count as that peak (ours)
POWER_PEAK_SEARCH_FACTOR = 3.0
#: where the speed is checked to vanish at large B: mu_t >= 10 (ours; the paper's "upper curves" are >= 5)
LARGE_MU_T = 10.0
#: -u at the largest B over the largest -u: below 1/2 (ours) for "-u -> 0 as B -> infinity"
LARGE_B_SPEED = Claim(
    0.5,
    "-u -> 0 as B -> infinity",
    "Sec. 4, fig:SwimBvsMut(a): 'we see that u -> 0 as B becomes larger'",
    check="below",
    ours=True,
    stated=(("SwimBvsMut", "-u -> 0"),),
)

#: fig:mutscaling(a), Sec. 4 and Sec. 5: -u ~ mu_t^(1/4); a fitted exponent within 0.05 (ours)
SPEED_EXPONENT = Claim(
    1 / 4,
    "-u ~ mu_t^(1/4)",
    "fig:mutscaling(a) caption; Sec. 4 'we show that -u ~ mu_t^{1/4}'; Sec. 5",
    check="within",
    tolerance=0.05,
    stated=(("mutscaling", "-u ~ mu_t^({:frac})"),),
)
#: fig:mutscaling(b), Sec. 4 (from d_x^3 y ~ mu_t^(-1/4 + 2/3)) and Sec. 5: P ~ mu_t^(5/12)
POWER_EXPONENT = Claim(
    5 / 12,
    "P ~ mu_t^(5/12)",
    "fig:mutscaling(b) caption; Sec. 4 'd_x^3 y ~ mu_t^{-1/4 + 2/3} = mu_t^{5/12}'; Sec. 5",
    check="within",
    tolerance=0.05,
    stated=(("mutscaling", "P ~ mu_t^({:frac})"),),
)
#: not the paper's: the mu_t range of the protocol under which its exponents were reproduced
#: (docs/protocol.md); fits report the exponents over it beside those over mu_t >= mu_t_min
SCALING_MU_T_RANGE = (100.0, 1000.0)

_LAYER_WHERE = "fig:boundarylayer caption and Sec. 4 (after eq:simbeam)"
#: the boundary-layer width ~ mu_t^(-1/3): curves are compared on x mu_t^(1/3)
WIDTH_EXPONENT = Claim(
    -1 / 3,
    "boundary-layer width ~ mu_t^(-1/3)",
    _LAYER_WHERE + ": 'the length of the boundary layer scales as mu_t^{-1/3}'",
    stated=(("boundarylayer", "width ~ mu_t^({:frac})"), ("boundarylayer", "x mu_t^({:nfrac})")),
)
#: d_x y ~ mu_t^(-1/4) in the layer; a fitted exponent within 0.05 (ours)
SLOPE_EXPONENT = Claim(
    -1 / 4,
    "d_x y ~ mu_t^(-1/4)",
    _LAYER_WHERE + ": 'd_x y ~ O(mu_t^{-1/4})'",
    check="within",
    tolerance=0.05,
    stated=(("boundarylayer", "d_x y ~ mu_t^({:frac})"), ("boundarylayer", "d_x y mu_t^({:nfrac})")),
)
#: d_x^4 y ~ mu_t^(3/4) in the layer; a fitted exponent within 0.1 (ours: a fourth derivative is noisier)
FOURTH_EXPONENT = Claim(
    3 / 4,
    "d_x^4 y ~ mu_t^(3/4)",
    _LAYER_WHERE + ": 'd_x^4 y ~ O(mu_t^{3/4})'",
    check="within",
    tolerance=0.1,
    stated=(("boundarylayer", "d_x^4 y ~ mu_t^({:frac})"), ("boundarylayer", "d_x^4 y mu_t^({:nfrac})")),
)
#: spread of the rescaled curves over that of the raw ones: below 1 = the rescaling collapses them (ours)
COLLAPSE = Claim(
    1.0,
    "the rescaled curves collapse (layer width ~ mu_t^(-1/3))",
    _LAYER_WHERE + ": 'Good collapse of curves is obtained within the boundary layer'",
    check="below",
    ours=True,
)

#: every claim, for the consistency test against claims.yaml and for the docs
CLAIMS: dict[str, Claim] = {
    "LINCOMP_ERROR": LINCOMP_ERROR,
    "ORBIT_MATCHES": ORBIT_MATCHES,
    "FIRST_RESONANCE_SHIFT": FIRST_RESONANCE_SHIFT,
    "HIGHER_RESONANCE_SHIFT": HIGHER_RESONANCE_SHIFT,
    "BISTABLE_WIDTH": BISTABLE_WIDTH,
    "BISTABLE_CENTRE": BISTABLE_CENTRE,
    "BISTABLE_WIDENING": BISTABLE_WIDENING,
    "DIRECT_TRANSITION_MU": DIRECT_TRANSITION_MU,
    "BAND_END_MU": BAND_END_MU,
    "SMALL_MU_T": SMALL_MU_T,
    "POWER_PEAK_B": POWER_PEAK_B,
    "LARGE_B_SPEED": LARGE_B_SPEED,
    "SPEED_EXPONENT": SPEED_EXPONENT,
    "POWER_EXPONENT": POWER_EXPONENT,
    "WIDTH_EXPONENT": WIDTH_EXPONENT,
    "SLOPE_EXPONENT": SLOPE_EXPONENT,
    "FOURTH_EXPONENT": FOURTH_EXPONENT,
    "COLLAPSE": COLLAPSE,
}
