# config/sweeps/periodiag.yaml under profile 'paper'
name: periodiag
description: fig:periodiag - fixed base, A = 0.3, state after 200 periods on a (B,
  mu) grid
base: fixed
grid:
  A:
  - 0.3
  B:
    start: 0.1
    stop: 3.0
    num: 24
    spacing: log
  mu_t:
    start: 0.05
    stop: 50.0
    num: 19
    spacing: log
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
  spectrum: false
