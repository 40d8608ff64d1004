"""Exceptions of the sweep layer (apart from the config's ConfigError), each mapped to its own exit code."""

from __future__ import annotations

__all__ = ["CubeDamagedError", "CubeLockedError", "SweepError", "TooLargeError"]


class SweepError(RuntimeError):
    """A sweep that cannot start or go on (a refused cube, a bad argument); the message says why."""


class CubeLockedError(SweepError):
    """Another run holds the cube's lock; the message names it (pid, host, start time, command)."""


class CubeDamagedError(SweepError):
    """A cube with damage a run cannot repair by recomputing points (its coordinates or metadata)."""


class TooLargeError(SweepError):
    """A grid whose cube or run would not fit the disk or the memory; the message gives the numbers."""
