# Shared set-up of the workflow: config validation, the paths module, profiles and the cost estimate.

import json
import sys
from pathlib import Path

from snakemake.utils import validate

sys.path.insert(0, str(Path(workflow.basedir) / "workflows" / "lib"))

import paths  # noqa: E402
import profiles  # noqa: E402

try:
    validate(config, schema="schemas/config.schema.yaml", set_default=True)
except Exception as _exc:  # snakemake appends the whole schema (~450 lines) to the one line that matters
    _context = _exc.__context__
    _where = ".".join(map(str, getattr(_context, "absolute_path", ()))) or "config"
    _what = getattr(_context, "message", None) or str(_exc).split("\n\n")[0].replace("\n", " ")
    raise ValueError(f"invalid workflow config: {_where}: {_what}") from None
paths.set_results(config["results"])

PYTHON = sys.executable
SCRIPTS = str(Path(workflow.basedir) / "workflows" / "scripts")
SWEEPS = paths.all_sweeps()
FIGURES = list(config.get("figures") or paths.FIGURE_INPUTS)
# What the report, the fits and the provenance cover: the chosen figures' cubes and the fits that need no
# other cube (all of them when `figures` is not set). SWEEPS stays every sweep, so any cube can be built.
_FIGURE_SWEEPS = {c for label in FIGURES for c in paths.figure_cubes(label)}
FITS = [f for f, inputs in paths.FIT_INPUTS.items()
        if not config.get("figures") or set(inputs.values()) <= _FIGURE_SWEEPS]
REPORT_SWEEPS = sorted(_FIGURE_SWEEPS | {c for f in FITS for c in paths.FIT_INPUTS[f].values()})

_problems = profiles.check_profile(config, SWEEPS)
_problems += [f"{paths.sweep_source(s)}: missing" for s in SWEEPS if not Path(paths.sweep_source(s)).exists()]
if _problems:
    raise ValueError("invalid workflow config:\n  " + "\n  ".join(_problems))

_EFFECTIVE = {s: profiles.effective_sweep(config, s, paths.sweep_source(s)) for s in SWEEPS}


def _check_sweeps():
    """Every effective sweep config must pass the sweep layer's validator before any job starts."""
    from foilsweep.sweep import validate_config

    problems = [f"{paths.sweep_source(s)} under profile {config['profile']!r}: {p}"
                for s in SWEEPS for p in validate_config(_EFFECTIVE[s])]
    if problems:
        raise ValueError("invalid sweep config:\n  " + "\n  ".join(problems))


_check_sweeps()


def effective_sweep(sweep):
    """The sweep config the cube is built from under the active profile (a dict)."""
    return _EFFECTIVE[sweep]


def effective_sweep_text(sweep):
    """The effective sweep config as the YAML text written to results/configs/<sweep>.yaml."""
    import yaml

    header = f"# {paths.sweep_source(sweep)} under profile {config['profile']!r}\n"
    return header + yaml.safe_dump(_EFFECTIVE[sweep], sort_keys=False)


def _expire_stale_configs():
    """An effective config on disk that says something else than its source under the active profile is made
    older than its source, so that snakemake writes it again and rebuilds the cube on it.

    snakemake alone would not: it reruns a job when its params change only if its own metadata says what
    they were, and a fresh clone has none. The paper gallery's configs are committed, so a clone made after
    a sweep file changed would otherwise build the cube from the config of the gallery before (so the
    091316e gallery ran its four swimming sweeps without the settle they had gained in 21ecc36). Compared as
    YAML, not as text, so that a change of formatting alone rebuilds nothing."""
    import os
    import yaml
    from foilsweep.sweep.config import config_differences

    for sweep in SWEEPS:
        path = Path(paths.sweep_config(sweep))
        if not path.exists():
            continue
        try:
            on_disk = yaml.safe_load(path.read_text())
        except yaml.YAMLError:
            on_disk = None
        on_disk = on_disk if isinstance(on_disk, dict) else {}
        if on_disk != _EFFECTIVE[sweep]:
            changed = config_differences(on_disk, _EFFECTIVE[sweep]) or ["name or description"]
            print(f"foilsweep: {path} is not {paths.sweep_source(sweep)} under profile {config['profile']!r} "
                  f"(differs in {', '.join(changed)}): out of date, so it is written again and "
                  f"its cube rebuilt", file=sys.stderr)
            # one second older than the source (an mtime of 0 reads to snakemake as no mtime at all)
            older = Path(paths.sweep_source(sweep)).stat().st_mtime - 1.0
            os.utime(path, (older, older))


_expire_stale_configs()


def _plans():
    from foilsweep.sweep import plan_sweep

    out = {}
    for sweep in SWEEPS:
        # out= points nowhere so the estimate is of a fresh run, whatever is on disk
        plan = plan_sweep(dict(_EFFECTIVE[sweep]), out="/nonexistent/foilsweep-plan.zarr",
                          workers=config["dask"]["workers"])
        out[sweep] = plan
    return out


PLANS = _plans()


def core_seconds(sweep):
    return PLANS[sweep]["core_seconds"] * config["cost"]["scale"]


def wall_minutes(sweep):
    plan = PLANS[sweep]
    return plan["wall_seconds"] * config["cost"]["scale"] / 60.0


if config["cost"]["print"]:
    _total = sum(core_seconds(s) for s in REPORT_SWEEPS)
    print(f"foilsweep profile {config['profile']!r}: {len(REPORT_SWEEPS)} sweeps, "
          f"{sum(PLANS[s]['simulations'] for s in REPORT_SWEEPS)} simulations, estimated {_total / 3600:.3g} "
          f"core-hours (about {_total / 60 / config['dask']['workers']:.3g} min on "
          f"{config['dask']['workers']} workers)", file=sys.stderr)
    for _s in REPORT_SWEEPS:
        _p = PLANS[_s]
        print(f"  {_s:18s} {_p['points']:6d} points x {_p['protocol_periods']:4d} periods "
              f"n={_p['numerics']['n']:<4d} {core_seconds(_s):9.0f} core-s", file=sys.stderr)


def _package_dir():
    import importlib.util

    return Path(importlib.util.find_spec("foilsweep").origin).parent


PACKAGE_DIR = _package_dir()


def figure_code(wildcards):
    """The figure's own module(s) and the shared figure and cube-analysis code (paths.figure_code): inputs
    of its rule, so editing one figure's module re-draws only the figures drawn there."""
    return [str(PACKAGE_DIR / p) for p in paths.figure_code(wildcards.label)]


FIT_CODE = [str(PACKAGE_DIR / p) for p in paths.FIT_CODE]


def figure_files():
    return [paths.figure(label, ext) for label in FIGURES for ext in paths.FIGURE_EXTENSIONS]


def run_cores():
    """The run's --cores, or 0 under a cluster executor (the SLURM profile), which defines no core total."""
    from snakemake.exceptions import WorkflowError

    try:
        return workflow.cores
    except WorkflowError:
        return 0


def sweep_exec_args():
    """The sweep CLI's execution options from config.dask."""
    dask = config["dask"]
    if dask.get("slurm_jobs"):
        options = " ".join(f"--slurm-option {k}={v}" for k, v in (dask.get("slurm_options") or {}).items())
        return f"--slurm {int(dask['slurm_jobs'])} {options}".strip()
    if dask.get("scheduler") == "threads":
        return "--scheduler threads --workers {threads}"
    if dask.get("scheduler"):
        return f"--scheduler {dask['scheduler']}"
    return "--workers {threads}"


#: A sweep estimated below this many core-seconds runs on one thread (docs/workflow.md), so that the other core
#: runs another job: a sweep's threads share one GIL (zarr's writes, the settle monitor, the reduction), and
#: a 2-thread cube job kept only 1.0-1.4 cores busy. Measured side by side on the quick profile (2026-12-20,
#: 2 cores, 26 cubes all below 50 core-s): 4 min 42 s with every sweep on one thread, two jobs side by side
#: for 274 of its 279 s, against 5 min 49 s with 2 threads a sweep, one job running most of the time; the
#: cubes were bit for bit the same. A long sweep (the paper profile's, 100-2000 core-s) keeps its threads:
#: at the end of a run it may be the only job left.
SMALL_SWEEP_CORE_SECONDS = 120.0


def sweep_threads(wildcards):
    """A sweep job's snakemake threads: dask.workers, but no more than the sweep can keep busy (its points,
    or its continuation chains) when the points run in the job itself, and one for a small sweep, so that
    the other core goes to another job. A client of a scheduler or of SLURM workers keeps dask.workers."""
    dask = config["dask"]
    if dask.get("slurm_jobs") or dask.get("scheduler") not in (None, "threads", "synchronous"):
        return dask["workers"]
    if core_seconds(wildcards.sweep) < SMALL_SWEEP_CORE_SECONDS:
        return 1
    return max(1, min(dask["workers"], PLANS[wildcards.sweep]["parallel"]))
