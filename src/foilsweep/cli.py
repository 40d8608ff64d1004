"""The ``foilsweep`` command: ``sweep CONFIG.yaml`` runs or resumes a sweep, ``show CUBE`` summarises one."""

from __future__ import annotations

import argparse
import importlib
import math
import os
import sys
from collections.abc import Sequence

__all__ = ["main"]

#: exit codes (docs/sweeps.md): distinct, so a script can tell them apart
EXIT_OK = 0
EXIT_FAILED_POINTS = 1  # --strict and the cube holds failed points
EXIT_BAD_INPUT = 2  # invalid config or arguments, a refused cube, a sweep too large to fit
EXIT_DAMAGED = 3  # verify found damage, or a cube whose coordinates or metadata are damaged
EXIT_LOCKED = 4  # another run holds the cube
EXIT_INTERNAL = 70  # an unexpected error (a bug, out of memory): one line, see FOILSWEEP_TRACEBACK=1
EXIT_INTERRUPTED = 130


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
        "--workers",
        type=int,
        help="worker processes of the local dask cluster, or threads with --scheduler threads "
        "(default: all cores)",
    )
    sweep.add_argument(
        "--scheduler",
        help="address of a running dask scheduler (tcp://host:8786); 'threads' to run the points on "
        "--workers threads of this process (no cluster to start); 'synchronous' to run them one by one here",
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
    sweep.add_argument(
        "--slurm-start-timeout",
        type=float,
        default=600.0,
        metavar="SECONDS",
        help="with --slurm: give up and cancel the jobs when no worker has started by then (default 600)",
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
    sweep.add_argument(
        "--progress-every",
        type=_positive_seconds,
        default=10.0,  # foilsweep.sweep.progress.EVERY, written out: importing foilsweep.sweep here is slow
        metavar="SECONDS",
        help="where stderr is not a terminal (a log), print the progress line at most every SECONDS "
        "(default 10; the workflow's cube jobs: 60)",
    )
    sweep.add_argument(
        "--summary",
        action="store_true",
        help="with --no-progress: still print the closing summary (counts, predicted vs measured cost)",
    )
    # Test and benchmark hook only (see foilsweep.sweep.standin): a module:function point function.
    sweep.add_argument("--point-function", help=argparse.SUPPRESS)

    show = sub.add_parser("show", help="summarise a cube: dims, status counts, provenance")
    show.add_argument("cube", help="the cube's zarr directory")
    show.add_argument("--verify", action="store_true", help="also read every chunk (as `foilsweep verify`)")

    verify = sub.add_parser(
        "verify",
        help="read every chunk of a cube and name each damaged point and file (exit 3 if any)",
        description="Read every chunk (checking crc32c checksums) and name each damaged point and file; "
        "resuming the sweep recomputes the damaged points.",
    )
    verify.add_argument("cube", help="the cube's zarr directory")

    validate = sub.add_parser("validate", help="check sweep configs and list every problem")
    validate.add_argument("configs", nargs="+", help="YAML configs")
    return parser


def _positive_seconds(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a number of seconds, got {text!r}") from None
    if not 0 < value < math.inf:
        raise argparse.ArgumentTypeError(f"must be a positive number of seconds, got {text!r}")
    return value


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


def _executor(args):
    """Where ``foilsweep sweep`` runs its points: SLURM jobs (--slurm), a scheduler, or local workers."""
    from foilsweep.sweep.executor import Executor, SlurmJobs

    slurm = None
    if args.slurm:
        slurm = SlurmJobs(args.slurm, _slurm_options(args.slurm_option), args.slurm_start_timeout)
    return Executor(workers=args.workers, scheduler=args.scheduler, slurm=slurm)


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``foilsweep``: the exit status is 0 ok, 1 failed points (--strict), 2 bad input,
    3 damaged cube, 4 cube locked by another run, 70 internal error, 130 interrupted."""
    args = _parser().parse_args(argv)
    from foilsweep import sweep

    try:
        if args.command in ("show", "verify"):
            if args.command == "show":
                print(sweep.describe_cube(args.cube))
                if not args.verify:
                    return EXIT_OK
            report = sweep.verify_cube(args.cube)
            print(report.describe())
            return EXIT_OK if report.ok else EXIT_DAMAGED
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
                args.config,
                out=args.out,
                workers=args.workers,
                measure=not args.no_measure,
                overwrite=args.overwrite,
                retry_failed=args.retry_failed,
            )
            print(describe_plan(plan))
            if plan.get("fits"):
                print(f"  refused: {plan['fits']}")
                return EXIT_BAD_INPUT
            return EXIT_OK
        sweep.run_sweep(
            args.config,
            out=args.out,
            overwrite=args.overwrite,
            strict=args.strict,
            progress=not args.no_progress,
            summary=True if args.summary else None,
            progress_every=args.progress_every,
            retry_failed=args.retry_failed,
            point_function=_load_hook(args.point_function) if args.point_function else None,
            executor=_executor(args),
        )
        return EXIT_OK
    except sweep.FailedPointsError as exc:
        print(f"foilsweep: {exc}", file=sys.stderr)
        return EXIT_FAILED_POINTS
    except sweep.CubeLockedError as exc:
        print(f"foilsweep: {exc}", file=sys.stderr)
        return EXIT_LOCKED
    except sweep.CubeDamagedError as exc:
        print(f"foilsweep: {exc}", file=sys.stderr)
        return EXIT_DAMAGED
    except (sweep.ConfigError, sweep.SweepError, OSError, ValueError) as exc:
        print(f"foilsweep: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        print("foilsweep: interrupted; run the same command again to resume", file=sys.stderr)
        return EXIT_INTERRUPTED
    except Exception as exc:  # noqa: BLE001 - anything else is a bug or the machine: one line, own code
        if os.environ.get("FOILSWEEP_TRACEBACK") == "1":
            raise
        text = " ".join(str(exc).split())[:300] or "(no message)"
        print(
            f"foilsweep: internal error: {type(exc).__name__}: {text} "
            "(FOILSWEEP_TRACEBACK=1 shows the traceback; please report it)",
            file=sys.stderr,
        )
        return EXIT_INTERNAL


if __name__ == "__main__":
    sys.exit(main())
