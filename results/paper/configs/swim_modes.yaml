# config/sweeps/swim_modes.yaml under profile 'paper'
name: swim_modes
description: 'fig:SwimMode - free base, A = 0.1, mu_f = 0.01: one period of shapes
  at B in {0.5, 2.5, 10} x mu_t in {1, 10, 100}'
base: free
grid:
  A:
  - 0.1
  B:
  - 0.5
  - 2.5
  - 10.0
  mu_t:
  - 1.0
  - 10.0
  - 100.0
  mu_f:
  - 0.01
periods: 300
settle: {}
window: 50
initial: rest
store:
  shapes: true
  tip: false
  spectrum: false
  phases: 24
