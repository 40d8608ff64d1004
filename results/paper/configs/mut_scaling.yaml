# config/sweeps/mut_scaling.yaml under profile 'paper'
name: mut_scaling
description: 'fig:mutscaling - free base, A = 0.1, mu_f = 0.01, B in {1, 5, 10, 100}:
  speed and power vs mu_t'
base: free
grid:
  A:
  - 0.1
  B:
  - 1.0
  - 5.0
  - 10.0
  - 100.0
  mu_t:
    start: 1.0
    stop: 1000.0
    num: 13
    spacing: log
  mu_f:
  - 0.01
periods: 300
window: 50
initial: rest
store:
  shapes: false
  tip: false
  spectrum: false
