"""Profiles: how the workflow's config turns each paper-resolution sweep file into the sweep actually run."""

from __future__ import annotations

import copy
from pathlib import Path

import yaml


def deep_merge(base: dict, override: dict) -> dict:
    """``override`` merged onto a copy of ``base``: mappings merge key by key, anything else replaces.

    So ``grid: {B: {num: 8}}`` keeps a range's start, stop and spacing and changes only its size, while a
    list replaces whatever was there. A value of ``null`` removes the key (back to the sweep's default).
    """
    out = copy.deepcopy(base)
    for key, value in (override or {}).items():
        if value is None:
            out.pop(key, None)
        elif isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = deep_merge(out[key], value)
        else:
            out[key] = copy.deepcopy(value)
    return out


def active_profile(config: dict) -> dict:
    """The entry of ``config["profiles"]`` named by ``config["profile"]`` (ValueError if missing)."""
    name = config["profile"]
    profiles = config.get("profiles") or {}
    if name not in profiles:
        raise ValueError(f"profile: {name!r} is not defined under profiles (have: {', '.join(profiles)})")
    return profiles[name] or {}


def effective_sweep(config: dict, sweep: str, source: str | Path) -> dict:
    """The sweep run under the active profile: source YAML <- profile defaults <- profile.sweeps[sweep]."""
    with open(source) as handle:
        base = yaml.safe_load(handle)
    profile = active_profile(config)
    merged = deep_merge(base, profile.get("defaults") or {})
    merged = deep_merge(merged, (profile.get("sweeps") or {}).get(sweep) or {})
    merged["name"] = sweep
    return merged


def check_profile(config: dict, sweeps: list[str]) -> list[str]:
    """Problems a JSON schema cannot see: an unknown active profile, overrides of sweeps that do not exist."""
    problems = []
    try:
        profile = active_profile(config)
    except ValueError as exc:
        return [str(exc)]
    for name in profile.get("sweeps") or {}:
        if name not in sweeps:
            problems.append(
                f"profiles.{config['profile']}.sweeps.{name}: no such sweep (have: {', '.join(sweeps)})"
            )
    return problems
