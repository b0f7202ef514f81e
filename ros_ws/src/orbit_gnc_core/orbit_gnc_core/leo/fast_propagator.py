"""Compiled (numba) RK4 propagation of the chaser/reference pair.

The same physics as :class:`~orbit_gnc_core.leo.force_model.LeoForceModel`
(two-body + J2 + exponential drag, thrust held in the reference's Hill axes),
written in scalar form so one control step costs microseconds instead of
milliseconds of numpy overhead on 3-vectors. ``test_leo_plant`` checks it
against the numpy model to round-off.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

# -- the packed arrays' layouts, named once (numba reads these module ints as constants) --
# force-model row ``params`` of :func:`pack_force_model`
FM_MU = 0              # gravitational parameter [m^3/s^2]
FM_R_EQ = 1            # equatorial radius [m]
FM_J2 = 2
FM_OMEGA_E = 3         # Earth rotation rate [rad/s] (co-rotating atmosphere)
FM_BALLISTIC = 4       # C_D A / m [m^2/kg]
FM_J2_REF = 5          # 1.0 if the reference body feels J2, else 0.0
FM_DRAG_REF = 6        # 1.0 if the reference body feels drag, else 0.0
N_FM = 7
# columns of the atmosphere table (``Atmosphere.table_km``, dynamics/atmosphere.py)
ATM_H0_KM, ATM_RHO0, ATM_SCALE_KM = 0, 1, 2
# one body's state: ECI position [m], velocity [m/s]
B_RX, B_RY, B_RZ, B_VX, B_VY, B_VZ = 0, 1, 2, 3, 4, 5
N_BODY = 6
# the pair state: the chaser's body state, then the reference's
PAIR_CHASER, PAIR_REFERENCE = 0, N_BODY
N_PAIR = 2 * N_BODY
CH_RX, CH_RY, CH_RZ, CH_VX, CH_VY, CH_VZ = (PAIR_CHASER + i for i in range(N_BODY))
REF_RX, REF_RY, REF_RZ, REF_VX, REF_VY, REF_VZ = (PAIR_REFERENCE + i for i in range(N_BODY))
PAIR_CHASER_ROWS = slice(PAIR_CHASER, PAIR_CHASER + N_BODY)
PAIR_REFERENCE_ROWS = slice(PAIR_REFERENCE, PAIR_REFERENCE + N_BODY)


@njit(cache=True)
def _accel(r0, r1, r2, v0, v1, v2, mu, re, j2, omega_e, ballistic, table, corotating,
           use_j2, use_drag, use_central=1.0):
    rr = r0 * r0 + r1 * r1 + r2 * r2
    r = math.sqrt(rr)
    k = -use_central * mu / (rr * r)
    a0, a1, a2 = k * r0, k * r1, k * r2
    if use_j2 > 0.0:
        f = use_j2 * 1.5 * j2 * mu * re * re / (rr * rr * r)
        zz = 5.0 * r2 * r2 / rr
        a0 += f * (zz - 1.0) * r0
        a1 += f * (zz - 1.0) * r1
        a2 += f * (zz - 3.0) * r2
    if use_drag > 0.0:
        h_km = (r - re) / 1000.0
        i = 0
        n = table.shape[0]
        while i + 1 < n and table[i + 1, ATM_H0_KM] <= h_km:
            i += 1
        rho = table[i, ATM_RHO0] * math.exp(-(h_km - table[i, ATM_H0_KM]) / table[i, ATM_SCALE_KM])
        w0, w1, w2 = v0, v1, v2
        if corotating:
            w0 += omega_e * r1
            w1 -= omega_e * r0
        speed = math.sqrt(w0 * w0 + w1 * w1 + w2 * w2)
        g = -0.5 * use_drag * rho * ballistic * speed
        a0 += g * w0
        a1 += g * w1
        a2 += g * w2
    return a0, a1, a2


@njit(cache=True)
def _hill_axes(rx, ry, rz, vx, vy, vz):
    """Hill axes (x radial, y along-track, z orbit normal) of the state r, v, in ECI, as 3-tuples."""
    rn = math.sqrt(rx * rx + ry * ry + rz * rz)
    hx, hy, hz = ry * vz - rz * vy, rz * vx - rx * vz, rx * vy - ry * vx
    hn = math.sqrt(hx * hx + hy * hy + hz * hz)
    xh = (rx / rn, ry / rn, rz / rn)
    zh = (hx / hn, hy / hn, hz / hn)
    yh = (zh[1] * xh[2] - zh[2] * xh[1], zh[2] * xh[0] - zh[0] * xh[2], zh[0] * xh[1] - zh[1] * xh[0])
    return xh, yh, zh


@njit(cache=True)
def _hill_to_eci(a_hill, rx, ry, rz, vx, vy, vz):
    """A vector given in the Hill axes of (r, v), in ECI axes (3-tuple)."""
    xh, yh, zh = _hill_axes(rx, ry, rz, vx, vy, vz)
    return (a_hill[0] * xh[0] + a_hill[1] * yh[0] + a_hill[2] * zh[0],
            a_hill[0] * xh[1] + a_hill[1] * yh[1] + a_hill[2] * zh[1],
            a_hill[0] * xh[2] + a_hill[1] * yh[2] + a_hill[2] * zh[2])


@njit(cache=True)
def _rhs(y, out, a_hill, params, table, corotating):
    mu, re, j2, omega_e, ballistic, j2_ref, drag_ref = (
        params[FM_MU], params[FM_R_EQ], params[FM_J2], params[FM_OMEGA_E], params[FM_BALLISTIC],
        params[FM_J2_REF], params[FM_DRAG_REF])
    # Hill axes of the reference (rows REF_*): thrust held constant in them.
    rx, ry, rz, vx, vy, vz = y[REF_RX], y[REF_RY], y[REF_RZ], y[REF_VX], y[REF_VY], y[REF_VZ]
    t0, t1, t2 = _hill_to_eci(a_hill, rx, ry, rz, vx, vy, vz)
    c = _accel(y[CH_RX], y[CH_RY], y[CH_RZ], y[CH_VX], y[CH_VY], y[CH_VZ], mu, re, j2, omega_e,
               ballistic, table, corotating, 1.0, 1.0)
    f = _accel(rx, ry, rz, vx, vy, vz, mu, re, j2, omega_e, ballistic, table, corotating,
               j2_ref, drag_ref)
    out[CH_RX], out[CH_RY], out[CH_RZ] = y[CH_VX], y[CH_VY], y[CH_VZ]
    out[CH_VX], out[CH_VY], out[CH_VZ] = c[0] + t0, c[1] + t1, c[2] + t2
    out[REF_RX], out[REF_RY], out[REF_RZ] = vx, vy, vz
    out[REF_VX], out[REF_VY], out[REF_VZ] = f[0], f[1], f[2]


@njit(cache=True)
def rk4_pair(y0, a_hill_m_s2, duration_s, h_max_s, params, table, corotating):
    """RK4 over ``duration_s`` in equal substeps <= ``h_max_s``; y = [chaser r v, reference r v]."""
    n = max(1, int(math.ceil(duration_s / h_max_s - 1e-9)))
    h = duration_s / n
    y = y0.copy()
    k1 = np.empty(N_PAIR)
    k2 = np.empty(N_PAIR)
    k3 = np.empty(N_PAIR)
    k4 = np.empty(N_PAIR)
    tmp = np.empty(N_PAIR)
    for _ in range(n):
        _rhs(y, k1, a_hill_m_s2, params, table, corotating)
        for j in range(N_PAIR):
            tmp[j] = y[j] + 0.5 * h * k1[j]
        _rhs(tmp, k2, a_hill_m_s2, params, table, corotating)
        for j in range(N_PAIR):
            tmp[j] = y[j] + 0.5 * h * k2[j]
        _rhs(tmp, k3, a_hill_m_s2, params, table, corotating)
        for j in range(N_PAIR):
            tmp[j] = y[j] + h * k3[j]
        _rhs(tmp, k4, a_hill_m_s2, params, table, corotating)
        for j in range(N_PAIR):
            y[j] += h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j])
    return y


@njit(cache=True)
def pair_perturbation(y, params, table, corotating):
    """(2, 3) perturbing accelerations [m/s^2] of chaser (row 0) and reference (row 1); same as
    LeoForceModel.pair_perturbation."""
    mu, re, j2, omega_e, ballistic, j2_ref, drag_ref = (
        params[FM_MU], params[FM_R_EQ], params[FM_J2], params[FM_OMEGA_E], params[FM_BALLISTIC],
        params[FM_J2_REF], params[FM_DRAG_REF])
    out = np.empty((2, 3))
    for row, (use_j2, use_drag) in enumerate(((1.0, 1.0), (j2_ref, drag_ref))):
        k = PAIR_REFERENCE if row else PAIR_CHASER
        a = _accel(y[k + B_RX], y[k + B_RY], y[k + B_RZ], y[k + B_VX], y[k + B_VY], y[k + B_VZ], mu, re,
                   j2, omega_e, ballistic, table, corotating, use_j2, use_drag, 0.0)
        for j in range(3):
            out[row, j] = a[j]
    return out


@njit(cache=True)
def reference_accel(y, params, table, corotating):
    """Total acceleration [m/s^2] of the reference (rows REF_* of y)."""
    a = _accel(y[REF_RX], y[REF_RY], y[REF_RZ], y[REF_VX], y[REF_VY], y[REF_VZ], params[FM_MU],
               params[FM_R_EQ], params[FM_J2], params[FM_OMEGA_E], params[FM_BALLISTIC], table,
               corotating, params[FM_J2_REF], params[FM_DRAG_REF])
    return np.array((a[0], a[1], a[2]))


def pack_force_model(force_model):
    """Flatten a LeoForceModel into the (params, table, corotating) arguments of :func:`rk4_pair`."""
    from .force_model import REFERENCE_MODELS
    e = force_model.earth
    j2_ref, drag_ref = REFERENCE_MODELS[force_model.reference_model]
    params = np.empty(N_FM)
    params[FM_MU] = e.mu_m3_s2
    params[FM_R_EQ] = e.r_eq_m
    params[FM_J2] = e.j2
    params[FM_OMEGA_E] = e.omega_rad_s
    params[FM_BALLISTIC] = force_model.ballistic_m2_kg
    params[FM_J2_REF] = j2_ref
    params[FM_DRAG_REF] = drag_ref
    return params, np.ascontiguousarray(force_model.atmosphere.table_km, dtype=float), bool(force_model.corotating)


# -- the same RK4 split in two: the reference ahead of time, the chaser once thrust is known --
# The reference rows of rk4_pair never depend on the chaser or the thrust, so a
# lockstep plant can integrate them while it waits for its controllers and
# only the chaser half stays on the critical path. Same operations in the same
# order as rk4_pair: the result is bit for bit the same (test_leo_plant).

@njit(cache=True)
def rk4_reference_stages(y0, duration_s, h_max_s, params, table, corotating):
    """Reference RK4 stage inputs (n, 4, 6) over ``duration_s`` and its final state (6,).

    ``y0`` is the full pair state (N_PAIR,); only the reference rows are used.
    """
    n = max(1, int(math.ceil(duration_s / h_max_s - 1e-9)))
    h = duration_s / n
    mu, re, j2, omega_e, ballistic, j2_ref, drag_ref = (
        params[FM_MU], params[FM_R_EQ], params[FM_J2], params[FM_OMEGA_E], params[FM_BALLISTIC],
        params[FM_J2_REF], params[FM_DRAG_REF])
    stages = np.empty((n, 4, N_BODY))
    y = y0[PAIR_REFERENCE:PAIR_REFERENCE + N_BODY].copy()
    k = np.empty((4, N_BODY))
    for i in range(n):
        for s in range(4):
            if s == 0:
                for j in range(N_BODY):
                    stages[i, 0, j] = y[j]
            else:
                c = h if s == 3 else 0.5 * h
                for j in range(N_BODY):
                    stages[i, s, j] = y[j] + c * k[s - 1, j]
            r = stages[i, s]
            f = _accel(r[B_RX], r[B_RY], r[B_RZ], r[B_VX], r[B_VY], r[B_VZ], mu, re, j2, omega_e,
                       ballistic, table, corotating, j2_ref, drag_ref)
            k[s, B_RX], k[s, B_RY], k[s, B_RZ] = r[B_VX], r[B_VY], r[B_VZ]
            k[s, B_VX], k[s, B_VY], k[s, B_VZ] = f[0], f[1], f[2]
        for j in range(N_BODY):
            y[j] += h / 6.0 * (k[0, j] + 2.0 * k[1, j] + 2.0 * k[2, j] + k[3, j])
    return stages, y


@njit(cache=True)
def rk4_chaser(y0, stages, y_ref_final, a_hill_m_s2, duration_s, params, table, corotating):
    """Finish :func:`rk4_pair` from precomputed reference stages: the pair state (N_PAIR,) at the end."""
    n = stages.shape[0]
    h = duration_s / n
    mu, re, j2, omega_e, ballistic = (params[FM_MU], params[FM_R_EQ], params[FM_J2], params[FM_OMEGA_E],
                                      params[FM_BALLISTIC])
    y = y0[PAIR_CHASER:PAIR_CHASER + N_BODY].copy()
    tmp = np.empty(N_BODY)
    k = np.empty((4, N_BODY))
    for i in range(n):
        for s in range(4):
            if s == 0:
                for j in range(N_BODY):
                    tmp[j] = y[j]
            else:
                c = h if s == 3 else 0.5 * h
                for j in range(N_BODY):
                    tmp[j] = y[j] + c * k[s - 1, j]
            r = stages[i, s]
            t0, t1, t2 = _hill_to_eci(a_hill_m_s2, r[B_RX], r[B_RY], r[B_RZ], r[B_VX], r[B_VY], r[B_VZ])
            c_acc = _accel(tmp[B_RX], tmp[B_RY], tmp[B_RZ], tmp[B_VX], tmp[B_VY], tmp[B_VZ], mu, re, j2,
                           omega_e, ballistic, table, corotating, 1.0, 1.0)
            k[s, B_RX], k[s, B_RY], k[s, B_RZ] = tmp[B_VX], tmp[B_VY], tmp[B_VZ]
            k[s, B_VX], k[s, B_VY], k[s, B_VZ] = c_acc[0] + t0, c_acc[1] + t1, c_acc[2] + t2
        for j in range(N_BODY):
            y[j] += h / 6.0 * (k[0, j] + 2.0 * k[1, j] + 2.0 * k[2, j] + k[3, j])
    out = np.empty(N_PAIR)
    out[PAIR_CHASER:PAIR_CHASER + N_BODY] = y
    out[PAIR_REFERENCE:PAIR_REFERENCE + N_BODY] = y_ref_final
    return out
