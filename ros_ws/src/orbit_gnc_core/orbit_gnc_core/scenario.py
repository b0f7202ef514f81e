"""Scenario YAML files: the one source of truth for orbits, spacecraft, gains and limits.

Scenarios live in ``orbit_gnc_core/config/<name>.yaml`` (installed as package
data and under ``share/orbit_gnc_core/config`` by colcon). A scenario may say
``extends: <other>`` to inherit every key it does not override (deep merge).
Nodes and batch code load the same files through :func:`load_scenario`.
"""
from __future__ import annotations

import copy
import re
from pathlib import Path

import yaml

from .scenario_schema import ScenarioError, ScenarioNotFoundError, validate_scenario

__all__ = ['ScenarioError', 'ScenarioNotFoundError', 'available_scenarios', 'deep_merge',
           'load_scenario', 'scenario_path', 'set_dotted']

CONFIG_DIR = Path(__file__).resolve().parent / 'config'


class ScenarioLoader(yaml.SafeLoader):
    """``yaml.SafeLoader`` that also reads YAML 1.2 floats such as ``1.0e8`` or ``1e-3`` as numbers.

    PyYAML follows YAML 1.1, where an exponent needs a sign and a dot (``1.0e+8``): ``1.0e8``
    would silently load as the *string* '1.0e8' (it did, for geo_approach's
    ``simulation.diverge_radius_m``). Every consumer converts with ``float()``, so the values
    are unchanged; the schema can now refuse strings where numbers belong.
    """


ScenarioLoader.add_implicit_resolver(
    'tag:yaml.org,2002:float',
    re.compile(r'^[-+]?(?:[0-9][0-9_]*(?:\.[0-9_]*)?|\.[0-9_]+)[eE][-+]?[0-9]+$'),
    list('-+0123456789.'))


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
    raise ScenarioNotFoundError(
        f'scenario={str(name_or_path)!r} not found: allowed names {available_scenarios()} '
        f'or a path to a .yaml file')


def load_scenario(name_or_path: str | Path, overrides: dict | None = None) -> dict:
    """Load a scenario as a plain dict, resolving ``extends`` and applying ``overrides``.

    The merged result is checked against the schema (:mod:`orbit_gnc_core.scenario_schema`):
    an unknown key, a wrong type, NaN/Inf, a value out of range, an unparsable file or an
    ``extends`` cycle raises :class:`ScenarioError` (a ``ValueError``) with one line.

    >>> sc = load_scenario('leo_mpc')
    >>> sc['spacecraft']['mass_kg']
    100.0
    """
    data = _resolve(scenario_path(name_or_path), ())
    if overrides:
        data = deep_merge(data, overrides)
    validate_scenario(data, str(name_or_path))
    return data


def _resolve(path: Path, chain: tuple) -> dict:
    """The file's mapping with its ``extends`` chain merged in (not yet validated)."""
    key = path.resolve()
    if key in chain:
        names = ' -> '.join(p.stem for p in (*chain, key))
        raise ScenarioError(f'scenario file {path}: extends cycle {names}')
    data = _read_yaml(path)
    parent = data.pop('extends', None)
    if parent is not None:
        if not isinstance(parent, str) or not parent:
            raise ScenarioError(f'scenario file {path}: extends={parent!r} is invalid: '
                                f'allowed a scenario name or a path to a .yaml file')
        sibling = path.parent / f'{parent}.yaml'
        base = _resolve(scenario_path(sibling if sibling.exists() else parent), (*chain, key))
        data = deep_merge(base, data)
    data['name'] = path.stem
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
    try:
        with open(path, encoding='utf-8') as fh:
            data = yaml.load(fh, Loader=ScenarioLoader)  # noqa: S506 (a SafeLoader)
    except yaml.YAMLError as exc:
        mark = getattr(exc, 'problem_mark', None)
        where = f' at line {mark.line + 1}, column {mark.column + 1}' if mark is not None else ''
        what = getattr(exc, 'problem', None) or str(exc).splitlines()[0]
        raise ScenarioError(f'scenario file {path}: invalid YAML{where}: {what}') from None
    except UnicodeDecodeError as exc:
        raise ScenarioError(f'scenario file {path}: not UTF-8 text ({exc.reason})') from None
    except OSError as exc:
        raise ScenarioError(f'scenario file {path}: cannot read ({exc.strerror or exc})') from None
    if data is None:
        data = {}
    if not isinstance(data, dict):
        raise ScenarioError(f'scenario file {path}: top level must be a mapping, got {type(data).__name__}')
    return data
