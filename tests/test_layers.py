"""The layer picture of DESIGN.md holds in the code: every import inside foilsweep points down or sideways
within a layer, never up (read from the source with ast, function-level imports included)."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / "src" / "foilsweep"

# lowest first; a module may import its own layer and those below. sweep and figures are siblings above
# analysis: neither may import the other.
LAYERS = {
    "kernel": 0,
    "errors": 0,
    "metadata": 0,
    "parameters": 0,
    "numerics": 0,
    "resources": 0,
    "linear": 0,
    "restart": 1,
    "settle": 1,
    "dynamics": 1,
    "simulate": 1,
    "analysis": 2,
    "sweep": 3,
    "figures": 3,
    "cli": 4,
}


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(SRC.parent).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def _imports(path: Path, name: str | None = None) -> list[tuple[int, str]]:
    """(line, imported foilsweep module) for every import in the file of module ``name`` (default: from its
    path); ``from foilsweep import x`` counts as importing ``foilsweep.x``."""
    name = name or _module_name(path)
    package = name if path.name == "__init__.py" else name.rsplit(".", 1)[0]
    out = []
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            out += [(node.lineno, a.name) for a in node.names if a.name.split(".")[0] == "foilsweep"]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[: len(base) - (node.level - 1)]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            if target.split(".")[0] != "foilsweep":
                continue
            if target == "foilsweep":  # from foilsweep import simulate, analysis, ...
                out += [(node.lineno, f"foilsweep.{a.name}") for a in node.names]
            else:
                out.append((node.lineno, target))
    return out


def _layer(module: str) -> tuple[str, int] | None:
    parts = module.split(".")
    if len(parts) < 2:
        return None
    top = parts[1]
    return (top, LAYERS[top]) if top in LAYERS else None


FILES = sorted(p for p in SRC.rglob("*.py") if p.name != "__init__.py" or p.parent != SRC)


def test_every_module_has_a_layer():
    tops = {p.relative_to(SRC).parts[0].removesuffix(".py") for p in FILES}
    assert tops <= set(LAYERS), f"modules without a layer in this test: {sorted(tops - set(LAYERS))}"


def _violations(module: str, imports: list[tuple[int, str]]) -> list[str]:
    here = _layer(module)
    wrong = []
    for line, target in imports:
        if target == "foilsweep" or (target.startswith("foilsweep.") and target.split(".")[1] not in LAYERS):
            wrong.append(f"line {line}: imports the package root's name {target!r}")
            continue
        there = _layer(target)
        if there is None:
            continue
        sibling = there[1] == here[1] and there[0] != here[0] and here[1] == LAYERS["sweep"]
        if there[1] > here[1] or sibling:
            wrong.append(f"line {line}: {here[0]} (layer {here[1]}) imports {target} (layer {there[1]})")
    return wrong


@pytest.mark.parametrize("path", FILES, ids=lambda p: str(p.relative_to(SRC)))
def test_no_import_points_up(path):
    wrong = _violations(_module_name(path), _imports(path))
    assert not wrong, "\n".join(wrong)


def test_the_checker_sees_upward_and_sideways_imports(tmp_path):
    probe = tmp_path / "probe.py"
    probe.write_text(
        "import numpy\nfrom . import _residual\n\ndef f():\n    from ..sweep import run\n"
        "    from foilsweep import figures\n    from foilsweep import __version__\n"
    )
    found = _imports(probe, "foilsweep.kernel._probe")
    assert [t for _, t in found] == [
        "foilsweep.kernel",
        "foilsweep.sweep",
        "foilsweep.figures",
        "foilsweep.__version__",
    ]
    wrong = _violations("foilsweep.kernel._probe", found)
    assert len(wrong) == 3 and "package root" in wrong[2]
    assert _violations("foilsweep.figures.fixed", [(1, "foilsweep.sweep.cube")])  # siblings
    assert not _violations("foilsweep.figures.fixed", [(1, "foilsweep.analysis.cubes")])


# What each kind of workflow job imports before it does anything (workflows/scripts/figure.py, fit.py and
# `foilsweep sweep`), and the scipy subpackages that only some functions need: each costs most of a second
# of every job's start-up, so they are imported inside those functions (linear's brentq, the scaling fits'
# t quantile, resonance_peaks' find_peaks, interpolation off the saved times).
JOB_IMPORTS = {
    "figure or fit job": "import foilsweep; from foilsweep import figures, analysis; import foilsweep.sweep",
    "sweep job": "import foilsweep.cli, foilsweep.sweep.run, foilsweep.sweep.reduce, foilsweep.analysis",
}
DEFERRED = ("scipy.stats", "scipy.optimize", "scipy.signal", "scipy.interpolate")


@pytest.mark.parametrize("job", sorted(JOB_IMPORTS))
def test_a_jobs_start_up_imports_no_scipy_subpackage_it_may_not_need(job):
    import json
    import subprocess
    import sys

    code = f"{JOB_IMPORTS[job]}; import json, sys; print(json.dumps(sorted(sys.modules)))"
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stderr[-2000:]
    loaded = set(json.loads(result.stdout.splitlines()[-1]))
    assert "foilsweep.analysis.scaling" in loaded and "foilsweep.linear" in loaded  # the importers are there
    imported = sorted(loaded & set(DEFERRED))
    assert not imported, f"{job} imports {imported} at start-up"


def test_the_deferred_imports_still_work():
    # each function whose scipy import moved inside it, called once (their results are tested elsewhere)
    import numpy as np
    import xarray as xr

    from foilsweep import linear
    from foilsweep.analysis import fit_power_law, values_at
    from foilsweep.analysis.vibration import resonance_peaks

    assert abs(linear.omega(1)[0] - 1.8751040687) < 1e-9  # the clamped-free beam's first root
    x = np.array([1.0, 2.0, 4.0, 8.0])
    low, high = fit_power_law(x, 3 * x**0.25 * (1 + 0.01 * np.array([1, -1, 1, -1]))).interval
    assert low < 0.25 < high
    peaks = resonance_peaks(np.linspace(1, 10, 50), np.exp(-((np.linspace(1, 10, 50) - 4) ** 2)), log=False)
    assert abs(peaks.B[0] - 4) < 0.2
    t = np.linspace(0, 1, 11)
    da = xr.DataArray(t**2, coords={"t": t}, dims="t")
    assert abs(values_at(da, [0.55])[0] - 0.3025) < 1e-3  # between two saved times: interpolated
