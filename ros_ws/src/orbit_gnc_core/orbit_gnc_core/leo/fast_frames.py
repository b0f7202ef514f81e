"""Compiled (numba) Hill-frame conversions for the per-step hot path.

The same formulas as :mod:`orbit_gnc_core.dynamics.frames` (the readable
numpy reference), in scalar form: one call instead of a dozen small numpy
operations, which cost ~20 us per relative state and ~27 us per
feed-forward estimate here. ``test_fast_frames`` holds them to the numpy
versions to round-off.

Hill axes: x radial, y along-track, z orbit normal. The frame rate is
omega = z_hat |h| / r^2 + x_hat r (a_ref . z_hat) / |h| (see
:func:`~orbit_gnc_core.dynamics.frames.hill_rate_eci`).
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from .fast_propagator import (CH_RX, CH_RY, CH_RZ, CH_VX, CH_VY, CH_VZ, FM_BALLISTIC, FM_DRAG_REF,
                               FM_J2, FM_J2_REF, FM_MU, FM_OMEGA_E, FM_R_EQ, N_PAIR, REF_RX, REF_RY,
                               REF_RZ, REF_VX, REF_VY, REF_VZ, _accel, _hill_axes)


@njit(cache=True)
def _hill_axes_and_rate(rx, ry, rz, vx, vy, vz, ax, ay, az):
    """(x_hat, y_hat, z_hat, omega) of the reference's Hill frame, in ECI, as 3-tuples."""
    r = math.sqrt(rx * rx + ry * ry + rz * rz)
    hx, hy, hz = ry * vz - rz * vy, rz * vx - rx * vz, rx * vy - ry * vx
    hn = math.sqrt(hx * hx + hy * hy + hz * hz)
    xh, yh, zh = _hill_axes(rx, ry, rz, vx, vy, vz)
    in_plane = hn / (r * r)
    out_of_plane = r * (ax * zh[0] + ay * zh[1] + az * zh[2]) / hn
    om = (zh[0] * in_plane + xh[0] * out_of_plane, zh[1] * in_plane + xh[1] * out_of_plane,
          zh[2] * in_plane + xh[2] * out_of_plane)
    return xh, yh, zh, om


@njit(cache=True)
def _reference_accel(y, params, table, corotating):
    return _accel(y[REF_RX], y[REF_RY], y[REF_RZ], y[REF_VX], y[REF_VY], y[REF_VZ], params[FM_MU], params[FM_R_EQ], params[FM_J2], params[FM_OMEGA_E],
                  params[FM_BALLISTIC], table, corotating, params[FM_J2_REF], params[FM_DRAG_REF])


@njit(cache=True)
def hill_relative_from_pair(y, params, table, corotating):
    """Exact Hill relative state (6,) [m, m/s] of y = [chaser r v, reference r v] (ECI).

    Same as ``eci_to_hill_relative`` with the reference's total acceleration
    from its own force model (``reference_accel``).
    """
    a = _reference_accel(y, params, table, corotating)
    xh, yh, zh, om = _hill_axes_and_rate(y[REF_RX], y[REF_RY], y[REF_RZ], y[REF_VX], y[REF_VY], y[REF_VZ], a[0], a[1], a[2])
    d0, d1, d2 = y[CH_RX] - y[REF_RX], y[CH_RY] - y[REF_RY], y[CH_RZ] - y[REF_RZ]
    e0 = y[CH_VX] - y[REF_VX] - (om[1] * d2 - om[2] * d1)
    e1 = y[CH_VY] - y[REF_VY] - (om[2] * d0 - om[0] * d2)
    e2 = y[CH_VZ] - y[REF_VZ] - (om[0] * d1 - om[1] * d0)
    out = np.empty(6)
    for i, axis in enumerate((xh, yh, zh)):
        out[i] = axis[0] * d0 + axis[1] * d1 + axis[2] * d2
        out[3 + i] = axis[0] * e0 + axis[1] * e1 + axis[2] * e2
    return out


@njit(cache=True)
def hill_disturbance(r_ref, v_ref, x_hill, params, table, corotating):
    """Differential perturbation (3,) [m/s^2] in Hill axes from the reference ECI state and a Hill state.

    The chaser's ECI state is rebuilt from the Hill state (inverse of
    :func:`hill_relative_from_pair`); the perturbation is chaser minus reference
    (J2 and drag of each, per the reference model flags), rotated into Hill axes.
    """
    y = np.empty(N_PAIR)
    for i in range(3):
        y[REF_RX + i], y[REF_VX + i] = r_ref[i], v_ref[i]
    a = _reference_accel(y, params, table, corotating)
    xh, yh, zh, om = _hill_axes_and_rate(y[REF_RX], y[REF_RY], y[REF_RZ], y[REF_VX], y[REF_VY], y[REF_VZ], a[0], a[1], a[2])
    dr = np.empty(3)
    for j in range(3):
        dr[j] = xh[j] * x_hill[0] + yh[j] * x_hill[1] + zh[j] * x_hill[2]
        y[CH_RX + j] = r_ref[j] + dr[j]
    for j in range(3):
        dv = xh[j] * x_hill[3] + yh[j] * x_hill[4] + zh[j] * x_hill[5]
        cross = (om[1] * dr[2] - om[2] * dr[1], om[2] * dr[0] - om[0] * dr[2],
                 om[0] * dr[1] - om[1] * dr[0])[j]
        y[CH_VX + j] = v_ref[j] + dv + cross
    mu, re, j2, omega_e, ballistic = params[FM_MU], params[FM_R_EQ], params[FM_J2], params[FM_OMEGA_E], params[FM_BALLISTIC]
    c = _accel(y[CH_RX], y[CH_RY], y[CH_RZ], y[CH_VX], y[CH_VY], y[CH_VZ], mu, re, j2, omega_e, ballistic, table,
               corotating, 1.0, 1.0, 0.0)
    f = _accel(y[REF_RX], y[REF_RY], y[REF_RZ], y[REF_VX], y[REF_VY], y[REF_VZ], mu, re, j2, omega_e, ballistic, table,
               corotating, params[FM_J2_REF], params[FM_DRAG_REF], 0.0)
    d0, d1, d2 = c[0] - f[0], c[1] - f[1], c[2] - f[2]
    out = np.empty(3)
    for i, axis in enumerate((xh, yh, zh)):
        out[i] = axis[0] * d0 + axis[1] * d1 + axis[2] * d2
    return out
