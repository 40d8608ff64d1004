# config/sweeps/boundary_layer.yaml under profile 'paper'
name: boundary_layer
description: 'fig:boundarylayer - free base, B = 10, A = 0.1, mu_f = 0.01: shapes
  at several mu_t for the boundary-layer collapse'
base: free
grid:
  A:
  - 0.1
  B:
  - 10.0
  mu_t:
  - 10.0
  - 30.0
  - 100.0
  - 300.0
  - 1000.0
  mu_f:
  - 0.01
periods: 300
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
