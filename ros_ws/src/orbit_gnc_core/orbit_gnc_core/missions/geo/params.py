"""The GEO mission's node parameters: the case keys first, then the laws' and the plant's.

Defaults come from the scenario's ``graph`` case (``orbit_gnc_core.geo.case``): the
gains tables under the case's gain-unit reading, the limits, the coupling and the
attitude law. Names are exactly those ``orbit-gnc tune geo`` writes
(``pd_kp_force_N_per_m``, ``pd_kd_force_N_s_per_m``, ``kp_torque_Nm_per_rad``,
``kd_torque_Nms_per_rad``), so its YAML loads with ``--params-file``. All SI.
"""
from __future__ import annotations

import math

from ...attitude.pd_euler import LAWS
from ...geo.case import resolve_case
from ...geo.scenario import COUPLINGS, GAIN_UNITS, force_gains_si
from ...params import ParamSpec

# Case key of each node parameter that sets one (the attitude node calls it 'law').
CASE_KEY = {'gains': 'gains', 'gain_unit': 'gain_unit', 'coupling': 'coupling',
            'attitude_case': 'attitude_case', 'law': 'attitude_control',
            'orbital_rate_thrust_term': 'orbital_rate_thrust_term'}


def _vec(values) -> list[float]:
    return [float(v) for v in values]


def _limit(value) -> float:
    return math.inf if value is None else float(value)


def node_case(sc: dict, values: dict) -> dict:
    """The scenario's case with the case keys among a node's parameter ``values``."""
    return resolve_case(sc, {CASE_KEY[k]: v for k, v in values.items() if k in CASE_KEY})


def case_params(role: str, sc: dict) -> list[ParamSpec]:
    """The case keys a node of ``role`` declares (defaults: the scenario's graph case)."""
    case = resolve_case(sc)
    specs = {
        'gains': ParamSpec('gains', case['gains'], 'gains table giving the defaults (decoupled: '
                           'table 5, coupled: table 6)', choices=('decoupled', 'coupled'), read_only=True),
        'gain_unit': ParamSpec('gain_unit', case['gain_unit'], 'reading of the tables for the '
                               'defaults: per_m (N/m, N s/m) or per_km (N/km, N s/km)',
                               choices=tuple(GAIN_UNITS), read_only=True),
        'coupling': ParamSpec('coupling', case['coupling'], 'translation-attitude coupling model '
                              '(lever_arm: the law controls the body point d and reads the attitude)',
                              choices=COUPLINGS, read_only=True),
        'attitude_case': ParamSpec('attitude_case', case['attitude_case'],
                                   'initial attitude (table 4 case)',
                                   choices=tuple(sc['initial_attitude']), read_only=True),
        'law': ParamSpec('law', case['attitude_control'], 'euler321: eq 28-29 on 3-2-1 angles '
                         'w.r.t. the orbital frame; quaternion: quaternion-error PD (no '
                         'singularity); off: zero torque', choices=LAWS, read_only=True),
        'orbital_rate_thrust_term': ParamSpec(
            'orbital_rate_thrust_term', bool(case['orbital_rate_thrust_term']),
            'orbital-frame rate (eq 12) includes the held thrust\'s out-of-plane part, in the '
            'plant\'s paper coupling and in the torque law (the attitude law then reads '
            'orbit/thrust_cmd); default: the scenario\'s model.orbital_rate_thrust_term',
            read_only=True),
    }
    names = {'plant': ('coupling', 'attitude_case', 'orbital_rate_thrust_term'), 'position': ('gains', 'gain_unit', 'coupling'),
             'attitude': ('law', 'orbital_rate_thrust_term')}[role]
    return [specs[n] for n in names]


def params_of(role: str, sc: dict, case: dict) -> list[ParamSpec]:
    lim = sc['limits']
    if role == 'plant':
        return [
            ParamSpec('max_force_N', [_limit(lim.get('thrust_max_N'))] * 3,
                      'per-axis thrust limit applied by the plant [N], ECI axes as the PD law (inf: none)',
                      lo=0.0, length=3),
            ParamSpec('max_torque_N_m', [_limit(lim.get('torque_max_Nm'))] * 3,
                      'per-axis torque limit applied by the plant [N m], body axes (inf: none)',
                      lo=0.0, length=3),
        ]
    if role == 'position':
        g = sc['gains'][case['gains']]
        unit = case['gain_unit']
        return [
            ParamSpec('controller', 'pd', 'position control law (GEO: the PD force law, eq 26-27)',
                      choices=('pd',), read_only=True),
            ParamSpec('pd_kp_force_N_per_m', _vec(force_gains_si(g['kp_force'], unit)),
                      'PD proportional force gain per ECI axis [N/m]', lo=0.0, hi=1.0e9, length=3),
            ParamSpec('pd_kd_force_N_s_per_m', _vec(force_gains_si(g['kd_force'], unit)),
                      'PD derivative force gain per ECI axis [N s/m]', lo=0.0, hi=1.0e9, length=3),
            ParamSpec('thrust_max_N', _limit(lim.get('thrust_max_N')),
                      'per-ECI-axis command limit of the law [N] (inf: none)', lo=1.0e-9),
        ]
    a = sc['gains']['attitude']
    return [
        ParamSpec('kp_torque_Nm_per_rad', _vec(a['kp_torque_Nm_per_rad']),
                  'proportional torque gain, body axes [N m/rad]', lo=0.0, hi=1.0e9, length=3),
        ParamSpec('kd_torque_Nms_per_rad', _vec(a['kd_torque_Nms_per_rad']),
                  'derivative torque gain, body axes [N m s/rad]', lo=0.0, hi=1.0e9, length=3),
        ParamSpec('torque_max_N_m', _limit(lim.get('torque_max_Nm')),
                  'per-axis torque limit of the law [N m] (inf: none)', lo=1.0e-9),
    ]
