# What the paper says each figure shows (from FIGURES.md), shown beside our figure in results/report.md.
lincomp:
  title: "fig:lincomp - nonlinear vs linear, mu = 0"
  panels: "(a) free-end y(t); (b) its spectrum"
  case: "fixed, mu = 0, A = 0.01, B = 1, t <= 20, the Appendix B initial state"
  claim: "The nonlinear simulation agrees with the linear analytic solution; the first mode dominates."
lmcompA:
  title: "fig:lmcompA - spectra from the linearly periodic state"
  panels: "spectrum amplitude vs frequency"
  case: "fixed, mu = 0, B = 1, A in {0.01, 0.05, 0.1}, initial state that makes the linear solution periodic"
  claim: "A second peak at the first natural frequency grows with A."
periodiag:
  title: "fig:periodiag - periodicity on the (B, mu) plane"
  panels: "(a) mu < 1, (b) larger mu"
  case: "fixed, A = 0.3, state after 200 periods"
  claim: >
    mu < 0.7: direct period-1 -> chaos as B falls; 0.7 < mu < 7: a transition band of N-periodic states
    (symmetric/asymmetric period 1, 3, 5, 6, 9, 10, 13); mu > 7: direct again, asymmetric at large B.
FreqMu1A0.3:
  title: "fig:FreqMu1A0.3 - bifurcation diagram at mu = 1"
  panels: "(a) A_v over 50 periods vs B; (b) PSD of the free-end y vs B"
  case: "fixed, A = 0.3, mu = 1"
  claim: >
    Regions (1)-(10) as B falls: sym P1, asym P1, asym P13, asym P10, asym P5, sym P1, sym P3,
    non-periodic, sym P9, non-periodic.
periodorbit:
  title: "fig:periodorbit - snapshots and phase plots at mu = 1"
  panels: "10 snapshot panels + 10 phase plots (y_t vs y of the free end), 50 periods"
  case: "fixed, A = 0.3, mu = 1, B in {0.6, 0.5, 0.48, 0.45, 0.4, 0.35, 0.33, 0.31, 0.3, 0.2}"
  claim: >
    sym P1, asym P1, asym P13, asym P10, asym P5, sym P1, sym P3, non-periodic, sym P9, non-periodic.
    (Protocol note: from rest the asymmetric states between B = 0.5 and 0.33 did not appear in an
    independent implementation; each panel title gives our state beside the paper's.)
periodiagA:
  title: "fig:periodiagA - periodicity on the (A, mu) plane"
  panels: "(a), (b) two mu ranges"
  case: "fixed, B = 0.5, state after 200 periods"
  claim: >
    Periodic -> non-periodic as A grows; an N-periodic band at moderate mu; asymmetric before chaos at
    large mu.
resonancemu:
  title: "fig:resonancemu - resonances and friction"
  panels: "(a) A_v vs B with the linear mu = 0 curve dashed; (b)-(e) one-period snapshots"
  case: "fixed, A = 0.05, mu in {0.1, 0.5, 1}; snapshots at mu = 0.1, B = 6, 1, 0.09, 0.02"
  claim: >
    Resonances near B = 4 pi^2 / omega_i^4; damped by mu and shifted right except the first; the
    snapshots show modes 1-4.
resonanceA:
  title: "fig:resonanceA - resonances and amplitude, bistability"
  panels: "(a) A_v vs B; (b) zoom at the bistable band; (c), (d) snapshots on the lower and upper branch"
  case: "fixed, mu = 0.1, A in {0.03, 0.05, 0.07, 0.1, 0.3, 0.5}, symmetric period-1 states only; snapshots A = 0.3, B = 3.05"
  claim: >
    Peaks shift right with A; bistability near B = 3 for A >= 0.3, wider as A grows (lower branch: tip
    anti-phase with the heave; upper: in phase).
SwimBvsMut:
  title: "fig:SwimBvsMut - locomotion vs B for several mu_t"
  panels: "(a) -u vs B; (b) P vs B"
  case: "free, mu_f = 0.01, A = 0.1, mu_t in {0.3, 1, 3, 5, 10, 30, 100}"
  claim: >
    A resonant power peak near B = 2 with a speed dip for mu_t < 5; smooth and faster at large mu_t;
    -u -> 0 and P -> a limit as B -> infinity.
SwimMode:
  title: "fig:SwimMode - swimming shapes"
  panels: "(a)-(c) one-period snapshots and leading-edge path, also re-centred; (d) contour of y(x, t)"
  case: "free, A = 0.1, mu_f = 0.01, B in {0.5, 2.5, 10}, mu_t in {1, 10, 100}; (d) B = 10, mu_t = 100"
  claim: "A travelling wave emerges at large mu_t; straight contours away from the leading edge."
mutscaling:
  title: "fig:mutscaling - scaling with mu_t"
  panels: "(a) log -u vs log mu_t; (b) log P vs log mu_t. Ours: (a), (b) the long run, (c), (d) the short run"
  case: "free, A = 0.1, mu_f = 0.01, B in {1, 5, 10, 100}"
  claim: >
    -u ~ mu_t^(1/4), P ~ mu_t^(5/12). (Protocol note: with mu_f = 0.01 the speed keeps rising for hundreds
    of periods, so the exponents depend on run length and mu_t range. Both protocols are shown side by side:
    the long run in (a), (b) and the short run in (c), (d), each legend giving the slope over mu_t >= 10 and
    over the shaded [100, 1000]; fits/scaling.json has all four with intervals.)
boundarylayer:
  title: "fig:boundarylayer - the leading-edge boundary layer"
  panels: "(a) d_x y vs x; (b) d_x y mu_t^(1/4) vs x mu_t^(1/3); (c) d_x^4 y mu_t^(-3/4) vs x mu_t^(1/3)"
  case: "free, B = 10, A = 0.1, mu_f = 0.01, several mu_t"
  claim: "Collapse: boundary-layer width ~ mu_t^(-1/3), d_x y ~ mu_t^(-1/4), d_x^4 y ~ mu_t^(3/4)."
SwimBvsA:
  title: "fig:SwimBvsA - locomotion vs B for several A"
  panels: "(a), (c) -u vs B; (b), (d) P vs B"
  case: "free, mu_f = 0.01, mu_t = 1 (a, b) and 100 (c, d), A in {0.03, 0.05, 0.07, 0.1, 0.3, 0.5}"
  claim: >
    At mu_t = 1 a speed minimum near B = 3 and reversal (rightward motion, -u < 0) below resonance for
    A >= 0.3; at mu_t = 100 speed roughly proportional to A for small A.
SwimModeA:
  title: "fig:SwimModeA - reverse and resonant swimming"
  panels: "(a), (b) one-period snapshots and leading-edge path"
  case: "free, A = 0.3, mu_f = 0.01, mu_t = 1, B = 1.8 (reverse) and B = 2.5 (resonant)"
  claim: >
    Leading and trailing edges move in opposite directions in the reverse mode, the same direction at
    resonance.
# Beyond the paper (issue 12; labels are ours, FIGURES.md "Beyond the paper"). "claim" is what the paper
# says or hypothesises about the question; our answer is the report's "Beyond the paper" section.
pinnedscaling:
  title: "pinnedscaling - clamped against pinned leading edges at large mu_t (beyond the paper)"
  panels: >
    (a)-(c) -u, P and -u / P vs mu_t, clamped beside pinned, settled runs; (d)-(f) the same on 50-period
    runs; (g)-(i) the pinned boundary layer: curvature envelope vs x and vs x mu_t^(1/3), |d_x^4 y| mu_t^(-2/3)
  case: "free, A = 0.1, mu_f = 0.01, B in {1, 10}, mu_t from 1 to 10^4; layer at B = 1"
  claim: >
    (Hypothesis, not tested in the paper.) "Other leading edge conditions, such as a pinned leading edge
    (zero curvature), may lead to different scalings and perhaps higher locomotor efficiency"; the clamped
    input power scaling "depends on the clamped boundary condition, which sets the slope to zero".
pitchmap:
  title: "pitchmap - a pitching clamp over pitch amplitude x phase (beyond the paper)"
  panels: "-u, P and -u / P over pitch (rad) x pitch phase (rad), one row per mu_t; star: the most efficient point"
  case: "free, clamped edge pitching theta(0, t) = pitch sin(2 pi t + phase), A = 0.1, B = 10, mu_f = 0.01, mu_t in {100, 1000}"
  claim: >
    (Hypothesis.) "For more advantageous choices of leading edge heaving and pitching, the passive elastic
    foil could approach the optimal foil's performance", whose input power does not grow with mu_t while the
    clamped foil's grows as mu_t^(5/12).
pinnedresonance:
  title: "pinnedresonance - resonances of the pinned foil (beyond the paper)"
  panels: "A_v / A vs B, one curve per A, with the linear frictionless response dashed and the linear B_i marked"
  case: "fixed, pinned leading edge, mu = 0.1, A in {0.01, 0.03, 0.1}"
  claim: >
    (Not in the paper.) Linear theory: the pinned-free beam's modes are tan beta = tanh beta beside a rigid
    rotation about the pin, so its first heave resonance is at B_1 = 4 pi^2 / beta_1^4 = 0.166 (3.19 clamped).
bandstaircase:
  title: "bandstaircase - the A = 0.3, mu = 1 band classified along B (beyond the paper, issue 13)"
  panels: >
    (a) largest Lyapunov exponent lambda_1 vs B (non-periodic points with +-1 sigma and the class's zero band
    3 sigma + ln(P)/P shaded; periodic points ln|rho_1| / N); (b) rotation number vs B, locking windows
    (plateaus at p/q) and where ours passes p/N of the paper's period-N states; (c) state class vs B with
    the multiplier crossings (|rho_1| = 1); grey verticals: the paper's states
  case: "fixed, A = 0.3, mu = 1, B from 0.30 to 0.62, each point from rest, settled or 200 periods"
  claim: >
    (Not in the paper, which calls every state that does not return within 20 periods "non-periodic".) As B
    falls: sym P1, asym P1 (0.5), asym P13 (0.48), asym P10 (0.45), asym P5 (0.4), sym P1 (0.35), sym P3
    (0.33), non-periodic (0.31), sym P9 (0.3): high-period orbits between non-periodic stretches, which is
    what mode locking on a torus would look like. Our answer is the report's "The transition band" section.
