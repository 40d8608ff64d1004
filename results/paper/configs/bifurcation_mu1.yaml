# config/sweeps/bifurcation_mu1.yaml under profile 'paper'
name: bifurcation_mu1
description: 'fig:FreqMu1A0.3 - fixed base, A = 0.3, mu = 1: per-period free-end maxima
  over 50 periods and the spectrum vs B'
base: fixed
grid:
  A:
  - 0.3
  B:
    start: 0.2
    stop: 0.6
    num: 81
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
store:
  shapes: false
  tip: false
  spectrum: true
  f_max: 4.0
