"""A sweep's grid: the cube's dimensions and coordinates, and its points in the order they must run."""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .. import parameters

__all__ = ["Chains", "Grid", "Point", "axis_values", "expand_grid", "reorder_grid", "swept"]


def swept() -> tuple[str, ...]:
    """The parameters a grid can sweep (its axes), in declaration order: A, B, mu_t, mu_f, ..."""
    return tuple(p.name for p in parameters.placed("grid"))


@dataclass(frozen=True)
class Point:
    """One simulation of a sweep: its position in the cube and its parameters."""

    index: tuple[int, ...]  # position along the cube's dims, in Grid.dims order
    A: float
    B: float
    mu_t: float
    mu_f: float
    branch: str | None = None
    #: values of the grid's other axes (parameters declared after these four), as (name, value) pairs
    others: tuple[tuple[str, float], ...] = ()

    @property
    def parameters(self) -> dict[str, float]:
        return {"A": self.A, "B": self.B, "mu_t": self.mu_t, "mu_f": self.mu_f, **dict(self.others)}

    def label(self) -> str:
        text = ", ".join(f"{k}={v:.6g}" for k, v in self.parameters.items())
        return f"{text} ({self.branch})" if self.branch else text


_FOUR = ("A", "B", "mu_t", "mu_f")


class Chains(Sequence):
    """The chains of a grid, made on demand: a grid of a million points costs nothing until iterated.

    Chain ``j`` of a plain grid is the point at flat index ``j`` (C order over the dims); of a
    continuation grid, branch ``j // m`` and the ``j % m``-th combination (C order) of the other axes,
    with ``m`` the number of those combinations.
    """

    def __init__(self, grid: Grid, continuation: dict | None):
        self.grid = grid
        self.swept = tuple(d for d in grid.dims if d != "branch")
        self.shape = tuple(len(grid.coords[d]) for d in self.swept)
        self.continuation = continuation
        if continuation:
            self.axis = self.swept.index(continuation["axis"])
            self.others = [d for d in range(len(self.swept)) if d != self.axis]
            self.rest_shape = tuple(self.shape[d] for d in self.others)
            self.per_branch = int(np.prod(self.rest_shape))
            self.order = np.argsort(grid.coords[self.swept[self.axis]], kind="stable")
            self.branches = list(continuation["directions"])
        self._values = {d: [float(v) for v in grid.coords[d]] for d in self.swept}

    def __len__(self) -> int:
        if not self.continuation:
            return int(np.prod(self.shape))
        return len(self.branches) * self.per_branch

    def _point(self, branch_index, branch, idx) -> Point:
        values = {d: self._values[d][i] for d, i in zip(self.swept, idx, strict=True)}
        mu_f = values["mu_t"] if self.grid.mu_f_same else values["mu_f"]
        index = ((branch_index,) if self.continuation else ()) + tuple(int(i) for i in idx)
        others = tuple((d, v) for d, v in values.items() if d not in _FOUR)
        return Point(index, values["A"], values["B"], values["mu_t"], mu_f, branch, others)

    def __getitem__(self, j):
        if isinstance(j, slice):
            return [self[i] for i in range(*j.indices(len(self)))]
        j = _position(j, len(self))
        if not self.continuation:
            return [self._point(0, None, np.unravel_index(j, self.shape))]
        b, r = divmod(j, self.per_branch)
        branch = self.branches[b]
        rest = np.unravel_index(r, self.rest_shape) if self.rest_shape else ()
        order = self.order[::-1] if branch == "backward" else self.order
        chain = []
        for i in order:
            idx = [0] * len(self.swept)
            idx[self.axis] = int(i)
            for d, k in zip(self.others, rest, strict=True):
                idx[d] = int(k)
            chain.append(self._point(b, branch, idx))
        return chain

    def __iter__(self) -> Iterator[list[Point]]:
        for j in range(len(self)):
            yield self[j]


def _position(i: int, size: int) -> int:
    """A sequence index (negative counts from the end) as a position in [0, size), else IndexError."""
    j = i + size if i < 0 else i
    if not 0 <= j < size:
        raise IndexError(i)
    return j


class _Points(Sequence):
    def __init__(self, chains: Chains):
        self.chains = chains
        self.per_chain = len(chains[0]) if len(chains) else 0

    def __len__(self) -> int:
        return len(self.chains) * self.per_chain

    def __getitem__(self, i):
        if isinstance(i, slice):
            return [self[k] for k in range(*i.indices(len(self)))]
        c, k = divmod(_position(i, len(self)), self.per_chain)
        return self.chains[c][k]

    def __iter__(self):
        for chain in self.chains:
            yield from chain


@dataclass
class Grid:
    """The expanded grid of a normalised config.

    ``dims`` are the cube's swept dimensions in order (``branch`` first for continuation sweeps, then
    ``A, B, mu_t``, ``mu_f`` unless ``mu_f: same``, then any other declared axis the config gives);
    ``coords`` their values. ``chains`` lists the
    simulations in the order they must run: one single-point chain per grid point, or for a continuation
    sweep one chain per branch and combination of the other axes, each point starting from the previous
    point's final state. It is a lazy sequence (:class:`Chains`): the points of a large grid are made only
    as they are visited, so planning and the template cost no more for a million points than for ten.
    """

    dims: tuple[str, ...]
    coords: dict[str, np.ndarray]
    mu_f_same: bool
    chains: Sequence[list[Point]] = field(default_factory=list)

    @property
    def shape(self) -> tuple[int, ...]:
        return tuple(len(self.coords[d]) for d in self.dims)

    @property
    def size(self) -> int:
        return int(np.prod(self.shape, dtype=np.int64))

    @property
    def single(self) -> bool:
        """Whether every chain is one point (no continuation): chain j is then flat index j."""
        return not isinstance(self.chains, Chains) or not self.chains.continuation

    @property
    def points(self) -> Sequence[Point]:
        return (
            _Points(self.chains) if isinstance(self.chains, Chains) else [p for c in self.chains for p in c]
        )


def axis_values(spec: Any) -> np.ndarray:
    """The values of one grid axis, sorted ascending: a list, a {start, stop, num, spacing} range (a
    descending range too), or one number. Sorted so that label slices (``cube.sel(A=slice(0.1, 0.2))``)
    select what they say; the order a list was typed in means nothing to the cube."""
    return np.sort(_axis_values(spec))


def _axis_values(spec: Any) -> np.ndarray:
    if isinstance(spec, (int, float)) and not isinstance(spec, bool):
        return np.array([float(spec)])
    if isinstance(spec, dict):
        start, stop, num = float(spec["start"]), float(spec["stop"]), int(spec["num"])
        if num == 1:
            return np.array([start])
        if spec.get("spacing", "linear") == "log":
            return np.geomspace(start, stop, num)
        return np.linspace(start, stop, num)
    return np.asarray(spec, dtype=float)


def expand_grid(config: dict) -> Grid:
    """Expand a config's grid into the cube's dims, coordinates and the ordered chains of points.

    Accepts a raw or normalised config (a raw one is normalised first). Axis values are sorted ascending.
    A continuation sweep runs along ``continuation.axis`` in increasing order on the ``forward`` branch and
    decreasing on ``backward``. The chains are made lazily (see :class:`Grid`).
    """
    if "store" not in config or "numerics" not in config:
        from .config import normalize_config

        config = normalize_config(config)
    grid = config["grid"]
    same = grid.get("mu_f", "same") == "same"
    coords = {}
    for p in parameters.placed("grid"):
        # A parameter with a default is an axis only when the config gives one, so older cubes stay as
        # they are; mu_f: same is a coordinate along mu_t, not an axis.
        spec = grid.get(p.name)
        if (spec is not None and spec != "same") or p.in_config_required:
            coords[p.name] = axis_values(spec)
    continuation = config.get("continuation")
    dims = (("branch",) if continuation else ()) + tuple(coords)
    if continuation:
        coords = {"branch": np.array(list(continuation["directions"]), dtype=object), **coords}
    out = Grid(dims=dims, coords=coords, mu_f_same=same)
    out.chains = Chains(out, continuation)
    return out


def reorder_grid(grid: Grid, stored: dict[str, np.ndarray], continuation: dict | None) -> Grid:
    """The grid with each axis in the order a cube stores it. A cube written before axes were sorted holds
    them as the config listed them; its points must be written where its coordinates say."""
    coords = dict(grid.coords)
    for d, values in stored.items():
        if d in coords and d != "branch" and sorted(values.tolist()) == coords[d].tolist():
            coords[d] = np.asarray(values, dtype=float)
    out = Grid(dims=grid.dims, coords=coords, mu_f_same=grid.mu_f_same)
    out.chains = Chains(out, continuation)
    return out
