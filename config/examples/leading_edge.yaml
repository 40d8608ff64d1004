# Beyond the paper (issue 12): a pitching clamp theta(0, t) = pitch sin(2 pi t + pitch_phase) on the free
# foil at large mu_t, a small map over pitch and its phase (pitch = 0 is the paper's clamp). For the pinned,
# torque-free edge write `leading_edge: pinned` and drop the pitch axes (a pinned edge has pitch 0).
name: leading_edge
description: "Free base, A = 0.1, B = 10, mu_t = 100, mu_f = 0.01: speed and power of a pitching clamp"
base: free
leading_edge: clamped
grid:
  A: [0.1]
  B: [10.0]
  mu_t: [100.0]
  mu_f: [0.01]
  pitch: [0.0, 0.2, 0.4]
  pitch_phase: {start: -1.5708, stop: 1.5708, num: 3}
periods: 20
window: 10
numerics: {n: 64, steps_per_period: 200}
store: {shapes: false, tip: true, spectrum: false}
