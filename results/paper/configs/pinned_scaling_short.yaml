# config/sweeps/pinned_scaling_short.yaml under profile 'paper'
name: pinned_scaling_short
description: 'fig:pinnedscaling - free base, pinned (torque-free) leading edge, A
  = 0.1, mu_f = 0.01, B in {1, 10}: speed and power vs mu_t up to 1e4, 50-period runs
  (the protocol that reproduces the paper''s clamped exponents)'
base: free
leading_edge: pinned
grid:
  A:
  - 0.1
  B:
  - 1.0
  - 10.0
  mu_t:
    start: 1.0
    stop: 10000.0
    num: 17
    spacing: log
  mu_f:
  - 0.01
periods: 50
window: 20
initial: rest
store:
  shapes: false
  tip: false
  spectrum: false
