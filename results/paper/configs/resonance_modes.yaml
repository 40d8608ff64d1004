# config/sweeps/resonance_modes.yaml under profile 'paper'
name: resonance_modes
description: 'fig:resonancemu (b)-(e) - fixed base, A = 0.05, mu = 0.1: one period
  of shapes at B = 6, 1, 0.09, 0.02 (modes 1-4)'
base: fixed
grid:
  A:
  - 0.05
  B:
  - 6.0
  - 1.0
  - 0.09
  - 0.02
  mu_t:
  - 0.1
  mu_f: same
periods: 100
settle: {}
window: 20
initial: rest
store:
  shapes: true
  tip: false
  spectrum: false
  phases: 16
