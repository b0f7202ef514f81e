"""Scenario YAML files: the one source of truth for orbits, spacecraft, gains and limits.

Scenarios live in ``orbit_gnc_core/config/<name>.yaml`` (installed as package
data and under ``share/orbit_gnc_core/config`` by colcon). A scenario may say
``extends: <other>`` to inherit every key it does not override (deep merge).
Nodes and batch code load the same files through :func:`load_scenario`.
"""
from __future__ import annotations

import copy
from pathlib import Path

import yaml

CONFIG_DIR = Path(__file__).resolve().parent / 'config'


def available_scenarios() -> list[str]:
    """Names of the scenarios shipped with the package."""
    return sorted(p.stem for p in CONFIG_DIR.glob('*.yaml'))


def scenario_path(name_or_path: str | Path) -> Path:
    """Resolve a scenario name (``leo_mpc``) or a YAML path to a file path."""
    candidate = Path(name_or_path)
    if candidate.suffix in ('.yaml', '.yml') and candidate.exists():
        return candidate
    named = CONFIG_DIR / f'{name_or_path}.yaml'
    if named.exists():
        return named
    raise FileNotFoundError(
        f'scenario={str(name_or_path)!r} not found: allowed names {available_scenarios()} '
        f'or a path to a .yaml file')


def load_scenario(name_or_path: str | Path, overrides: dict | None = None) -> dict:
    """Load a scenario as a plain dict, resolving ``extends`` and applying ``overrides``.

    >>> sc = load_scenario('leo_mpc')
    >>> sc['spacecraft']['mass_kg']
    100.0
    """
    path = scenario_path(name_or_path)
    data = _read_yaml(path)
    parent = data.pop('extends', None)
    if parent is not None:
        sibling = path.parent / f'{parent}.yaml'
        base = load_scenario(sibling if sibling.exists() else parent)
        data = deep_merge(base, data)
    data['name'] = path.stem
    if overrides:
        data = deep_merge(data, overrides)
    return data


def deep_merge(base: dict, top: dict) -> dict:
    """Return ``base`` updated recursively with ``top`` (neither is modified)."""
    out = copy.deepcopy(base)
    for key, value in top.items():
        if isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = deep_merge(out[key], value)
        else:
            out[key] = copy.deepcopy(value)
    return out


def set_dotted(data: dict, dotted_key: str, value) -> dict:
    """Return a copy of ``data`` with ``a.b.c`` set to ``value`` (for CLI/parameter overrides)."""
    out = copy.deepcopy(data)
    node = out
    *parents, leaf = dotted_key.split('.')
    for key in parents:
        node = node.setdefault(key, {})
    node[leaf] = value
    return out


def _read_yaml(path: Path) -> dict:
    with open(path, encoding='utf-8') as fh:
        data = yaml.safe_load(fh) or {}
    if not isinstance(data, dict):
        raise ValueError(f'scenario file {path}: top level must be a mapping, got {type(data).__name__}')
    return data
