# figures + fits -> results/report.md: each figure beside the paper's claim, each number beside the paper's.


rule report:
    input:
        figures=figure_files(),
        fits=[paths.fit(name) for name in FITS],
        cubes=[paths.cube(s) for s in REPORT_SWEEPS],
        benchmarks=[paths.benchmark("cube", s) for s in REPORT_SWEEPS],
        claims=paths.CLAIMS,
        script=f"{SCRIPTS}/report.py",
    output:
        paths.REPORT,
    log:
        paths.log("report", "report"),
    params:
        python=PYTHON,
        figures=" ".join(FIGURES),
        left_out=" ".join(["--left-out"] + [l for l in paths.FIGURE_INPUTS if l not in FIGURES])
        if len(FIGURES) < len(paths.FIGURE_INPUTS) else "",
        profile=config["profile"],
    localrule: True
    shell:
        "{params.python} {input.script} --claims {input.claims} --profile {params.profile}"
        " --figures {params.figures} {params.left_out} --fits {input.fits} --cubes {input.cubes}"
        " --benchmarks {input.benchmarks} --out {output} > {log} 2>&1"


rule provenance:
    """What made the results: package version and commit (the run's and each cube's), the effective configs'
    hashes, cores, wall time, core-hours, per sweep points converged / failed / settled."""
    input:
        configs=[paths.sweep_config(s) for s in REPORT_SWEEPS],
        cubes=[paths.cube(s) for s in REPORT_SWEEPS],
        benchmarks=[paths.benchmark("cube", s) for s in REPORT_SWEEPS],
        script=f"{SCRIPTS}/provenance.py",
    output:
        paths.PROVENANCE,
    log:
        paths.log("report", "provenance"),
    params:
        python=PYTHON,
        profile=config["profile"],
        cores=run_cores(),
    localrule: True
    shell:
        "{params.python} {input.script} --profile {params.profile} --cores {params.cores}"
        " --configs {input.configs} --cubes {input.cubes} --benchmarks {input.benchmarks}"
        " --out {output} > {log} 2>&1"
