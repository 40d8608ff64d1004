# config/sweeps/swim_A.yaml under profile 'paper'
name: swim_A
description: 'fig:SwimBvsA - free base, mu_f = 0.01, mu_t in {1, 100}, six A: speed
  and power vs B'
base: free
grid:
  A:
  - 0.03
  - 0.05
  - 0.07
  - 0.1
  - 0.3
  - 0.5
  B:
    start: 0.1
    stop: 100.0
    num: 40
    spacing: log
  mu_t:
  - 1.0
  - 100.0
  mu_f:
  - 0.01
periods: 300
settle: {}
window: 50
initial: rest
store:
  shapes: false
  tip: false
  spectrum: false
