# Bistability near the first resonance (paper fig:resonanceA): continuation in B upward and downward at
# A = 0.3, mu = 0.1. Each step starts from its neighbour's final state; the two directions are the cube's
# `branch` dimension (forward = increasing B, reaching the lower branch; backward = the upper one).
name: bistable_continuation
description: "Fixed base, A = 0.3, mu = 0.1: continuation in B through the bistable band near B = 3"
base: fixed
grid:
  A: [0.3]
  B: {start: 2.6, stop: 3.6, num: 11}
  mu_t: [0.1]
  mu_f: same
periods: 40
window: 10
initial: rest
continuation: {axis: B, directions: [forward, backward]}
periodicity: {max_period: 5, rtol: 1.0e-3}
store: {shapes: true, tip: true, spectrum: false, phases: 10}
