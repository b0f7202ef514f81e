"""Run descriptions -> batched kernel inputs -> per-run results, for experiments, PSO and campaigns.

A :class:`RunSpec` names one closed-loop run (gains, coupling model, attitude case and
control); :func:`simulate_runs` stacks any number of them into one batch for
:func:`orbit_gnc_core.geo.lanes.simulate_batch` (the lane kernel; the scalar reference is
:func:`orbit_gnc_core.geo.kernel.simulate_batch_scalar`, equal bit for bit).
"""
from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field

import numpy as np

from ..attitude.dynamics import orbital_frame_dcm, orbital_rate_R
from ..attitude.quaternion import (EulerSingularityWarning, dcm_from_euler321,
                                   euler321_rates_to_body_rates, quat_from_dcm)
from ..validation import ParameterError, require_choice, require_positive
from . import kernel as K
from . import lanes
from . import layout as L
from .orbit import initial_relative_state
from .scenario import (ATTITUDE_CONTROLS, COUPLINGS, force_gains_si, limit_si, mu_si,
                       target_elements_si)


@dataclass
class RunSpec:
    """One run. Force gains in SI [N/m, N s/m]; torque gains [N m/rad, N m s/rad]."""
    name: str
    kp_force_N_per_m: np.ndarray
    kd_force_N_s_per_m: np.ndarray
    kp_torque_Nm_per_rad: np.ndarray
    kd_torque_Nms_per_rad: np.ndarray
    coupling: str = 'none'
    attitude_control: str = 'euler321'
    euler_deg: np.ndarray = field(default_factory=lambda: np.zeros(3))
    euler_rates_deg_s: np.ndarray = field(default_factory=lambda: np.zeros(3))
    mass_kg: float | None = None
    rho_offset_m: np.ndarray = field(default_factory=lambda: np.zeros(3))
    rho_dot_offset_m_s: np.ndarray = field(default_factory=lambda: np.zeros(3))
    orbital_rate_thrust_term: bool = True   # omega_RI includes the held thrust (model.orbital_rate_thrust_term)
    meta: dict = field(default_factory=dict)


def model_thrust_term(sc: dict) -> bool:
    """The scenario's reading of omega_RI (``model.orbital_rate_thrust_term``, default true)."""
    return bool(sc.get('model', {}).get('orbital_rate_thrust_term', True))


def spec_from_scenario(sc: dict, name: str, *, gains: str, gain_unit: str, coupling: str,
                       attitude_case: str, attitude_control: str,
                       orbital_rate_thrust_term: bool | None = None, **kw) -> RunSpec:
    """Build a RunSpec from the scenario's tables (gains = 'decoupled' | 'coupled').

    ``orbital_rate_thrust_term`` None: the scenario's ``model.orbital_rate_thrust_term``.
    """
    require_choice('gains', gains, ('decoupled', 'coupled'))
    require_choice('coupling', coupling, COUPLINGS)
    require_choice('attitude_control', attitude_control, ATTITUDE_CONTROLS)
    require_choice('attitude_case', attitude_case, sc['initial_attitude'])
    g = sc['gains'][gains]
    a = sc['gains']['attitude']
    att = sc['initial_attitude'][attitude_case]
    thrust = (model_thrust_term(sc) if orbital_rate_thrust_term is None
              else bool(orbital_rate_thrust_term))
    return RunSpec(name=name,
                   kp_force_N_per_m=force_gains_si(g['kp_force'], gain_unit),
                   kd_force_N_s_per_m=force_gains_si(g['kd_force'], gain_unit),
                   kp_torque_Nm_per_rad=np.asarray(a['kp_torque_Nm_per_rad'], float),
                   kd_torque_Nms_per_rad=np.asarray(a['kd_torque_Nms_per_rad'], float),
                   coupling=coupling, attitude_control=attitude_control,
                   euler_deg=np.asarray(att['euler_deg'], float),
                   euler_rates_deg_s=np.asarray(att['euler_rates_deg_s'], float),
                   orbital_rate_thrust_term=thrust,
                   meta=dict(gains=gains, gain_unit=gain_unit, coupling=coupling,
                             attitude_case=attitude_case, attitude_control=attitude_control,
                             orbital_rate_thrust_term=thrust),
                   **kw)


def initial_state(sc: dict, spec: RunSpec) -> np.ndarray:
    """Kernel state (N_STATE, layout ``S_*``) at t = 0.

    Table 4's angles are 3-2-1 angles of the body w.r.t. the chaser's orbital frame R and
    its rates are Euler-angle rates: omega_BR = E(angles) rates, then
    omega_BI = omega_BR + A_BR omega_RI (eq 6, 15).
    """
    r_t, v_t, rho, rho_dot = initial_relative_state(target_elements_si(sc),
                                                    float(sc['chaser']['delta_a_km']) * 1e3, mu_si(sc))
    rho = rho + spec.rho_offset_m
    rho_dot = rho_dot + spec.rho_dot_offset_m_s
    r_c, v_c = r_t - rho, v_t - rho_dot
    eul = np.radians(spec.euler_deg)
    a_br = dcm_from_euler321(*eul)
    c_ri = orbital_frame_dcm(r_c, v_c)
    a_bi = a_br @ c_ri
    q_bi = quat_from_dcm(a_bi)
    w_br = euler321_rates_to_body_rates(eul, np.radians(spec.euler_rates_deg_s))
    w_bi = w_br + a_br @ orbital_rate_R(r_c, v_c)
    y = np.empty(L.N_STATE)
    y[L.S_RHO], y[L.S_RHO_DOT], y[L.S_R_T], y[L.S_V_T] = rho, rho_dot, r_t, v_t
    y[L.S_Q], y[L.S_OMEGA] = q_bi, w_bi
    y[L.S_H_WHEEL] = np.asarray(sc['chaser'].get('wheel_momentum0_Nms', [0, 0, 0]), float)
    return y


def param_row(sc: dict, spec: RunSpec) -> np.ndarray:
    """The kernel parameter row (P_COLS, layout ``P_*``) of a run."""
    p = np.empty(L.P_COLS)
    p[L.P_KP_FORCE] = spec.kp_force_N_per_m
    p[L.P_KD_FORCE] = spec.kd_force_N_s_per_m
    p[L.P_KP_TORQUE] = spec.kp_torque_Nm_per_rad
    p[L.P_KD_TORQUE] = spec.kd_torque_Nms_per_rad
    p[L.P_INERTIA] = sc['chaser']['inertia_kg_m2']
    p[L.P_MASS] = spec.mass_kg if spec.mass_kg is not None else sc['chaser']['mass_kg']
    p[L.P_LEVER_ARM] = sc['chaser']['lever_arm_body_m']
    p[L.P_COUPLING] = L.COUPLING_CODES[spec.coupling]
    p[L.P_ATT_LAW] = L.ATTITUDE_CODES[spec.attitude_control]
    p[L.P_THRUST_MAX] = limit_si(sc['limits'].get('thrust_max_N'))
    p[L.P_TORQUE_MAX] = limit_si(sc['limits'].get('torque_max_Nm'))
    p[L.P_WRI_THRUST] = 1.0 if spec.orbital_rate_thrust_term else 0.0
    return p


@dataclass
class BatchResult:
    names: list
    t_s: np.ndarray          # (n_rec,)
    metrics: np.ndarray      # (B, N_METRICS), columns layout.M_*
    records: np.ndarray      # (B, n_rec, N_REC), columns layout.R_*
    y_final: np.ndarray      # (B, N_STATE)

    def metric_dict(self, b: int) -> dict:
        out = {}
        for k, name in enumerate(L.METRIC_NAMES):
            v = float(self.metrics[b, k])
            out[name] = None if math.isnan(v) else v
        out['diverged'] = bool(self.metrics[b, L.M_DIVERGED])
        out['euler_singular_steps'] = int(self.metrics[b, L.M_EULER_SINGULAR])
        return out


def simulate_arrays(y0, params, *, mu, dt_s, duration_s, record_every=1, approach_radius_m=100.0,
                    settle_angle_deg=1.0, diverge_radius_m=1e8, with_attitude=True,
                    euler_warn_deg=85.0, continuous=False, kernel='lanes'):
    """Thin validated wrapper over the compiled batch kernel.

    ``continuous``: control laws evaluated at every RK4 stage instead of held over the step
    (the reference for the zero-order hold's effect). ``kernel``: 'lanes' (the batch
    kernel, :mod:`.lanes`) or 'scalar' (its one-run-at-a-time reference, ZOH only; equal
    bit for bit).
    """
    require_positive('dt_s', dt_s)
    require_positive('duration_s', duration_s)
    require_choice('kernel', kernel, ('lanes', 'scalar'))
    n_steps = int(round(duration_s / dt_s))
    if n_steps < 1:
        raise ParameterError(f'duration_s={duration_s!r} is invalid: needs >= one step of dt_s={dt_s}')
    args = (np.ascontiguousarray(y0, float), np.ascontiguousarray(params, float),
            float(mu), float(dt_s), n_steps, max(1, int(record_every)),
            float(approach_radius_m), math.radians(settle_angle_deg),
            float(diverge_radius_m), bool(with_attitude), math.radians(euler_warn_deg))
    if kernel == 'scalar':
        if continuous:
            raise ParameterError("kernel='scalar' is invalid with continuous=True: allowed kernel='lanes'")
        return K.simulate_batch_scalar(*args)
    return lanes.simulate_batch(*args, bool(continuous))


def simulate_runs(sc: dict, specs: list[RunSpec], *, duration_s: float, dt_s: float | None = None,
                  record_every: int = 1, continuous: bool = False) -> BatchResult:
    """Integrate all ``specs`` as one batch; warns if any run neared the Euler singularity.

    ``continuous``: control evaluated at every RK4 stage (no zero-order hold).
    """
    sim = sc['simulation']
    dt = float(dt_s if dt_s is not None else sim['dt_s'])
    y0 = np.stack([initial_state(sc, s) for s in specs])
    params = np.stack([param_row(sc, s) for s in specs])
    from ..missions.geo import MISSION   # the mission's batch port (imported late: it imports us)
    y, metrics, rec = MISSION.batch.simulate(
        y0, params, mu=mu_si(sc), dt_s=dt, duration_s=duration_s, record_every=record_every,
        approach_radius_m=sim['approach_radius_m'], settle_angle_deg=sim['settle_angle_deg'],
        diverge_radius_m=sim['diverge_radius_m'], with_attitude=True,
        euler_warn_deg=sim['euler_warn_deg'], continuous=continuous)
    n_rec = rec.shape[1]
    t = np.arange(n_rec) * dt * max(1, int(record_every))
    bad = [s.name for s, m in zip(specs, metrics) if m[L.M_EULER_SINGULAR] > 0 and s.attitude_control == 'euler321']
    if bad:
        warnings.warn(f'3-2-1 Euler angles passed |theta| > {sim["euler_warn_deg"]} deg in runs {bad}: '
                      f'the Euler PD law is near its singularity there', EulerSingularityWarning)
    return BatchResult([s.name for s in specs], t, metrics, rec, y)
