"""The GEO gain-tuning problem: 12 gains -> one batched closed-loop simulation -> cost.

Decision vector (in the chosen gain-unit reading, as the paper's tables are):
``[K_PF x,y,z, K_DF x,y,z, K_PT x,y,z, K_DT x,y,z]`` (blocks ``layout.G_*``, the order of the
kernel parameter row's gain block ``layout.P_GAINS``).

Two objectives (``pso.objective.kind``; the paper only says "minimise control effort and
fuel", so both are ours):

``physical`` (the default): the bus's actuators and the mission's terms, weights in
``pso.physical.weights`` of the scenario, all in m/s of delta-v::

    J = dv + w_t t_app/1 h + w_miss |rho(T)|/1 km [not approached] + w_s t_settle/1 h
        + w_a alpha(T)/1 deg + w_h torque_impulse/1000 N m s
        + w_fc force_variation/(2 F_max) + w_tc torque_variation/(2 T_max)

flown with the thrust and torque limits of a real bus (``pso.physical.thrust_max_N``,
``torque_max_Nm``), from the tumbling start (the attitude gains only matter when there
is something to do), over ``pso.physical.duration_s``, searched in log10 of the gains
within ``pso.physical.bounds`` (SI, spanning decades).  With saturated actuators the
effort terms alone are flat along ``K_P, K_D -> c K_P, c K_D``; the cycling terms
(a full swing of the command, 2 F_max or 2 T_max, costs w_fc or w_tc) charge the
chattering that high gains cause at the 1 s control period, so the optimum is interior
(measured: docs/geo_model_choices.md).

``paper`` (the objective before issue 11; old results reproduce bit for bit)::

    J = dv + w_t * t_app / 1000 s + w_e * |rho(T)| / 100 m + w_a * alpha(T) / 1 deg

dv [m/s] = sum |F| dt / m; t_app the approach time (|rho| < 100 m and stays), the
horizon if never reached; alpha the final attitude error to the orbital frame.
Weights from ``pso.objective`` in the scenario YAML, no actuator limits beyond the
scenario's ``limits``, linear search within ``pso.bounds``.  Its optimum sits on the
bounds (all three K_PF at the minimum): effort falls with the gains and nothing stops it.

A diverged particle (non-finite state or |rho| > diverge_radius) is masked in the kernel
and costs ``inf`` under either objective.

The default gain reading for the paper objective is per_m: its 2000 s horizon at the 1 s
RK4 step fits 500 x 50 evaluations in seconds.  Under per_km the approach takes days, so
the same search needs ~500x more steps; pass ``gain_unit='per_km'`` with a long
``duration_s`` only if you can afford it.  The physical objective's gains are SI (per_m).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..geo import layout as L
from ..geo.scenario import GAIN_UNITS, mu_si
from ..geo.simulation import initial_state, param_row, spec_from_scenario
from ..missions.geo import MISSION

GAIN_NAMES = [f'{g}_{a}' for g in ('kp_force', 'kd_force', 'kp_torque', 'kd_torque') for a in 'xyz']


OBJECTIVES = ('physical', 'paper')


@dataclass
class GainProblem:
    """Picklable: carries only arrays and floats, so Dask / process workers can run it.

    ``objective`` 'paper' | 'physical' picks :meth:`cost_from_metrics`; ``weights`` are that
    objective's (see the module docstring); ``log_scale``: search log10 of the gains
    (``pso_minimize(..., log_scale=prob.log_scale)``); ``limits`` the (thrust, torque) limits
    of the cycling terms [N, N m].
    """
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
    objective: str = 'paper'
    log_scale: bool = False
    limits: tuple = (np.inf, np.inf)
    kernel: str = 'lanes'       # 'lanes' (the batch kernel) | 'scalar' (its reference, same numbers)

    def params_for(self, x: np.ndarray) -> np.ndarray:
        x = np.atleast_2d(x)
        p = np.repeat(self.base_params[None, :], len(x), axis=0)
        p[:, L.P_FORCE_GAINS] = x[:, L.G_FORCE] * self.force_scale
        p[:, L.P_TORQUE_GAINS] = x[:, L.G_TORQUE]
        return p

    def simulate(self, x: np.ndarray):
        x = np.atleast_2d(x)
        y0 = np.repeat(self.y0[None, :], len(x), axis=0)
        return MISSION.batch.simulate(y0, self.params_for(x), mu=self.mu, dt_s=self.dt_s,
                               duration_s=self.duration_s, record_every=10**9,
                               approach_radius_m=self.approach_radius_m,
                               settle_angle_deg=self.settle_angle_deg,
                               diverge_radius_m=self.diverge_radius_m, kernel=self.kernel)

    def cost_terms(self, m: np.ndarray) -> dict:
        """Each term of the physical objective [m/s] per run (the objective's sum, by name)."""
        if self.objective != 'physical':
            raise ValueError("cost_terms: only the physical objective has named terms")
        w = dict(zip(PHYSICAL_WEIGHTS, self.weights))
        f_max, t_max = self.limits
        missed = np.isnan(m[:, L.M_APPROACH_TIME])
        t_app = np.where(missed, self.duration_s, m[:, L.M_APPROACH_TIME])
        t_set = np.where(np.isnan(m[:, L.M_ATT_SETTLE_TIME]), self.duration_s, m[:, L.M_ATT_SETTLE_TIME])
        return {'delta_v': w['w_delta_v'] * m[:, L.M_DELTA_V],
                'approach_time': w['w_time_per_h'] * t_app / 3600.0,
                'miss': w['w_miss_per_km'] * np.where(missed, m[:, L.M_FINAL_RANGE], 0.0) / 1000.0,
                'attitude_settle': w['w_settle_per_h'] * t_set / 3600.0,
                'attitude_error': w['w_attitude_per_deg'] * m[:, L.M_FINAL_ATT_ERR],
                'torque_impulse': w['w_torque_impulse_per_kNms'] * m[:, L.M_TORQUE_IMPULSE] / 1000.0,
                'thruster_cycling': w['w_thruster_cycle'] * m[:, L.M_FORCE_VARIATION] / (2.0 * f_max),
                'wheel_cycling': w['w_wheel_cycle'] * m[:, L.M_TORQUE_VARIATION] / (2.0 * t_max)}

    def cost_from_metrics(self, m: np.ndarray) -> np.ndarray:
        if self.objective == 'physical':
            j = sum(self.cost_terms(m).values())
            return np.where(m[:, L.M_DIVERGED] > 0, np.inf, j)
        w_t, w_e, w_a = self.weights
        t_app = np.where(np.isnan(m[:, L.M_APPROACH_TIME]), self.duration_s, m[:, L.M_APPROACH_TIME])
        j = (m[:, L.M_DELTA_V] + w_t * t_app / 1000.0 + w_e * m[:, L.M_FINAL_RANGE] / 100.0
             + w_a * m[:, L.M_FINAL_ATT_ERR])
        return np.where(m[:, L.M_DIVERGED] > 0, np.inf, j)

    def __call__(self, x: np.ndarray) -> np.ndarray:
        _, m, _ = self.simulate(x)
        return self.cost_from_metrics(m)


# the physical objective's weights, in this order (pso.physical.weights; units in the YAML)
PHYSICAL_WEIGHTS = ('w_delta_v', 'w_time_per_h', 'w_miss_per_km', 'w_settle_per_h', 'w_attitude_per_deg',
                    'w_torque_impulse_per_kNms', 'w_thruster_cycle', 'w_wheel_cycle')
_BLOCKS = ('kp_force', 'kd_force', 'kp_torque', 'kd_torque')


def _bounds(b: dict) -> tuple[np.ndarray, np.ndarray]:
    lo = np.array([b[k][0] for k in _BLOCKS for _ in range(3)], float)
    hi = np.array([b[k][1] for k in _BLOCKS for _ in range(3)], float)
    return lo, hi


def objective_of(sc: dict, objective: str | None = None) -> str:
    """The objective a tuning uses: ``objective``, else ``pso.objective.kind``, else physical when
    the scenario has a ``pso.physical`` section (paper otherwise: an older scenario file)."""
    from ..validation import ParameterError, require_choice
    cfg = sc['pso']
    kind = objective or cfg['objective'].get('kind', 'physical' if 'physical' in cfg else 'paper')
    if kind == 'physical' and 'physical' not in cfg:
        raise ParameterError("objective='physical' is invalid for this scenario: it has no pso.physical "
                             "section; allowed 'paper'")
    return require_choice('objective', kind, OBJECTIVES)


def make_problem(sc: dict, *, gain_unit: str | None = None, duration_s: float | None = None,
                 dt_s: float | None = None, objective: str | None = None) -> GainProblem:
    """The tuning problem of the scenario's ``pso`` section under ``objective``
    ('physical' | 'paper'; default ``pso.objective.kind``)."""
    cfg = sc['pso']
    kind = objective_of(sc, objective)
    sim = sc['simulation']
    if kind == 'paper':
        unit = gain_unit or cfg['gain_unit']
        spec = spec_from_scenario(sc, 'pso', gains='coupled', gain_unit=unit, coupling=cfg['coupling'],
                                  attitude_case=cfg['attitude_case'],
                                  attitude_control=cfg['attitude_control'])
        lo, hi = _bounds(cfg['bounds'])
        o = cfg['objective']
        return GainProblem(initial_state(sc, spec), param_row(sc, spec), GAIN_UNITS[unit], mu_si(sc),
                           float(dt_s or cfg['dt_s']), float(duration_s or cfg['duration_s']),
                           float(sim['approach_radius_m']), float(sim['settle_angle_deg']),
                           float(sim['diverge_radius_m']),
                           (float(o['w_time_per_1000s']), float(o['w_final_error_per_100m']),
                            float(o['w_attitude_per_deg'])), lo, hi)
    ph = cfg['physical']
    if gain_unit not in (None, 'per_m'):
        from ..validation import ParameterError
        raise ParameterError(f"gain_unit={gain_unit!r} is invalid with the physical objective: its gains "
                             f"are SI (per_m); allowed per_m, or objective 'paper'")
    spec = spec_from_scenario(sc, 'pso', gains='coupled', gain_unit='per_m', coupling=cfg['coupling'],
                              attitude_case=ph['attitude_case'], attitude_control=cfg['attitude_control'])
    p = param_row(sc, spec)
    f_max, t_max = float(ph['thrust_max_N']), float(ph['torque_max_Nm'])
    p[L.P_THRUST_MAX] = f_max
    p[L.P_TORQUE_MAX] = t_max
    lo, hi = _bounds(ph['bounds'])
    w = ph['weights']
    return GainProblem(initial_state(sc, spec), p, 1.0, mu_si(sc),
                       float(dt_s or ph['dt_s']), float(duration_s or ph['duration_s']),
                       float(sim['approach_radius_m']), float(sim['settle_angle_deg']),
                       float(sim['diverge_radius_m']), tuple(float(w[k]) for k in PHYSICAL_WEIGHTS),
                       lo, hi, 'physical', ph.get('search', 'log') == 'log', (f_max, t_max))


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
