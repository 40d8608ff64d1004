# A two-by-two sweep that takes seconds: try the machinery (foilsweep sweep config/examples/tiny.yaml).
name: tiny
base: fixed
grid:
  A: [0.1, 0.2]
  B: [0.5, 2.0]
  mu_t: [1.0]
periods: 6
numerics: {n: 16, steps_per_period: 100}
