# config/sweeps/band_staircase_fine.yaml under profile 'paper'
name: band_staircase_fine
description: 'fit band_fine - fixed base, A = 0.3, mu = 1: the band''s locking stretch
  B 0.355-0.385 at Delta B = 2.5e-4, where band_staircase (Delta B = 1e-3) found the
  P5 windows, the P20 and the tori near 1/5 and 2/5 (issue 13, item 6)'
base: fixed
grid:
  A:
  - 0.3
  B:
    start: 0.355
    stop: 0.385
    num: 121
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
