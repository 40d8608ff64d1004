# The paper's resolution: config/sweeps/*.yaml as written (200 periods for the periodicity diagrams, fine
# B grids, up to 300 for free locomotion at mu_f = 0.01), at simulate()'s default numerics (n = 64, 400
# steps a period). Run: snakemake --cores N --configfile config/paper.yaml  (a dry run, -n, prints the cost).
profile: paper
results: results/paper     # the committed gallery: figures, fits, report, configs, provenance (cubes stay local)
profiles:
  paper:
    description: The sweep files unchanged, at the solver's default numerics.
    defaults: {}
    sweeps: {}
