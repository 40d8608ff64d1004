# config/sweeps/resonance_mu.yaml under profile 'paper'
name: resonance_mu
description: 'fig:resonancemu (a) - fixed base, A = 0.05, mu in {0.1, 0.5, 1}: A_v
  vs B across the first three resonances'
base: fixed
grid:
  A:
  - 0.05
  B:
    start: 0.005
    stop: 10.0
    num: 120
    spacing: log
  mu_t:
  - 0.1
  - 0.5
  - 1.0
  mu_f: same
periods: 100
settle: {}
window: 20
initial: rest
store:
  shapes: false
  tip: false
  spectrum: false
