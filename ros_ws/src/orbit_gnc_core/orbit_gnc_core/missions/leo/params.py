"""The LEO mission's node parameters (names, defaults from the scenario, units, ranges)."""
from __future__ import annotations

from ...control.factory import CONTROLLER_KINDS
from ...params import ParamSpec

# Position-node parameter -> the scenario key it overrides (the core reads the scenario).
SCENARIO_KEYS = {
    'q': 'controller.mpc.q', 'r': 'controller.mpc.r',
    'np': 'controller.mpc.np', 'nc': 'controller.mpc.nc',
    'max_force_N': 'thrusters.max_force_N',
    'kp_N_per_m': 'controller.pd.kp_N_per_m', 'kd_N_s_per_m': 'controller.pd.kd_N_s_per_m',
}
KINDS = tuple(k for k in CONTROLLER_KINDS if k != 'none')


def _vec(values) -> list[float]:
    return [float(x) for x in values]


def plant_params(sc: dict) -> list[ParamSpec]:
    return [ParamSpec('max_force_N', _vec(sc['thrusters']['max_force_N']),
                      'per-axis thrust limit applied by the plant [N], Hill axes', lo=0.0,
                      hi=1.0e4, length=3)]


def position_params(sc: dict) -> list[ParamSpec]:
    c = sc['controller']
    mpc, pd = c.get('mpc', {}), c.get('pd', {})
    return [
        ParamSpec('controller', c.get('kind', 'mpc'), 'position control law', choices=KINDS,
                  read_only=True),
        ParamSpec('q', _vec(mpc.get('q', [1.0] * 3)),
                  'output (position) weight, diagonal [1/m^2]', lo=0.0, hi=1.0e12, length=3),
        ParamSpec('r', _vec(mpc.get('r', [1.0] * 3)),
                  'input weight, diagonal [1/N^2]', lo=1.0e-12, hi=1.0e12, length=3),
        ParamSpec('np', int(mpc.get('np', 10)), 'MPC prediction horizon [steps]', lo=1, hi=2000,
                  read_only=True),
        ParamSpec('nc', int(mpc.get('nc', 4)), 'MPC control horizon [steps], <= np', lo=1, hi=2000,
                  read_only=True),
        ParamSpec('max_force_N', _vec(sc['thrusters']['max_force_N']),
                  'per-axis thrust bound of the controller [N]', lo=0.0, hi=1.0e4, length=3),
        ParamSpec('kp_N_per_m', _vec(pd.get('kp_N_per_m', [0.0] * 3)),
                  'PD proportional gain [N/m]', lo=0.0, hi=1.0e6, length=3),
        ParamSpec('kd_N_s_per_m', _vec(pd.get('kd_N_s_per_m', [0.0] * 3)),
                  'PD derivative gain [N s/m]', lo=0.0, hi=1.0e6, length=3),
        ParamSpec('ephemeris', 'own', 'feed-forward reference ephemeris: own (propagated on board '
                  'from the scenario, one message per step) or topic (orbit/reference_eci)',
                  choices=('own', 'topic'), read_only=True),
    ]


def attitude_params(sc: dict) -> list[ParamSpec]:
    att = sc.get('attitude', {}).get('controller', {})
    return [
        ParamSpec('q_cmd', _vec(att.get('q_cmd', [0.0, 0.0, 0.0, 1.0])),
                  'commanded attitude quaternion (x, y, z, w), body from ECI', lo=-1.0, hi=1.0, length=4),
        ParamSpec('kp_N_m', _vec(att.get('kp_N_m', [0.05] * 3)),
                  'proportional gain [N m per unit quaternion error]', lo=0.0, hi=1.0e6, length=3),
        ParamSpec('kd_N_m_s', _vec(att.get('kd_N_m_s', [0.5] * 3)),
                  'derivative gain [N m s/rad]', lo=0.0, hi=1.0e6, length=3),
        ParamSpec('torque_max_N_m', _vec(att.get('torque_max_N_m', [0.01] * 3)),
                  'per-axis torque limit [N m]', lo=0.0, hi=1.0e3, length=3),
    ]
