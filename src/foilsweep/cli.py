"""The ``foilsweep`` command: ``sweep CONFIG.yaml`` runs or resumes a sweep, ``show CUBE`` summarises one."""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Sequence

__all__ = ["main"]

EXIT_OK, EXIT_FAILED_POINTS, EXIT_BAD_INPUT = 0, 1, 2


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="foilsweep", description=__doc__.split(":", 1)[0] + ".")
    sub = parser.add_subparsers(dest="command", required=True)

    sweep = sub.add_parser(
        "sweep",
        help="run or resume a sweep from a YAML config",
        description="Run a sweep into a zarr cube; re-running the same config resumes it.",
    )
    sweep.add_argument("config", help="the sweep's YAML config")
    sweep.add_argument("--out", help="cube directory (default results/cubes/<name>.zarr)")
    sweep.add_argument(
        "--workers", type=int, help="worker processes of the local dask cluster (default: all cores)"
    )
    sweep.add_argument(
        "--scheduler",
        help="address of a running dask scheduler (tcp://host:8786), or 'synchronous' to run in this process",
    )
    sweep.add_argument(
        "--slurm",
        type=int,
        metavar="JOBS",
        help="run on SLURM through dask-jobqueue with JOBS single-core worker jobs",
    )
    sweep.add_argument(
        "--slurm-option",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="a dask_jobqueue.SLURMCluster option (queue=short, account=x, walltime=02:00:00)",
    )
    sweep.add_argument("--overwrite", action="store_true", help="replace a cube made from another config")
    sweep.add_argument("--retry-failed", action="store_true", help="run the cube's failed points again")
    sweep.add_argument("--strict", action="store_true", help="exit with status 1 if any point failed")
    sweep.add_argument("--dry-run", action="store_true", help="print the grid size and estimated cost only")
    sweep.add_argument(
        "--no-measure",
        action="store_true",
        help="with --dry-run: estimate from the cost model only, without timing one period",
    )
    sweep.add_argument("--no-progress", action="store_true", help="no progress line or summary")
    # Test and benchmark hook only (see foilsweep.sweep.standin): a module:function point function.
    sweep.add_argument("--point-function", help=argparse.SUPPRESS)

    show = sub.add_parser("show", help="summarise a cube: dims, status counts, provenance")
    show.add_argument("cube", help="the cube's zarr directory")

    validate = sub.add_parser("validate", help="check sweep configs and list every problem")
    validate.add_argument("configs", nargs="+", help="YAML configs")
    return parser


def _load_hook(spec: str):
    module, _, name = spec.partition(":")
    if not name:
        raise ValueError(f"--point-function must be module:function, got {spec!r}")
    return getattr(importlib.import_module(module), name)


def _slurm_options(pairs: list[str]) -> dict:
    import yaml

    options = {}
    for pair in pairs:
        key, sep, value = pair.partition("=")
        if not sep or not key:
            raise ValueError(f"--slurm-option must be KEY=VALUE, got {pair!r}")
        options[key.strip()] = yaml.safe_load(value)
    return options


def _run_on_slurm(args, run_options: dict) -> None:
    from dask.distributed import Client

    from foilsweep.sweep import run_sweep
    from foilsweep.sweep.slurm import slurm_cluster

    cluster = slurm_cluster(jobs=args.slurm, **_slurm_options(args.slurm_option))
    try:
        with Client(cluster) as client:
            run_sweep(args.config, client=client, **run_options)
    finally:
        cluster.close()


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``foilsweep``: the exit status is 0 ok, 1 failed points (--strict), 2 bad input."""
    args = _parser().parse_args(argv)
    from foilsweep import sweep

    try:
        if args.command == "show":
            print(sweep.describe_cube(args.cube))
            return EXIT_OK
        if args.command == "validate":
            bad = 0
            for path in args.configs:
                try:
                    sweep.load_config(path)
                    print(f"{path}: ok")
                except sweep.ConfigError as exc:
                    bad += 1
                    print(exc, file=sys.stderr)
            return EXIT_BAD_INPUT if bad else EXIT_OK
        if args.dry_run:
            from foilsweep.sweep.run import describe_plan

            plan = sweep.plan_sweep(
                args.config, out=args.out, workers=args.workers, measure=not args.no_measure
            )
            print(describe_plan(plan))
            return EXIT_OK
        run_options = {
            "out": args.out,
            "overwrite": args.overwrite,
            "strict": args.strict,
            "progress": not args.no_progress,
            "retry_failed": args.retry_failed,
            "point_function": _load_hook(args.point_function) if args.point_function else None,
        }
        if args.slurm:
            sweep.load_config(args.config)  # refuse a bad config before submitting any job
            _run_on_slurm(args, run_options)
        else:
            sweep.run_sweep(args.config, workers=args.workers, scheduler=args.scheduler, **run_options)
        return EXIT_OK
    except sweep.FailedPointsError as exc:
        print(f"foilsweep: {exc}", file=sys.stderr)
        return EXIT_FAILED_POINTS
    except (sweep.ConfigError, sweep.SweepError, OSError, ValueError) as exc:
        print(f"foilsweep: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        print("foilsweep: interrupted; run the same command again to resume", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
