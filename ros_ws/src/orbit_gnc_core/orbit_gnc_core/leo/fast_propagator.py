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
        while i + 1 < n and table[i + 1, 0] <= h_km:
            i += 1
        rho = table[i, 1] * math.exp(-(h_km - table[i, 0]) / table[i, 2])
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
    mu, re, j2, omega_e, ballistic, j2_ref, drag_ref = (params[0], params[1], params[2],
                                                        params[3], params[4], params[5], params[6])
    # Hill axes of the reference (rows 6..11): thrust held constant in them.
    rx, ry, rz, vx, vy, vz = y[6], y[7], y[8], y[9], y[10], y[11]
    t0, t1, t2 = _hill_to_eci(a_hill, rx, ry, rz, vx, vy, vz)
    c = _accel(y[0], y[1], y[2], y[3], y[4], y[5], mu, re, j2, omega_e, ballistic, table,
               corotating, 1.0, 1.0)
    f = _accel(rx, ry, rz, vx, vy, vz, mu, re, j2, omega_e, ballistic, table, corotating,
               j2_ref, drag_ref)
    out[0], out[1], out[2] = y[3], y[4], y[5]
    out[3], out[4], out[5] = c[0] + t0, c[1] + t1, c[2] + t2
    out[6], out[7], out[8] = vx, vy, vz
    out[9], out[10], out[11] = f[0], f[1], f[2]


@njit(cache=True)
def rk4_pair(y0, a_hill_m_s2, duration_s, h_max_s, params, table, corotating):
    """RK4 over ``duration_s`` in equal substeps <= ``h_max_s``; y = [chaser r v, reference r v]."""
    n = max(1, int(math.ceil(duration_s / h_max_s - 1e-9)))
    h = duration_s / n
    y = y0.copy()
    k1 = np.empty(12)
    k2 = np.empty(12)
    k3 = np.empty(12)
    k4 = np.empty(12)
    tmp = np.empty(12)
    for _ in range(n):
        _rhs(y, k1, a_hill_m_s2, params, table, corotating)
        for j in range(12):
            tmp[j] = y[j] + 0.5 * h * k1[j]
        _rhs(tmp, k2, a_hill_m_s2, params, table, corotating)
        for j in range(12):
            tmp[j] = y[j] + 0.5 * h * k2[j]
        _rhs(tmp, k3, a_hill_m_s2, params, table, corotating)
        for j in range(12):
            tmp[j] = y[j] + h * k3[j]
        _rhs(tmp, k4, a_hill_m_s2, params, table, corotating)
        for j in range(12):
            y[j] += h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j])
    return y


@njit(cache=True)
def pair_perturbation(y, params, table, corotating):
    """(2, 3) perturbing accelerations [m/s^2] of chaser and reference; same as LeoForceModel.pair_perturbation."""
    mu, re, j2, omega_e, ballistic, j2_ref, drag_ref = (params[0], params[1], params[2],
                                                        params[3], params[4], params[5], params[6])
    out = np.empty((2, 3))
    for row, (use_j2, use_drag) in enumerate(((1.0, 1.0), (j2_ref, drag_ref))):
        k = 6 * row
        a = _accel(y[k], y[k + 1], y[k + 2], y[k + 3], y[k + 4], y[k + 5], mu, re, j2, omega_e,
                   ballistic, table, corotating, use_j2, use_drag, 0.0)
        for j in range(3):
            out[row, j] = a[j]
    return out


@njit(cache=True)
def reference_accel(y, params, table, corotating):
    """Total acceleration [m/s^2] of the reference (rows 6..11 of y)."""
    a = _accel(y[6], y[7], y[8], y[9], y[10], y[11], params[0], params[1], params[2], params[3],
               params[4], table, corotating, params[5], params[6])
    return np.array((a[0], a[1], a[2]))


def pack_force_model(force_model):
    """Flatten a LeoForceModel into the (params, table, corotating) arguments of :func:`rk4_pair`."""
    from .force_model import REFERENCE_MODELS
    e = force_model.earth
    j2_ref, drag_ref = REFERENCE_MODELS[force_model.reference_model]
    params = np.array([e.mu_m3_s2, e.r_eq_m, e.j2, e.omega_rad_s, force_model.ballistic_m2_kg,
                       j2_ref, drag_ref])
    return params, np.ascontiguousarray(force_model.atmosphere.table_km, dtype=float), bool(force_model.corotating)


# -- the same RK4 split in two: the reference ahead of time, the chaser once thrust is known --
# The reference rows of rk4_pair never depend on the chaser or the thrust, so a
# lockstep plant can integrate them while it waits for its controllers and
# only the chaser half stays on the critical path. Same operations in the same
# order as rk4_pair: the result is bit for bit the same (test_leo_plant).

@njit(cache=True)
def rk4_reference_stages(y0, duration_s, h_max_s, params, table, corotating):
    """Reference RK4 stage inputs (n, 4, 6) over ``duration_s`` and its final state (6,).

    ``y0`` is the full pair state (12,); only rows 6..11 are used.
    """
    n = max(1, int(math.ceil(duration_s / h_max_s - 1e-9)))
    h = duration_s / n
    mu, re, j2, omega_e, ballistic, j2_ref, drag_ref = (params[0], params[1], params[2],
                                                        params[3], params[4], params[5], params[6])
    stages = np.empty((n, 4, 6))
    y = y0[6:12].copy()
    k = np.empty((4, 6))
    for i in range(n):
        for s in range(4):
            if s == 0:
                for j in range(6):
                    stages[i, 0, j] = y[j]
            else:
                c = h if s == 3 else 0.5 * h
                for j in range(6):
                    stages[i, s, j] = y[j] + c * k[s - 1, j]
            r = stages[i, s]
            f = _accel(r[0], r[1], r[2], r[3], r[4], r[5], mu, re, j2, omega_e, ballistic, table,
                       corotating, j2_ref, drag_ref)
            k[s, 0], k[s, 1], k[s, 2] = r[3], r[4], r[5]
            k[s, 3], k[s, 4], k[s, 5] = f[0], f[1], f[2]
        for j in range(6):
            y[j] += h / 6.0 * (k[0, j] + 2.0 * k[1, j] + 2.0 * k[2, j] + k[3, j])
    return stages, y


@njit(cache=True)
def rk4_chaser(y0, stages, y_ref_final, a_hill_m_s2, duration_s, params, table, corotating):
    """Finish :func:`rk4_pair` from precomputed reference stages: the pair state (12,) at the end."""
    n = stages.shape[0]
    h = duration_s / n
    mu, re, j2, omega_e, ballistic = params[0], params[1], params[2], params[3], params[4]
    y = y0[0:6].copy()
    tmp = np.empty(6)
    k = np.empty((4, 6))
    for i in range(n):
        for s in range(4):
            if s == 0:
                for j in range(6):
                    tmp[j] = y[j]
            else:
                c = h if s == 3 else 0.5 * h
                for j in range(6):
                    tmp[j] = y[j] + c * k[s - 1, j]
            r = stages[i, s]
            t0, t1, t2 = _hill_to_eci(a_hill_m_s2, r[0], r[1], r[2], r[3], r[4], r[5])
            c_acc = _accel(tmp[0], tmp[1], tmp[2], tmp[3], tmp[4], tmp[5], mu, re, j2, omega_e,
                           ballistic, table, corotating, 1.0, 1.0)
            k[s, 0], k[s, 1], k[s, 2] = tmp[3], tmp[4], tmp[5]
            k[s, 3], k[s, 4], k[s, 5] = c_acc[0] + t0, c_acc[1] + t1, c_acc[2] + t2
        for j in range(6):
            y[j] += h / 6.0 * (k[0, j] + 2.0 * k[1, j] + 2.0 * k[2, j] + k[3, j])
    out = np.empty(12)
    out[0:6] = y
    out[6:12] = y_ref_final
    return out
