"""The GEO truth plant as an object: translation + attitude, stepped with held commands.

Wraps the batch kernel's own physics (:func:`orbit_gnc_core.geo.kernel.rk4_step_one`:
eq 5 with the cubes, eq 10-11 and 19, the switchable coupling of eq 21-22) for one
run, so a lockstep loop (in process or over DDS) integrates exactly what
:func:`~orbit_gnc_core.geo.simulation.simulate_runs` integrates.

Commands arrive as a force in the target's LVLH axes [N] and a torque in body axes
[N m], held over the step (ZOH); the plant clips both per axis at its own limits (a
plant never trusts a command) and converts the force to ECI for the kernel.
"""
from __future__ import annotations

import math

import numpy as np

from ..state_check import position_failure, vector_failure
from ..validation import require_positive
from . import kernel as K
from . import layout as L
from .case import case_spec, resolve_case
from .orbit import eci_vector_to_lvlh, lvlh_vector_to_eci, to_lvlh
from .scenario import limit_si, mu_si
from .simulation import initial_state, param_row


def applied_force_lvlh(force_lvlh_N, r_target_eci_m, v_target_eci_m_s, max_force_N) -> np.ndarray:
    """The force [N, LVLH] the plant applies for a commanded one: clipped per ECI axis at
    ``max_force_N`` [N], as the PD force law (eq 26-27, per ECI axis) and the batch kernel do.

    Clipping the LVLH components instead gave another trajectory whenever a limit was reached
    (1.3 km apart after 600 s on a saturating PSO particle, test_geo_batch_port.py).
    """
    f = np.asarray(force_lvlh_N, float)
    f_eci = lvlh_vector_to_eci(f, r_target_eci_m, v_target_eci_m_s)
    if np.all(np.abs(f_eci) <= max_force_N):
        return f.copy()        # within the limits: the command itself, bit for bit
    f_eci = np.clip(f_eci, -max_force_N, max_force_N)
    return eci_vector_to_lvlh(f_eci, r_target_eci_m, v_target_eci_m_s)


class GeoPlant:
    """One GEO run's state (N_STATE, layout ``S_*``), integrated by fixed RK4 steps.

    Parameters
    ----------
    y0 : (N_STATE,) kernel state (rho, rho_dot, r_T, v_T ECI; q_body_eci; omega_body; h_wheel)
    params : (P_COLS,) kernel parameter row (inertia, mass, lever arm, coupling code)
    mu_m3_s2 : gravitational parameter [m^3/s^2]
    max_force_N, max_torque_N_m : per-axis limits [N] (ECI axes: the PD force law acts and
        saturates per ECI axis, eq 26-27, and so does the batch kernel), [N m] (body axes);
        inf = none
    """

    frame = 'lvlh'

    def __init__(self, y0, params, mu_m3_s2: float, max_force_N: float = math.inf,
                 max_torque_N_m: float = math.inf):
        self.y = np.array(y0, dtype=float)
        self.p = np.array(params, dtype=float)
        self.mu_m3_s2 = require_positive('mu_m3_s2', mu_m3_s2)
        self.max_force_N = float(max_force_N)
        self.max_torque_N_m = float(max_torque_N_m)
        self.t_s = 0.0
        self.last_applied_N = np.zeros(3)
        self.last_applied_N_m = np.zeros(3)

    @classmethod
    def from_scenario(cls, sc: dict, case: dict | None = None) -> 'GeoPlant':
        """Plant of a case (:func:`~orbit_gnc_core.geo.case.resolve_case`), limits from ``limits``."""
        case = resolve_case(sc, case)
        spec = case_spec(sc, case)
        return cls(initial_state(sc, spec), param_row(sc, spec), mu_si(sc),
                   limit_si(sc['limits'].get('thrust_max_N')),
                   limit_si(sc['limits'].get('torque_max_Nm')))

    @property
    def mass_kg(self) -> float:
        return float(self.p[L.P_MASS])

    def state(self) -> np.ndarray:
        """Copy of the kernel state (N_STATE, layout ``S_*``)."""
        return self.y.copy()

    def relative_state_eci(self) -> np.ndarray:
        """(6,) rho = R_T - R_C [m] and its inertial rate [m/s], ECI axes."""
        return self.y[L.S_REL].copy()

    def relative_state_lvlh(self) -> np.ndarray:
        """(6,) rho [m] and its rate seen in the target's rotating LVLH frame [m/s], LVLH axes."""
        rho, rho_dot = to_lvlh(self.y[L.S_RHO], self.y[L.S_RHO_DOT], self.y[L.S_R_T], self.y[L.S_V_T])
        return np.concatenate([rho, rho_dot])

    def target_eci(self) -> tuple[np.ndarray, np.ndarray]:
        """Target (the LVLH origin) ECI position [m] and velocity [m/s]."""
        return self.y[L.S_R_T].copy(), self.y[L.S_V_T].copy()

    reference_eci = target_eci

    def chaser_eci(self) -> tuple[np.ndarray, np.ndarray]:
        """Chaser ECI position [m] and velocity [m/s]: R_C = R_T - rho."""
        return self.y[L.S_R_T] - self.y[L.S_RHO], self.y[L.S_V_T] - self.y[L.S_RHO_DOT]

    def quaternion_xyzw(self) -> np.ndarray:
        """q_body_eci (Sidi, scalar last = ROS (x, y, z, w))."""
        return self.y[L.S_Q].copy()

    def omega_body_rad_s(self) -> np.ndarray:
        """Body rate w.r.t. inertial space [rad/s], body axes."""
        return self.y[L.S_OMEGA].copy()

    def wheel_momentum_body_Nms(self) -> np.ndarray:
        return self.y[L.S_H_WHEEL].copy()

    def disturbance_lvlh(self) -> np.ndarray:
        """Modelled disturbance acceleration [m/s^2]: none in the GEO model (two-body only)."""
        return np.zeros(3)

    def force_lvlh_to_eci(self, force_lvlh_N) -> np.ndarray:
        return lvlh_vector_to_eci(np.asarray(force_lvlh_N, float), self.y[L.S_R_T], self.y[L.S_V_T])

    def force_eci_to_lvlh(self, force_eci_N) -> np.ndarray:
        return eci_vector_to_lvlh(np.asarray(force_eci_N, float), self.y[L.S_R_T], self.y[L.S_V_T])

    def failure(self) -> str | None:
        """Why the state cannot be stepped on (non-finite, the chaser below the Earth's surface), or None."""
        return vector_failure(self.y, 'state') or position_failure(self.chaser_eci()[0], 'chaser')

    def step(self, force_lvlh_N, torque_body_N_m, dt_s: float) -> tuple[np.ndarray, np.ndarray]:
        """Hold the clipped commands over ``dt_s`` [s]; returns (applied force LVLH, torque body).

        The force is clipped per ECI axis (:func:`applied_force_lvlh`), the torque per body axis.
        """
        f = applied_force_lvlh(force_lvlh_N, self.y[L.S_R_T], self.y[L.S_V_T], self.max_force_N)
        f_eci = self.force_lvlh_to_eci(f)
        tq = np.clip(np.asarray(torque_body_N_m, float), -self.max_torque_N_m, self.max_torque_N_m)
        self.y = K.rk4_step_one(self.y, self.p, f_eci, tq, self.mu_m3_s2, float(dt_s), True)
        self.t_s += float(dt_s)
        self.last_applied_N = f
        self.last_applied_N_m = tq
        return f, tq
