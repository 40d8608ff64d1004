# config/sweeps/pinned_resonance.yaml under profile 'paper'
name: pinned_resonance
description: 'fig:pinnedresonance - fixed base, pinned leading edge, mu = 0.1, small
  A: A_v vs B across the pinned beam''s first resonances (tan b = tanh b)'
base: fixed
leading_edge: pinned
grid:
  A:
  - 0.01
  - 0.03
  - 0.1
  B:
    start: 0.002
    stop: 3.0
    num: 100
    spacing: log
  mu_t:
  - 0.1
  mu_f: same
periods: 150
settle: {}
window: 20
initial: rest
store:
  shapes: false
  tip: false
  spectrum: false
