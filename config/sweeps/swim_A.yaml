name: swim_A
description: "fig:SwimBvsA - free base, mu_f = 0.01, mu_t in {1, 100}, six A: speed and power vs B"
base: free
grid:
  A: [0.03, 0.05, 0.07, 0.1, 0.3, 0.5]
  B: {start: 0.1, stop: 100.0, num: 40, spacing: log}
  mu_t: [1.0, 100.0]
  mu_f: [0.01]
periods: 300          # the cap: at mu_f = 0.01 the speed settles over hundreds of periods
settle: {}            # stop once settled: -u and P drift < 1e-5 a period (docs/settle.md, swimming)
window: 50
initial: rest
store: {shapes: false, tip: false, spectrum: false}
