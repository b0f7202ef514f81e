"""Build a position controller from a scenario: the one place that maps YAML to controller objects."""
from __future__ import annotations

import numpy as np

from ..constants import earth_constants
from ..validation import require_choice, require_positive
from .cw_model import discretise_cw, mean_motion
from .lqr import LqrController
from .mpc import MpcController
from .pd import PdPositionController

CONTROLLER_KINDS = ('mpc', 'lqr', 'lqr_saturated', 'pd', 'none')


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
    method = method or ctrl.get('mpc', {}).get('discretisation', 'zoh')
    return discretise_cw(mean_motion(e.mu_m3_s2, reference_radius_m(sc)),
                         sc['simulation']['control_dt_s'], sc['spacecraft']['mass_kg'], method)


def make_position_controller(sc: dict, kind: str | None = None):
    """Controller for ``kind`` in CONTROLLER_KINDS (default: the scenario's ``controller.kind``)."""
    ctrl = sc['controller']
    kind = require_choice('controller.kind', kind or ctrl.get('kind', 'mpc'), set(CONTROLLER_KINDS))
    u_max = sc['thrusters']['max_force_N']
    mpc_cfg = ctrl.get('mpc', {})
    if kind == 'none':
        return NoController()
    if kind == 'pd':
        pd = ctrl['pd']
        return PdPositionController(pd['kp_N_per_m'], pd['kd_N_s_per_m'], u_max)
    model = prediction_model(sc)
    if kind in ('lqr', 'lqr_saturated'):
        return LqrController(model, mpc_cfg['q'], mpc_cfg['r'], u_max, saturate=(kind == 'lqr_saturated'),
                             feedforward=ctrl.get('lqr', {}).get('feedforward', False))
    return MpcController(model, mpc_cfg['np'], mpc_cfg['nc'], mpc_cfg['q'], mpc_cfg['r'], u_max,
                         mpc_cfg.get('output_min_m'), mpc_cfg.get('output_max_m'),
                         feedforward=mpc_cfg.get('feedforward', True),
                         soft_penalty=mpc_cfg.get('soft_penalty', 0.05),
                         osqp_settings=mpc_cfg.get('osqp'))
