# foilsweep workflow: the quick profile (every figure, coarse grids and short runs; minutes on 2 cores).
# Paper resolution: --configfile config/paper.yaml; CI: --configfile config/ci.yaml. Keys: docs/workflow.md.
# Defaults of workflows/schemas/config.schema.yaml are repeated here on purpose (remote jobs do not see them).

profile: quick
results: results       # every output goes under here (config/paper.yaml: results/paper, the committed gallery)

figures: [lincomp, lmcompA, periodiag, FreqMu1A0.3, periodorbit, periodiagA, resonancemu, resonanceA,
          SwimBvsMut, SwimMode, mutscaling, boundarylayer, SwimBvsA, SwimModeA,
          pinnedscaling, pitchmap, pinnedresonance, bandstaircase]

dask:
  scheduler: threads     # threads: points on threads of the sweep job; null: local cluster of processes per
                         # sweep job; tcp://host:8786: a running scheduler; synchronous: one by one in the job
  workers: 2
  slurm_jobs: null       # N: each sweep submits N dask-jobqueue worker jobs (foilsweep sweep --slurm N)
  slurm_options: {}      # e.g. {queue: short, account: myproject, walltime: "04:00:00"}

fits:
  mu_t_min: 10.0
  boundary_layer_xi_max: 2.0
  boundary_layer_phase: 0
  resonance_modes: 3
  edge_mu_t_min: 100.0

cost:
  print: true
  scale: 1.0            # the cost table (src/foilsweep/sweep/cost_table.json) is measured: no correction

slurm:
  mem_mb_per_worker: 1000
  runtime_margin: 4.0    # the cost table is measured on one machine whose own speed drifts 2.6x; a slower node needs cost.scale too
  min_runtime: 10

profiles:
  quick:
    description: >
      Coarse grids, short runs, n = 32 and 200 steps a period: the qualitative physics (resonance peaks,
      periodic -> chaotic, the mu_t trends) in a few minutes. Not converged in run length for mu_f = 0.01.
    defaults:
      numerics: {n: 32, steps_per_period: 200}
    sweeps:
      lincomp:
        numerics: {n: 64, steps_per_period: 400}   # 20 periods: cheap at the accurate default
      lmcompA:
        periods: 20
        window: 20
        numerics: {n: 64, steps_per_period: 400}
      periodiag:
        grid:
          B: {start: 0.15, stop: 2.0, num: 8}
          mu_t: {start: 0.1, stop: 30.0, num: 7}
        periods: 150                               # mu = 0.1 needs ~100 periods to settle
        window: 50
      periodiagA:
        grid:
          A: {start: 0.05, stop: 0.6, num: 7}
          mu_t: {start: 0.1, stop: 30.0, num: 7}
        periods: 150                               # mu = 0.1 needs ~100 periods to settle
        window: 50
      bifurcation_mu1:
        grid:
          B: {num: 17}
        periods: 100
        window: 50
      periodorbit:
        periods: 100
        window: 50
        store: {phases: 12}
      resonance_mu:
        grid:
          B: {start: 0.006, stop: 10.0, num: 32}
        periods: 50
        window: 10
      resonance_modes:
        periods: 50
        window: 10
      resonance_A:
        grid:
          B: {start: 0.008, stop: 10.0, num: 18}
        periods: 60                                # per continuation step: mu = 0.1 settles slowly
        window: 10
      resonance_A_zoom:
        grid:
          B: {start: 2.6, stop: 3.6, num: 11}      # steps of 0.1: B = 3.0 and 3.1 bracket the paper's 3.05
        periods: 40
        window: 10
      swim_mu_t:
        grid:
          B: {start: 0.1, stop: 100.0, num: 13}
        periods: 120
        window: 20
      swim_modes:
        periods: 80
        window: 20
        store: {phases: 16}
      mut_scaling:
        grid:
          mu_t: {start: 1.0, stop: 1000.0, num: 7}
        periods: 160                               # mu_f = 0.01: -u still rising; see scaling.speed_change
        window: 20
      mut_scaling_short:
        grid:
          mu_t: {start: 1.0, stop: 1000.0, num: 7}
        periods: 40                                # same grid, 40 vs 160 periods: exponent vs run length
        window: 20
        window: 20
      boundary_layer:
        grid:
          mu_t: [10.0, 30.0, 100.0, 300.0]
        numerics: {n: 64, steps_per_period: 400}
        periods: 160
        window: 20
      swim_A:
        grid:
          B: {start: 0.1, stop: 100.0, num: 12}
        periods: 60
        window: 20
      swim_modes_A:
        periods: 80
        window: 20
      # beyond the paper (issue 12): the leading edge
      clamped_scaling:
        grid:
          mu_t: {start: 1.0, stop: 10000.0, num: 9}  # half decades
        periods: 160                               # the cap (settled runs)
        window: 20
      pinned_scaling:
        grid:
          mu_t: {start: 1.0, stop: 10000.0, num: 9}
        periods: 160
        window: 20
      clamped_scaling_short:
        grid:
          mu_t: {start: 1.0, stop: 10000.0, num: 9}
      pinned_scaling_short:
        grid:
          mu_t: {start: 1.0, stop: 10000.0, num: 9}
      pinned_layer:
        grid:
          mu_t: [100.0, 1000.0, 10000.0]
        numerics: {n: 64, steps_per_period: 400}
        periods: 160
        window: 20
      pitch_map:
        grid:
          pitch: {start: 0.0, stop: 0.6, num: 4}
          pitch_phase: {num: 9}
        periods: 120
        window: 20
      pinned_resonance:
        grid:
          A: [0.01, 0.1]
          B: {num: 30}
        periods: 80
        window: 20
      # beyond the paper (issue 13): the band classified along B
      band_staircase:
        grid:
          B: {num: 17}                             # Delta B = 0.02: the shape of the band, no 1e-3 windows
        periods: 100
        window: 40
        dynamics: {floquet: true, lyapunov_periods: 30}  # 52 core-s of points (33 points, 40: 137)
      band_staircase_fine:
        grid:
          B: {num: 7}                              # Delta B = 0.005 over 0.355-0.385
        periods: 100
        window: 40
        dynamics: {floquet: true, lyapunov_periods: 40}
