name: band_staircase
description: "fig:bandstaircase - fixed base, A = 0.3, mu = 1: largest Lyapunov exponent, rotation number and state class vs B across the paper's transition band, Delta B = 1e-3 (issue 13, item 6)"
base: fixed
grid:
  A: [0.3]
  B: {start: 0.30, stop: 0.62, num: 321, spacing: linear}   # Delta B = 0.001: a locking window 1e-3 wide holds a point
  mu_t: [1.0]
  mu_f: same
periods: 200          # the cap, as bifurcation_mu1: periodic points settle in 70-150, the others run it all
settle: {}
window: 50
initial: rest
periodicity: {max_period: 20}
dynamics: {floquet: true, lyapunov_periods: 100}   # 100: lambda_1's threshold ln(P)/P 0.046 and sigma ~0.03
store: {shapes: false, tip: false, spectrum: false}
