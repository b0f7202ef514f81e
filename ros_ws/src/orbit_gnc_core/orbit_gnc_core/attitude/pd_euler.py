"""PD torque law of paper 001 (eq 28-29) on 3-2-1 Euler angles, or on the quaternion error.

The attitude is regulated to the chaser's orbital frame R (z nadir, y minus the orbit
normal): eq 28 extracts the 3-2-1 angles of A_BR = A(q_BI) C_RI^T, eq 29 is
``T = -K_P [phi, theta, psi] - K_D omega_BR`` per body axis, clipped per axis, with
``omega_BR = omega_BI - A_BR omega_RI`` (eq 6, 15) and omega_RI from the chaser's r, v
(eq 12-14), optionally with the out-of-plane part of the held thrust (eq 12, third row;
the scenario switch ``model.orbital_rate_thrust_term``, which the plant's paper coupling
reads too, so the law and the plant use one omega_RI).
Near theta = +-90 deg the angles are singular: ``euler_singular`` flags |theta| above
``euler_warn_deg``; the quaternion law ``T = -2 K_P q_v - K_D omega_BR`` has no singularity.
The arithmetic is the batch kernel's (:func:`orbit_gnc_core.geo.kernel.torque_law_one`).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..validation import ParameterError, require_choice, require_gains, require_positive

LAWS = ('euler321', 'quaternion', 'off')


@dataclass
class AttitudePdOutput:
    torque_body_N_m: np.ndarray        # (3,) command, body axes [N m]
    euler321_rad: np.ndarray           # (3,) [phi, theta, psi] of body w.r.t. R
    principal_angle_rad: float         # rotation angle of A_BR [rad]
    omega_br_body_rad_s: np.ndarray    # (3,) body rate w.r.t. R, body axes
    euler_singular: bool               # |theta| > euler_warn_deg


class AttitudePdController:
    """PD torque to the orbital frame.

    Parameters
    ----------
    kp_torque_Nm_per_rad, kd_torque_Nms_per_rad : (3,) gains, body axes (table 7)
    torque_max_N_m : per-axis torque limit [N m] (inf = none)
    law : 'euler321' (eq 28-29) | 'quaternion' | 'off' (zero torque)
    mass_kg : chaser mass [kg] (thrust -> acceleration in omega_RI)
    orbital_rate_thrust_term : include the held thrust's out-of-plane part in omega_RI
        (kernel row ``P_WRI_THRUST``; false: the printed omega_RI = [0, -h/r^2, 0])
    euler_warn_deg : |theta| beyond which ``euler_singular`` is set [deg]
    """

    def __init__(self, kp_torque_Nm_per_rad, kd_torque_Nms_per_rad, torque_max_N_m: float = math.inf,
                 law: str = 'euler321', mass_kg: float = 1.0, orbital_rate_thrust_term: bool = True,
                 euler_warn_deg: float = 85.0):
        from ..geo import layout as L

        kp = require_gains('kp_torque_Nm_per_rad', kp_torque_Nm_per_rad)
        kd = require_gains('kd_torque_Nms_per_rad', kd_torque_Nms_per_rad)
        if not torque_max_N_m > 0:
            raise ParameterError(f'torque_max_N_m={torque_max_N_m!r} is invalid: must be > 0')
        self.law = require_choice('law', law, LAWS)
        self.p = np.zeros(L.P_COLS)
        self.p[L.P_KP_TORQUE] = kp
        self.p[L.P_KD_TORQUE] = kd
        self.p[L.P_MASS] = require_positive('mass_kg', mass_kg)
        self.p[L.P_ATT_LAW] = L.ATTITUDE_CODES[law]
        self.p[L.P_TORQUE_MAX] = float(torque_max_N_m)
        self.orbital_rate_thrust_term = bool(orbital_rate_thrust_term)
        self.p[L.P_WRI_THRUST] = 1.0 if self.orbital_rate_thrust_term else 0.0
        self.euler_warn_rad = math.radians(euler_warn_deg)

    @classmethod
    def from_scenario(cls, sc: dict, case: dict | None = None) -> 'AttitudePdController':
        """Table 7 gains, ``limits.torque_max_Nm``, the case's law and thrust term."""
        from ..geo.case import resolve_case
        from ..geo.scenario import limit_si

        case = resolve_case(sc, case)
        a = sc['gains']['attitude']
        return cls(a['kp_torque_Nm_per_rad'], a['kd_torque_Nms_per_rad'],
                   limit_si(sc['limits'].get('torque_max_Nm')), case['attitude_control'],
                   sc['chaser']['mass_kg'], case['orbital_rate_thrust_term'],
                   sc['simulation']['euler_warn_deg'])

    @classmethod
    def from_row(cls, params, euler_warn_deg: float = 85.0) -> 'AttitudePdController':
        """The law of one GEO kernel parameter row (gains, limit, law, mass, thrust term)."""
        from ..geo import layout as L

        p = np.asarray(params, float)
        law = {code: name for name, code in L.ATTITUDE_CODES.items()}[int(p[L.P_ATT_LAW])]
        return cls(p[L.P_KP_TORQUE], p[L.P_KD_TORQUE], float(p[L.P_TORQUE_MAX]), law,
                   float(p[L.P_MASS]), bool(p[L.P_WRI_THRUST]), euler_warn_deg)

    def command(self, q_body_eci_xyzw, omega_body_rad_s, r_chaser_eci_m, v_chaser_eci_m_s,
                force_lvlh_N=None, r_target_eci_m=None, v_target_eci_m_s=None) -> AttitudePdOutput:
        """Torque for the attitude q_body_eci (x, y, z, w), body rate omega_BI [rad/s].

        ``force_lvlh_N`` (the thrust held over the same step, target LVLH axes, with the
        target's ECI state to rotate it) enters omega_RI when ``orbital_rate_thrust_term``.
        """
        from ..geo import kernel as K
        from ..geo import layout as L
        from ..geo.orbit import lvlh_vector_to_eci

        y = np.zeros(L.N_STATE)
        y[L.S_R_T] = r_chaser_eci_m    # rho = 0: the kernel's R_C = R_T - rho is the chaser
        y[L.S_V_T] = v_chaser_eci_m_s
        y[L.S_Q] = q_body_eci_xyzw
        y[L.S_OMEGA] = omega_body_rad_s
        f_eci = np.zeros(3)
        if self.orbital_rate_thrust_term and force_lvlh_N is not None:
            if r_target_eci_m is None or v_target_eci_m_s is None:
                raise ParameterError('force_lvlh_N needs r_target_eci_m and v_target_eci_m_s')
            f_eci = lvlh_vector_to_eci(np.asarray(force_lvlh_N, float), r_target_eci_m, v_target_eci_m_s)
        out, eul = K.torque_law_one(y, self.p, f_eci)
        return AttitudePdOutput(out[L.C_TORQUE].copy(), eul, float(out[L.C_ALPHA]), out[L.C_OMEGA_BR].copy(),
                                bool(abs(eul[L.E_THETA]) > self.euler_warn_rad))
