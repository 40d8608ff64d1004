# Snakemake profile for a SLURM cluster through the official executor plugin
# (pip install "foilsweep[cluster]" installs snakemake-executor-plugin-slurm). From the repo root:
#
#   snakemake --workflow-profile workflows/profiles/slurm --configfile config/paper.yaml -n   # plan + cost
#   snakemake --workflow-profile workflows/profiles/slurm --configfile config/paper.yaml
#
# Each sweep is one SLURM job running a local dask cluster of `threads` workers on its node; runtime and
# memory come from the cube rule (estimated cost x config.slurm.runtime_margin, mem per worker).
# See docs/workflow.md for handing the points to a dask-jobqueue scheduler instead.
executor: slurm
jobs: 40                      # SLURM jobs in flight at once
latency-wait: 60              # shared filesystems can be slow to show a finished job's outputs
retries: 1
rerun-incomplete: true
keep-incomplete: true         # an interrupted sweep keeps its partial cube (results/cubes/.partial) anyway
printshellcmds: true
default-resources:
  # slurm_account: my_account   # uncomment where the cluster requires an account (or pass --slurm-no-account)
  # slurm_partition: compute    # uncomment to choose a partition; otherwise the cluster's default
  runtime: 20                 # minutes, for figures and fits
  mem_mb: 2000
  cpus_per_task: 1
set-threads:
  cube: 16                    # dask workers per sweep job (overrides config.dask.workers on the cluster)
set-resources:
  cube:
    cpus_per_task: 16
