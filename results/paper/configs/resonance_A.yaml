# config/sweeps/resonance_A.yaml under profile 'paper'
name: resonance_A
description: 'fig:resonanceA (a) - fixed base, mu = 0.1, six A: A_v vs B by continuation
  in B both ways'
base: fixed
grid:
  A:
  - 0.03
  - 0.05
  - 0.07
  - 0.1
  - 0.3
  - 0.5
  B:
    start: 0.005
    stop: 10.0
    num: 100
    spacing: log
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
  shapes: false
  tip: false
  spectrum: false
