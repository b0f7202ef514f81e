"""The missions: one folder each, found by the scenario's ``mission:`` key.

``get_mission('leo')`` imports ``orbit_gnc_core.missions.leo`` and returns its
``MISSION`` (an :class:`orbit_gnc_core.ports.Mission`). Adding a mission is adding
a folder here with an ``__init__.py`` that defines ``MISSION``, plus a scenario
file with ``mission: <folder name>``: no node, loader or launcher changes.
"""
from __future__ import annotations

import importlib
import pkgutil
from pathlib import Path

from ..validation import ParameterError


def available_missions() -> list[str]:
    """Names of the mission folders."""
    return sorted(m.name for m in pkgutil.iter_modules([str(Path(__file__).parent)]) if m.ispkg)


def get_mission(name: str):
    """The ``MISSION`` object of ``orbit_gnc_core.missions.<name>``."""
    if name not in available_missions():
        raise ParameterError(f'mission={name!r} is invalid: allowed {available_missions()}')
    return importlib.import_module(f'{__name__}.{name}').MISSION


def mission_of(sc: dict):
    """The mission a scenario names (``mission:``)."""
    return get_mission(sc.get('mission', ''))
