"""Several spacecraft in one scenario: the ``formation`` list and its members.

A scenario without ``formation`` is one spacecraft (member name ``''``: topics
``orbit/...`` in the node's namespace). With ``formation``, each entry names a member
(its namespace: ``/sat1/orbit/...``) and overrides any key of the scenario for it
(initial state, controller, ...); the rest is shared (reference orbit, step, length).

>>> from orbit_gnc_core.scenario import load_scenario
>>> [name for name, _ in members(load_scenario('leo_formation'))]
['sat1', 'sat2', 'sat3', 'sat4']
"""
from __future__ import annotations

from .scenario import deep_merge


def members(sc: dict) -> list[tuple[str, dict]]:
    """``[(name, member scenario)]``: ``[('', sc)]`` for a single spacecraft."""
    entries = sc.get('formation')
    if not entries:
        return [('', sc)]
    base = {k: v for k, v in sc.items() if k != 'formation'}
    out = []
    for entry in entries:
        over = {k: v for k, v in entry.items() if k != 'name'}
        member = deep_merge(base, over)
        member['name'] = f"{sc.get('name', 'scenario')}/{entry['name']}"
        out.append((entry['name'], member))
    return out


def namespaced(member: str, name: str) -> str:
    """``orbit/<name>`` under the member's namespace (relative: the node's own namespace above)."""
    return f'{member}/orbit/{name}' if member else f'orbit/{name}'
