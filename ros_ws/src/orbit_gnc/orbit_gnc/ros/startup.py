"""Start-up steps shared by the nodes: which scenario, loaded once, refused in one line."""
from __future__ import annotations

from orbit_gnc.ros.params import StartupParameterError

DEFAULT_SCENARIO = 'leo_mpc'
# What the LEO plant and controllers read; GEO scenarios have another schema
# and need a GEO plant adapter (not yet in the core's public API).
LEO_KEYS = ('orbit', 'spacecraft', 'simulation', 'thrusters', 'controller', 'initial_state_hill')
# GEO scenarios (paper 001, orbit_gnc_core.geo) are recognised by these keys.
GEO_KEYS = ('target_orbit', 'chaser', 'initial_attitude', 'gains')


def is_geo(sc: dict) -> bool:
    """True for a GEO approach scenario (``config/geo_approach.yaml`` schema)."""
    return all(k in sc for k in GEO_KEYS)


def load_scenario_param(node, default: str = DEFAULT_SCENARIO) -> dict:
    """Load the scenario named by the node's ``scenario`` parameter override.

    The scenario is read before the other parameters are declared because it
    supplies their defaults (the nodes and the in-process core share the file).
    """
    from orbit_gnc_core.scenario import load_scenario

    given = node._parameter_overrides.get('scenario')  # -p scenario:=... / params file
    name = default if given is None else given.value
    try:
        sc = load_scenario(name)
    except (FileNotFoundError, ValueError, TypeError) as exc:
        raise StartupParameterError(f'{node.get_name()}: parameter scenario={name!r} is invalid: {exc}')
    sc['name'] = str(name)
    if is_geo(sc):
        from orbit_gnc_core.geo.scenario import load_geo_scenario

        try:
            sc = load_geo_scenario(name)  # validated, one-line errors
        except ValueError as exc:
            raise StartupParameterError(f'{node.get_name()}: parameter scenario={name!r} is invalid: {exc}')
        sc['name'] = str(name)
        return sc
    missing = [k for k in LEO_KEYS if k not in sc]
    if missing:
        raise StartupParameterError(
            f'{node.get_name()}: parameter scenario={name!r} is invalid: the node graph runs LEO '
            f'scenarios (keys {list(LEO_KEYS)}); this one lacks {missing}')
    return sc
