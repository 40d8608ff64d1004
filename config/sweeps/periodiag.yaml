name: periodiag
description: "fig:periodiag - fixed base, A = 0.3, state after 200 periods on a (B, mu) grid"
base: fixed
grid:
  A: [0.3]
  B: {start: 0.1, stop: 3.0, num: 24, spacing: log}
  mu_t: {start: 0.05, stop: 50.0, num: 19, spacing: log}   # 1/6 decade: 0.7 and 7 fall between nodes
  mu_f: same
periods: 200
settle: {}            # stop each point once settled (foilsweep.settle, default tolerances); periods is the cap
window: 50
initial: rest
periodicity: {max_period: 20}
store: {shapes: false, tip: false, spectrum: false}
