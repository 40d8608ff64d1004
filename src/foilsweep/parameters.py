"""The one declaration of every parameter of a trajectory, and the checks every layer reads from it.

Each :class:`Parameter` says its name, type, default, bounds, meaning, units and where a sweep config holds
it (a ``grid`` axis, a ``top``-level key or a key of ``numerics``). ``simulate`` checks its arguments with
:func:`check_arguments`; the sweep validator, the config's JSON schema (``foilsweep.sweep.config_schema``)
and the parameter tables of README.md and docs/sweeps.md (:func:`update_tables`) are made from the same
declaration. A new parameter is one line of :data:`PARAMETERS` (plus its use in ``simulate`` and the
kernel).
"""

from __future__ import annotations

import math
import numbers
import re
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from typing import Any

__all__ = [
    "MIN_N",
    "PARAMETERS",
    "Parameter",
    "check_arguments",
    "check_value",
    "declared",
    "default_save_every",
    "numerics_problems",
    "run_steps",
    "update_tables",
]

#: the fewest arclength intervals the kernel accepts (its stencils need a few interior nodes)
MIN_N = 8


def default_save_every(steps_per_period: int) -> int:
    """Largest divisor of ``steps_per_period`` not above steps_per_period/50 (about 50 saves a period)."""
    target = max(1, steps_per_period // 50)
    return max(d for d in range(1, target + 1) if steps_per_period % d == 0)


@dataclass(frozen=True)
class Parameter:
    """One parameter of ``simulate`` and of a sweep config.

    ``default`` None means required (``same_as``: equal to that parameter; ``default_rule``: computed
    from the values checked before it). Bounds are inclusive unless ``exclusive_*``. On a restart a
    ``grid`` parameter left None takes the restart's value (a changed one makes a continuation step),
    ``restart="match"`` ones are fixed by the restart, the others are per call. ``protocol`` parameters say
    how long a run is and what it keeps rather than what is simulated. ``config_type`` narrows ``type``
    in a config (periods are whole there); ``required`` says a config must give it even though
    ``simulate`` has a default. ``since_older`` marks a ``restart="match"`` parameter added after restart
    states were first written: a state without it is read as having the default.
    """

    name: str
    type: type
    default: Any
    where: str
    meaning: str
    minimum: float | None = None
    exclusive_minimum: bool = False
    maximum: float | None = None
    exclusive_maximum: bool = False
    choices: tuple[str, ...] = ()
    units: str = "1"
    restart: str = ""
    same_as: str | None = None
    default_rule: Callable[[dict], Any] | None = None
    default_text: str | None = None
    required: bool = False
    config_type: type | None = None
    protocol: bool = False
    since_older: bool = False

    def __post_init__(self):
        if self.where not in ("grid", "top", "numerics"):
            raise ValueError(f"{self.name}: where must be grid, top or numerics, got {self.where!r}")

    @property
    def on_restart(self) -> str:
        """``inherit`` (None takes the restart's value), ``match`` (must equal it) or ``""`` (per call)."""
        return "inherit" if self.where == "grid" else self.restart

    @property
    def config_key(self) -> str:
        """The key path of the parameter in a sweep config."""
        return self.name if self.where == "top" else f"{self.where}.{self.name}"

    @property
    def in_config_required(self) -> bool:
        """Whether a sweep config must give it."""
        return self.required or (self.default is None and self.same_as is None and self.default_rule is None)

    def integer_bounds(self) -> tuple[int | None, int | None]:
        """Inclusive integer bounds (an integer above 0 is one of at least 1)."""
        low = self.minimum
        if low is not None and self.exclusive_minimum:
            low = math.floor(low) + 1
        high = self.maximum
        if high is not None and self.exclusive_maximum:
            high = math.ceil(high) - 1
        return (None if low is None else int(low)), (None if high is None else int(high))

    def outside(self, value: float) -> str | None:
        """The bound a finite number breaks, in words (``"greater than 0"``), or None if within bounds."""
        if self.minimum is not None:
            if self.exclusive_minimum and value <= self.minimum:
                return f"greater than {self.minimum:g}"
            if not self.exclusive_minimum and value < self.minimum:
                return f"at least {self.minimum:g}"
        if self.maximum is not None:
            if self.exclusive_maximum and value >= self.maximum:
                return f"less than {self.maximum:g}"
            if not self.exclusive_maximum and value > self.maximum:
                return f"at most {self.maximum:g}"
        return None


#: The declaration. Order matters: simulate checks in this order (a default rule reads the values before
#: it, a rule runs once the values it reads are checked), and the trajectory's attributes follow it.
# fmt: off
PARAMETERS: tuple[Parameter, ...] = (
    Parameter("A", float, None, "grid", "heave amplitude", minimum=0.0),
    Parameter("B", float, None, "grid", "bending rigidity", minimum=0.0, exclusive_minimum=True),
    Parameter("mu_t", float, None, "grid", "transverse friction coefficient", minimum=0.0),
    Parameter("mu_f", float, None, "grid", "tangential friction coefficient", minimum=0.0, same_as="mu_t"),
    Parameter("pitch", float, 0.0, "grid", "pitching amplitude of a clamped leading edge, theta(0, t) = "
              "pitch sin(2πt + pitch_phase); 0 is the paper's clamp; must be 0 when pinned", units="rad"),
    Parameter("pitch_phase", float, 0.0, "grid", "phase of the pitching ahead of the heave y(0, t) = "
              "A sin 2πt", units="rad"),
    Parameter("base", str, "fixed", "top", "`fixed`: X0 = 0; `free`: X0 from zero horizontal force at the "
              "leading edge, T(0) cos θ(0) + B κ_s(0) sin θ(0) = 0 (locomotion)",
              choices=("fixed", "free"), restart="match", required=True),
    Parameter("leading_edge", str, "clamped", "top", "`clamped`: θ(0, t) = pitch sin(2πt + pitch_phase); "
              "`pinned`: torque-free, κ(0, t) = 0 with θ(0, t) free", choices=("clamped", "pinned"),
              restart="match", since_older=True),
    Parameter("n", int, 64, "numerics", "arclength intervals, nodes s_j = j/n", minimum=MIN_N,
              restart="match"),
    Parameter("steps_per_period", int, 400, "numerics", "time steps per heave period", minimum=1,
              restart="match"),
    Parameter("periods", float, 20, "top", "heave periods to simulate (in a sweep: per point, per "
              "continuation step)", minimum=0.0, exclusive_minimum=True, units="heave periods", required=True,
              config_type=int, protocol=True),
    Parameter("save_every", int, None, "numerics", "keep every k-th step (about 50 a period, whole periods "
              "always saved); must divide `steps_per_period`", minimum=1, protocol=True,
              default_rule=lambda values: default_save_every(values["steps_per_period"]),
              default_text="largest divisor of `steps_per_period` ≤ spp/50"),
    Parameter("friction_eps", float, 1e-3, "numerics", "unit velocity regularised as u/sqrt(|u|² + ε²), "
              "ε = friction_eps · 2πA; 0 is the exact law", minimum=0.0),
    Parameter("tol", float, 1e-3, "numerics", "a step is accepted when the next quasi-Newton correction is "
              "below tol × (distance from the predictor)", minimum=0.0, exclusive_minimum=True),
)
# fmt: on


def declared() -> tuple[Parameter, ...]:
    """The declaration as it stands (looked up at each call, so a test can extend a copy of it)."""
    return PARAMETERS


def by_name(parameters: Iterable[Parameter] | None = None) -> dict[str, Parameter]:
    return {p.name: p for p in (declared() if parameters is None else parameters)}


def placed(where: str, parameters: Iterable[Parameter] | None = None) -> tuple[Parameter, ...]:
    """The parameters a sweep config holds at ``where`` (grid, top or numerics), in declaration order."""
    return tuple(p for p in (declared() if parameters is None else parameters) if p.where == where)


# ------------------------------------------------------------------------------------ simulate's checks


def check_value(parameter: Parameter, value, label: str | None = None):
    """``value`` as the parameter's type, or ValueError naming it (``label`` instead of its name)."""
    name = parameter.name if label is None else label
    if parameter.choices:
        if value not in parameter.choices:
            allowed = " or ".join(repr(c) for c in parameter.choices)
            raise ValueError(f"{name} must be {allowed}, got {value!r}")
        return value
    if parameter.type is int:
        if isinstance(value, bool) or not isinstance(value, numbers.Integral):
            raise ValueError(f"{name} must be an integer, got {value!r}")
        low, high = parameter.integer_bounds()
        if low is not None and value < low:
            raise ValueError(f"{name} must be >= {low}, got {value!r}")
        if high is not None and value > high:
            raise ValueError(f"{name} must be <= {high}, got {value!r}")
        return int(value)
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ValueError(f"{name} must be a real number, got {value!r}")
    value = float(value)
    if not math.isfinite(value):
        raise ValueError(f"{name} must be finite, got {value!r}")
    if parameter.minimum is not None:
        if parameter.exclusive_minimum and value <= parameter.minimum:
            raise ValueError(f"{name} must be > {parameter.minimum:g}, got {value!r}")
        if not parameter.exclusive_minimum and value < parameter.minimum:
            raise ValueError(f"{name} must be >= {parameter.minimum:g}, got {value!r}")
    if parameter.maximum is not None:
        if parameter.exclusive_maximum and value >= parameter.maximum:
            raise ValueError(f"{name} must be < {parameter.maximum:g}, got {value!r}")
        if not parameter.exclusive_maximum and value > parameter.maximum:
            raise ValueError(f"{name} must be <= {parameter.maximum:g}, got {value!r}")
    return value


def run_steps(periods: float, steps_per_period: int) -> int:
    """The run's length in steps; ValueError unless ``periods * steps_per_period`` is whole."""
    nsteps = round(periods * steps_per_period)
    if abs(nsteps - periods * steps_per_period) > 1e-9 * max(1.0, nsteps):
        raise ValueError(
            f"periods * steps_per_period must be a whole number of steps, got {periods} * {steps_per_period}"
        )
    return nsteps


def _check_save_every(values: dict) -> None:
    nsteps = run_steps(values["periods"], values["steps_per_period"])
    for key, message in numerics_problems(
        steps_per_period=values["steps_per_period"], save_every=values["save_every"], nsteps=nsteps
    ):
        raise ValueError(f"{key} {message}")


def _check_pinned_pitch(values: dict) -> None:
    if values["leading_edge"] == "pinned" and values["pitch"] != 0.0:
        raise ValueError(
            f"pitch must be 0 for a pinned leading edge (leading_edge='pinned' is torque-free: its angle is "
            f"not prescribed), got pitch={values['pitch']!r}"
        )


#: Rules over several parameters, each checked as soon as every parameter it reads has been.
RULES: tuple[tuple[tuple[str, ...], Callable[[dict], None]], ...] = (
    (("leading_edge", "pitch"), _check_pinned_pitch),
    (("periods", "steps_per_period"), lambda v: run_steps(v["periods"], v["steps_per_period"]) and None),
    (("periods", "steps_per_period", "save_every"), _check_save_every),
)


def check_arguments(given: dict, parameters: Iterable[Parameter] | None = None) -> dict:
    """simulate()'s arguments checked and with defaults filled in, in declaration order; ValueError naming
    the first bad one. ``given`` maps names to values, None for the default; parameters it does not name
    are left out (with their rules)."""
    out: dict = {}
    for p in declared() if parameters is None else parameters:
        if p.name not in given:
            continue
        value = given[p.name]
        if value is None and p.same_as is not None:
            out[p.name] = out[p.same_as]  # mu_f=None is mu_t, already checked
        else:
            if value is None:
                value = p.default_rule(out) if p.default_rule is not None else p.default
            if value is None:
                raise ValueError(f"{p.name} is required")
            out[p.name] = check_value(p, value)
        for names, rule in RULES:
            if p.name in names and set(names) <= set(out):
                rule(out)
    return out


def numerics_problems(
    n=None, steps_per_period=None, save_every=None, nsteps: int | None = None, prefix: str = ""
) -> list[tuple[str, str]]:
    """Every problem of a set of numerics as ``(argument, message)``; empty if they are valid.

    Arguments left None are not checked. ``nsteps`` (the run's length in steps), when known, bounds
    ``save_every``: a save interval longer than the run would keep only the initial state. ``prefix``
    goes before the names of other arguments a message mentions (the config says ``numerics.``).
    """
    out: list[tuple[str, str]] = []
    if n is not None and (not _is_int(n) or n < MIN_N):
        out.append(("n", f"must be an integer >= {MIN_N}, got {n!r}"))
    spp_ok = _is_int(steps_per_period) and steps_per_period >= 1
    if steps_per_period is not None and not spp_ok:
        out.append(("steps_per_period", f"must be an integer >= 1, got {steps_per_period!r}"))
    if save_every is None:
        return out
    if not _is_int(save_every) or save_every < 1:
        out.append(("save_every", f"must be an integer >= 1, got {save_every!r}"))
    elif spp_ok and steps_per_period % save_every:
        out.append(
            (
                "save_every",
                f"must divide {prefix}steps_per_period ({steps_per_period}) so that whole periods are saved, "
                f"got {save_every}",
            )
        )
    elif nsteps is not None and save_every > nsteps:
        out.append(
            (
                "save_every",
                f"({save_every}) exceeds the run's {nsteps} steps: nothing after t = 0 would be saved",
            )
        )
    return out


def _is_int(value) -> bool:
    return isinstance(value, numbers.Integral) and not isinstance(value, bool)


# ------------------------------------------------------------------------------------------ docs tables

#: the documents whose parameter tables are written from the declaration (paths from the repo root)
DOCUMENTS = ("README.md", "docs/sweeps.md")

#: the header cell that marks each generated table: simulate()'s arguments, a sweep config's keys
_TABLES = {"argument": "simulate", "key": "config"}


def _number(value) -> str:
    return f"{value:g}" if isinstance(value, float) else str(value)


def _bounds(p: Parameter, config: bool, symbol: str = "") -> str:
    """The bounds in the docs' words: ``≥ 8``, ``> 0``, ``in (0, 1)``; with ``symbol`` before them."""
    if p.choices:
        return ""
    kind = p.config_type if config and p.config_type is not None else p.type
    low, high = p.minimum, p.maximum
    low_open, high_open = p.exclusive_minimum, p.exclusive_maximum
    if kind is int:
        low, high = p.integer_bounds()
        low_open = high_open = False
    lead = f"{symbol} " if symbol else ""
    if low is not None and high is not None:
        left, right = "(" if low_open else "[", ")" if high_open else "]"
        return f"{symbol} in {left}{_number(low)}, {_number(high)}{right}".strip()
    if low is not None:
        return f"{lead}{'>' if low_open else '≥'} {_number(low)}"
    if high is not None:
        return f"{lead}{'<' if high_open else '≤'} {_number(high)}"
    return ""


def _simulate_default(p: Parameter) -> str:
    if p.same_as is not None:
        return f"None (= `{p.same_as}`)"
    if p.default_text is not None:
        return p.default_text
    if p.default is None:
        return "required (without `restart`)"
    return f"`{p.default}`" if isinstance(p.default, str) else _number(p.default)


def _type_words(p: Parameter, config: bool) -> str:
    if p.choices:
        return " \\| ".join(f"`{c}`" for c in p.choices)
    kind = p.config_type if config and p.config_type is not None else p.type
    return {int: "integer", float: "number" if config else "real", str: "string"}[kind]


def table_row(p: Parameter, table: str) -> str:
    """The docs' table row of one parameter: ``simulate`` (README's arguments of simulate) or ``config``
    (the keys of a sweep config, README and docs/sweeps.md)."""
    units = "" if p.units == "1" else f" ({p.units})"
    meaning = p.meaning.replace("|", "\\|")  # a bar inside a table cell ends it
    if table == "simulate":
        values = " ".join(filter(None, [_type_words(p, False), _bounds(p, False)])) + units
        if p.on_restart == "inherit":
            unless = f" (unless `{p.same_as}` is given)" if p.same_as is not None else ""
            meaning += f"; with `restart`, None keeps the restart's{unless}"
        elif p.on_restart == "match":
            meaning += "; fixed by a `restart`"
        return f"| `{p.name}` | {_simulate_default(p)} | {values} | {meaning} |"
    if p.where == "grid":
        kind = "axis or `same`" if p.same_as is not None else "axis"
        if p.same_as is not None:
            default = "`same`"
            meaning += (
                f"; `same`: {p.name} = {p.same_as} at every point (a coordinate along `{p.same_as}`, not a "
                "dimension), an axis makes it a dimension"
            )
        elif p.in_config_required:
            default = "required"
        else:
            default = f"{_number(p.default)} (no axis)"
            meaning += "; a dimension only when given"
        bounds = _bounds(p, True, p.name)
        return f"| `{p.config_key}` | {kind}{units}, {default}{'; ' + bounds if bounds else ''} | {meaning} |"
    if p.in_config_required:
        default = "required"
    elif p.default_text is not None:
        default = p.default_text
    else:
        default = f"`{p.default}`" if isinstance(p.default, str) else _number(p.default)
    values = " ".join(filter(None, [_type_words(p, True), _bounds(p, True)])) + units
    return f"| `{p.config_key}` | {values}, {default} | {meaning} |"


def _row_key(line: str) -> str | None:
    match = re.match(r"\|\s*`([^`]+)`\s*\|", line)
    return match.group(1) if match else None


def update_tables(text: str, parameters: Iterable[Parameter] | None = None) -> str:
    """``text`` (a markdown document) with every parameter row of its parameter tables written from the
    declaration: a row that names a declared parameter is replaced, a missing one is added after the row
    of the parameter declared before it (or at the table's end).

    A parameter table is one whose header's first cell is ``argument`` (simulate()'s arguments, keyed by
    name) or ``key`` (a sweep config's keys, keyed by ``numerics.n``, ``grid.A``, ``periods``).
    """
    params = list(declared() if parameters is None else parameters)
    lines = text.split("\n")
    out: list[str] = []
    i = 0
    while i < len(lines):
        header = re.match(r"\|\s*(\w+)\s*\|", lines[i])
        table = _TABLES.get(header.group(1)) if header else None
        if table is None or i + 1 >= len(lines) or not lines[i + 1].startswith("|---"):
            out.append(lines[i])
            i += 1
            continue
        j = i + 2
        while j < len(lines) and lines[j].startswith("|"):
            j += 1
        keyed = {p.name if table == "simulate" else p.config_key: p for p in params}
        body = lines[i + 2 : j]
        body = [
            table_row(keyed[key], table) if key in keyed else line
            for line, key in zip(body, map(_row_key, body), strict=True)
        ]
        for n, (key, p) in enumerate(keyed.items()):
            keys = [_row_key(line) for line in body]
            if key in keys:
                continue
            # after the parameter declared before it (in a config table: before it in the same place)
            before = [k for k, q in list(keyed.items())[:n] if table == "simulate" or q.where == p.where]
            before = before or list(keyed)[:n]
            at = keys.index(before[-1]) + 1 if before and before[-1] in keys else len(body)
            body.insert(at, table_row(p, table))
        out.extend(lines[i : i + 2] + body)
        i = j
    return "\n".join(out)


if __name__ == "__main__":
    from pathlib import Path

    root = Path(__file__).resolve().parents[2]
    for doc in DOCUMENTS:
        path = root / doc
        path.write_text(update_tables(path.read_text(encoding="utf-8")), encoding="utf-8")
        print(path)
