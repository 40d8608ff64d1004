# config/sweeps/mut_scaling_short.yaml under profile 'paper'
name: mut_scaling_short
description: fig:mutscaling short-run protocol - as mut_scaling but 50 periods, the
  run length under which docs/protocol.md found -u ~ mu_t^(1/4) over mu_t in [100,
  1000]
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
periods: 50
window: 20
initial: rest
store:
  shapes: false
  tip: false
  spectrum: false
