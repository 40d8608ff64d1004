# config/sweeps/swim_mu_t.yaml under profile 'paper'
name: swim_mu_t
description: 'fig:SwimBvsMut - free base, A = 0.1, mu_f = 0.01, seven mu_t: speed
  and power vs B'
base: free
grid:
  A:
  - 0.1
  B:
    start: 0.1
    stop: 100.0
    num: 40
    spacing: log
  mu_t:
  - 0.3
  - 1.0
  - 3.0
  - 5.0
  - 10.0
  - 30.0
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
