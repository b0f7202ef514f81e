"""Parameter tables of the three nodes for a GEO approach scenario (paper 001).

Defaults come from the scenario's ``graph`` case (``orbit_gnc_core.geo.case``): the
gains tables under the case's gain-unit reading, the limits, the coupling and the
attitude law.  Names are exactly those ``orbit-gnc tune geo`` writes
(``pd_kp_force_N_per_m``, ``pd_kd_force_N_s_per_m``, ``kp_torque_Nm_per_rad``,
``kd_torque_Nms_per_rad``), so its YAML loads with ``--params-file``.  All SI.
"""
from __future__ import annotations

import math

from orbit_gnc.ros.params import ParameterTable, ParamSpec, StartupParameterError

INF = math.inf
CASE_PARAMS = ('gains', 'gain_unit', 'coupling', 'attitude_case', 'attitude_control',
               'orbital_rate_thrust_term')


def node_case(node, sc: dict) -> dict:
    """The scenario's case with any case key given to the node (``-p coupling:=paper``)."""
    from orbit_gnc_core.geo.case import resolve_case

    from orbit_gnc_core.validation import ParameterError

    over = node._parameter_overrides
    names = {'law': 'attitude_control'}
    given = {}
    for k in (*CASE_PARAMS, 'law'):
        if k in over:
            value = over[k].value
            try:
                resolve_case(sc, {names.get(k, k): value})
            except ValueError as exc:  # name the node's parameter, keep the allowed values
                raise ParameterError(f'parameter {k}={value!r} is invalid: '
                                     f"{str(exc).split('is invalid: ', 1)[-1]}")
            given[names.get(k, k)] = value
    return resolve_case(sc, given)


def _vec(values):
    return [float(v) for v in values]


def _limit(value) -> float:
    return INF if value is None else float(value)


def plant_specs(sc: dict, case: dict) -> list[ParamSpec]:
    """orbit_sim_node (GEO): the case's model, limits and run length."""
    from orbit_gnc_core.geo.scenario import COUPLINGS

    lim = sc['limits']
    return [
        ParamSpec('coupling', case['coupling'], 'translation-attitude coupling of the plant model',
                  choices=COUPLINGS, read_only=True),
        ParamSpec('attitude_case', case['attitude_case'], 'initial attitude (table 4 case)',
                  choices=tuple(sc['initial_attitude']), read_only=True),
        ParamSpec('max_force_N', [_limit(lim.get('thrust_max_N'))] * 3,
                  'per-axis thrust limit applied by the plant [N], LVLH axes (inf: none)', lo=0.0,
                  length=3),
        ParamSpec('max_torque_N_m', [_limit(lim.get('torque_max_Nm'))] * 3,
                  'per-axis torque limit applied by the plant [N m], body axes (inf: none)', lo=0.0,
                  length=3),
    ]


def position_specs(sc: dict, case: dict) -> list[ParamSpec]:
    """orbit_mpc_node (GEO): the PD force law, eq 26-27."""
    from orbit_gnc_core.geo.scenario import COUPLINGS, GAIN_UNITS, force_gains_si

    g = sc['gains'][case['gains']]
    unit = case['gain_unit']
    return [
        ParamSpec('controller', 'pd', 'position control law (GEO: the PD force law, eq 26-27)',
                  choices=('pd',), read_only=True),
        ParamSpec('gains', case['gains'], 'gains table giving the defaults (decoupled: table 5, '
                  'coupled: table 6)', choices=('decoupled', 'coupled'), read_only=True),
        ParamSpec('gain_unit', unit, 'reading of the tables for the defaults: per_m (N/m, N s/m) '
                  'or per_km (N/km, N s/km)', choices=tuple(GAIN_UNITS), read_only=True),
        ParamSpec('pd_kp_force_N_per_m', _vec(force_gains_si(g['kp_force'], unit)),
                  'PD proportional force gain per ECI axis [N/m]', lo=0.0, hi=1.0e9, length=3),
        ParamSpec('pd_kd_force_N_s_per_m', _vec(force_gains_si(g['kd_force'], unit)),
                  'PD derivative force gain per ECI axis [N s/m]', lo=0.0, hi=1.0e9, length=3),
        ParamSpec('thrust_max_N', _limit(sc['limits'].get('thrust_max_N')),
                  'per-ECI-axis command limit of the law [N] (inf: none)', lo=1.0e-9),
        ParamSpec('coupling', case['coupling'], 'model the law is built for (lever_arm: controls '
                  'the body point d and reads /orbit/attitude)', choices=COUPLINGS, read_only=True),
        ParamSpec('diagnostics_period_s', 1.0, 'wall-clock period of /diagnostics [s]',
                  lo=0.01, hi=3600.0, read_only=True),
    ]


def attitude_specs(sc: dict, case: dict) -> list[ParamSpec]:
    """attitude_pd_node (GEO): the PD torque law, eq 28-29 (or the quaternion-error PD)."""
    from orbit_gnc_core.attitude.pd_euler import LAWS

    a = sc['gains']['attitude']
    return [
        ParamSpec('law', case['attitude_control'], 'euler321: eq 28-29 on 3-2-1 angles w.r.t. the '
                  'orbital frame; quaternion: quaternion-error PD (no singularity); off: zero torque',
                  choices=LAWS, read_only=True),
        ParamSpec('kp_torque_Nm_per_rad', _vec(a['kp_torque_Nm_per_rad']),
                  'proportional torque gain, body axes [N m/rad]', lo=0.0, hi=1.0e9, length=3),
        ParamSpec('kd_torque_Nms_per_rad', _vec(a['kd_torque_Nms_per_rad']),
                  'derivative torque gain, body axes [N m s/rad]', lo=0.0, hi=1.0e9, length=3),
        ParamSpec('torque_max_N_m', _limit(sc['limits'].get('torque_max_Nm')),
                  'per-axis torque limit of the law [N m] (inf: none)', lo=1.0e-9),
        ParamSpec('orbital_rate_thrust_term', bool(case['orbital_rate_thrust_term']),
                  'orbital-frame rate (eq 12) includes the held thrust (reads /orbit/thrust_cmd)',
                  read_only=True),
    ]


def declare_geo_params(node, sc: dict, label: str, specs_of, on_change):
    """Declare a GEO node's parameters: ``scenario`` plus ``specs_of(sc, case)``.

    Returns (case, ParameterTable). A bad case parameter is refused in one line
    prefixed by ``label`` (the node name).
    """
    try:
        case = node_case(node, sc)
    except ValueError as exc:
        raise StartupParameterError(f'{label}: {exc}')
    specs = [ParamSpec('scenario', sc['name'], 'scenario name or YAML path', read_only=True)]
    table = ParameterTable(node, specs + specs_of(sc, case), on_change=on_change)
    table.declare()
    return case, table
