# config/sweeps/clamped_scaling.yaml under profile 'paper'
name: clamped_scaling
description: 'fig:pinnedscaling - free base, the paper''s clamped leading edge beside
  the pinned one: A = 0.1, mu_f = 0.01, B in {1, 10}, mu_t up to 1e4, settled runs'
base: free
leading_edge: clamped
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
periods: 400
settle: {}
window: 50
initial: rest
store:
  shapes: false
  tip: false
  spectrum: false
