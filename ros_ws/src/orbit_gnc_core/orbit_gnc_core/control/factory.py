"""Build a position controller from a scenario: the one place that maps YAML to controller objects."""
from __future__ import annotations

import numpy as np

from ..constants import earth_constants
from ..validation import ParameterError, require_choice, require_positive
from .cw_model import discretise_cw, mean_motion
from .lqr import LqrController
from .mpc import MpcController
from .mpc_fuel import FuelMpcController
from .pd import PdPositionController

CONTROLLER_KINDS = ('mpc', 'lqr', 'lqr_saturated', 'pd', 'mpc_fuel', 'none')


class NoController:
    """Zero thrust: the uncontrolled drift run."""

    def command(self, t_s, x_hill, a_dist_hill=None):
        from .output import ControlOutput
        return ControlOutput(np.zeros(3), 'ok', {'solver_status': 'none'})


def reference_radius_m(sc: dict) -> float:
    e = earth_constants(sc.get('constants'))
    return e.r_eq_m + require_positive('orbit.altitude_m', sc['orbit']['altitude_m'])


def prediction_model(sc: dict, method: str | None = None):
    """The controller's discrete CW model at the scenario's sample time and reference radius."""
    e = earth_constants(sc.get('constants'))
    ctrl = sc['controller']
    method = method or ctrl['mpc']['discretisation']
    return discretise_cw(mean_motion(e.mu_m3_s2, reference_radius_m(sc)),
                         sc['simulation']['control_dt_s'], sc['spacecraft']['mass_kg'], method)


def make_position_controller(sc: dict, kind: str | None = None):
    """Controller for ``kind`` in CONTROLLER_KINDS (default: the scenario's ``controller.kind``)."""
    ctrl = sc['controller']
    kind = require_choice('controller.kind', kind or ctrl['kind'], set(CONTROLLER_KINDS))
    u_max = sc['thrusters']['max_force_N']
    mpc_cfg = ctrl.get('mpc', {})
    if kind == 'none':
        return NoController()
    if kind == 'pd':
        pd = ctrl['pd']
        return PdPositionController(pd['kp_N_per_m'], pd['kd_N_s_per_m'], u_max)
    model = prediction_model(sc)
    if kind == 'mpc_fuel':
        return make_fuel_mpc(sc, model)
    if kind in ('lqr', 'lqr_saturated'):
        return LqrController(model, mpc_cfg['q'], mpc_cfg['r'], u_max, saturate=(kind == 'lqr_saturated'),
                             feedforward=ctrl['lqr']['feedforward'])
    # Every setting from the scenario: its defaults live in config/leo.yaml only (the schema
    # requires them for controller.kind mpc).
    return MpcController(model, mpc_cfg['np'], mpc_cfg['nc'], mpc_cfg['q'], mpc_cfg['r'], u_max,
                         mpc_cfg.get('output_min_m'), mpc_cfg.get('output_max_m'),
                         feedforward=mpc_cfg['feedforward'], soft_penalty=mpc_cfg['soft_penalty'],
                         osqp_settings=mpc_cfg['osqp'], terminal=mpc_cfg['terminal'],
                         soft=mpc_cfg['soft'], terminal_region_m=mpc_cfg['terminal_region_m'],
                         l1_penalty=mpc_cfg['l1_penalty'])


def _steps(name: str, seconds, dt_s: float) -> int:
    """A horizon in seconds as a whole number (>= 1) of controller steps."""
    seconds = require_positive(name, seconds)
    return max(1, int(round(seconds / dt_s)))


def make_fuel_mpc(sc: dict, model=None):
    """The fuel-optimal MPC of ``controller.mpc_fuel`` (horizons in seconds, at the scenario's dt).

    Every key is read from the scenario: the defaults live in config/leo.yaml only.
    """
    cfg = sc['controller'].get('mpc_fuel')
    if not cfg:
        raise ParameterError('controller.kind=mpc_fuel needs the map controller.mpc_fuel '
                             '(its defaults are in config/leo.yaml: extends: leo)')
    model = model or prediction_model(sc)
    dt = model.dt_s
    return FuelMpcController(model, _steps('controller.mpc_fuel.horizon_s', cfg['horizon_s'], dt),
                             _steps('controller.mpc_fuel.hold_horizon_s', cfg['hold_horizon_s'], dt),
                             cfg['time_factor'], sc['thrusters']['max_force_N'],
                             cfg['output_min_m'], cfg['output_max_m'],
                             feedforward=cfg['feedforward'],
                             bound_penalty=cfg['bound_penalty_m_s_per_m'],
                             bound_slack=cfg['bound_slack'],
                             terminal_penalty=cfg['terminal_penalty_m_s_per_m'],
                             replan_miss_m=cfg['replan_miss_m'])
