"""PD force law of the GEO approach (paper 001, eq 26-27) as an object for lockstep loops.

``F = K_P rho_p + K_D rho_p'`` per ECI axis (the paper's gains are per X_I, Y_I, Z_I),
clipped per axis, with ``rho = R_T - R_C`` (so a positive gain pulls the chaser in:
the plant applies ``-F/m`` to rho'').  The controlled point is the centre of mass, or
with the lever-arm coupling the body-fixed point d (which needs the attitude).  The
arithmetic is the batch kernel's own (:func:`orbit_gnc_core.geo.kernel.force_law_one`);
this object only converts from and to the target's LVLH frame used on the wire.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..validation import ParameterError, require_choice, require_gains, require_vector
from . import kernel as K
from . import layout as L
from .case import resolve_case
from .orbit import eci_vector_to_lvlh, from_lvlh
from .scenario import COUPLINGS, force_gains_si, limit_si


@dataclass
class PdForceOutput:
    force_lvlh_N: np.ndarray       # (3,) command, target LVLH axes [N]
    force_eci_N: np.ndarray        # (3,) the same, ECI axes [N]
    controlled_range_m: float      # |rho_p| of the controlled point [m]


class PdForceController:
    """PD force on the relative state.

    Parameters
    ----------
    kp_force_N_per_m, kd_force_N_s_per_m : (3,) gains per ECI axis, SI [N/m], [N s/m]
    thrust_max_N : per-axis command limit [N] (inf = none)
    coupling : 'none' | 'paper' | 'lever_arm' (lever_arm controls the body point d)
    lever_arm_body_m : (3,) d [m], body axes
    """

    def __init__(self, kp_force_N_per_m, kd_force_N_s_per_m, thrust_max_N: float = math.inf,
                 coupling: str = 'none', lever_arm_body_m=(0.0, 0.0, 0.0)):
        kp = require_gains('kp_force_N_per_m', kp_force_N_per_m)
        kd = require_gains('kd_force_N_s_per_m', kd_force_N_s_per_m)
        if not thrust_max_N > 0:
            raise ParameterError(f'thrust_max_N={thrust_max_N!r} is invalid: must be > 0')
        self.coupling = require_choice('coupling', coupling, COUPLINGS)
        self.p = np.zeros(L.P_COLS)
        self.p[L.P_KP_FORCE] = kp
        self.p[L.P_KD_FORCE] = kd
        self.p[L.P_LEVER_ARM] = require_vector('lever_arm_body_m', lever_arm_body_m, 3)
        self.p[L.P_COUPLING] = L.COUPLING_CODES[coupling]
        self.p[L.P_THRUST_MAX] = float(thrust_max_N)

    @classmethod
    def from_scenario(cls, sc: dict, case: dict | None = None) -> 'PdForceController':
        """Tables 5/6 gains under the case's gain-unit reading, ``limits.thrust_max_N``."""
        case = resolve_case(sc, case)
        g = sc['gains'][case['gains']]
        return cls(force_gains_si(g['kp_force'], case['gain_unit']),
                   force_gains_si(g['kd_force'], case['gain_unit']),
                   limit_si(sc['limits'].get('thrust_max_N')), case['coupling'],
                   sc['chaser']['lever_arm_body_m'])

    @classmethod
    def from_row(cls, params) -> 'PdForceController':
        """The law of one kernel parameter row (SI gains, limit, coupling, lever arm), as the
        batch kernel flies it: a PSO particle or a campaign case through the ports."""
        p = np.asarray(params, float)
        coupling = {code: name for name, code in L.COUPLING_CODES.items()}[int(p[L.P_COUPLING])]
        return cls(p[L.P_KP_FORCE], p[L.P_KD_FORCE], float(p[L.P_THRUST_MAX]), coupling,
                   p[L.P_LEVER_ARM])

    @property
    def needs_attitude(self) -> bool:
        """The lever-arm point moves with the body: the law needs q and omega."""
        return self.coupling == 'lever_arm'

    def command(self, rho_lvlh_m, rho_dot_lvlh_m_s, r_target_eci_m, v_target_eci_m_s,
                q_body_eci_xyzw=None, omega_body_rad_s=None) -> PdForceOutput:
        """Force for the relative state in LVLH (rho = R_T - R_C, rate seen in LVLH)."""
        rho, rho_dot = from_lvlh(np.asarray(rho_lvlh_m, float), np.asarray(rho_dot_lvlh_m_s, float),
                                 r_target_eci_m, v_target_eci_m_s)
        y = np.zeros(L.N_STATE)
        y[L.S_RHO] = rho
        y[L.S_RHO_DOT] = rho_dot
        if self.needs_attitude:
            if q_body_eci_xyzw is None or omega_body_rad_s is None:
                raise ParameterError('coupling=lever_arm needs q_body_eci_xyzw and omega_body_rad_s')
            y[L.S_Q] = q_body_eci_xyzw
            y[L.S_OMEGA] = omega_body_rad_s
        f_eci, rng = K.force_law_one(y, self.p, self.needs_attitude)
        return PdForceOutput(eci_vector_to_lvlh(f_eci, r_target_eci_m, v_target_eci_m_s), f_eci,
                             float(rng))
