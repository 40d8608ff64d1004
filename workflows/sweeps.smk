# config -> cube: the effective sweep YAML of the active profile, then the sweep itself.


rule sweep_config:
    """Write the sweep config that runs under the active profile (source + profile overrides). A shell job on
    purpose: a run: job would start a second snakemake process that parses the whole workflow again."""
    input:
        source=paths.sweep_source("{sweep}"),
    output:
        paths.sweep_config("{sweep}"),
    params:
        text=lambda wildcards: effective_sweep_text(wildcards.sweep),
    wildcard_constraints:
        sweep="|".join(SWEEPS),
    localrule: True
    shell:
        "printf '%s' {params.text:q} > {output}"


rule cube:
    """Run one sweep into its cube. The sweep writes into a partial cube named by the config's hash, outside
    snakemake's outputs, so an interrupted run resumes; the finished cube is moved into place. Its log gets a
    progress line (points done, failed, rate, ETA) once a minute and the closing summary."""
    input:
        config=paths.sweep_config("{sweep}"),
    output:
        directory(paths.cube("{sweep}")),
    log:
        paths.log("cube", "{sweep}"),
    benchmark:
        paths.benchmark("cube", "{sweep}"),
    params:
        python=PYTHON,
        partial=paths.partial_cubes(),
        execution=lambda wildcards, threads: sweep_exec_args().format(threads=threads),
    threads: sweep_threads
    resources:
        runtime=lambda wildcards: max(config["slurm"]["min_runtime"],
                                      int(config["slurm"]["runtime_margin"] * wall_minutes(wildcards.sweep)) + 1),
        mem_mb=lambda wildcards, threads: config["slurm"]["mem_mb_per_worker"] * threads + 1000,
        cpus_per_task=lambda wildcards, threads: threads,
    wildcard_constraints:
        sweep="|".join(SWEEPS),
    shell:
        """
        mkdir -p {params.partial}
        fingerprint=$(sha256sum {input.config} | cut -c1-16)
        partial={params.partial}/{wildcards.sweep}-$fingerprint.zarr
        {params.python} -m foilsweep.cli sweep {input.config} --out $partial {params.execution} \
            --progress-every 60 > {log} 2>&1
        mv $partial {output}
        """
