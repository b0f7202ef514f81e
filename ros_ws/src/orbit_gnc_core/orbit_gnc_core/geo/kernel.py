"""Batched fixed-step RK4 simulation of the coupled GEO approach, compiled with numba.

Every run of a batch (a PSO swarm, a Monte Carlo campaign, the experiment's cases)
is integrated in one compiled call, never one solver call per run.
Runs never read each other's data, so a batch split into chunks (Dask, process
pool) gives bit-identical results to the whole batch.

Why numba: the per-run right-hand side is ~200 scalar flops; numpy on (B, 3) arrays
pays ~µs of dispatch per operation, numba compiles the loop to ~0.17 µs per run and
stage here, ~0.04 µs on lanes (measured in bench/bench_geo_pso.py).  The scalar code below mirrors the
readable numpy reference functions in :mod:`orbit_gnc_core.geo.orbit`,
:mod:`orbit_gnc_core.geo.coupling` and :mod:`orbit_gnc_core.attitude`, and
the tests check the two against each other.

State per run (N_STATE = 22): rho_eci_m(3), rho_dot_eci_m_s(3), r_t_eci_m(3), v_t_eci_m_s(3),
q_body_eci(4, Sidi scalar last), omega_body_eci_rad_s(3, body axes), h_wheel_body_Nms(3).

Parameter row per run (P_COLS): K_PF(3) [N/m], K_DF(3) [N s/m], K_PT(3) [N m/rad],
K_DT(3) [N m s/rad], inertia diag(3) [kg m^2], mass [kg], lever arm d_body(3) [m],
coupling code, attitude-control code, thrust limit per axis [N], torque limit per axis [N m],
orbital-rate thrust-term flag (1.0: omega_RI includes the held thrust's out-of-plane part).

Every entry of these rows (and of the metric, record and control-output rows) is named in
:mod:`orbit_gnc_core.geo.layout` (``L.S_*``, ``L.P_*``, ``L.M_*``, ``L.R_*``, ``L.C_*``);
numba reads the names as compile-time constants.

Control is zero-order hold over a step (computed at the step start, as a real
thruster or wheel command is).

:func:`simulate_batch_scalar` integrates one run at a time and is the reference of the
batch kernel :func:`orbit_gnc_core.geo.lanes.simulate_batch`, which integrates 16 runs
side by side (SIMD across runs) and returns the same numbers bit for bit (and can
evaluate the laws at every RK4 stage instead of holding them: ``continuous``).
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from . import layout as L
from .layout import ATTITUDE_CODES, COUPLING_CODES, METRIC_NAMES, N_STATE, P_COLS, RECORD_NAMES

__all__ = ['ATTITUDE_CODES', 'COUPLING_CODES', 'METRIC_NAMES', 'N_STATE', 'P_COLS', 'RECORD_NAMES',
           'check_layout', 'control_one', 'force_law_one', 'rhs_one', 'rk4_step_one', 'simulate_batch_scalar',
           'torque_law_one']


@njit(cache=True, inline='always', error_model='numpy')
def _dcm(q0, q1, q2, q3, a):
    """A(q) eq 9 into a (3,3) scratch, q scalar last (q3 here is q4 of the paper)."""
    a[0, 0] = q0 * q0 - q1 * q1 - q2 * q2 + q3 * q3
    a[0, 1] = 2.0 * (q0 * q1 + q2 * q3)
    a[0, 2] = 2.0 * (q0 * q2 - q1 * q3)
    a[1, 0] = 2.0 * (q0 * q1 - q2 * q3)
    a[1, 1] = -q0 * q0 + q1 * q1 - q2 * q2 + q3 * q3
    a[1, 2] = 2.0 * (q1 * q2 + q0 * q3)
    a[2, 0] = 2.0 * (q0 * q2 + q1 * q3)
    a[2, 1] = 2.0 * (q1 * q2 - q0 * q3)
    a[2, 2] = -q0 * q0 - q1 * q1 + q2 * q2 + q3 * q3


@njit(cache=True, error_model='numpy')
def _orbital(y, a_bi, a_br, w_ri, fx, fy, fz, mass, thrust_term):
    """Chaser orbital frame R: fills A_BR = A_BI C_RI^T and omega_RI (R axes, eq 12-14).

    ``thrust_term`` (p[P_WRI_THRUST]) != 0: omega_RI's third row carries the held thrust's
    out-of-plane acceleration (eq 12); 0: the printed omega_RI = [0, -h/r^2, 0] (eq 13-14).

    Returns r' * h / r^3 * 2 (the Keplerian d/dt of -omega_RIy, for omega_BR').
    """
    rx = y[L.S_RT_X] - y[L.S_RHO_X]; ry = y[L.S_RT_Y] - y[L.S_RHO_Y]; rz = y[L.S_RT_Z] - y[L.S_RHO_Z]
    vx = y[L.S_VT_X] - y[L.S_RHOD_X]; vy = y[L.S_VT_Y] - y[L.S_RHOD_Y]; vz = y[L.S_VT_Z] - y[L.S_RHOD_Z]
    hx = ry * vz - rz * vy; hy = rz * vx - rx * vz; hz = rx * vy - ry * vx
    h = math.sqrt(hx * hx + hy * hy + hz * hz)
    r = math.sqrt(rx * rx + ry * ry + rz * rz)
    # rows of C_RI: x_R = y_R x z_R, y_R = -h_hat, z_R = -r_hat
    zx = -rx / r; zy = -ry / r; zz = -rz / r
    yx = -hx / h; yy = -hy / h; yz = -hz / h
    xx = yy * zz - yz * zy; xy = yz * zx - yx * zz; xz = yx * zy - yy * zx
    for i in range(3):
        a_br[i, 0] = a_bi[i, 0] * xx + a_bi[i, 1] * xy + a_bi[i, 2] * xz
        a_br[i, 1] = a_bi[i, 0] * yx + a_bi[i, 1] * yy + a_bi[i, 2] * yz
        a_br[i, 2] = a_bi[i, 0] * zx + a_bi[i, 1] * zy + a_bi[i, 2] * zz
    # out-of-plane control acceleration turns R about the radius (eq 12, third row)
    w_ri[0] = 0.0
    w_ri[1] = -h / (r * r)
    if thrust_term != 0.0:
        a_h = (fx * hx + fy * hy + fz * hz) / (h * mass)
        w_ri[2] = -r * a_h / h
    else:
        w_ri[2] = 0.0
    rdot = (rx * vx + ry * vy + rz * vz) / r
    return 2.0 * h * rdot / (r * r * r)


@njit(cache=True, error_model='numpy')
def _rhs(y, p, fx, fy, fz, tx, ty, tz, mu, with_att, dy, a_bi, a_br, w_ri):
    """dy/dt for one run under held force F (ECI) [N] and control torque T (body) [N m]."""
    m = p[L.P_MASS]
    # eq 5 with the cubes: rho'' = -mu R_T/|R_T|^3 + mu R_C/|R_C|^3 - F/m
    rtx = y[L.S_RT_X]; rty = y[L.S_RT_Y]; rtz = y[L.S_RT_Z]
    rcx = rtx - y[L.S_RHO_X]; rcy = rty - y[L.S_RHO_Y]; rcz = rtz - y[L.S_RHO_Z]
    nt = math.sqrt(rtx * rtx + rty * rty + rtz * rtz)
    nc = math.sqrt(rcx * rcx + rcy * rcy + rcz * rcz)
    kt = -mu / (nt * nt * nt)
    kc = mu / (nc * nc * nc)
    dy[L.S_RHO_X] = y[L.S_RHOD_X]; dy[L.S_RHO_Y] = y[L.S_RHOD_Y]; dy[L.S_RHO_Z] = y[L.S_RHOD_Z]
    dy[L.S_RHOD_X] = kt * rtx + kc * rcx - fx / m
    dy[L.S_RHOD_Y] = kt * rty + kc * rcy - fy / m
    dy[L.S_RHOD_Z] = kt * rtz + kc * rcz - fz / m
    dy[L.S_RT_X] = y[L.S_VT_X]; dy[L.S_RT_Y] = y[L.S_VT_Y]; dy[L.S_RT_Z] = y[L.S_VT_Z]
    dy[L.S_VT_X] = kt * rtx; dy[L.S_VT_Y] = kt * rty; dy[L.S_VT_Z] = kt * rtz
    for k in range(L.S_Q1, L.N_STATE):
        dy[k] = 0.0
    if not with_att:
        return
    q0 = y[L.S_Q1]; q1 = y[L.S_Q2]; q2 = y[L.S_Q3]; q3 = y[L.S_Q4]
    wx = y[L.S_W_X]; wy = y[L.S_W_Y]; wz = y[L.S_W_Z]
    # eq 10-11 with omega_BI: q is body from ECI
    dy[L.S_Q1] = 0.5 * (wz * q1 - wy * q2 + wx * q3)
    dy[L.S_Q2] = 0.5 * (-wz * q0 + wx * q2 + wy * q3)
    dy[L.S_Q3] = 0.5 * (wy * q0 - wx * q1 + wz * q3)
    dy[L.S_Q4] = 0.5 * (-wx * q0 - wy * q1 - wz * q2)
    # eq 19, wheels: I w' = T_C - w x (I w + h_w), h_w' = -T_C
    ix = p[L.P_I_X]; iy = p[L.P_I_Y]; iz = p[L.P_I_Z]
    hx = ix * wx + y[L.S_HW_X]; hy = iy * wy + y[L.S_HW_Y]; hz = iz * wz + y[L.S_HW_Z]
    dwx = (tx - (wy * hz - wz * hy)) / ix
    dwy = (ty - (wz * hx - wx * hz)) / iy
    dwz = (tz - (wx * hy - wy * hx)) / iz
    dy[L.S_W_X] = dwx; dy[L.S_W_Y] = dwy; dy[L.S_W_Z] = dwz
    dy[L.S_HW_X] = -tx; dy[L.S_HW_Y] = -ty; dy[L.S_HW_Z] = -tz
    if p[L.P_COUPLING] == L.COUPLING_PAPER:
        # paper's eq 22: omega_BR (body components) used as if inertial
        _dcm(q0, q1, q2, q3, a_bi)
        wri_dot_y = _orbital(y, a_bi, a_br, w_ri, fx, fy, fz, m, p[L.P_WRI_THRUST])
        # omega_RI in body axes: A_BR omega_RI
        rbx = a_br[0, 1] * w_ri[1] + a_br[0, 2] * w_ri[2]
        rby = a_br[1, 1] * w_ri[1] + a_br[1, 2] * w_ri[2]
        rbz = a_br[2, 1] * w_ri[1] + a_br[2, 2] * w_ri[2]
        ox = wx - rbx; oy = wy - rby; oz = wz - rbz
        # omega_BR' (body-frame derivative) = omega_BI' + omega_BR x (A omega_RI) - A omega_RI'
        odx = dwx + (oy * rbz - oz * rby) - a_br[0, 1] * wri_dot_y
        ody = dwy + (oz * rbx - ox * rbz) - a_br[1, 1] * wri_dot_y
        odz = dwz + (ox * rby - oy * rbx) - a_br[2, 1] * wri_dot_y
        x = y[L.S_RHO_X]; yy_ = y[L.S_RHO_Y]; z = y[L.S_RHO_Z]
        vx = y[L.S_RHOD_X]; vy = y[L.S_RHOD_Y]; vz = y[L.S_RHOD_Z]
        # w x (w x rho)
        cx = oy * z - oz * yy_; cy = oz * x - ox * z; cz = ox * yy_ - oy * x
        ccx = oy * cz - oz * cy; ccy = oz * cx - ox * cz; ccz = ox * cy - oy * cx
        # w x rho'
        vvx = oy * vz - oz * vy; vvy = oz * vx - ox * vz; vvz = ox * vy - oy * vx
        # w' x rho
        dcx = ody * z - odz * yy_; dcy = odz * x - odx * z; dcz = odx * yy_ - ody * x
        dy[L.S_RHOD_X] -= ccx + 2.0 * vvx + dcx
        dy[L.S_RHOD_Y] -= ccy + 2.0 * vvy + dcy
        dy[L.S_RHOD_Z] -= ccz + 2.0 * vvz + dcz


@njit(cache=True, error_model='numpy')
def _force_law(y, p, with_att, out, a_bi):
    """PD force, eq 26-27 per ECI axis, into out[C_F_X..C_F_Z] (ECI) [N]; out[C_RANGE] = |rho_p| [m].

    On the controlled point: the centre of mass, or with the lever-arm coupling the
    body-fixed point d: rho_p = rho - A^T d, rho_p' = rho' - A^T (omega x d).
    ``a_bi`` must hold A(q) when ``with_att`` (the caller fills it with :func:`_dcm`).
    """
    mx = y[L.S_RHO_X]; my = y[L.S_RHO_Y]; mz = y[L.S_RHO_Z]
    vx = y[L.S_RHOD_X]; vy = y[L.S_RHOD_Y]; vz = y[L.S_RHOD_Z]
    if with_att and p[L.P_COUPLING] == L.COUPLING_LEVER_ARM:
        dx = p[L.P_D_X]; dyy = p[L.P_D_Y]; dz = p[L.P_D_Z]
        wx = y[L.S_W_X]; wy = y[L.S_W_Y]; wz = y[L.S_W_Z]
        ux = wy * dz - wz * dyy; uy = wz * dx - wx * dz; uz = wx * dyy - wy * dx
        for i in range(3):
            mx_i = a_bi[0, i] * dx + a_bi[1, i] * dyy + a_bi[2, i] * dz
            mv_i = a_bi[0, i] * ux + a_bi[1, i] * uy + a_bi[2, i] * uz
            if i == 0:
                mx -= mx_i; vx -= mv_i
            elif i == 1:
                my -= mx_i; vy -= mv_i
            else:
                mz -= mx_i; vz -= mv_i
    fmax = p[L.P_THRUST_MAX]
    out[L.C_F_X] = min(max(p[L.P_KPF_X] * mx + p[L.P_KDF_X] * vx, -fmax), fmax)
    out[L.C_F_Y] = min(max(p[L.P_KPF_Y] * my + p[L.P_KDF_Y] * vy, -fmax), fmax)
    out[L.C_F_Z] = min(max(p[L.P_KPF_Z] * mz + p[L.P_KDF_Z] * vz, -fmax), fmax)
    out[L.C_RANGE] = math.sqrt(mx * mx + my * my + mz * mz)


@njit(cache=True, error_model='numpy')
def _torque_law(y, p, f0, f1, f2, out, a_bi, a_br, w_ri, eul):
    """PD torque into out[C_T_X..C_T_Z] (body) [N m]; out[C_ALPHA] = alpha, out[C_WBR_*] = omega_BR,
    eul = 3-2-1 angles (E_PHI, E_THETA, E_PSI).

    Eq 29 on the 3-2-1 angles of the body w.r.t. the chaser's orbital frame R (eq 28), or
    the quaternion-error PD ``T = -2 K_P q_v - K_D omega_BR`` (q4 >= 0, no singularity),
    by p[P_ATT_LAW] (ATT_OFF: torque zero; ATT_EULER321; ATT_QUATERNION).  The rate of R
    (eq 12) includes the out-of-plane part of the held force ``f`` (ECI) [N] when
    p[P_WRI_THRUST] != 0.  ``a_bi`` = A(q).
    """
    _orbital(y, a_bi, a_br, w_ri, f0, f1, f2, p[L.P_MASS], p[L.P_WRI_THRUST])
    obx = y[L.S_W_X] - (a_br[0, 1] * w_ri[1] + a_br[0, 2] * w_ri[2])
    oby = y[L.S_W_Y] - (a_br[1, 1] * w_ri[1] + a_br[1, 2] * w_ri[2])
    obz = y[L.S_W_Z] - (a_br[2, 1] * w_ri[1] + a_br[2, 2] * w_ri[2])
    out[L.C_WBR_X] = obx; out[L.C_WBR_Y] = oby; out[L.C_WBR_Z] = obz
    tr = a_br[0, 0] + a_br[1, 1] + a_br[2, 2]
    c4 = 0.5 * math.sqrt(max(0.0, 1.0 + tr))
    out[L.C_ALPHA] = 2.0 * math.acos(min(1.0, c4))
    s = min(1.0, max(-1.0, -a_br[0, 2]))
    eul[L.E_PHI] = math.atan2(a_br[1, 2], a_br[2, 2])
    eul[L.E_THETA] = math.asin(s)
    eul[L.E_PSI] = math.atan2(a_br[0, 1], a_br[0, 0])
    mode = p[L.P_ATT_LAW]
    if mode == L.ATT_OFF:
        return
    if mode == L.ATT_EULER321:
        ex = -eul[L.E_PHI]; ey = -eul[L.E_THETA]; ez = -eul[L.E_PSI]
    else:
        if c4 > 1e-6:
            k = 1.0 / (2.0 * c4)   # 2 q_v = (skew part)/(2 q4)
            ex = -(a_br[1, 2] - a_br[2, 1]) * k
            ey = -(a_br[2, 0] - a_br[0, 2]) * k
            ez = -(a_br[0, 1] - a_br[1, 0]) * k
        else:   # 180 deg: axis from the diagonal, any sign is a shortest rotation
            ex = -2.0 * math.sqrt(max(0.0, (1.0 + 2.0 * a_br[0, 0] - tr) / 4.0))
            ey = -2.0 * math.sqrt(max(0.0, (1.0 + 2.0 * a_br[1, 1] - tr) / 4.0))
            ez = -2.0 * math.sqrt(max(0.0, (1.0 + 2.0 * a_br[2, 2] - tr) / 4.0))
    tmax = p[L.P_TORQUE_MAX]
    out[L.C_T_X] = min(max(p[L.P_KPT_X] * ex - p[L.P_KDT_X] * obx, -tmax), tmax)
    out[L.C_T_Y] = min(max(p[L.P_KPT_Y] * ey - p[L.P_KDT_Y] * oby, -tmax), tmax)
    out[L.C_T_Z] = min(max(p[L.P_KPT_Z] * ez - p[L.P_KDT_Z] * obz, -tmax), tmax)


@njit(cache=True, error_model='numpy')
def _control(y, p, with_att, out, a_bi, a_br, w_ri, eul):
    """ZOH commands at a step start into out (N_CTL, layout ``C_*``) and eul (N_EULER).

    The force law (:func:`_force_law`), then the torque law (:func:`_torque_law`) with
    that force in the orbital-frame rate.
    """
    if with_att:
        _dcm(y[L.S_Q1], y[L.S_Q2], y[L.S_Q3], y[L.S_Q4], a_bi)
    _force_law(y, p, with_att, out, a_bi)
    out[L.C_T_X] = 0.0; out[L.C_T_Y] = 0.0; out[L.C_T_Z] = 0.0
    out[L.C_ALPHA] = 0.0; out[L.C_WBR_X] = 0.0; out[L.C_WBR_Y] = 0.0; out[L.C_WBR_Z] = 0.0
    eul[L.E_PHI] = 0.0; eul[L.E_THETA] = 0.0; eul[L.E_PSI] = 0.0
    if not with_att:
        return
    _torque_law(y, p, out[L.C_F_X], out[L.C_F_Y], out[L.C_F_Z], out, a_bi, a_br, w_ri, eul)


@njit(cache=True, error_model='numpy')
def _rk4_step(yb, p, fx, fy, fz, tx, ty, tz, mu, dt, with_att, k1, k2, k3, k4, ys, a_bi, a_br, w_ri):
    """One RK4 step of ``dt`` [s] in place under held F (ECI) and T (body); renormalises q."""
    _rhs(yb, p, fx, fy, fz, tx, ty, tz, mu, with_att, k1, a_bi, a_br, w_ri)
    for k in range(L.N_STATE):
        ys[k] = yb[k] + 0.5 * dt * k1[k]
    _rhs(ys, p, fx, fy, fz, tx, ty, tz, mu, with_att, k2, a_bi, a_br, w_ri)
    for k in range(L.N_STATE):
        ys[k] = yb[k] + 0.5 * dt * k2[k]
    _rhs(ys, p, fx, fy, fz, tx, ty, tz, mu, with_att, k3, a_bi, a_br, w_ri)
    for k in range(L.N_STATE):
        ys[k] = yb[k] + dt * k3[k]
    _rhs(ys, p, fx, fy, fz, tx, ty, tz, mu, with_att, k4, a_bi, a_br, w_ri)
    for k in range(L.N_STATE):
        yb[k] += dt / 6.0 * (k1[k] + 2.0 * k2[k] + 2.0 * k3[k] + k4[k])
    if with_att:
        qn = math.sqrt(yb[L.S_Q1] ** 2 + yb[L.S_Q2] ** 2 + yb[L.S_Q3] ** 2 + yb[L.S_Q4] ** 2)
        for k in range(L.S_Q1, L.S_Q4 + 1):
            yb[k] /= qn


@njit(cache=True, error_model='numpy')
def rhs_one(y, p, force_eci_N, torque_body_Nm, mu, with_att):
    """Python-callable right-hand side (tests compare it with the numpy references)."""
    dy = np.zeros(L.N_STATE)
    a_bi = np.zeros((3, 3)); a_br = np.zeros((3, 3)); w_ri = np.zeros(3)
    _rhs(y, p, force_eci_N[0], force_eci_N[1], force_eci_N[2], torque_body_Nm[0],
         torque_body_Nm[1], torque_body_Nm[2], mu, with_att, dy, a_bi, a_br, w_ri)
    return dy


@njit(cache=True, error_model='numpy')
def control_one(y, p, with_att):
    """Python-callable ZOH control: returns (out (N_CTL, layout ``C_*``), euler (N_EULER))."""
    out = np.zeros(L.N_CTL); eul = np.zeros(L.N_EULER)
    a_bi = np.zeros((3, 3)); a_br = np.zeros((3, 3)); w_ri = np.zeros(3)
    _control(y, p, with_att, out, a_bi, a_br, w_ri, eul)
    return out, eul


@njit(cache=True, error_model='numpy')
def force_law_one(y, p, with_att):
    """Python-callable PD force: returns (force_eci_N (3), controlled-point range [m])."""
    out = np.zeros(L.N_CTL)
    a_bi = np.zeros((3, 3))
    if with_att:
        _dcm(y[L.S_Q1], y[L.S_Q2], y[L.S_Q3], y[L.S_Q4], a_bi)
    _force_law(y, p, with_att, out, a_bi)
    return out[L.C_F_X:L.C_F_Z + 1].copy(), out[L.C_RANGE]


@njit(cache=True, error_model='numpy')
def torque_law_one(y, p, force_eci_N):
    """Python-callable PD torque: returns (out (N_CTL) with the torque entries
    C_T_X .. C_WBR_Z filled, euler (N_EULER))."""
    out = np.zeros(L.N_CTL); eul = np.zeros(L.N_EULER)
    a_bi = np.zeros((3, 3)); a_br = np.zeros((3, 3)); w_ri = np.zeros(3)
    _dcm(y[L.S_Q1], y[L.S_Q2], y[L.S_Q3], y[L.S_Q4], a_bi)
    _torque_law(y, p, force_eci_N[0], force_eci_N[1], force_eci_N[2], out, a_bi, a_br, w_ri, eul)
    return out, eul


@njit(cache=True, error_model='numpy')
def rk4_step_one(y, p, force_eci_N, torque_body_Nm, mu, dt, with_att):
    """Python-callable RK4 step (the batch kernel's own step): returns the new state."""
    yb = y.copy()
    k1 = np.empty(L.N_STATE); k2 = np.empty(L.N_STATE); k3 = np.empty(L.N_STATE)
    k4 = np.empty(L.N_STATE); ys = np.empty(L.N_STATE)
    a_bi = np.zeros((3, 3)); a_br = np.zeros((3, 3)); w_ri = np.zeros(3)
    _rk4_step(yb, p, force_eci_N[0], force_eci_N[1], force_eci_N[2], torque_body_Nm[0],
              torque_body_Nm[1], torque_body_Nm[2], mu, dt, with_att, k1, k2, k3, k4, ys,
              a_bi, a_br, w_ri)
    return yb


@njit(cache=True, error_model='numpy')
def _run_one(yb, p, mu, dt, n_steps, rec_every, approach_radius_m, settle_angle_rad,
             diverge_radius_m, with_att, singular_theta_rad, met, rec):
    """Integrate one run in place; fills its metric row (``M_*``) and record block (``R_*``)."""
    k1 = np.empty(L.N_STATE); k2 = np.empty(L.N_STATE); k3 = np.empty(L.N_STATE)
    k4 = np.empty(L.N_STATE); ys = np.empty(L.N_STATE)
    ctl = np.empty(L.N_CTL); eul = np.empty(L.N_EULER)
    a_bi = np.zeros((3, 3)); a_br = np.zeros((3, 3)); w_ri = np.zeros(3)
    t_out = -dt
    t_unsettled = -dt
    pfx = 0.0; pfy = 0.0; pfz = 0.0; ptx = 0.0; pty = 0.0; ptz = 0.0
    for step in range(n_steps + 1):
        t = step * dt
        _control(yb, p, with_att, ctl, a_bi, a_br, w_ri, eul)
        rng = math.sqrt(yb[L.S_RHO_X] * yb[L.S_RHO_X] + yb[L.S_RHO_Y] * yb[L.S_RHO_Y]
                        + yb[L.S_RHO_Z] * yb[L.S_RHO_Z])
        # NaN fails every comparison, so this also masks a non-finite state
        ok = (rng < diverge_radius_m) and math.isfinite(
            yb[L.S_RHOD_X] + yb[L.S_RHOD_Y] + yb[L.S_RHOD_Z] + yb[L.S_Q1] + yb[L.S_W_X]
            + yb[L.S_W_Y] + yb[L.S_W_Z] + ctl[L.C_F_X] + ctl[L.C_T_X])
        if not ok:
            met[L.M_DIVERGED] = 1.0
            met[L.M_APPROACH_TIME] = np.nan
            met[L.M_ATT_SETTLE_TIME] = np.nan
            return
        fx = ctl[L.C_F_X]; fy = ctl[L.C_F_Y]; fz = ctl[L.C_F_Z]
        tx = ctl[L.C_T_X]; ty = ctl[L.C_T_Y]; tz = ctl[L.C_T_Z]
        fn = math.sqrt(fx * fx + fy * fy + fz * fz)
        tn = math.sqrt(tx * tx + ty * ty + tz * tz)
        if ctl[L.C_RANGE] >= approach_radius_m:
            t_out = t
        if with_att and ctl[L.C_ALPHA] > settle_angle_rad:
            t_unsettled = t
        if abs(eul[L.E_THETA]) > singular_theta_rad:
            met[L.M_EULER_SINGULAR] += 1.0
        # out of the target's orbit plane: rho . h_T/|h_T|
        hx = yb[L.S_RT_Y] * yb[L.S_VT_Z] - yb[L.S_RT_Z] * yb[L.S_VT_Y]
        hy = yb[L.S_RT_Z] * yb[L.S_VT_X] - yb[L.S_RT_X] * yb[L.S_VT_Z]
        hz = yb[L.S_RT_X] * yb[L.S_VT_Y] - yb[L.S_RT_Y] * yb[L.S_VT_X]
        oop = abs(yb[L.S_RHO_X] * hx + yb[L.S_RHO_Y] * hy + yb[L.S_RHO_Z] * hz) / math.sqrt(
            hx * hx + hy * hy + hz * hz)
        met[L.M_MAX_OUT_OF_PLANE] = max(met[L.M_MAX_OUT_OF_PLANE], oop)
        met[L.M_FINAL_RANGE] = ctl[L.C_RANGE]
        met[L.M_FINAL_ATT_ERR] = ctl[L.C_ALPHA] * 180.0 / math.pi
        if step % rec_every == 0:
            r = rec[step // rec_every]
            for k in range(L.N_TRANSLATION):
                r[L.R_RHO_X + k] = yb[L.S_RHO_X + k]
            r[L.R_PHI] = eul[L.E_PHI]; r[L.R_THETA] = eul[L.E_THETA]; r[L.R_PSI] = eul[L.E_PSI]
            r[L.R_WBR_X] = ctl[L.C_WBR_X]; r[L.R_WBR_Y] = ctl[L.C_WBR_Y]; r[L.R_WBR_Z] = ctl[L.C_WBR_Z]
            r[L.R_F_X] = fx; r[L.R_F_Y] = fy; r[L.R_F_Z] = fz
            r[L.R_T_X] = tx; r[L.R_T_Y] = ty; r[L.R_T_Z] = tz
            r[L.R_ATT_ERR] = ctl[L.C_ALPHA]
        if step == n_steps:
            break
        # the last sample is a measurement only: effort is counted over [0, T)
        met[L.M_PEAK_FORCE] = max(met[L.M_PEAK_FORCE], fn)
        met[L.M_DELTA_V] += fn * dt / p[L.P_MASS]
        met[L.M_PEAK_TORQUE] = max(met[L.M_PEAK_TORQUE], tn)
        met[L.M_TORQUE_IMPULSE] += tn * dt
        if step > 0:
            met[L.M_FORCE_VARIATION] += math.sqrt((fx - pfx) ** 2 + (fy - pfy) ** 2 + (fz - pfz) ** 2)
            met[L.M_TORQUE_VARIATION] += math.sqrt((tx - ptx) ** 2 + (ty - pty) ** 2 + (tz - ptz) ** 2)
        pfx = fx; pfy = fy; pfz = fz; ptx = tx; pty = ty; ptz = tz
        _rk4_step(yb, p, fx, fy, fz, tx, ty, tz, mu, dt, with_att, k1, k2, k3, k4, ys,
                  a_bi, a_br, w_ri)
    met[L.M_APPROACH_TIME] = t_out + dt if met[L.M_FINAL_RANGE] < approach_radius_m else np.nan
    if with_att and met[L.M_FINAL_ATT_ERR] * math.pi / 180.0 <= settle_angle_rad:
        met[L.M_ATT_SETTLE_TIME] = t_unsettled + dt
    else:
        met[L.M_ATT_SETTLE_TIME] = np.nan


@njit(cache=True, error_model='numpy', parallel=True)
def simulate_batch_scalar(y0, params, mu, dt, n_steps, rec_every, approach_radius_m,
                          settle_angle_rad, diverge_radius_m, with_att, singular_theta_rad):
    """RK4-integrate every run of the batch over ``n_steps`` steps of ``dt`` [s], one run at a time.

    The scalar reference of the batch kernel: :func:`orbit_gnc_core.geo.lanes.simulate_batch`
    (what :func:`~orbit_gnc_core.geo.simulation.simulate_arrays` calls) integrates
    :data:`~orbit_gnc_core.geo.lanes.LANES` runs side by side and returns these numbers bit
    for bit, ~3x faster (``bench/bench_geo_pso.py``).

    One compiled call for the whole batch; runs are independent lanes spread over
    numba's threads (``numba.set_num_threads``), so the result does not depend on the
    thread count or on how a caller chunks the batch.

    Returns
    -------
    y_final : (B, N_STATE)
    metrics : (B, N_METRICS), columns ``M_*``; approach/settle times NaN when not reached
    records : (B, n_steps // rec_every + 1, N_REC), columns ``R_*``; NaN after divergence
    """
    nb = y0.shape[0]
    n_rec = n_steps // rec_every + 1
    y = y0.copy()
    metrics = np.zeros((nb, L.N_METRICS))
    records = np.full((nb, n_rec, L.N_REC), np.nan)
    for b in prange(nb):
        _run_one(y[b], params[b], mu, dt, n_steps, rec_every, approach_radius_m, settle_angle_rad,
                 diverge_radius_m, with_att, singular_theta_rad, metrics[b], records[b])
    return y, metrics, records


@njit(cache=True)
def _compiled_layout():
    """The layout fingerprint this file's (cached) machine code was compiled against."""
    return L.FINGERPRINT


def check_layout() -> None:
    """Raise if numba's cache of this file holds code compiled against another layout.

    numba keys its on-disk cache on a hash of this file's source only; a change to
    :mod:`.layout` alone would otherwise run stale machine code silently.
    """
    if _compiled_layout() != L.FINGERPRINT:
        raise RuntimeError(f'orbit_gnc_core.geo.kernel: numba\'s cache of kernel.py was compiled against '
                           f'another geo/layout.py; delete kernel.*.nbi and kernel.*.nbc in '
                           f'{_compiled_layout.stats.cache_path} to recompile')


check_layout()
