"""A temporary, instrumented copy of this checkout's ``src/`` for the benchmarks that measure inside the
compiled kernel (broyden_staleness.py, step_budget.py): nothing of it is on main's path.

Each patch is an exact text replacement asserted to apply once, so a changed kernel stops the benchmark
instead of being measured wrongly.
"""

from __future__ import annotations

import shutil
from pathlib import Path

SRC = Path(__file__).resolve().parents[1] / "src"


def instrumented_copy(tmp: Path, patches: dict[str, list[tuple[str, str]]]) -> Path:
    """Copy ``src/`` to ``tmp / "src"`` and apply ``patches`` ({path under src/: [(old, new), ...]});
    returns the copy's root, for PYTHONPATH. SystemExit naming the file when a patch does not apply."""
    root = Path(tmp) / "src"
    shutil.copytree(SRC, root, ignore=shutil.ignore_patterns("__pycache__"))
    for relative, replacements in patches.items():
        path = root / relative
        text = path.read_text()
        for old, new in replacements:
            if text.count(old) != 1:
                looked = old[:60]
                raise SystemExit(f"the kernel changed: cannot instrument {path.name} (looked for {looked!r})")
            text = text.replace(old, new)
        path.write_text(text)
    return root
