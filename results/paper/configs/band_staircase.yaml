# config/sweeps/band_staircase.yaml under profile 'paper'
name: band_staircase
description: 'fig:bandstaircase - fixed base, A = 0.3, mu = 1: largest Lyapunov exponent,
  rotation number and state class vs B across the paper''s transition band, Delta
  B = 1e-3 (issue 13, item 6)'
base: fixed
grid:
  A:
  - 0.3
  B:
    start: 0.3
    stop: 0.62
    num: 321
    spacing: linear
  mu_t:
  - 1.0
  mu_f: same
periods: 200
settle: {}
window: 50
initial: rest
periodicity:
  max_period: 20
dynamics:
  floquet: true
  lyapunov_periods: 100
store:
  shapes: false
  tip: false
  spectrum: false
