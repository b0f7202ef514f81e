"""GEO run metrics from a lockstep trajectory, with the batch kernel's definitions.

The kernel (:func:`orbit_gnc_core.geo.kernel._run_one`) computes its metrics inline;
this is the same bookkeeping over a logged trajectory (states at t_0..t_N, commands
held over [t_k, t_k+1)), so the in-process loop and the node graph report alike.
"""
from __future__ import annotations

import math

import numpy as np

from . import kernel as K
from . import layout as L
from .orbit import lvlh_vector_to_eci


def trajectory_metrics(sc: dict, params, t_s, states, force_N, torque_N_m) -> dict:
    """Metrics of ``K.METRIC_NAMES`` (None where not reached).

    Parameters
    ----------
    params : (P_COLS,) kernel parameter row of the run (coupling, lever arm, mass)
    t_s : (N+1,) sample times [s]; states : (N+1, N_STATE) kernel states
    force_N : (N, 3) applied force, target LVLH axes [N] (rotated to ECI with the states'
        target orbit for the variation metric, as the plant applies it)
    torque_N_m : (N, 3) applied torque, body axes [N m]
    """
    sim = sc['simulation']
    p = np.asarray(params, float)
    y_all = np.asarray(states, float)
    f_vec = np.asarray(force_N, float)
    f = np.linalg.norm(f_vec, axis=1)
    tq_vec = np.asarray(torque_N_m, float)
    tq = np.linalg.norm(np.asarray(torque_N_m, float), axis=1)
    t = np.asarray(t_s, float)
    dt = float(t[1] - t[0]) if len(t) > 1 else 0.0
    radius, settle = float(sim['approach_radius_m']), math.radians(float(sim['settle_angle_deg']))
    singular = math.radians(float(sim['euler_warn_deg']))
    m = dict.fromkeys(L.METRIC_NAMES, 0.0)
    t_out = t_uns = -dt
    n = len(t) - 1
    for k in range(n + 1):
        y = y_all[k]
        _, rng = K.force_law_one(y, p, True)
        out, eul = K.torque_law_one(y, p, np.zeros(3))
        if not (np.linalg.norm(y[L.S_RHO]) < float(sim['diverge_radius_m']) and np.all(np.isfinite(y))):
            m.update(diverged=True, approach_time_s=None, attitude_settle_time_s=None)
            return _finish(m)
        if rng >= radius:
            t_out = t[k]
        if out[L.C_ALPHA] > settle:
            t_uns = t[k]
        if abs(eul[L.E_THETA]) > singular:
            m['euler_singular_steps'] += 1
        h = np.cross(y[L.S_R_T], y[L.S_V_T])
        m['max_out_of_plane_m'] = max(m['max_out_of_plane_m'], abs(y[L.S_RHO] @ h) / np.linalg.norm(h))
        m['final_range_m'] = float(rng)
        m['final_attitude_error_deg'] = float(out[L.C_ALPHA]) * 180.0 / math.pi
        if k == n:
            break
        m['peak_force_N'] = max(m['peak_force_N'], f[k])
        m['delta_v_m_s'] += f[k] * dt / p[L.P_MASS]
        m['peak_torque_Nm'] = max(m['peak_torque_Nm'], tq[k])
        m['torque_impulse_Nms'] += tq[k] * dt
        f_eci = lvlh_vector_to_eci(f_vec[k], y[L.S_R_T], y[L.S_V_T])
        if k > 0:
            m['force_variation_N'] += math.sqrt(float(np.sum((f_eci - f_prev) ** 2)))
            m['torque_variation_Nm'] += math.sqrt(float(np.sum((tq_vec[k] - tq_vec[k - 1]) ** 2)))
        f_prev = f_eci
    m['diverged'] = False
    m['approach_time_s'] = t_out + dt if m['final_range_m'] < radius else None
    m['attitude_settle_time_s'] = (t_uns + dt if m['final_attitude_error_deg'] * math.pi / 180.0
                                   <= settle else None)
    return _finish(m)


def _finish(m: dict) -> dict:
    out = {k: (None if v is None else float(v)) for k, v in m.items()}
    out['diverged'] = bool(m['diverged'])
    out['euler_singular_steps'] = int(m['euler_singular_steps'])
    return out
