# config/sweeps/periodiagA.yaml under profile 'paper'
name: periodiagA
description: fig:periodiagA - fixed base, B = 0.5, state after 200 periods on an (A,
  mu) grid
base: fixed
grid:
  A:
    start: 0.02
    stop: 0.6
    num: 20
    spacing: log
  B:
  - 0.5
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
