name: mut_scaling_short
description: "fig:mutscaling run-length check - as mut_scaling but a third of the run: how the fitted exponents depend on the run length"
base: free
grid:
  A: [0.1]
  B: [1.0, 5.0, 10.0, 100.0]
  mu_t: {start: 1.0, stop: 1000.0, num: 13, spacing: log}
  mu_f: [0.01]
periods: 100          # mut_scaling runs 300: the exponents of the two are compared in fits/scaling.json
window: 50
initial: rest
store: {shapes: false, tip: false, spectrum: false}
