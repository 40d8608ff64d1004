# figures + fits -> results/report.md: each figure beside the paper's claim, each number beside the paper's.


rule report:
    input:
        figures=figure_files(),
        fits=[paths.fit(name) for name in paths.FIT_INPUTS],
        cubes=[paths.cube(s) for s in SWEEPS],
        benchmarks=[paths.benchmark("cube", s) for s in SWEEPS],
        claims=paths.CLAIMS,
        script=f"{SCRIPTS}/report.py",
    output:
        paths.REPORT,
    log:
        paths.log("report", "report"),
    params:
        python=PYTHON,
        figures=" ".join(FIGURES),
        profile=config["profile"],
    localrule: True
    shell:
        "{params.python} {input.script} --claims {input.claims} --profile {params.profile}"
        " --figures {params.figures} --fits {input.fits} --cubes {input.cubes}"
        " --benchmarks {input.benchmarks} --out {output} > {log} 2>&1"
