"""Session set-up shared by every test file."""

from __future__ import annotations


def pytest_configure(config) -> None:
    """Under pytest-xdist (pyproject's ``-n 2``), compile the kernel once in the controller before the
    workers start, so that on a cold numba cache (every CI run) two workers never compile and write the
    same ``cache=True`` functions at the same moment (the race foilsweep.sweep.points.warm_up avoids for
    a sweep's workers, numba #4807); the workers then load it from the cache. A no-op in the workers and
    in a single-process run (``-n 0``), which compiles on first use as before."""
    if hasattr(config, "workerinput") or not getattr(config.option, "numprocesses", None):
        return
    from foilsweep.simulate import simulate

    # every kernel entry point a sweep reaches (one compiled signature: the base, the leading edge and the
    # friction law are run-time values)
    simulate(A=0.05, B=1.0, mu_t=1.0, base="free", periods=0.25, n=8, steps_per_period=16)
