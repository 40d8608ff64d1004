# cubes -> figures: results/figures/<label>.pdf and .png, one rule instance per paper figure.


def _figure_inputs(wildcards):
    return {key: (paths.cube(value) if isinstance(value, str) else [paths.cube(v) for v in value])
            for key, value in paths.FIGURE_INPUTS[wildcards.label].items()}


rule figure:
    input:
        unpack(_figure_inputs),
        code=figure_code,
        script=f"{SCRIPTS}/figure.py",
    output:
        pdf=paths.figure("{label}", "pdf"),
        png=paths.figure("{label}", "png"),
    log:
        paths.log("figure", "{label}"),
    benchmark:
        paths.benchmark("figure", "{label}"),
    params:
        python=PYTHON,
        cubes=lambda wildcards, input: " ".join(f"{k}={v}" for k, v in input.items() if k not in ("code", "script")),
        stem=lambda wildcards, output: output.png[: -len(".png")],
        options=lambda wildcards: json.dumps(
            {"mu_t_min": config["fits"]["mu_t_min"]} if wildcards.label == "mutscaling"
            else {"mu_t_min": config["fits"]["edge_mu_t_min"]} if wildcards.label == "pinnedscaling" else {}),
    localrule: True
    wildcard_constraints:
        label="|".join(l.replace(".", r"\.") for l in paths.FIGURE_INPUTS),
    shell:
        "{params.python} {input.script} {wildcards.label} {params.cubes} --stem {params.stem}"
        " --options '{params.options}' > {log} 2>&1"
