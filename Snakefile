# foilsweep: every figure of Wang & Alben from one command.
#   snakemake --cores 2                                  quick profile (config/config.yaml)
#   snakemake --cores 2 --configfile config/paper.yaml   the paper's resolution (-n first: prints the cost)
#   snakemake --cores 2 --configfile config/ci.yaml      tiny end-to-end check
# The rules live in workflows/*.smk; every file name comes from workflows/lib/paths.py.

configfile: "config/config.yaml"


include: "workflows/common.smk"
include: "workflows/sweeps.smk"
include: "workflows/fits.smk"
include: "workflows/figures.smk"
include: "workflows/report.smk"


rule all:
    default_target: True
    input:
        figure_files(),
        paths.REPORT,
        paths.PROVENANCE,
