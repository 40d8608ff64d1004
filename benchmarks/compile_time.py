"""The kernel's compile time from an empty numba cache, per function, and the cache's load time after it.

A fresh clone (CI, a new user's first ``snakemake``, a cluster node with its own cache directory) compiles
the kernel before its first point: in the quick profile the first two cube jobs each do it, side by side.
Every run here is a fresh process with ``NUMBA_CACHE_DIR`` pointed at a new temporary directory (so no
cache, whatever the source tree's ``__pycache__`` holds), timing the first ``simulate`` of a short fixed-base
run (the free base compiles nothing more: ``free`` is a runtime argument) and then, in another fresh
process on the now warm cache, the same call (the cache load every later job pays).

Per function it prints the compile time *excluding* the functions it calls (numba's ``numba:compile``
events, nested), largest first, for the first of the ``--repeat`` runs; the totals are the median.

Usage: ``python benchmarks/compile_time.py [--repeat 3] [--top 15]`` (with ``PYTHONPATH`` pointing at
another ``src`` to measure that tree).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile

CHILD = r"""
import json, sys, time
from numba.core import event
import foilsweep

recorder = event.RecordingListener()
event.register("numba:compile", recorder)
t0 = time.perf_counter()
foilsweep.simulate(A=0.1, B=1.0, mu_t=1.0, mu_f=1.0, base="fixed", n=16, steps_per_period=50, periods=0.2)
total = time.perf_counter() - t0
stack, own = [], {}
for ts, ev in recorder.buffer:
    func = ev.data["dispatcher"].py_func
    name = func.__module__.rsplit(".", 1)[-1] + "." + func.__qualname__.split(".")[0]
    if ev.is_start:
        stack.append([name, ts, 0.0])
    else:
        name, start, children = stack.pop()
        own[name] = own.get(name, 0.0) + (ts - start) - children
        if stack:
            stack[-1][2] += ts - start
json.dump({"total": total, "own": own, "file": foilsweep.__file__}, sys.stdout)
"""


def _child(cache: str) -> dict:
    env = dict(os.environ, NUMBA_CACHE_DIR=cache)
    done = subprocess.run([sys.executable, "-c", CHILD], env=env, capture_output=True, text=True, check=True)
    return json.loads(done.stdout)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--top", type=int, default=15)
    args = parser.parse_args()
    cold, warm, first = [], [], None
    for _ in range(args.repeat):
        with tempfile.TemporaryDirectory(prefix="numba-cache-") as cache:
            run = _child(cache)
            cold.append(run["total"])
            first = first or run
            warm.append(_child(cache)["total"])
    print(f"foilsweep from {first['file']}; load average {os.getloadavg()[0]:.2f}")
    print(f"first simulate, empty cache: median {statistics.median(cold):.1f} s "
          f"(runs {', '.join(f'{t:.1f}' for t in cold)})")  # fmt: skip
    print(f"first simulate, warm cache:  median {statistics.median(warm):.2f} s "
          f"(runs {', '.join(f'{t:.2f}' for t in warm)})")  # fmt: skip
    own = sorted(first["own"].items(), key=lambda kv: -kv[1])
    print(f"\ncompile time excluding callees, first run ({sum(first['own'].values()):.1f} s in all):")
    for name, seconds in own[: args.top]:
        print(f"  {seconds:6.2f} s  {name}")
    rest = sum(s for _, s in own[args.top :])
    print(f"  {rest:6.2f} s  the other {max(0, len(own) - args.top)} functions")


if __name__ == "__main__":
    main()
