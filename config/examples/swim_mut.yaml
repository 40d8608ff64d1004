# Free locomotion: speed -u_bar and power P_bar against B for several mu_t (paper fig:SwimBvsMut), mu_f = 0.01.
# With mu_f this small the speed settles slowly; speed_drift in the cube says how far from steady each point is.
name: swim_mut
description: "Free base, A = 0.1, mu_f = 0.01: locomotion speed and power against B and mu_t"
base: free
grid:
  A: [0.1]
  B: [0.5, 1.0, 2.0, 5.0, 10.0]
  mu_t: [1.0, 10.0, 100.0]
  mu_f: [0.01]
periods: 100
window: 20
numerics: {n: 64, steps_per_period: 200}
store: {shapes: true, tip: false, spectrum: false}
