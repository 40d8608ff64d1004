# config/sweeps/pinned_layer.yaml under profile 'paper'
name: pinned_layer
description: 'fig:pinnedscaling (g-i) - free base, pinned leading edge, B = 1, A =
  0.1, mu_f = 0.01: shapes at several mu_t for the pinned boundary-layer collapse'
base: free
leading_edge: pinned
grid:
  A:
  - 0.1
  B:
  - 1.0
  mu_t:
  - 30.0
  - 100.0
  - 300.0
  - 1000.0
  - 3000.0
  - 10000.0
  mu_f:
  - 0.01
periods: 400
settle: {}
window: 50
initial: rest
numerics:
  n: 128
  steps_per_period: 400
store:
  shapes: true
  tip: false
  spectrum: false
  phases: 8
