# cube -> fits: the numbers the report sets beside the paper's (results/fits/<name>.json).


rule fit:
    input:
        unpack(lambda wildcards: {k: paths.cube(v) for k, v in paths.FIT_INPUTS[wildcards.fit].items()}),
        code=FIT_CODE,
        script=f"{SCRIPTS}/fit.py",
    output:
        paths.fit("{fit}"),
    log:
        paths.log("fit", "{fit}"),
    benchmark:
        paths.benchmark("fit", "{fit}"),
    params:
        python=PYTHON,
        options=lambda wildcards: json.dumps(config["fits"]),
        cubes=lambda wildcards, input: " ".join(f"{k}={v}" for k, v in input.items() if k not in ("code", "script")),
    localrule: True
    wildcard_constraints:
        fit="|".join(paths.FIT_INPUTS),
    shell:
        "{params.python} {input.script} {wildcards.fit} {params.cubes} --out {output}"
        " --options '{params.options}' > {log} 2>&1"
