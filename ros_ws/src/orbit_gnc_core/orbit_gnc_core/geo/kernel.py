"""Batched fixed-step RK4 simulation of the coupled GEO approach, compiled with numba.

Every run of a batch (a PSO swarm, a Monte Carlo campaign, the experiment's cases)
is integrated in one compiled call, never one solver call per run.
Runs never read each other's data, so a batch split into chunks (Dask, process
pool) gives bit-identical results to the whole batch.

Why numba: the per-run right-hand side is ~200 scalar flops; numpy on (B, 3) arrays
pays ~µs of dispatch per operation, numba compiles the loop to ~0.1 µs per run and
stage (measured in bench/bench_geo_pso.py).  The scalar code below mirrors the
readable numpy reference functions in :mod:`orbit_gnc_core.geo.orbit`,
:mod:`orbit_gnc_core.geo.coupling` and :mod:`orbit_gnc_core.attitude`, and
the tests check the two against each other.

State per run (22): rho_eci_m(3), rho_dot_eci_m_s(3), r_t_eci_m(3), v_t_eci_m_s(3),
q_body_eci(4, Sidi scalar last), omega_body_eci_rad_s(3, body axes), h_wheel_body_Nms(3).

Parameter row per run (P_COLS): K_PF(3) [N/m], K_DF(3) [N s/m], K_PT(3) [N m/rad],
K_DT(3) [N m s/rad], inertia diag(3) [kg m^2], mass [kg], lever arm d_body(3) [m],
coupling code, attitude-control code, thrust limit per axis [N], torque limit per axis [N m].

Control is zero-order hold over a step (computed at the step start, as a real
thruster or wheel command is).
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

N_STATE = 22
P_COLS = 23
COUPLING_CODES = {'none': 0, 'paper': 1, 'lever_arm': 2}
ATTITUDE_CODES = {'off': 0, 'euler321': 1, 'quaternion': 2}
METRIC_NAMES = ('approach_time_s', 'peak_force_N', 'delta_v_m_s', 'max_out_of_plane_m',
                'attitude_settle_time_s', 'peak_torque_Nm', 'diverged', 'final_range_m',
                'final_attitude_error_deg', 'torque_impulse_Nms', 'euler_singular_steps')
RECORD_NAMES = ('rho_x', 'rho_y', 'rho_z', 'rhod_x', 'rhod_y', 'rhod_z',
                'rt_x', 'rt_y', 'rt_z', 'vt_x', 'vt_y', 'vt_z',
                'phi', 'theta', 'psi', 'wbr_x', 'wbr_y', 'wbr_z',
                'f_x', 'f_y', 'f_z', 't_x', 't_y', 't_z', 'att_err')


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
def _orbital(y, a_bi, a_br, w_ri, fx, fy, fz, mass):
    """Chaser orbital frame R: fills A_BR = A_BI C_RI^T and omega_RI (R axes, eq 12-14).

    Returns r' * h / r^3 * 2 (the Keplerian d/dt of -omega_RIy, for omega_BR').
    """
    rx = y[6] - y[0]; ry = y[7] - y[1]; rz = y[8] - y[2]
    vx = y[9] - y[3]; vy = y[10] - y[4]; vz = y[11] - y[5]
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
    a_h = (fx * hx + fy * hy + fz * hz) / (h * mass)
    w_ri[0] = 0.0
    w_ri[1] = -h / (r * r)
    w_ri[2] = -r * a_h / h
    rdot = (rx * vx + ry * vy + rz * vz) / r
    return 2.0 * h * rdot / (r * r * r)


@njit(cache=True, error_model='numpy')
def _rhs(y, p, fx, fy, fz, tx, ty, tz, mu, with_att, dy, a_bi, a_br, w_ri):
    """dy/dt for one run under held force F (ECI) [N] and control torque T (body) [N m]."""
    m = p[15]
    # eq 5 with the cubes: rho'' = -mu R_T/|R_T|^3 + mu R_C/|R_C|^3 - F/m
    rtx = y[6]; rty = y[7]; rtz = y[8]
    rcx = rtx - y[0]; rcy = rty - y[1]; rcz = rtz - y[2]
    nt = math.sqrt(rtx * rtx + rty * rty + rtz * rtz)
    nc = math.sqrt(rcx * rcx + rcy * rcy + rcz * rcz)
    kt = -mu / (nt * nt * nt)
    kc = mu / (nc * nc * nc)
    dy[0] = y[3]; dy[1] = y[4]; dy[2] = y[5]
    dy[3] = kt * rtx + kc * rcx - fx / m
    dy[4] = kt * rty + kc * rcy - fy / m
    dy[5] = kt * rtz + kc * rcz - fz / m
    dy[6] = y[9]; dy[7] = y[10]; dy[8] = y[11]
    dy[9] = kt * rtx; dy[10] = kt * rty; dy[11] = kt * rtz
    for k in range(12, 22):
        dy[k] = 0.0
    if not with_att:
        return
    q0 = y[12]; q1 = y[13]; q2 = y[14]; q3 = y[15]
    wx = y[16]; wy = y[17]; wz = y[18]
    # eq 10-11 with omega_BI: q is body from ECI
    dy[12] = 0.5 * (wz * q1 - wy * q2 + wx * q3)
    dy[13] = 0.5 * (-wz * q0 + wx * q2 + wy * q3)
    dy[14] = 0.5 * (wy * q0 - wx * q1 + wz * q3)
    dy[15] = 0.5 * (-wx * q0 - wy * q1 - wz * q2)
    # eq 19, wheels: I w' = T_C - w x (I w + h_w), h_w' = -T_C
    ix = p[12]; iy = p[13]; iz = p[14]
    hx = ix * wx + y[19]; hy = iy * wy + y[20]; hz = iz * wz + y[21]
    dwx = (tx - (wy * hz - wz * hy)) / ix
    dwy = (ty - (wz * hx - wx * hz)) / iy
    dwz = (tz - (wx * hy - wy * hx)) / iz
    dy[16] = dwx; dy[17] = dwy; dy[18] = dwz
    dy[19] = -tx; dy[20] = -ty; dy[21] = -tz
    if p[19] == 1.0:
        # paper's eq 22: omega_BR (body components) used as if inertial
        _dcm(q0, q1, q2, q3, a_bi)
        wri_dot_y = _orbital(y, a_bi, a_br, w_ri, fx, fy, fz, m)
        # omega_RI in body axes: A_BR omega_RI
        rbx = a_br[0, 1] * w_ri[1] + a_br[0, 2] * w_ri[2]
        rby = a_br[1, 1] * w_ri[1] + a_br[1, 2] * w_ri[2]
        rbz = a_br[2, 1] * w_ri[1] + a_br[2, 2] * w_ri[2]
        ox = wx - rbx; oy = wy - rby; oz = wz - rbz
        # omega_BR' (body-frame derivative) = omega_BI' + omega_BR x (A omega_RI) - A omega_RI'
        odx = dwx + (oy * rbz - oz * rby) - a_br[0, 1] * wri_dot_y
        ody = dwy + (oz * rbx - ox * rbz) - a_br[1, 1] * wri_dot_y
        odz = dwz + (ox * rby - oy * rbx) - a_br[2, 1] * wri_dot_y
        x = y[0]; yy_ = y[1]; z = y[2]; vx = y[3]; vy = y[4]; vz = y[5]
        # w x (w x rho)
        cx = oy * z - oz * yy_; cy = oz * x - ox * z; cz = ox * yy_ - oy * x
        ccx = oy * cz - oz * cy; ccy = oz * cx - ox * cz; ccz = ox * cy - oy * cx
        # w x rho'
        vvx = oy * vz - oz * vy; vvy = oz * vx - ox * vz; vvz = ox * vy - oy * vx
        # w' x rho
        dcx = ody * z - odz * yy_; dcy = odz * x - odx * z; dcz = odx * yy_ - ody * x
        dy[3] -= ccx + 2.0 * vvx + dcx
        dy[4] -= ccy + 2.0 * vvy + dcy
        dy[5] -= ccz + 2.0 * vvz + dcz


@njit(cache=True, error_model='numpy')
def _force_law(y, p, with_att, out, a_bi):
    """PD force, eq 26-27 per ECI axis, into out[0:3] (ECI) [N]; out[6] = |rho_p| [m].

    On the controlled point: the centre of mass, or with the lever-arm coupling the
    body-fixed point d: rho_p = rho - A^T d, rho_p' = rho' - A^T (omega x d).
    ``a_bi`` must hold A(q) when ``with_att`` (the caller fills it with :func:`_dcm`).
    """
    mx = y[0]; my = y[1]; mz = y[2]; vx = y[3]; vy = y[4]; vz = y[5]
    if with_att and p[19] == 2.0:
        dx = p[16]; dyy = p[17]; dz = p[18]
        wx = y[16]; wy = y[17]; wz = y[18]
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
    fmax = p[21]
    out[0] = min(max(p[0] * mx + p[3] * vx, -fmax), fmax)
    out[1] = min(max(p[1] * my + p[4] * vy, -fmax), fmax)
    out[2] = min(max(p[2] * mz + p[5] * vz, -fmax), fmax)
    out[6] = math.sqrt(mx * mx + my * my + mz * mz)


@njit(cache=True, error_model='numpy')
def _torque_law(y, p, f0, f1, f2, out, a_bi, a_br, w_ri, eul):
    """PD torque into out[3:6] (body) [N m]; out[7] = alpha, out[8:11] = omega_BR, eul = 3-2-1.

    Eq 29 on the 3-2-1 angles of the body w.r.t. the chaser's orbital frame R (eq 28), or
    the quaternion-error PD ``T = -2 K_P q_v - K_D omega_BR`` (q4 >= 0, no singularity),
    by p[20] (0: off, torque zero; 1: euler321; 2: quaternion).  The rate of R (eq 12)
    includes the out-of-plane part of the held force ``f`` (ECI) [N].  ``a_bi`` = A(q).
    """
    _orbital(y, a_bi, a_br, w_ri, f0, f1, f2, p[15])
    obx = y[16] - (a_br[0, 1] * w_ri[1] + a_br[0, 2] * w_ri[2])
    oby = y[17] - (a_br[1, 1] * w_ri[1] + a_br[1, 2] * w_ri[2])
    obz = y[18] - (a_br[2, 1] * w_ri[1] + a_br[2, 2] * w_ri[2])
    out[8] = obx; out[9] = oby; out[10] = obz
    tr = a_br[0, 0] + a_br[1, 1] + a_br[2, 2]
    c4 = 0.5 * math.sqrt(max(0.0, 1.0 + tr))
    out[7] = 2.0 * math.acos(min(1.0, c4))
    s = min(1.0, max(-1.0, -a_br[0, 2]))
    eul[0] = math.atan2(a_br[1, 2], a_br[2, 2])
    eul[1] = math.asin(s)
    eul[2] = math.atan2(a_br[0, 1], a_br[0, 0])
    mode = p[20]
    if mode == 0.0:
        return
    if mode == 1.0:
        ex = -eul[0]; ey = -eul[1]; ez = -eul[2]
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
    tmax = p[22]
    out[3] = min(max(p[6] * ex - p[9] * obx, -tmax), tmax)
    out[4] = min(max(p[7] * ey - p[10] * oby, -tmax), tmax)
    out[5] = min(max(p[8] * ez - p[11] * obz, -tmax), tmax)


@njit(cache=True, error_model='numpy')
def _control(y, p, with_att, out, a_bi, a_br, w_ri, eul):
    """ZOH commands at a step start: out = [F(3) ECI, T(3) body, rho_m, alpha, omega_BR(3)].

    The force law (:func:`_force_law`), then the torque law (:func:`_torque_law`) with
    that force in the orbital-frame rate.
    """
    if with_att:
        _dcm(y[12], y[13], y[14], y[15], a_bi)
    _force_law(y, p, with_att, out, a_bi)
    out[3] = 0.0; out[4] = 0.0; out[5] = 0.0
    out[7] = 0.0; out[8] = 0.0; out[9] = 0.0; out[10] = 0.0
    eul[0] = 0.0; eul[1] = 0.0; eul[2] = 0.0
    if not with_att:
        return
    _torque_law(y, p, out[0], out[1], out[2], out, a_bi, a_br, w_ri, eul)


@njit(cache=True, error_model='numpy')
def _rk4_step(yb, p, fx, fy, fz, tx, ty, tz, mu, dt, with_att, k1, k2, k3, k4, ys, a_bi, a_br, w_ri):
    """One RK4 step of ``dt`` [s] in place under held F (ECI) and T (body); renormalises q."""
    _rhs(yb, p, fx, fy, fz, tx, ty, tz, mu, with_att, k1, a_bi, a_br, w_ri)
    for k in range(N_STATE):
        ys[k] = yb[k] + 0.5 * dt * k1[k]
    _rhs(ys, p, fx, fy, fz, tx, ty, tz, mu, with_att, k2, a_bi, a_br, w_ri)
    for k in range(N_STATE):
        ys[k] = yb[k] + 0.5 * dt * k2[k]
    _rhs(ys, p, fx, fy, fz, tx, ty, tz, mu, with_att, k3, a_bi, a_br, w_ri)
    for k in range(N_STATE):
        ys[k] = yb[k] + dt * k3[k]
    _rhs(ys, p, fx, fy, fz, tx, ty, tz, mu, with_att, k4, a_bi, a_br, w_ri)
    for k in range(N_STATE):
        yb[k] += dt / 6.0 * (k1[k] + 2.0 * k2[k] + 2.0 * k3[k] + k4[k])
    if with_att:
        qn = math.sqrt(yb[12] ** 2 + yb[13] ** 2 + yb[14] ** 2 + yb[15] ** 2)
        for k in range(12, 16):
            yb[k] /= qn


@njit(cache=True, error_model='numpy')
def rhs_one(y, p, force_eci_N, torque_body_Nm, mu, with_att):
    """Python-callable right-hand side (tests compare it with the numpy references)."""
    dy = np.zeros(N_STATE)
    a_bi = np.zeros((3, 3)); a_br = np.zeros((3, 3)); w_ri = np.zeros(3)
    _rhs(y, p, force_eci_N[0], force_eci_N[1], force_eci_N[2], torque_body_Nm[0],
         torque_body_Nm[1], torque_body_Nm[2], mu, with_att, dy, a_bi, a_br, w_ri)
    return dy


@njit(cache=True, error_model='numpy')
def control_one(y, p, with_att):
    """Python-callable ZOH control: returns (out(11), euler(3))."""
    out = np.zeros(11); eul = np.zeros(3)
    a_bi = np.zeros((3, 3)); a_br = np.zeros((3, 3)); w_ri = np.zeros(3)
    _control(y, p, with_att, out, a_bi, a_br, w_ri, eul)
    return out, eul


@njit(cache=True, error_model='numpy')
def force_law_one(y, p, with_att):
    """Python-callable PD force: returns (force_eci_N (3), controlled-point range [m])."""
    out = np.zeros(11)
    a_bi = np.zeros((3, 3))
    if with_att:
        _dcm(y[12], y[13], y[14], y[15], a_bi)
    _force_law(y, p, with_att, out, a_bi)
    return out[0:3].copy(), out[6]


@njit(cache=True, error_model='numpy')
def torque_law_one(y, p, force_eci_N):
    """Python-callable PD torque: returns (out(11) with out[3:11] filled, euler(3))."""
    out = np.zeros(11); eul = np.zeros(3)
    a_bi = np.zeros((3, 3)); a_br = np.zeros((3, 3)); w_ri = np.zeros(3)
    _dcm(y[12], y[13], y[14], y[15], a_bi)
    _torque_law(y, p, force_eci_N[0], force_eci_N[1], force_eci_N[2], out, a_bi, a_br, w_ri, eul)
    return out, eul


@njit(cache=True, error_model='numpy')
def rk4_step_one(y, p, force_eci_N, torque_body_Nm, mu, dt, with_att):
    """Python-callable RK4 step (the batch kernel's own step): returns the new state."""
    yb = y.copy()
    k1 = np.empty(N_STATE); k2 = np.empty(N_STATE); k3 = np.empty(N_STATE); k4 = np.empty(N_STATE)
    ys = np.empty(N_STATE)
    a_bi = np.zeros((3, 3)); a_br = np.zeros((3, 3)); w_ri = np.zeros(3)
    _rk4_step(yb, p, force_eci_N[0], force_eci_N[1], force_eci_N[2], torque_body_Nm[0],
              torque_body_Nm[1], torque_body_Nm[2], mu, dt, with_att, k1, k2, k3, k4, ys,
              a_bi, a_br, w_ri)
    return yb


@njit(cache=True, error_model='numpy')
def _run_one(yb, p, mu, dt, n_steps, rec_every, approach_radius_m, settle_angle_rad,
             diverge_radius_m, with_att, singular_theta_rad, met, rec):
    """Integrate one run in place; fills its metric row and record block."""
    k1 = np.empty(N_STATE); k2 = np.empty(N_STATE); k3 = np.empty(N_STATE); k4 = np.empty(N_STATE)
    ys = np.empty(N_STATE)
    ctl = np.empty(11); eul = np.empty(3)
    a_bi = np.zeros((3, 3)); a_br = np.zeros((3, 3)); w_ri = np.zeros(3)
    t_out = -dt
    t_unsettled = -dt
    for step in range(n_steps + 1):
        t = step * dt
        _control(yb, p, with_att, ctl, a_bi, a_br, w_ri, eul)
        rng = math.sqrt(yb[0] * yb[0] + yb[1] * yb[1] + yb[2] * yb[2])
        # NaN fails every comparison, so this also masks a non-finite state
        ok = (rng < diverge_radius_m) and math.isfinite(yb[3] + yb[4] + yb[5] + yb[12] + yb[16]
                                                        + yb[17] + yb[18] + ctl[0] + ctl[3])
        if not ok:
            met[6] = 1.0
            met[0] = np.nan
            met[4] = np.nan
            return
        fx = ctl[0]; fy = ctl[1]; fz = ctl[2]; tx = ctl[3]; ty = ctl[4]; tz = ctl[5]
        fn = math.sqrt(fx * fx + fy * fy + fz * fz)
        tn = math.sqrt(tx * tx + ty * ty + tz * tz)
        if ctl[6] >= approach_radius_m:
            t_out = t
        if with_att and ctl[7] > settle_angle_rad:
            t_unsettled = t
        if abs(eul[1]) > singular_theta_rad:
            met[10] += 1.0
        # out of the target's orbit plane: rho . h_T/|h_T|
        hx = yb[7] * yb[11] - yb[8] * yb[10]
        hy = yb[8] * yb[9] - yb[6] * yb[11]
        hz = yb[6] * yb[10] - yb[7] * yb[9]
        oop = abs(yb[0] * hx + yb[1] * hy + yb[2] * hz) / math.sqrt(hx * hx + hy * hy + hz * hz)
        met[3] = max(met[3], oop)
        met[7] = ctl[6]
        met[8] = ctl[7] * 180.0 / math.pi
        if step % rec_every == 0:
            r = rec[step // rec_every]
            for k in range(12):
                r[k] = yb[k]
            r[12] = eul[0]; r[13] = eul[1]; r[14] = eul[2]
            r[15] = ctl[8]; r[16] = ctl[9]; r[17] = ctl[10]
            r[18] = fx; r[19] = fy; r[20] = fz; r[21] = tx; r[22] = ty; r[23] = tz
            r[24] = ctl[7]
        if step == n_steps:
            break
        # the last sample is a measurement only: effort is counted over [0, T)
        met[1] = max(met[1], fn)
        met[2] += fn * dt / p[15]
        met[5] = max(met[5], tn)
        met[9] += tn * dt
        _rk4_step(yb, p, fx, fy, fz, tx, ty, tz, mu, dt, with_att, k1, k2, k3, k4, ys,
                  a_bi, a_br, w_ri)
    met[0] = t_out + dt if met[7] < approach_radius_m else np.nan
    if with_att and met[8] * math.pi / 180.0 <= settle_angle_rad:
        met[4] = t_unsettled + dt
    else:
        met[4] = np.nan


@njit(cache=True, error_model='numpy', parallel=True)
def simulate_batch(y0, params, mu, dt, n_steps, rec_every, approach_radius_m,
                   settle_angle_rad, diverge_radius_m, with_att, singular_theta_rad):
    """RK4-integrate every run of the batch over ``n_steps`` steps of ``dt`` [s].

    One compiled call for the whole batch; runs are independent lanes spread over
    numba's threads (``numba.set_num_threads``), so the result does not depend on the
    thread count or on how a caller chunks the batch.

    Returns
    -------
    y_final : (B, 22)
    metrics : (B, len(METRIC_NAMES)); approach/settle times NaN when not reached
    records : (B, n_steps // rec_every + 1, len(RECORD_NAMES)); NaN after divergence
    """
    nb = y0.shape[0]
    n_rec = n_steps // rec_every + 1
    y = y0.copy()
    metrics = np.zeros((nb, 11))
    records = np.full((nb, n_rec, 25), np.nan)
    for b in prange(nb):
        _run_one(y[b], params[b], mu, dt, n_steps, rec_every, approach_radius_m, settle_angle_rad,
                 diverge_radius_m, with_att, singular_theta_rad, metrics[b], records[b])
    return y, metrics, records
