# config/sweeps/resonance_A_zoom.yaml under profile 'paper'
name: resonance_A_zoom
description: 'fig:resonanceA (b)-(d) - fixed base, mu = 0.1, A in {0.3, 0.5}: the
  bistable band near the first resonance by continuation'
base: fixed
grid:
  A:
  - 0.3
  - 0.5
  B:
    start: 2.5
    stop: 4.0
    num: 31
    spacing: linear
  mu_t:
  - 0.1
  mu_f: same
periods: 100
settle: {}
window: 20
initial: rest
continuation:
  axis: B
  directions:
  - forward
  - backward
store:
  shapes: true
  tip: false
  spectrum: false
  phases: 16
