# Tiny end-to-end profile for CI: every rule, every figure and the report in well under 3 minutes on 2 cores.
# The numbers are not physics; they only have to exist and be finite. Points run in the job's own process.
profile: ci
dask:
  scheduler: synchronous
  workers: 1
fits:
  mu_t_min: 1.0
cost:
  print: false
profiles:
  ci:
    description: Two or three points per sweep, a few periods, n = 16 and 100 steps a period.
    defaults:
      numerics: {n: 16, steps_per_period: 100}
      periods: 4
      window: 2
    sweeps:
      lincomp: {periods: 3, window: 3}
      lmcompA: {grid: {A: [0.01, 0.1]}, periods: 3, window: 3}
      periodiag: {grid: {B: [0.5, 1.0], mu_t: [0.5, 2.0]}}
      periodiagA: {grid: {A: [0.1, 0.3], mu_t: [0.5, 2.0]}}
      bifurcation_mu1: {grid: {B: [0.4, 0.6]}}
      periodorbit: {grid: {B: [0.6, 0.4]}, store: {phases: 4}}
      resonance_mu: {grid: {B: [0.5, 2.0, 5.0], mu_t: [0.5, 1.0]}}
      resonance_modes: {grid: {B: [6.0, 1.0]}, store: {phases: 4}}
      resonance_A: {grid: {A: [0.05, 0.3], B: [1.0, 3.0]}, periods: 2, window: 1, settle: null}
      resonance_A_zoom: {grid: {A: [0.3], B: [3.0, 3.1]}, periods: 2, window: 1, settle: null,
                         store: {phases: 4}}
      swim_mu_t: {grid: {B: [1.0, 10.0], mu_t: [1.0, 100.0]}}
      swim_modes: {grid: {B: [2.5, 10.0], mu_t: [10.0, 100.0]}, store: {phases: 4}}
      mut_scaling: {grid: {B: [10.0], mu_t: [1.0, 10.0, 100.0]}}
      mut_scaling_short: {grid: {B: [10.0], mu_t: [1.0, 10.0, 100.0]}, periods: 3}
      boundary_layer: {grid: {mu_t: [10.0, 100.0]}, numerics: {n: 24, steps_per_period: 100}, store: {phases: 4}}
      swim_A: {grid: {A: [0.1, 0.3], B: [1.0, 10.0]}}
      swim_modes_A: {store: {phases: 4}}
      clamped_scaling: {grid: {B: [10.0], mu_t: [10.0, 1000.0]}}
      pinned_scaling: {grid: {B: [10.0], mu_t: [10.0, 1000.0]}}
      clamped_scaling_short: {grid: {B: [10.0], mu_t: [10.0, 1000.0]}}
      pinned_scaling_short: {grid: {B: [10.0], mu_t: [10.0, 1000.0]}}
      pinned_layer: {grid: {mu_t: [100.0, 1000.0]}, numerics: {n: 24, steps_per_period: 100}, store: {phases: 4}}
      pitch_map: {grid: {mu_t: [100.0], pitch: [0.0, 0.3], pitch_phase: [-1.5, 1.5]}}
      pinned_resonance: {grid: {A: [0.01], B: [0.05, 0.2]}}
      band_staircase: {grid: {B: [0.45, 0.6]}, dynamics: {floquet: true, lyapunov_periods: 2}}
      band_staircase_fine: {grid: {B: [0.37, 0.376]}, dynamics: {floquet: true, lyapunov_periods: 2}}
