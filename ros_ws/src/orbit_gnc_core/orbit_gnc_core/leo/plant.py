"""The LEO truth plant: chaser and reference propagated in ECI, thrust held in Hill axes.

The plant owns simulated time. Each :meth:`LeoPlant.step` applies a thrust
command [N, Hill axes] held constant (zero-order hold) over ``dt_s``,
saturated per axis at the thruster limit (a plant never trusts a command),
integrated with fixed RK4 substeps (deterministic, for lockstep runs) or
adaptive DOP853 (reference accuracy).
"""
from __future__ import annotations

import numpy as np

from ..dynamics.frames import hill_dcm, hill_to_eci_state
from ..dynamics.integrators import dop853_propagate, rk4_propagate
from ..dynamics.kepler import elements_to_rv
from ..saturation import saturate_thrust
from ..state_check import position_failure, vector_failure
from ..validation import require_choice, require_positive, require_vector
from .fast_frames import hill_relative_from_pair
from .fast_propagator import pack_force_model, pair_perturbation, reference_accel, rk4_chaser, \
    rk4_reference_stages
from .force_model import LeoForceModel


def reference_state_from_scenario(sc: dict, mu_m3_s2: float, r_eq_m: float):
    """ECI state (r [m], v [m/s]) of the reference orbit from the scenario's Keplerian elements."""
    orb = sc['orbit']
    altitude = require_positive('orbit.altitude_m', orb['altitude_m'])
    ecc = float(orb.get('eccentricity', 0.0))
    return elements_to_rv(r_eq_m + altitude, ecc, np.radians(orb['inclination_deg']),
                          np.radians(orb['raan_deg']), np.radians(orb['arg_perigee_deg']),
                          np.radians(orb.get('true_anomaly_deg', 0.0)), mu_m3_s2)


class LeoPlant:
    """Nonlinear truth model of the chaser/reference pair.

    Parameters
    ----------
    force_model : LeoForceModel
    rv_pair_eci : (2, 6) initial [r, v] of chaser (row 0) and reference (row 1), m and m/s
    mass_kg : chaser mass [kg]
    max_force_N : (3,) per-axis thrust limit [N]
    plant_step_s : RK4 substep [s]
    integrator : 'rk4' | 'dop853'
    """

    def __init__(self, force_model: LeoForceModel, rv_pair_eci: np.ndarray, mass_kg: float,
                 max_force_N, plant_step_s: float = 1.0, integrator: str = 'rk4'):
        self.force_model = force_model
        self.mass_kg = require_positive('spacecraft.mass_kg', mass_kg)
        self.max_force_N = require_vector('thrusters.max_force_N', max_force_N, 3)
        if np.any(self.max_force_N < 0):
            raise ValueError(f'thrusters.max_force_N={self.max_force_N.tolist()} is invalid: must be >= 0')
        self.plant_step_s = require_positive('simulation.plant_step_s', plant_step_s)
        self.integrator = require_choice('simulation.integrator', integrator,
                                         {'rk4', 'rk4_numpy', 'dop853'})
        self._packed = pack_force_model(force_model)
        self._rv = np.array(rv_pair_eci, dtype=float).reshape(2, 6)
        self.t_s = 0.0
        self.last_applied_N = np.zeros(3)
        self._prepared = None   # (dt_s, the _rv it was made from, stages, final reference): prepare_step

    @classmethod
    def from_scenario(cls, sc: dict) -> 'LeoPlant':
        force_model = LeoForceModel.from_scenario(sc)
        e = force_model.earth
        r_ref, v_ref = reference_state_from_scenario(sc, e.mu_m3_s2, e.r_eq_m)
        init = sc['initial_state_hill']
        x0_hill = np.concatenate((require_vector('initial_state_hill.position_m', init['position_m'], 3),
                                  require_vector('initial_state_hill.velocity_m_s', init['velocity_m_s'], 3)))
        rv_pair = np.zeros((2, 6))
        rv_pair[1] = np.concatenate((r_ref, v_ref))
        a_ref = force_model.pair_rhs(np.vstack((rv_pair[1], rv_pair[1])), np.zeros(3))[1, 3:]
        r_c, v_c = hill_to_eci_state(r_ref, v_ref, x0_hill, a_ref)
        rv_pair[0] = np.concatenate((r_c, v_c))
        sim = sc['simulation']
        return cls(force_model, rv_pair, sc['spacecraft']['mass_kg'], sc['thrusters']['max_force_N'],
                   sim.get('plant_step_s', 1.0), sim.get('integrator', 'rk4'))

    # -- state access -------------------------------------------------------
    def chaser_eci(self):
        """Chaser (r [m], v [m/s]) in ECI."""
        return self._rv[0, :3].copy(), self._rv[0, 3:].copy()

    def reference_eci(self):
        """Reference (r [m], v [m/s]) in ECI."""
        return self._rv[1, :3].copy(), self._rv[1, 3:].copy()

    def reference_accel_eci(self) -> np.ndarray:
        """Total acceleration of the reference [m/s^2] (gravity + what it feels)."""
        return reference_accel(self._rv.reshape(-1), *self._packed)

    def relative_state_hill(self) -> np.ndarray:
        """Exact Hill relative state [dx dy dz dvx dvy dvz] (m, m/s), from the two ECI states.

        Compiled (``fast_frames``); ``eci_to_hill_relative`` is the numpy reference.
        """
        return hill_relative_from_pair(self._rv.reshape(-1), *self._packed)

    def disturbance_hill(self) -> np.ndarray:
        """Modelled differential perturbation (chaser minus reference) [m/s^2], Hill axes."""
        a_pair = pair_perturbation(self._rv.reshape(-1), *self._packed)
        return hill_dcm(self._rv[1, :3], self._rv[1, 3:]) @ (a_pair[0] - a_pair[1])

    def failure(self) -> str | None:
        """Why the state cannot be stepped on (non-finite, a body below the Earth's surface), or None."""
        rv = self._rv
        return (vector_failure(rv, 'ECI state') or position_failure(rv[0, :3], 'chaser')
                or position_failure(rv[1, :3], 'reference'))

    # -- stepping -----------------------------------------------------------
    def saturate(self, u_hill_N) -> np.ndarray:
        """Per-axis clip to the thruster limits; non-finite commands become zero thrust."""
        return saturate_thrust(np.asarray(u_hill_N, dtype=float).reshape(3), self.max_force_N)

    def prepare_step(self, dt_s: float) -> None:
        """Integrate the reference over the next ``dt_s`` [s] now, ahead of the thrust.

        The reference never depends on the chaser or the thrust, so a lockstep
        plant calls this while it waits for its controllers; :meth:`step` then
        integrates only the chaser. The result is bit for bit the same with or
        without it (``rk4`` only; the other integrators ignore it).
        """
        if self.integrator != 'rk4':
            return
        stages, ref_final = rk4_reference_stages(self._rv.reshape(-1), dt_s, self.plant_step_s,
                                                 *self._packed)
        self._prepared = (dt_s, self._rv, stages, ref_final)

    def _prepared_for(self, dt_s: float):
        p = self._prepared
        # _rv is replaced (never changed in place) by each step: identity marks the state.
        if p is None or p[0] != dt_s or p[1] is not self._rv:
            self.prepare_step(dt_s)
            p = self._prepared
        return p

    def step(self, u_hill_N, dt_s: float) -> np.ndarray:
        """Advance ``dt_s`` [s] with thrust ``u_hill_N`` [N] held in Hill axes; return the applied thrust."""
        dt_s = require_positive('dt_s', dt_s)
        u = self.saturate(u_hill_N)
        a_thrust_hill = u / self.mass_kg
        if self.integrator == 'rk4':  # rk4_pair, split: reference (maybe ahead of time), then chaser
            _, _, stages, ref_final = self._prepared_for(dt_s)
            y1 = rk4_chaser(self._rv.reshape(-1), stages, ref_final, a_thrust_hill, dt_s, *self._packed)
            self._prepared = None
        else:
            y1 = self._propagate_numpy(a_thrust_hill, dt_s)
        self._rv = y1.reshape(2, 6)
        self.t_s += dt_s
        self.last_applied_N = u
        return u

    def _propagate_numpy(self, a_thrust_hill, dt_s):
        """Readable numpy path: 'rk4_numpy' (same RK4 as the compiled one) or 'dop853'."""
        fm = self.force_model

        def rhs(_t, y):
            pair = y.reshape(2, 6)
            a_eci = hill_dcm(pair[1, :3], pair[1, 3:]).T @ a_thrust_hill
            return fm.pair_rhs(pair, a_eci).reshape(-1)

        y0 = self._rv.reshape(-1)
        if self.integrator == 'rk4_numpy':
            return rk4_propagate(rhs, self.t_s, y0, dt_s, self.plant_step_s)
        return dop853_propagate(rhs, self.t_s, y0, dt_s)

