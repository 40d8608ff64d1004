# config/sweeps/pitch_map.yaml under profile 'paper'
name: pitch_map
description: 'fig:pitchmap - free base, pitching clamp theta(0, t) = pitch sin(2 pi
  t + pitch_phase), A = 0.1, B = 10, mu_f = 0.01, mu_t in {100, 1000}: speed, power
  and efficiency over pitch x phase'
base: free
leading_edge: clamped
grid:
  A:
  - 0.1
  B:
  - 10.0
  mu_t:
  - 100.0
  - 1000.0
  mu_f:
  - 0.01
  pitch:
  - 0.0
  - 0.05
  - 0.1
  - 0.15
  - 0.2
  - 0.3
  - 0.4
  - 0.5
  - 0.6
  pitch_phase:
    start: -3.141592653589793
    stop: 3.141592653589793
    num: 13
periods: 400
settle: {}
window: 50
initial: rest
store:
  shapes: false
  tip: false
  spectrum: false
