# Snakemake profile for a SLURM cluster through the official executor plugin
# (pip install "foilsweep[cluster]" installs snakemake-executor-plugin-slurm). From the repo root:
#
#   snakemake --workflow-profile workflows/profiles/slurm --configfile config/paper.yaml -n   # plan + cost
#   snakemake --workflow-profile workflows/profiles/slurm --configfile config/paper.yaml
#
# Only the cube rule becomes a SLURM job: one sweep on one node, a local dask cluster of config.dask.workers
# processes, so it asks for cpus-per-task = dask.workers, mem = slurm.mem_mb_per_worker x workers + 1000 MB
# and runtime = slurm.runtime_margin x the estimated wall time (at least slurm.min_runtime minutes); a bigger
# node per sweep is a config file away (dask: {workers: 16}). Figures, fits, the report, provenance and the
# effective sweep configs are light and run here, on the submitting node (localrule in the workflow).
# Site overrides (account, partition, qos) need no edit here; see docs/workflow.md "On a SLURM cluster":
#   snakemake ... --default-resources slurm_account=myproject slurm_partition=short
# Tested against a real one-node SLURM 22.05 (no accounting) by tests/test_slurm.py.
executor: slurm
jobs: 40                      # SLURM jobs in flight at once
latency-wait: 60              # shared filesystems can be slow to show a finished job's outputs
retries: 1
rerun-incomplete: true
keep-incomplete: true         # an interrupted sweep keeps its partial cube (results/cubes/.partial) anyway
printshellcmds: true
# Job status from squeue: works with and without accounting (the plugin's default, sacct, sees nothing on a
# cluster without slurmdbd, and snakemake would wait forever for jobs that have finished). The plugin falls
# back to sacct by itself where MinJobAge is shorter than 3 x the interval below and sacct works.
slurm-status-command: squeue
# First status check 10 s after submission and again 10 s after any job finished; the plugin adds 10 s per
# check that saw no change, up to 180 s, so hour-long sweeps are polled rarely and short ones promptly.
slurm-init-seconds-before-status-checks: 10
# The jobstep plugin drops SLURM_CONF before its srun; bin/srun puts it back (a no-op where SLURM_CONF is
# unset, i.e. slurm.conf at the default path or configless).
precommand: 'export FOILSWEEP_SLURM_CONF="${SLURM_CONF:-}" PATH="$PWD/workflows/profiles/slurm/bin:$PATH"'
default-resources:
  runtime: 20                 # minutes; the cube rule sets its own from the cost estimate
  mem_mb: 2000
