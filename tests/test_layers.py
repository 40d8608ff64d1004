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
