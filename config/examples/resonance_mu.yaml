# Resonance curves A_v(B) of a fixed-base foil for three friction coefficients (paper fig:resonancemu),
# coarse: 12 B values on a log grid. Each point starts from rest and runs 60 periods; the last 20 are analysed.
name: resonance_mu
description: "Fixed base, A = 0.05: vibration amplitude against B for mu = 0.1, 0.5, 1 (mu_f = mu_t)"
base: fixed
grid:
  A: [0.05]
  B: {start: 0.5, stop: 6.0, num: 12, spacing: log}
  mu_t: [0.1, 0.5, 1.0]
  mu_f: same
periods: 60
window: 20
numerics: {n: 64, steps_per_period: 400}
store: {shapes: true, tip: false, spectrum: true, phases: 10, f_max: 5}
