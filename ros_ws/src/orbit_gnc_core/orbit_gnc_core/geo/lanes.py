"""The batch kernel on lanes: W runs of one model side by side, so the CPU's vector units
integrate W closed loops per instruction (SIMD across runs).

:func:`simulate_batch` has the contract of the scalar reference
:func:`orbit_gnc_core.geo.kernel.simulate_batch_scalar` and returns the same numbers bit for
bit (``test/test_geo_model_choices.py`` checks every model, divergence and records).  It
does the scalar kernel's arithmetic, operation for operation, in the same order, on
lane-major arrays ``(row, lane)``:

* runs are grouped by model (coupling code, attitude-law code, omega_RI reading), so the
  branches on the model are taken once per block of :data:`LANES` runs, never per run;
  a short last block repeats its first run in the empty lanes and drops their results;
* every loop over lanes is straight-line arithmetic (selects, not branches, not numba's
  builtin min/max, flat loops over a block's rows) that LLVM vectorises; ``asin`` and
  ``atan2`` (libm, not vectorisable bit for bit) are one small scalar loop per step, and
  ``acos`` runs only where the angle itself is needed (:data:`SETTLE_BAND`);
* a diverged run is frozen where the scalar kernel returns (its state, metrics and
  records stop there); a block ends when all its runs have diverged;
* a block of at most :data:`SCALAR_MAX_RUNS` runs (a small batch of mixed models, e.g. the
  experiment's) runs them on the scalar kernel instead: same numbers, no idle lanes.

``continuous=True`` evaluates the control laws at every RK4 stage instead of holding them
over the step (zero-order hold, the default and what a flight computer does): the
reference for how much the 1 s hold changes the approach (docs/geo_model_choices.md).
Effort metrics then use the RK4 weights, ``dv = dt/6 (|F1| + 2|F2| + 2|F3| + |F4|)/m``.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit, prange, set_parallel_chunksize

from . import layout as L
from .kernel import _run_one

LANES = 16    # runs per block (>= 16: LLVM vectorises a loop of fewer trips only without alias checks)
W = LANES     # arrays are lane-major and flat: entry (row, lane) at row * W + lane
# a block holding this many runs or fewer runs them one at a time on the scalar kernel
# (same numbers; a block of 16 lanes costs about as much as 3-4 scalar runs:
# docs/geo_model_choices.md, section 4)
SCALAR_MAX_RUNS = 3

# rows of the per-lane status block ST
_ST_ALIVE, _ST_T_OUT, _ST_T_UNS = 0, 1, 2
_ST_PF = 3      # previous step's force (3) and torque (3): the variation metrics
_ST_C_FINAL = 9     # cos(alpha/2) of the last live step (NaN: none yet): M_FINAL_ATT_ERR at the end
_ST_BAND = 10       # 1: this step's cos(alpha/2) lies in the settle band, acos decides
_N_ST = 11
# rows of the rotation scratch AB: A_BR row-major (9), then omega_RI y, z, d/dt omega_RI y
_AB_WRI1, _AB_WRI2, _AB_WRID = 9, 10, 11
_N_AB = 12
# lane rows of the command block C after layout's N_CTL rows: the held force over the mass
# [m/s^2], formed once per control evaluation (a step's four RK4 stages share it, the same
# quotient the scalar kernel forms at each stage)
_C_ACC_X = L.N_CTL
_N_C = L.N_CTL + 3
_DEG = 180.0


# The principal angle alpha = 2 acos(c), c = min(1, cos(alpha/2)) (the scalar kernel's formula).
# The lanes keep c in row C_ALPHA and call acos (libm, ~10 ns) only where alpha itself is
# needed: a record, the final error, and a settle test within SETTLE_BAND of the threshold.
# Outside that band the test alpha > s is c < cos(s/2): acos is decreasing with slope of
# magnitude >= 1 and libm's acos is within an ulp (~1e-16) of it, far inside 1e-9, so the
# comparison gives the same answer as comparing libm's alpha (test_geo_model_choices).
SETTLE_BAND = 1e-9


@njit(cache=True, inline='always')
def _alpha(c):
    return 2.0 * math.acos(c)


@njit(cache=True)
def _settle_band(settle_angle_rad):
    """(c_lo, c_hi): c < c_lo is alpha > settle_angle_rad for sure, c > c_hi is not."""
    c = math.cos(0.5 * settle_angle_rad)
    return c - SETTLE_BAND, c + SETTLE_BAND


# numba's builtin min/max (Python's rule: keep the first unless the second compares
# greater / less) as plain selects: the builtins keep LLVM from vectorising a loop over lanes
@njit(cache=True, inline='always')
def _max(a, b):
    return b if b > a else a


@njit(cache=True, inline='always')
def _min(a, b):
    return b if b < a else a


@njit(cache=True, inline='always')
def _clip(v, lim):
    """min(max(v, -lim), lim), the same value in every case (NaN included)."""
    return _min(_max(v, -lim), lim)


@njit(cache=True, inline='always', error_model='numpy')
def _rhs_lane(Y, j, P, C, mu, with_att, paper, D):
    """:func:`kernel._rhs` of lane ``j``: D[(:) * W + j] = dy/dt at Y[(:) * W + j] under the held C[(:) * W + j]."""
    tx = C[L.C_T_X * W + j]; ty = C[L.C_T_Y * W + j]; tz = C[L.C_T_Z * W + j]
    rtx = Y[L.S_RT_X * W + j]; rty = Y[L.S_RT_Y * W + j]; rtz = Y[L.S_RT_Z * W + j]
    rcx = rtx - Y[L.S_RHO_X * W + j]; rcy = rty - Y[L.S_RHO_Y * W + j]; rcz = rtz - Y[L.S_RHO_Z * W + j]
    nt = math.sqrt(rtx * rtx + rty * rty + rtz * rtz)
    nc = math.sqrt(rcx * rcx + rcy * rcy + rcz * rcz)
    kt = -mu / (nt * nt * nt)
    kc = mu / (nc * nc * nc)
    D[L.S_RHO_X * W + j] = Y[L.S_RHOD_X * W + j]; D[L.S_RHO_Y * W + j] = Y[L.S_RHOD_Y * W + j]; D[L.S_RHO_Z * W + j] = Y[L.S_RHOD_Z * W + j]
    ax = kt * rtx + kc * rcx - C[_C_ACC_X * W + j]              # fx / m
    ay = kt * rty + kc * rcy - C[(_C_ACC_X + 1) * W + j]
    az = kt * rtz + kc * rcz - C[(_C_ACC_X + 2) * W + j]
    D[L.S_RT_X * W + j] = Y[L.S_VT_X * W + j]; D[L.S_RT_Y * W + j] = Y[L.S_VT_Y * W + j]; D[L.S_RT_Z * W + j] = Y[L.S_VT_Z * W + j]
    D[L.S_VT_X * W + j] = kt * rtx; D[L.S_VT_Y * W + j] = kt * rty; D[L.S_VT_Z * W + j] = kt * rtz
    if not with_att:
        for k in range(L.S_Q1, L.N_STATE):
            D[k * W + j] = 0.0
        D[L.S_RHOD_X * W + j] = ax; D[L.S_RHOD_Y * W + j] = ay; D[L.S_RHOD_Z * W + j] = az
        return
    q0 = Y[L.S_Q1 * W + j]; q1 = Y[L.S_Q2 * W + j]; q2 = Y[L.S_Q3 * W + j]; q3 = Y[L.S_Q4 * W + j]
    wx = Y[L.S_W_X * W + j]; wy = Y[L.S_W_Y * W + j]; wz = Y[L.S_W_Z * W + j]
    D[L.S_Q1 * W + j] = 0.5 * (wz * q1 - wy * q2 + wx * q3)
    D[L.S_Q2 * W + j] = 0.5 * (-wz * q0 + wx * q2 + wy * q3)
    D[L.S_Q3 * W + j] = 0.5 * (wy * q0 - wx * q1 + wz * q3)
    D[L.S_Q4 * W + j] = 0.5 * (-wx * q0 - wy * q1 - wz * q2)
    ix = P[L.P_I_X * W + j]; iy = P[L.P_I_Y * W + j]; iz = P[L.P_I_Z * W + j]
    hx = ix * wx + Y[L.S_HW_X * W + j]; hy = iy * wy + Y[L.S_HW_Y * W + j]; hz = iz * wz + Y[L.S_HW_Z * W + j]
    dwx = (tx - (wy * hz - wz * hy)) / ix
    dwy = (ty - (wz * hx - wx * hz)) / iy
    dwz = (tz - (wx * hy - wy * hx)) / iz
    D[L.S_W_X * W + j] = dwx; D[L.S_W_Y * W + j] = dwy; D[L.S_W_Z * W + j] = dwz
    D[L.S_HW_X * W + j] = -tx; D[L.S_HW_Y * W + j] = -ty; D[L.S_HW_Z * W + j] = -tz
    if paper:
        # A(q) (kernel._dcm)
        a00 = q0 * q0 - q1 * q1 - q2 * q2 + q3 * q3
        a01 = 2.0 * (q0 * q1 + q2 * q3)
        a02 = 2.0 * (q0 * q2 - q1 * q3)
        a10 = 2.0 * (q0 * q1 - q2 * q3)
        a11 = -q0 * q0 + q1 * q1 - q2 * q2 + q3 * q3
        a12 = 2.0 * (q1 * q2 + q0 * q3)
        a20 = 2.0 * (q0 * q2 + q1 * q3)
        a21 = 2.0 * (q1 * q2 - q0 * q3)
        a22 = -q0 * q0 - q1 * q1 + q2 * q2 + q3 * q3
        # kernel._orbital: only the columns 1, 2 of A_BR enter here
        rx = rtx - Y[L.S_RHO_X * W + j]; ry = rty - Y[L.S_RHO_Y * W + j]; rz = rtz - Y[L.S_RHO_Z * W + j]
        vx = Y[L.S_VT_X * W + j] - Y[L.S_RHOD_X * W + j]; vy = Y[L.S_VT_Y * W + j] - Y[L.S_RHOD_Y * W + j]
        vz = Y[L.S_VT_Z * W + j] - Y[L.S_RHOD_Z * W + j]
        ohx = ry * vz - rz * vy; ohy = rz * vx - rx * vz; ohz = rx * vy - ry * vx
        h = math.sqrt(ohx * ohx + ohy * ohy + ohz * ohz)
        r = math.sqrt(rx * rx + ry * ry + rz * rz)
        zx = -rx / r; zy = -ry / r; zz = -rz / r
        yx = -ohx / h; yy = -ohy / h; yz = -ohz / h
        b01 = a00 * yx + a01 * yy + a02 * yz
        b02 = a00 * zx + a01 * zy + a02 * zz
        b11 = a10 * yx + a11 * yy + a12 * yz
        b12 = a10 * zx + a11 * zy + a12 * zz
        b21 = a20 * yx + a21 * yy + a22 * yz
        b22 = a20 * zx + a21 * zy + a22 * zz
        w1 = -h / (r * r)
        w2 = 0.0
        if P[L.P_WRI_THRUST * W + j] != 0.0:
            fx = C[L.C_F_X * W + j]; fy = C[L.C_F_Y * W + j]; fz = C[L.C_F_Z * W + j]
            a_h = (fx * ohx + fy * ohy + fz * ohz) / (h * P[L.P_MASS * W + j])
            w2 = -r * a_h / h
        rdot = (rx * vx + ry * vy + rz * vz) / r
        wri_dot_y = 2.0 * h * rdot / (r * r * r)
        rbx = b01 * w1 + b02 * w2
        rby = b11 * w1 + b12 * w2
        rbz = b21 * w1 + b22 * w2
        ox = wx - rbx; oy = wy - rby; oz = wz - rbz
        odx = dwx + (oy * rbz - oz * rby) - b01 * wri_dot_y
        ody = dwy + (oz * rbx - ox * rbz) - b11 * wri_dot_y
        odz = dwz + (ox * rby - oy * rbx) - b21 * wri_dot_y
        x = Y[L.S_RHO_X * W + j]; yy_ = Y[L.S_RHO_Y * W + j]; z = Y[L.S_RHO_Z * W + j]
        ux = Y[L.S_RHOD_X * W + j]; uy = Y[L.S_RHOD_Y * W + j]; uz = Y[L.S_RHOD_Z * W + j]
        cx = oy * z - oz * yy_; cy = oz * x - ox * z; cz = ox * yy_ - oy * x
        ccx = oy * cz - oz * cy; ccy = oz * cx - ox * cz; ccz = ox * cy - oy * cx
        vvx = oy * uz - oz * uy; vvy = oz * ux - ox * uz; vvz = ox * uy - oy * ux
        dcx = ody * z - odz * yy_; dcy = odz * x - odx * z; dcz = odx * yy_ - ody * x
        ax = ax - (ccx + 2.0 * vvx + dcx)
        ay = ay - (ccy + 2.0 * vvy + dcy)
        az = az - (ccz + 2.0 * vvz + dcz)
    D[L.S_RHOD_X * W + j] = ax; D[L.S_RHOD_Y * W + j] = ay; D[L.S_RHOD_Z * W + j] = az


@njit(cache=True, error_model='numpy')
def _rhs_block(Y, P, C, mu, with_att, paper, D):
    if with_att:
        if paper:
            for j in range(W):
                _rhs_lane(Y, j, P, C, mu, True, True, D)
        else:
            for j in range(W):
                _rhs_lane(Y, j, P, C, mu, True, False, D)
    else:
        for j in range(W):
            _rhs_lane(Y, j, P, C, mu, False, False, D)


@njit(cache=True, inline='always', error_model='numpy')
def _force_lane(Y, j, P, with_lever, C, AB):
    """:func:`kernel._force_law` (and the A(q), A_BR, omega_RI the torque law needs) of lane j."""
    q0 = Y[L.S_Q1 * W + j]; q1 = Y[L.S_Q2 * W + j]; q2 = Y[L.S_Q3 * W + j]; q3 = Y[L.S_Q4 * W + j]
    a00 = q0 * q0 - q1 * q1 - q2 * q2 + q3 * q3
    a01 = 2.0 * (q0 * q1 + q2 * q3)
    a02 = 2.0 * (q0 * q2 - q1 * q3)
    a10 = 2.0 * (q0 * q1 - q2 * q3)
    a11 = -q0 * q0 + q1 * q1 - q2 * q2 + q3 * q3
    a12 = 2.0 * (q1 * q2 + q0 * q3)
    a20 = 2.0 * (q0 * q2 + q1 * q3)
    a21 = 2.0 * (q1 * q2 - q0 * q3)
    a22 = -q0 * q0 - q1 * q1 + q2 * q2 + q3 * q3
    mx = Y[L.S_RHO_X * W + j]; my = Y[L.S_RHO_Y * W + j]; mz = Y[L.S_RHO_Z * W + j]
    vx = Y[L.S_RHOD_X * W + j]; vy = Y[L.S_RHOD_Y * W + j]; vz = Y[L.S_RHOD_Z * W + j]
    if with_lever:
        dx = P[L.P_D_X * W + j]; dyy = P[L.P_D_Y * W + j]; dz = P[L.P_D_Z * W + j]
        wx = Y[L.S_W_X * W + j]; wy = Y[L.S_W_Y * W + j]; wz = Y[L.S_W_Z * W + j]
        ux = wy * dz - wz * dyy; uy = wz * dx - wx * dz; uz = wx * dyy - wy * dx
        mx -= a00 * dx + a10 * dyy + a20 * dz
        vx -= a00 * ux + a10 * uy + a20 * uz
        my -= a01 * dx + a11 * dyy + a21 * dz
        vy -= a01 * ux + a11 * uy + a21 * uz
        mz -= a02 * dx + a12 * dyy + a22 * dz
        vz -= a02 * ux + a12 * uy + a22 * uz
    fmax = P[L.P_THRUST_MAX * W + j]
    fx = _clip(P[L.P_KPF_X * W + j] * mx + P[L.P_KDF_X * W + j] * vx, fmax)
    fy = _clip(P[L.P_KPF_Y * W + j] * my + P[L.P_KDF_Y * W + j] * vy, fmax)
    fz = _clip(P[L.P_KPF_Z * W + j] * mz + P[L.P_KDF_Z * W + j] * vz, fmax)
    C[L.C_F_X * W + j] = fx; C[L.C_F_Y * W + j] = fy; C[L.C_F_Z * W + j] = fz
    m = P[L.P_MASS * W + j]
    C[_C_ACC_X * W + j] = fx / m; C[(_C_ACC_X + 1) * W + j] = fy / m; C[(_C_ACC_X + 2) * W + j] = fz / m
    C[L.C_RANGE * W + j] = math.sqrt(mx * mx + my * my + mz * mz)
    # kernel._orbital at the step state, with this force (the torque law's omega_RI)
    rx = Y[L.S_RT_X * W + j] - Y[L.S_RHO_X * W + j]; ry = Y[L.S_RT_Y * W + j] - Y[L.S_RHO_Y * W + j]
    rz = Y[L.S_RT_Z * W + j] - Y[L.S_RHO_Z * W + j]
    ovx = Y[L.S_VT_X * W + j] - Y[L.S_RHOD_X * W + j]; ovy = Y[L.S_VT_Y * W + j] - Y[L.S_RHOD_Y * W + j]
    ovz = Y[L.S_VT_Z * W + j] - Y[L.S_RHOD_Z * W + j]
    hx = ry * ovz - rz * ovy; hy = rz * ovx - rx * ovz; hz = rx * ovy - ry * ovx
    h = math.sqrt(hx * hx + hy * hy + hz * hz)
    r = math.sqrt(rx * rx + ry * ry + rz * rz)
    zx = -rx / r; zy = -ry / r; zz = -rz / r
    yx = -hx / h; yy = -hy / h; yz = -hz / h
    xx = yy * zz - yz * zy; xy = yz * zx - yx * zz; xz = yx * zy - yy * zx
    AB[0 * W + j] = a00 * xx + a01 * xy + a02 * xz
    AB[1 * W + j] = a00 * yx + a01 * yy + a02 * yz
    AB[2 * W + j] = a00 * zx + a01 * zy + a02 * zz
    AB[3 * W + j] = a10 * xx + a11 * xy + a12 * xz
    AB[4 * W + j] = a10 * yx + a11 * yy + a12 * yz
    AB[5 * W + j] = a10 * zx + a11 * zy + a12 * zz
    AB[6 * W + j] = a20 * xx + a21 * xy + a22 * xz
    AB[7 * W + j] = a20 * yx + a21 * yy + a22 * yz
    AB[8 * W + j] = a20 * zx + a21 * zy + a22 * zz
    AB[_AB_WRI1 * W + j] = -h / (r * r)
    # computed on every lane and selected: a branch here keeps LLVM from vectorising the loop
    a_h = (fx * hx + fy * hy + fz * hz) / (h * P[L.P_MASS * W + j])
    AB[_AB_WRI2 * W + j] = -r * a_h / h if P[L.P_WRI_THRUST * W + j] != 0.0 else 0.0


@njit(cache=True, error_model='numpy')
def _control_block(Y, P, with_att, lever, quaternion, C, E, AB):
    """:func:`kernel._control` on every lane: C (N_CTL, W) commands, E (N_EULER, W) angles."""
    if with_att:
        if lever:
            for j in range(W):
                _force_lane(Y, j, P, True, C, AB)
        else:
            for j in range(W):
                _force_lane(Y, j, P, False, C, AB)
    else:
        for j in range(W):
            mx = Y[L.S_RHO_X * W + j]; my = Y[L.S_RHO_Y * W + j]; mz = Y[L.S_RHO_Z * W + j]
            vx = Y[L.S_RHOD_X * W + j]; vy = Y[L.S_RHOD_Y * W + j]; vz = Y[L.S_RHOD_Z * W + j]
            fmax = P[L.P_THRUST_MAX * W + j]
            C[L.C_F_X * W + j] = _clip(P[L.P_KPF_X * W + j] * mx + P[L.P_KDF_X * W + j] * vx, fmax)
            C[L.C_F_Y * W + j] = _clip(P[L.P_KPF_Y * W + j] * my + P[L.P_KDF_Y * W + j] * vy, fmax)
            C[L.C_F_Z * W + j] = _clip(P[L.P_KPF_Z * W + j] * mz + P[L.P_KDF_Z * W + j] * vz, fmax)
            C[L.C_RANGE * W + j] = math.sqrt(mx * mx + my * my + mz * mz)
            for k in range(L.C_T_X, L.N_CTL):
                if k != L.C_RANGE:
                    C[k * W + j] = 0.0
            C[L.C_ALPHA * W + j] = 1.0          # cos(alpha/2) of alpha = 0
            m = P[L.P_MASS * W + j]
            C[_C_ACC_X * W + j] = C[L.C_F_X * W + j] / m; C[(_C_ACC_X + 1) * W + j] = C[L.C_F_Y * W + j] / m
            C[(_C_ACC_X + 2) * W + j] = C[L.C_F_Z * W + j] / m
            E[L.E_PHI * W + j] = 0.0; E[L.E_THETA * W + j] = 0.0; E[L.E_PSI * W + j] = 0.0
        return
    # omega_BR, the principal angle's cosine, the asin argument (vectorised)
    for j in range(W):
        w1 = AB[_AB_WRI1 * W + j]; w2 = AB[_AB_WRI2 * W + j]
        C[L.C_WBR_X * W + j] = Y[L.S_W_X * W + j] - (AB[1 * W + j] * w1 + AB[2 * W + j] * w2)
        C[L.C_WBR_Y * W + j] = Y[L.S_W_Y * W + j] - (AB[4 * W + j] * w1 + AB[5 * W + j] * w2)
        C[L.C_WBR_Z * W + j] = Y[L.S_W_Z * W + j] - (AB[7 * W + j] * w1 + AB[8 * W + j] * w2)
        tr = AB[0 * W + j] + AB[4 * W + j] + AB[8 * W + j]
        AB[_AB_WRID * W + j] = tr
        C[L.C_ALPHA * W + j] = _min(1.0, 0.5 * math.sqrt(_max(0.0, 1.0 + tr)))   # cos(alpha/2): see _alpha
        E[L.E_THETA * W + j] = _min(1.0, _max(-1.0, -AB[2 * W + j]))           # s until the scalar loop
    # libm, one lane at a time (bit for bit the scalar kernel's calls)
    for j in range(W):
        E[L.E_PHI * W + j] = math.atan2(AB[5 * W + j], AB[8 * W + j])
        E[L.E_THETA * W + j] = math.asin(E[L.E_THETA * W + j])
        E[L.E_PSI * W + j] = math.atan2(AB[1 * W + j], AB[0 * W + j])
    mode = P[L.P_ATT_LAW * W]
    if mode == L.ATT_OFF:
        for j in range(W):
            C[L.C_T_X * W + j] = 0.0; C[L.C_T_Y * W + j] = 0.0; C[L.C_T_Z * W + j] = 0.0
        return
    if quaternion:
        for j in range(W):
            tr = AB[_AB_WRID * W + j]
            c4 = 0.5 * math.sqrt(_max(0.0, 1.0 + tr))
            if c4 > 1e-6:
                k = 1.0 / (2.0 * c4)
                ex = -(AB[5 * W + j] - AB[7 * W + j]) * k
                ey = -(AB[6 * W + j] - AB[2 * W + j]) * k
                ez = -(AB[1 * W + j] - AB[3 * W + j]) * k
            else:
                ex = -2.0 * math.sqrt(_max(0.0, (1.0 + 2.0 * AB[0 * W + j] - tr) / 4.0))
                ey = -2.0 * math.sqrt(_max(0.0, (1.0 + 2.0 * AB[4 * W + j] - tr) / 4.0))
                ez = -2.0 * math.sqrt(_max(0.0, (1.0 + 2.0 * AB[8 * W + j] - tr) / 4.0))
            tmax = P[L.P_TORQUE_MAX * W + j]
            C[L.C_T_X * W + j] = _clip(P[L.P_KPT_X * W + j] * ex - P[L.P_KDT_X * W + j] * C[L.C_WBR_X * W + j], tmax)
            C[L.C_T_Y * W + j] = _clip(P[L.P_KPT_Y * W + j] * ey - P[L.P_KDT_Y * W + j] * C[L.C_WBR_Y * W + j], tmax)
            C[L.C_T_Z * W + j] = _clip(P[L.P_KPT_Z * W + j] * ez - P[L.P_KDT_Z * W + j] * C[L.C_WBR_Z * W + j], tmax)
    else:
        for j in range(W):
            ex = -E[L.E_PHI * W + j]; ey = -E[L.E_THETA * W + j]; ez = -E[L.E_PSI * W + j]
            tmax = P[L.P_TORQUE_MAX * W + j]
            C[L.C_T_X * W + j] = _clip(P[L.P_KPT_X * W + j] * ex - P[L.P_KDT_X * W + j] * C[L.C_WBR_X * W + j], tmax)
            C[L.C_T_Y * W + j] = _clip(P[L.P_KPT_Y * W + j] * ey - P[L.P_KDT_Y * W + j] * C[L.C_WBR_Y * W + j], tmax)
            C[L.C_T_Z * W + j] = _clip(P[L.P_KPT_Z * W + j] * ez - P[L.P_KDT_Z * W + j] * C[L.C_WBR_Z * W + j], tmax)


@njit(cache=True, error_model='numpy')
def _stage(Y, K, h, YS):
    """YS = Y + h K: one flat loop (a loop per state row would re-check aliasing per row: 3x slower)."""
    for i in range(L.N_STATE * W):
        YS[i] = Y[i] + h * K[i]


@njit(cache=True, error_model='numpy')
def _advance(Y, K1, K2, K3, K4, ST, sixth, with_att):
    """The RK4 update of the live lanes, then their quaternion renormalised (selects, flat loops)."""
    for k in range(L.N_STATE):
        for j in range(W):
            i = k * W + j
            y = Y[i]
            v = y + sixth * (K1[i] + 2.0 * K2[i] + 2.0 * K3[i] + K4[i])
            Y[i] = v if ST[_ST_ALIVE * W + j] != 0.0 else y
    if not with_att:
        return
    for j in range(W):
        q0 = Y[L.S_Q1 * W + j]; q1 = Y[L.S_Q2 * W + j]; q2 = Y[L.S_Q3 * W + j]; q3 = Y[L.S_Q4 * W + j]
        qn = math.sqrt(q0 ** 2 + q1 ** 2 + q2 ** 2 + q3 ** 2)
        alive = ST[_ST_ALIVE * W + j] != 0.0
        Y[L.S_Q1 * W + j] = q0 / qn if alive else q0
        Y[L.S_Q2 * W + j] = q1 / qn if alive else q1
        Y[L.S_Q3 * W + j] = q2 / qn if alive else q2
        Y[L.S_Q4 * W + j] = q3 / qn if alive else q3


@njit(cache=True, error_model='numpy')
def _run_block(y0, params, lanes, mu, dt, n_steps, rec_every, approach_radius_m, settle_angle_rad,
               diverge_radius_m, with_att, singular_theta_rad, continuous, y_out, met_out, rec_out):
    """Integrate the runs ``lanes`` (indices into the batch, -1 = empty lane) side by side."""
    Y = np.empty(L.N_STATE * W); P = np.empty(L.P_COLS * W)
    for j in range(W):
        b = lanes[j] if lanes[j] >= 0 else lanes[0]
        for k in range(L.N_STATE):
            Y[k * W + j] = y0[b, k]
        for k in range(L.P_COLS):
            P[k * W + j] = params[b, k]
    paper = with_att and P[L.P_COUPLING * W] == L.COUPLING_PAPER
    lever = with_att and P[L.P_COUPLING * W] == L.COUPLING_LEVER_ARM
    quaternion = P[L.P_ATT_LAW * W] == L.ATT_QUATERNION
    K1 = np.empty(L.N_STATE * W); K2 = np.empty(L.N_STATE * W); K3 = np.empty(L.N_STATE * W)
    K4 = np.empty(L.N_STATE * W); YS = np.empty(L.N_STATE * W)
    C = np.empty(_N_C * W); E = np.empty(L.N_EULER * W); AB = np.empty(_N_AB * W)
    CS = np.empty(_N_C * W); ES = np.empty(L.N_EULER * W); ABS = np.empty(_N_AB * W)
    MET = np.zeros(L.N_METRICS * W); ST = np.empty(_N_ST * W)
    for j in range(W):
        ST[_ST_ALIVE * W + j] = 1.0; ST[_ST_T_OUT * W + j] = -dt; ST[_ST_T_UNS * W + j] = -dt
        ST[_ST_C_FINAL * W + j] = np.nan
    c_lo, c_hi = _settle_band(settle_angle_rad)
    inf = math.inf
    half = 0.5 * dt
    sixth = dt / 6.0
    n_alive = W
    for step in range(n_steps + 1):
        t = step * dt
        last = step == n_steps
        _control_block(Y, P, with_att, lever, quaternion, C, E, AB)
        held_effort = (not last) & (not continuous)
        varied = (not last) & (step > 0)
        n_alive = 0
        for j in range(W):
            alive = ST[_ST_ALIVE * W + j] != 0.0
            rng = math.sqrt(Y[L.S_RHO_X * W + j] * Y[L.S_RHO_X * W + j] + Y[L.S_RHO_Y * W + j] * Y[L.S_RHO_Y * W + j]
                            + Y[L.S_RHO_Z * W + j] * Y[L.S_RHO_Z * W + j])
            tot = (Y[L.S_RHOD_X * W + j] + Y[L.S_RHOD_Y * W + j] + Y[L.S_RHOD_Z * W + j] + Y[L.S_Q1 * W + j] + Y[L.S_W_X * W + j]
                   + Y[L.S_W_Y * W + j] + Y[L.S_W_Z * W + j] + C[L.C_F_X * W + j] + C[L.C_T_X * W + j])
            # & on the flags, not `and`: short-circuit branches would keep this loop scalar
            ok = (rng < diverge_radius_m) & (abs(tot) < inf)
            dies = alive & (not ok)
            live = alive & ok
            MET[L.M_DIVERGED * W + j] = 1.0 if dies else MET[L.M_DIVERGED * W + j]
            MET[L.M_APPROACH_TIME * W + j] = np.nan if dies else MET[L.M_APPROACH_TIME * W + j]
            MET[L.M_ATT_SETTLE_TIME * W + j] = np.nan if dies else MET[L.M_ATT_SETTLE_TIME * W + j]
            ST[_ST_ALIVE * W + j] = 1.0 if live else 0.0
            n_alive += 1 if live else 0
            fx = C[L.C_F_X * W + j]; fy = C[L.C_F_Y * W + j]; fz = C[L.C_F_Z * W + j]
            tx = C[L.C_T_X * W + j]; ty = C[L.C_T_Y * W + j]; tz = C[L.C_T_Z * W + j]
            fn = math.sqrt(fx * fx + fy * fy + fz * fz)
            tn = math.sqrt(tx * tx + ty * ty + tz * tz)
            ST[_ST_T_OUT * W + j] = t if (live & (C[L.C_RANGE * W + j] >= approach_radius_m)) else ST[_ST_T_OUT * W + j]
            # alpha > settle_angle_rad decided on cos(alpha/2) away from the threshold (_settle_band);
            # a lane within the band is decided by acos after this loop
            c = C[L.C_ALPHA * W + j]
            ST[_ST_T_UNS * W + j] = t if (live & with_att & (c < c_lo)) else ST[_ST_T_UNS * W + j]
            ST[_ST_BAND * W + j] = 1.0 if (live & with_att & (c >= c_lo) & (c <= c_hi)) else 0.0
            MET[L.M_EULER_SINGULAR * W + j] += 1.0 if (live & (abs(E[L.E_THETA * W + j]) > singular_theta_rad)) else 0.0
            hx = Y[L.S_RT_Y * W + j] * Y[L.S_VT_Z * W + j] - Y[L.S_RT_Z * W + j] * Y[L.S_VT_Y * W + j]
            hy = Y[L.S_RT_Z * W + j] * Y[L.S_VT_X * W + j] - Y[L.S_RT_X * W + j] * Y[L.S_VT_Z * W + j]
            hz = Y[L.S_RT_X * W + j] * Y[L.S_VT_Y * W + j] - Y[L.S_RT_Y * W + j] * Y[L.S_VT_X * W + j]
            oop = abs(Y[L.S_RHO_X * W + j] * hx + Y[L.S_RHO_Y * W + j] * hy + Y[L.S_RHO_Z * W + j] * hz) / math.sqrt(
                hx * hx + hy * hy + hz * hz)
            # every update below is a select on the lane's flags (branches would keep the loop scalar)
            m = MET[L.M_MAX_OUT_OF_PLANE * W + j]
            MET[L.M_MAX_OUT_OF_PLANE * W + j] = _max(m, oop) if live else m
            m = MET[L.M_FINAL_RANGE * W + j]
            MET[L.M_FINAL_RANGE * W + j] = C[L.C_RANGE * W + j] if live else m
            m = ST[_ST_C_FINAL * W + j]
            ST[_ST_C_FINAL * W + j] = c if live else m     # M_FINAL_ATT_ERR from it at the end
            held = live & held_effort          # held_effort: not the last step, not continuous
            m = MET[L.M_PEAK_FORCE * W + j]
            MET[L.M_PEAK_FORCE * W + j] = _max(m, fn) if held else m
            m = MET[L.M_DELTA_V * W + j]
            MET[L.M_DELTA_V * W + j] = m + fn * dt / P[L.P_MASS * W + j] if held else m
            m = MET[L.M_PEAK_TORQUE * W + j]
            MET[L.M_PEAK_TORQUE * W + j] = _max(m, tn) if held else m
            m = MET[L.M_TORQUE_IMPULSE * W + j]
            MET[L.M_TORQUE_IMPULSE * W + j] = m + tn * dt if held else m
            varies = live & varied             # varied: neither the first nor the last step
            pfx = ST[_ST_PF * W + j]; pfy = ST[(_ST_PF + 1) * W + j]; pfz = ST[(_ST_PF + 2) * W + j]
            ptx = ST[(_ST_PF + 3) * W + j]; pty = ST[(_ST_PF + 4) * W + j]; ptz = ST[(_ST_PF + 5) * W + j]
            m = MET[L.M_FORCE_VARIATION * W + j]
            MET[L.M_FORCE_VARIATION * W + j] = m + math.sqrt((fx - pfx) ** 2 + (fy - pfy) ** 2 + (fz - pfz) ** 2) \
                if varies else m
            m = MET[L.M_TORQUE_VARIATION * W + j]
            MET[L.M_TORQUE_VARIATION * W + j] = m + math.sqrt((tx - ptx) ** 2 + (ty - pty) ** 2 + (tz - ptz) ** 2) \
                if varies else m
            ST[_ST_PF * W + j] = fx; ST[(_ST_PF + 1) * W + j] = fy; ST[(_ST_PF + 2) * W + j] = fz
            ST[(_ST_PF + 3) * W + j] = tx; ST[(_ST_PF + 4) * W + j] = ty; ST[(_ST_PF + 5) * W + j] = tz
        for j in range(W):
            if ST[_ST_BAND * W + j] != 0.0 and _alpha(C[L.C_ALPHA * W + j]) > settle_angle_rad:
                ST[_ST_T_UNS * W + j] = t
        if step % rec_every == 0:
            ri = step // rec_every
            for j in range(W):
                b = lanes[j]
                if b < 0 or ST[_ST_ALIVE * W + j] == 0.0:
                    continue
                r = rec_out[b, ri]
                for k in range(L.N_TRANSLATION):
                    r[L.R_RHO_X + k] = Y[(L.S_RHO_X + k) * W + j]
                r[L.R_PHI] = E[L.E_PHI * W + j]; r[L.R_THETA] = E[L.E_THETA * W + j]; r[L.R_PSI] = E[L.E_PSI * W + j]
                r[L.R_WBR_X] = C[L.C_WBR_X * W + j]; r[L.R_WBR_Y] = C[L.C_WBR_Y * W + j]; r[L.R_WBR_Z] = C[L.C_WBR_Z * W + j]
                r[L.R_F_X] = C[L.C_F_X * W + j]; r[L.R_F_Y] = C[L.C_F_Y * W + j]; r[L.R_F_Z] = C[L.C_F_Z * W + j]
                r[L.R_T_X] = C[L.C_T_X * W + j]; r[L.R_T_Y] = C[L.C_T_Y * W + j]; r[L.R_T_Z] = C[L.C_T_Z * W + j]
                r[L.R_ATT_ERR] = _alpha(C[L.C_ALPHA * W + j])
        if last or n_alive == 0:
            break
        # RK4 (kernel._rk4_step), the commands held (or, continuous, re-evaluated per stage)
        _rhs_block(Y, P, C, mu, with_att, paper, K1)
        _stage(Y, K1, half, YS)
        if continuous:
            _control_block(YS, P, with_att, lever, quaternion, CS, ES, ABS)
            _effort(CS, P, MET, ST, dt, 2.0)
            _rhs_block(YS, P, CS, mu, with_att, paper, K2)
        else:
            _rhs_block(YS, P, C, mu, with_att, paper, K2)
        _stage(Y, K2, half, YS)
        if continuous:
            _control_block(YS, P, with_att, lever, quaternion, CS, ES, ABS)
            _effort(CS, P, MET, ST, dt, 2.0)
            _rhs_block(YS, P, CS, mu, with_att, paper, K3)
        else:
            _rhs_block(YS, P, C, mu, with_att, paper, K3)
        _stage(Y, K3, dt, YS)
        if continuous:
            _effort(C, P, MET, ST, dt, 1.0)
            _control_block(YS, P, with_att, lever, quaternion, CS, ES, ABS)
            _effort(CS, P, MET, ST, dt, 1.0)
            _rhs_block(YS, P, CS, mu, with_att, paper, K4)
        else:
            _rhs_block(YS, P, C, mu, with_att, paper, K4)
        _advance(Y, K1, K2, K3, K4, ST, sixth, with_att)
    for j in range(W):
        if ST[_ST_C_FINAL * W + j] == ST[_ST_C_FINAL * W + j]:      # not NaN: the lane was live once
            MET[L.M_FINAL_ATT_ERR * W + j] = _alpha(ST[_ST_C_FINAL * W + j]) * _DEG / math.pi
        if ST[_ST_ALIVE * W + j] != 0.0:
            MET[L.M_APPROACH_TIME * W + j] = (ST[_ST_T_OUT * W + j] + dt if MET[L.M_FINAL_RANGE * W + j] < approach_radius_m
                                         else np.nan)
            if with_att and MET[L.M_FINAL_ATT_ERR * W + j] * math.pi / _DEG <= settle_angle_rad:
                MET[L.M_ATT_SETTLE_TIME * W + j] = ST[_ST_T_UNS * W + j] + dt
            else:
                MET[L.M_ATT_SETTLE_TIME * W + j] = np.nan
        b = lanes[j]
        if b < 0:
            continue
        for k in range(L.N_STATE):
            y_out[b, k] = Y[k * W + j]
        for k in range(L.N_METRICS):
            met_out[b, k] = MET[k * W + j]


@njit(cache=True, error_model='numpy')
def _effort(C, P, MET, ST, dt, weight):
    """Continuous control: one RK4-weighted stage of the effort integrals and the peaks."""
    for j in range(W):
        if ST[_ST_ALIVE * W + j] == 0.0:
            continue
        fx = C[L.C_F_X * W + j]; fy = C[L.C_F_Y * W + j]; fz = C[L.C_F_Z * W + j]
        tx = C[L.C_T_X * W + j]; ty = C[L.C_T_Y * W + j]; tz = C[L.C_T_Z * W + j]
        fn = math.sqrt(fx * fx + fy * fy + fz * fz)
        tn = math.sqrt(tx * tx + ty * ty + tz * tz)
        MET[L.M_PEAK_FORCE * W + j] = _max(MET[L.M_PEAK_FORCE * W + j], fn)
        MET[L.M_DELTA_V * W + j] += weight * fn * dt / 6.0 / P[L.P_MASS * W + j]
        MET[L.M_PEAK_TORQUE * W + j] = _max(MET[L.M_PEAK_TORQUE * W + j], tn)
        MET[L.M_TORQUE_IMPULSE * W + j] += weight * tn * dt / 6.0


@njit(cache=True, error_model='numpy')
def _blocks(params, lanes_per_block):
    """Runs grouped by model key into blocks: (B_blocks, W) run indices, -1 = empty lane."""
    nb = params.shape[0]
    key = np.empty(nb)
    for b in range(nb):
        key[b] = params[b, L.P_COUPLING] * 100.0 + params[b, L.P_ATT_LAW] * 10.0 + (
            1.0 if params[b, L.P_WRI_THRUST] != 0.0 else 0.0)
    order = np.argsort(key, kind='mergesort')
    out = np.full((nb + 16, lanes_per_block), -1, dtype=np.int64)
    nblk = 0
    fill = lanes_per_block
    prev = -1.0
    for i in range(nb):
        b = order[i]
        if fill == lanes_per_block or key[b] != prev:
            nblk += 1
            fill = 0
            prev = key[b]
        out[nblk - 1, fill] = b
        fill += 1
    return out[:nblk]


def simulate_batch(y0, params, mu, dt, n_steps, rec_every, approach_radius_m,
                   settle_angle_rad, diverge_radius_m, with_att, singular_theta_rad, continuous=False):
    """RK4-integrate every run of the batch over ``n_steps`` steps of ``dt`` [s], on lanes.

    Same arguments and results as :func:`orbit_gnc_core.geo.kernel.simulate_batch_scalar`
    (bit for bit); blocks of :data:`LANES` runs are spread over numba's threads, so the
    result depends neither on the thread count nor on how a caller chunks the batch.
    ``continuous``: control evaluated at each RK4 stage (no hold; see the module docstring).

    Returns
    -------
    y_final : (B, N_STATE)
    metrics : (B, N_METRICS), columns ``M_*``; approach/settle times NaN when not reached
    records : (B, n_steps // rec_every + 1, N_REC), columns ``R_*``; NaN after divergence
    """
    # one block per chunk: a thread that finishes (or loses its core to another process)
    # does not leave the other with half the batch (a block ends early when its runs diverge)
    previous = set_parallel_chunksize(1)
    try:
        return _simulate_batch(y0, params, mu, dt, n_steps, rec_every, approach_radius_m,
                               settle_angle_rad, diverge_radius_m, with_att, singular_theta_rad,
                               continuous)
    finally:
        set_parallel_chunksize(previous)


@njit(cache=True, error_model='numpy', parallel=True)
def _simulate_batch(y0, params, mu, dt, n_steps, rec_every, approach_radius_m,
                    settle_angle_rad, diverge_radius_m, with_att, singular_theta_rad, continuous):
    nb = y0.shape[0]
    n_rec = n_steps // rec_every + 1
    y = y0.copy()
    metrics = np.zeros((nb, L.N_METRICS))
    records = np.full((nb, n_rec, L.N_REC), np.nan)
    blocks = _blocks(params, W)
    for ib in prange(blocks.shape[0]):
        lanes = blocks[ib]
        fill = 0
        for j in range(W):
            fill += 1 if lanes[j] >= 0 else 0
        if fill <= SCALAR_MAX_RUNS and not continuous:
            for j in range(fill):
                b = lanes[j]
                _run_one(y[b], params[b], mu, dt, n_steps, rec_every, approach_radius_m, settle_angle_rad,
                         diverge_radius_m, with_att, singular_theta_rad, metrics[b], records[b])
        else:
            _run_block(y0, params, lanes, mu, dt, n_steps, rec_every, approach_radius_m,
                       settle_angle_rad, diverge_radius_m, with_att, singular_theta_rad, continuous,
                       y, metrics, records)
    return y, metrics, records


def _source_stamp() -> int:
    """The layout fingerprint mixed with a CRC of kernel.py (whose ``_run_one`` is linked in)."""
    import zlib
    from pathlib import Path
    crc = zlib.crc32(Path(__file__).with_name('kernel.py').read_bytes())
    return (L.FINGERPRINT * 1000003 + crc) % (2 ** 61 - 1)


STAMP = _source_stamp()


@njit(cache=True)
def _compiled_stamp():
    """The stamp this file's (cached) machine code was compiled against."""
    return STAMP


def check_layout() -> None:
    """Drop numba's cache of this file when it was compiled against another layout or kernel.py.

    numba keys its on-disk cache on this file's source only; a change to :mod:`.layout` or to
    :mod:`.kernel` (linked into :func:`_simulate_batch`) would otherwise run stale machine
    code silently.  No function of this file has run yet at import, so deleting the cache
    files makes them compile afresh.
    """
    if _compiled_stamp() == STAMP:
        return
    from pathlib import Path
    cache = Path(_compiled_stamp.stats.cache_path)
    for f in cache.glob('lanes.*.nb[ic]'):
        try:
            f.unlink()
        except OSError:
            pass
    _compiled_stamp.recompile()
    if _compiled_stamp() != STAMP:
        raise RuntimeError(f'orbit_gnc_core.geo.lanes: stale numba cache in {cache}; delete lanes.*.nbi '
                           f'and lanes.*.nbc there to recompile')


check_layout()
