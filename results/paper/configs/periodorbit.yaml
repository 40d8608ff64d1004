# config/sweeps/periodorbit.yaml under profile 'paper'
name: periodorbit
description: 'fig:periodorbit - fixed base, A = 0.3, mu = 1: snapshots and free-end
  phase plots over 50 periods at ten B'
base: fixed
grid:
  A:
  - 0.3
  B:
  - 0.6
  - 0.5
  - 0.48
  - 0.45
  - 0.4
  - 0.35
  - 0.33
  - 0.31
  - 0.3
  - 0.2
  mu_t:
  - 1.0
  mu_f: same
periods: 200
window: 50
initial: rest
periodicity:
  max_period: 20
store:
  shapes: true
  tip: true
  spectrum: false
  phases: 20
