# config/sweeps/lmcompA.yaml under profile 'paper'
name: lmcompA
description: fig:lmcompA - fixed base, mu = 0, B = 1, A in {0.01, 0.05, 0.1} from
  the linear periodic state
base: fixed
grid:
  A:
  - 0.01
  - 0.05
  - 0.1
  B:
  - 1.0
  mu_t:
  - 0.0
  mu_f: same
periods: 40
window: 40
initial: periodic
store:
  shapes: false
  tip: true
  spectrum: true
  f_max: 5.0
