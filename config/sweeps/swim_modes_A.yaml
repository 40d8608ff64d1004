name: swim_modes_A
description: "fig:SwimModeA - free base, A = 0.3, mu_f = 0.01, mu_t = 1: shapes at B = 1.8 (reverse) and 2.5 (resonant)"
base: free
grid:
  A: [0.3]
  B: [1.8, 2.5]
  mu_t: [1.0]
  mu_f: [0.01]
periods: 300          # the cap: at mu_f = 0.01 the speed settles over hundreds of periods
settle: {}            # stop once settled: -u and P drift < 1e-5 a period (docs/settle.md, swimming)
window: 50
initial: rest
store: {shapes: true, tip: false, spectrum: false, phases: 20}
