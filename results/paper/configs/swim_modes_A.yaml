# config/sweeps/swim_modes_A.yaml under profile 'paper'
name: swim_modes_A
description: 'fig:SwimModeA - free base, A = 0.3, mu_f = 0.01, mu_t = 1: shapes at
  B = 1.8 (reverse) and 2.5 (resonant)'
base: free
grid:
  A:
  - 0.3
  B:
  - 1.8
  - 2.5
  mu_t:
  - 1.0
  mu_f:
  - 0.01
periods: 300
settle: {}
window: 50
initial: rest
store:
  shapes: true
  tip: false
  spectrum: false
  phases: 20
