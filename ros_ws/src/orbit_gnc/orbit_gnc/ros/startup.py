"""Start-up steps shared by the nodes: which scenario and mission, and the parameters they define.

The scenario is read first (its ``scenario`` parameter, declared the public way)
because it supplies the other parameters' defaults: the nodes and the in-process
core share the file. The scenario's mission (``mission:``) says which parameters
each node role has (:meth:`orbit_gnc_core.ports.Mission.params`).
"""
from __future__ import annotations

from orbit_gnc.ros.params import ParameterTable, ParamSpec, StartupParameterError, given_value

DEFAULT_SCENARIO = 'leo_mpc'


def load_scenario_param(node, default: str = DEFAULT_SCENARIO):
    """(scenario, [(member, member scenario)], mission) of the node's ``scenario`` parameter.

    Refused in one line (exit 2) when the file is missing or fails the schema.
    """
    from orbit_gnc_core.formation import members
    from orbit_gnc_core.missions import mission_of
    from orbit_gnc_core.scenario import load_scenario

    given = given_value(node, 'scenario')
    name = default if given is None else given
    try:
        if not isinstance(name, str):
            raise ValueError('allowed a scenario name or a path to a .yaml file')
        sc = load_scenario(name)
        sc['name'] = name
        mission = mission_of(sc)
    except (FileNotFoundError, ValueError, TypeError) as exc:
        raise StartupParameterError(f'{node.get_name()}: parameter scenario={name!r} is invalid: {exc}')
    return sc, members(sc), mission


def declare_mission_params(node, mission, role: str, sc: dict, on_change, node_specs=None):
    """Declare ``role``'s parameters: ``scenario``, the mission's case keys, then the rest.

    ``node_specs(case)`` adds the node's own parameters (they may depend on the case,
    e.g. the run length). Returns (table, values, the mission's values alone).
    """
    case_specs = mission.case_params(role, sc)
    scenario_spec = ParamSpec('scenario', sc['name'], 'scenario name or YAML path', read_only=True)
    table = ParameterTable(node, [scenario_spec, *case_specs], on_change=on_change)
    table.declare()
    case = {s.name: table.values[s.name] for s in case_specs}
    try:
        mission_specs = mission.params(role, sc, case)
    except ValueError as exc:  # the core's one-line ParameterError
        raise StartupParameterError(f'{node.get_name()}: {exc}')
    own = node_specs(case) if node_specs is not None else []
    table.declare(specs=[*own, *mission_specs])
    names = {s.name for s in (*case_specs, *mission_specs)}
    return table, table.values, {k: v for k, v in table.values.items() if k in names}

