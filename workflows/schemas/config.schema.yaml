$schema: "https://json-schema.org/draft/2020-12/schema"
title: foilsweep workflow configuration
description: >
  The workflow's config (config/config.yaml is the quick profile; --configfile config/paper.yaml or
  config/ci.yaml switch profile). Every key is documented in docs/workflow.md. Defaults are repeated in
  config/config.yaml because schema defaults do not reach remote jobs (snakemake #3614).
type: object
additionalProperties: false
required: [profile, profiles]
properties:
  profile:
    description: Name of the entry of `profiles` that applies to this run.
    type: string
    default: quick
  profiles:
    description: >
      Named resolution profiles. Each sweep's config/sweeps/<name>.yaml holds the paper's resolution; the
      active profile's `defaults` and then `sweeps.<name>` are deep-merged onto it (mappings merge key by
      key, lists and numbers replace, null deletes a key) to give results/configs/<name>.yaml.
    type: object
    minProperties: 1
    additionalProperties:
      $ref: "#/$defs/profile"
  results:
    description: >
      Directory every output goes under (configs, cubes, fits, figures, report, logs, benchmarks).
      config/paper.yaml sets results/paper, the committed gallery.
    type: string
    minLength: 1
    default: results
  figures:
    description: >
      Figure labels to build (FIGURES.md labels without `fig:`); default all of them: the paper's fourteen
      and the four beyond it (pinnedscaling, pitchmap, pinnedresonance, bandstaircase).
    type: array
    uniqueItems: true
    items:
      enum: [lincomp, lmcompA, periodiag, FreqMu1A0.3, periodorbit, periodiagA, resonancemu, resonanceA,
             SwimBvsMut, SwimMode, mutscaling, boundarylayer, SwimBvsA, SwimModeA, pinnedscaling, pitchmap,
             pinnedresonance, bandstaircase]
  dask:
    description: How each sweep job runs its points.
    type: object
    additionalProperties: false
    default: {scheduler: threads, workers: 2, slurm_jobs: null, slurm_options: {}}
    properties:
      scheduler:
        description: >
          "threads": each sweep job runs its points on `workers` threads of its own process (the compiled
          kernel releases the GIL; no cluster to start); null: a local dask cluster of `workers` processes
          per sweep job (a point that kills its worker fails alone; scales past a few workers); an address
          (tcp://host:8786): hand the points to that running dask.distributed scheduler; "synchronous": run
          them one by one in the job's own process (the ci profile).
        type: [string, "null"]
        default: threads
      workers:
        description: >
          Worker threads (or processes) of each sweep job, and its snakemake threads; a sweep whose points
          run in the job uses no more than it can keep busy (its points, or its continuation chains), and
          one if it is estimated below 5 core-s.
        type: integer
        minimum: 1
        default: 2
      slurm_jobs:
        description: >
          null, or a number of SLURM jobs: each sweep starts its own dask-jobqueue SLURMCluster of that many
          worker jobs (foilsweep sweep --slurm N); the sweep job itself is then only the client.
        type: [integer, "null"]
        minimum: 1
        default: null
      slurm_options:
        description: dask_jobqueue.SLURMCluster keywords for slurm_jobs (queue, account, walltime, ...).
        type: object
        additionalProperties: {type: [string, number]}
        default: {}
  fits:
    description: Choices of the fits (results/fits/*.json).
    type: object
    additionalProperties: false
    default: {mu_t_min: 10.0, boundary_layer_xi_max: 2.0, boundary_layer_phase: 0, resonance_modes: 3,
              edge_mu_t_min: 100.0}
    properties:
      mu_t_min:
        description: Smallest mu_t used in the mu_t scaling fits (the large-mu_t regime).
        type: number
        exclusiveMinimum: 0
        default: 10.0
      boundary_layer_xi_max:
        description: Collapse of the rescaled boundary-layer curves is measured on x mu_t^(1/3) in [0, this].
        type: number
        exclusiveMinimum: 0
        default: 2.0
      boundary_layer_phase:
        description: Index of the stored phase whose shape is differentiated (0 = integer times).
        type: integer
        minimum: 0
        default: 0
      resonance_modes:
        description: Linear resonances B_i = 4 pi^2 / omega_i^4 compared with the fitted peaks (i = 1..this).
        type: integer
        minimum: 1
        maximum: 6
        default: 3
      edge_mu_t_min:
        description: >
          Smallest mu_t of the leading-edge exponent fits on settled runs (fit leading_edge, figure
          pinnedscaling; docs/leading_edge.md).
        type: number
        exclusiveMinimum: 0
        default: 100.0
  cost:
    description: The cost estimate printed before every run (and by a dry run).
    type: object
    additionalProperties: false
    default: {print: true, scale: 1.0}
    properties:
      print:
        description: Print each sweep's points and estimated core-seconds when the workflow is parsed.
        type: boolean
        default: true
      scale:
        description: Factor on the sweep layer's cost model (foilsweep.sweep.plan_sweep), from measurement.
        type: number
        exclusiveMinimum: 0
        default: 1.5
  slurm:
    description: Resources the SLURM profile requests per sweep job.
    type: object
    additionalProperties: false
    default: {mem_mb_per_worker: 1000, runtime_margin: 4.0, min_runtime: 10}
    properties:
      mem_mb_per_worker: {type: integer, minimum: 100, default: 1000}
      runtime_margin:
        description: Requested runtime = margin x estimated wall time (at least min_runtime minutes).
        type: number
        minimum: 1
        default: 4.0
      min_runtime: {type: integer, minimum: 1, default: 10}
$defs:
  profile:
    type: object
    additionalProperties: false
    properties:
      description:
        type: string
      defaults:
        description: Sweep-config keys merged onto every sweep of this profile (e.g. numerics).
        type: object
      sweeps:
        description: Per-sweep overrides, keyed by sweep name (config/sweeps/<name>.yaml).
        type: object
        additionalProperties:
          type: object
