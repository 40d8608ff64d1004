# config/sweeps/lincomp.yaml under profile 'paper'
name: lincomp
description: fig:lincomp - fixed base, mu = 0, A = 0.01, B = 1 from the paper's Appendix
  B initial state, t <= 20
base: fixed
grid:
  A:
  - 0.01
  B:
  - 1.0
  mu_t:
  - 0.0
  mu_f: same
periods: 20
window: 20
initial: paper
store:
  shapes: false
  tip: true
  spectrum: true
  f_max: 5.0
