"""The GEO gain-tuning problem: 12 gains -> one batched closed-loop simulation -> cost.

Decision vector (in the chosen gain-unit reading, as the paper's tables are):
``[K_PF x,y,z, K_DF x,y,z, K_PT x,y,z, K_DT x,y,z]`` (blocks ``layout.G_*``, the order of the
kernel parameter row's gain block ``layout.P_GAINS``).

Objective (the paper only says "minimise control effort and fuel"; this one is ours)::

    J = dv + w_t * t_app / 1000 s + w_e * |rho(T)| / 100 m + w_a * alpha(T) / 1 deg

dv [m/s] = sum |F| dt / m; t_app the approach time (|rho| < 100 m and stays), the
horizon if never reached; alpha the final attitude error to the orbital frame.
Weights from ``pso.objective`` in the scenario YAML.  A diverged particle (non-finite
state or |rho| > diverge_radius) is masked in the kernel and costs ``inf``.

The default gain reading for tuning is per_m: its 2000 s horizon at the 1 s RK4 step
fits 500 x 50 evaluations in seconds.  Under per_km the approach takes days, so the
same search needs ~500x more steps; pass ``gain_unit='per_km'`` with a long
``duration_s`` only if you can afford it.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..geo import layout as L
from ..geo.scenario import GAIN_UNITS, mu_si
from ..geo.simulation import initial_state, param_row, simulate_arrays, spec_from_scenario

GAIN_NAMES = [f'{g}_{a}' for g in ('kp_force', 'kd_force', 'kp_torque', 'kd_torque') for a in 'xyz']


@dataclass
class GainProblem:
    """Picklable: carries only arrays and floats, so Dask / process workers can run it."""
    y0: np.ndarray
    base_params: np.ndarray
    force_scale: float
    mu: float
    dt_s: float
    duration_s: float
    approach_radius_m: float
    settle_angle_deg: float
    diverge_radius_m: float
    weights: tuple
    lower: np.ndarray
    upper: np.ndarray

    def params_for(self, x: np.ndarray) -> np.ndarray:
        x = np.atleast_2d(x)
        p = np.repeat(self.base_params[None, :], len(x), axis=0)
        p[:, L.P_FORCE_GAINS] = x[:, L.G_FORCE] * self.force_scale
        p[:, L.P_TORQUE_GAINS] = x[:, L.G_TORQUE]
        return p

    def simulate(self, x: np.ndarray):
        x = np.atleast_2d(x)
        y0 = np.repeat(self.y0[None, :], len(x), axis=0)
        return simulate_arrays(y0, self.params_for(x), mu=self.mu, dt_s=self.dt_s,
                               duration_s=self.duration_s, record_every=10**9,
                               approach_radius_m=self.approach_radius_m,
                               settle_angle_deg=self.settle_angle_deg,
                               diverge_radius_m=self.diverge_radius_m)

    def cost_from_metrics(self, m: np.ndarray) -> np.ndarray:
        w_t, w_e, w_a = self.weights
        t_app = np.where(np.isnan(m[:, L.M_APPROACH_TIME]), self.duration_s, m[:, L.M_APPROACH_TIME])
        j = (m[:, L.M_DELTA_V] + w_t * t_app / 1000.0 + w_e * m[:, L.M_FINAL_RANGE] / 100.0
             + w_a * m[:, L.M_FINAL_ATT_ERR])
        return np.where(m[:, L.M_DIVERGED] > 0, np.inf, j)

    def __call__(self, x: np.ndarray) -> np.ndarray:
        _, m, _ = self.simulate(x)
        return self.cost_from_metrics(m)


def make_problem(sc: dict, *, gain_unit: str | None = None, duration_s: float | None = None,
                 dt_s: float | None = None) -> GainProblem:
    cfg = sc['pso']
    unit = gain_unit or cfg['gain_unit']
    spec = spec_from_scenario(sc, 'pso', gains='coupled', gain_unit=unit, coupling=cfg['coupling'],
                              attitude_case=cfg['attitude_case'],
                              attitude_control=cfg['attitude_control'])
    b = cfg['bounds']
    lo = np.array([b[k][0] for k in ('kp_force', 'kd_force', 'kp_torque', 'kd_torque') for _ in range(3)], float)
    hi = np.array([b[k][1] for k in ('kp_force', 'kd_force', 'kp_torque', 'kd_torque') for _ in range(3)], float)
    o = cfg['objective']
    sim = sc['simulation']
    return GainProblem(initial_state(sc, spec), param_row(sc, spec), GAIN_UNITS[unit], mu_si(sc),
                       float(dt_s or cfg['dt_s']), float(duration_s or cfg['duration_s']),
                       float(sim['approach_radius_m']), float(sim['settle_angle_deg']),
                       float(sim['diverge_radius_m']),
                       (float(o['w_time_per_1000s']), float(o['w_final_error_per_100m']),
                        float(o['w_attitude_per_deg'])), lo, hi)


def paper_gains_vector(sc: dict) -> np.ndarray:
    """Tables 6 and 7 as a decision vector (table units)."""
    g, a = sc['gains']['coupled'], sc['gains']['attitude']
    return np.concatenate([g['kp_force'], g['kd_force'], a['kp_torque_Nm_per_rad'],
                           a['kd_torque_Nms_per_rad']]).astype(float)


def gains_to_ros_params(x: np.ndarray, gain_unit: str, meta: dict | None = None) -> dict:
    """ROS 2 parameter-file dict (``--params-file``) for orbit_mpc_node and attitude_pd_node, SI."""
    s = GAIN_UNITS[gain_unit]
    x = np.asarray(x, float)
    mpc = {'controller': 'pd',
           'pd_kp_force_N_per_m': [float(v) for v in x[L.G_KP_FORCE] * s],
           'pd_kd_force_N_s_per_m': [float(v) for v in x[L.G_KD_FORCE] * s]}
    att = {'kp_torque_Nm_per_rad': [float(v) for v in x[L.G_KP_TORQUE]],
           'kd_torque_Nms_per_rad': [float(v) for v in x[L.G_KD_TORQUE]]}
    out = {'/**': {'ros__parameters': {}},
           'orbit_mpc_node': {'ros__parameters': mpc},
           'attitude_pd_node': {'ros__parameters': att}}
    if meta:
        out['/**']['ros__parameters'] = {'tuning_' + k: v for k, v in meta.items()}
    return out
