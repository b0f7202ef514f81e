"""Layout of the GEO kernel's packed float arrays: every row and column named once, here.

The compiled kernel (:mod:`orbit_gnc_core.geo.kernel`) works on flat float64 rows, so a
batch of runs is one (B, n) array and numba compiles scalar code.  This module names
each entry of those rows; no other file indexes them by a bare number.

* state row ``y`` (:data:`N_STATE`): ``S_*``
* parameter row ``p`` (:data:`P_COLS`): ``P_*``, with the codes stored in it
  (``COUPLING_*``, ``ATT_*``)
* metric row (:data:`N_METRICS`): ``M_*``, named by :data:`METRIC_NAMES`
* record row (:data:`N_REC`): ``R_*``, named by :data:`RECORD_NAMES`
* control output ``out`` of the control laws (:data:`N_CTL`): ``C_*``, and the
  3-2-1 Euler angles returned beside it: ``E_*``
* the 12 gains (a block of the parameter row, also the PSO decision vector): ``G_*``

Scalar names (``S_RT_X``) are module-level ints: numba reads them as compile-time
constants, so the kernel compiles to the same code as with literal indices.  The
``slice`` names (``S_R_T``) are for Python callers (numba kernels use the scalars).

numba's on-disk cache (``cache=True``) is keyed on a hash of ``kernel.py``'s source only, not
on this file: the kernel checks at import that its cached code was compiled against these
values (:func:`orbit_gnc_core.geo.kernel.check_layout`) and refuses stale code, naming the
cache files to delete.
"""
from __future__ import annotations

# ----------------------------------------------------------------------------- state row
# rho = R_T - R_C (eq 4) and its inertial rate, ECI [m, m/s]
S_RHO_X, S_RHO_Y, S_RHO_Z = 0, 1, 2
S_RHOD_X, S_RHOD_Y, S_RHOD_Z = 3, 4, 5
# target position and velocity, ECI [m, m/s]
S_RT_X, S_RT_Y, S_RT_Z = 6, 7, 8
S_VT_X, S_VT_Y, S_VT_Z = 9, 10, 11
# q_body_eci, Sidi convention, scalar last (q4) = ROS (x, y, z, w)
S_Q1, S_Q2, S_Q3, S_Q4 = 12, 13, 14, 15
# omega_BI, body axes [rad/s]
S_W_X, S_W_Y, S_W_Z = 16, 17, 18
# reaction-wheel momentum, body axes [N m s]
S_HW_X, S_HW_Y, S_HW_Z = 19, 20, 21
N_STATE = 22

S_RHO = slice(S_RHO_X, S_RHO_Z + 1)
S_RHO_DOT = slice(S_RHOD_X, S_RHOD_Z + 1)
S_REL = slice(S_RHO_X, S_RHOD_Z + 1)            # rho, rho_dot (6)
S_R_T = slice(S_RT_X, S_RT_Z + 1)
S_V_T = slice(S_VT_X, S_VT_Z + 1)
S_TRANSLATION = slice(S_RHO_X, S_VT_Z + 1)      # rho, rho_dot, r_T, v_T (12)
S_Q = slice(S_Q1, S_Q4 + 1)
S_OMEGA = slice(S_W_X, S_W_Z + 1)
S_ATTITUDE = slice(S_Q1, S_W_Z + 1)             # q, omega (7)
S_H_WHEEL = slice(S_HW_X, S_HW_Z + 1)

# ----------------------------------------------------------------------------- parameter row
# PD force gains per ECI axis [N/m], [N s/m]
P_KPF_X, P_KPF_Y, P_KPF_Z = 0, 1, 2
P_KDF_X, P_KDF_Y, P_KDF_Z = 3, 4, 5
# PD torque gains per body axis [N m/rad], [N m s/rad]
P_KPT_X, P_KPT_Y, P_KPT_Z = 6, 7, 8
P_KDT_X, P_KDT_Y, P_KDT_Z = 9, 10, 11
# principal inertia diag [kg m^2]
P_I_X, P_I_Y, P_I_Z = 12, 13, 14
P_MASS = 15                                     # [kg]
P_D_X, P_D_Y, P_D_Z = 16, 17, 18                # lever arm d, body axes [m]
P_COUPLING = 19                                 # a COUPLING_* code
P_ATT_LAW = 20                                  # an ATT_* code
P_THRUST_MAX = 21                               # per-axis force limit [N] (inf = none)
P_TORQUE_MAX = 22                               # per-axis torque limit [N m] (inf = none)
# 1.0: omega_RI (eq 12) includes the held thrust's out-of-plane part (a rotation of R about
# the radius, -r a_h/h); 0.0: the paper's printed omega_RI = [0, -h/r^2, 0] (eq 13-14).
# One switch for every use of omega_RI: the paper coupling in the plant and the torque law.
P_WRI_THRUST = 23
P_COLS = 24

P_KP_FORCE = slice(P_KPF_X, P_KPF_Z + 1)
P_KD_FORCE = slice(P_KDF_X, P_KDF_Z + 1)
P_KP_TORQUE = slice(P_KPT_X, P_KPT_Z + 1)
P_KD_TORQUE = slice(P_KDT_X, P_KDT_Z + 1)
P_FORCE_GAINS = slice(P_KPF_X, P_KDF_Z + 1)     # K_PF, K_DF (6)
P_TORQUE_GAINS = slice(P_KPT_X, P_KDT_Z + 1)    # K_PT, K_DT (6)
P_GAINS = slice(P_KPF_X, P_KDT_Z + 1)           # all 12 gains
P_INERTIA = slice(P_I_X, P_I_Z + 1)
P_LEVER_ARM = slice(P_D_X, P_D_Z + 1)

# codes stored in p[P_COUPLING] and p[P_ATT_LAW]
COUPLING_NONE, COUPLING_PAPER, COUPLING_LEVER_ARM = 0, 1, 2
COUPLING_CODES = {'none': COUPLING_NONE, 'paper': COUPLING_PAPER, 'lever_arm': COUPLING_LEVER_ARM}
ATT_OFF, ATT_EULER321, ATT_QUATERNION = 0, 1, 2
ATTITUDE_CODES = {'off': ATT_OFF, 'euler321': ATT_EULER321, 'quaternion': ATT_QUATERNION}

# ----------------------------------------------------------------------------- gain block
# the same blocks inside the 12 gains (P_GAINS): the layout of the PSO decision vector


def _in_gains(block: slice) -> slice:
    return slice(block.start - P_GAINS.start, block.stop - P_GAINS.start)


G_KP_FORCE = _in_gains(P_KP_FORCE)
G_KD_FORCE = _in_gains(P_KD_FORCE)
G_KP_TORQUE = _in_gains(P_KP_TORQUE)
G_KD_TORQUE = _in_gains(P_KD_TORQUE)
G_FORCE = _in_gains(P_FORCE_GAINS)
G_TORQUE = _in_gains(P_TORQUE_GAINS)
N_GAINS = P_GAINS.stop - P_GAINS.start

# ----------------------------------------------------------------------------- control output
# out of the control laws: F (ECI) [N], T (body) [N m], controlled-point range |rho_p| [m],
# principal angle of A_BR [rad], omega_BR (body axes) [rad/s]
C_F_X, C_F_Y, C_F_Z = 0, 1, 2
C_T_X, C_T_Y, C_T_Z = 3, 4, 5
C_RANGE = 6
C_ALPHA = 7
C_WBR_X, C_WBR_Y, C_WBR_Z = 8, 9, 10
N_CTL = 11

C_FORCE = slice(C_F_X, C_F_Z + 1)
C_TORQUE = slice(C_T_X, C_T_Z + 1)
C_OMEGA_BR = slice(C_WBR_X, C_WBR_Z + 1)

# 3-2-1 Euler angles of the body w.r.t. the orbital frame R (eq 28) [rad]
E_PHI, E_THETA, E_PSI = 0, 1, 2
N_EULER = 3

# ----------------------------------------------------------------------------- metric row
METRIC_NAMES = ('approach_time_s', 'peak_force_N', 'delta_v_m_s', 'max_out_of_plane_m',
                'attitude_settle_time_s', 'peak_torque_Nm', 'diverged', 'final_range_m',
                'final_attitude_error_deg', 'torque_impulse_Nms', 'euler_singular_steps',
                'force_variation_N', 'torque_variation_Nm')
M_APPROACH_TIME = METRIC_NAMES.index('approach_time_s')          # NaN when not reached
M_PEAK_FORCE = METRIC_NAMES.index('peak_force_N')
M_DELTA_V = METRIC_NAMES.index('delta_v_m_s')
M_MAX_OUT_OF_PLANE = METRIC_NAMES.index('max_out_of_plane_m')
M_ATT_SETTLE_TIME = METRIC_NAMES.index('attitude_settle_time_s')  # NaN when not reached
M_PEAK_TORQUE = METRIC_NAMES.index('peak_torque_Nm')
M_DIVERGED = METRIC_NAMES.index('diverged')                      # 1.0 when diverged
M_FINAL_RANGE = METRIC_NAMES.index('final_range_m')
M_FINAL_ATT_ERR = METRIC_NAMES.index('final_attitude_error_deg')
M_TORQUE_IMPULSE = METRIC_NAMES.index('torque_impulse_Nms')
M_EULER_SINGULAR = METRIC_NAMES.index('euler_singular_steps')
# sum over steps of |F_k - F_k-1| and |T_k - T_k-1| of the held commands: thruster and wheel
# cycling (a command that chatters between its limits every step scores 2 F_max per step)
M_FORCE_VARIATION = METRIC_NAMES.index('force_variation_N')
M_TORQUE_VARIATION = METRIC_NAMES.index('torque_variation_Nm')
N_METRICS = len(METRIC_NAMES)

# ----------------------------------------------------------------------------- record row
# the translation columns (R_RHO_X .. R_VT_Z) are the state's S_RHO_X .. S_VT_Z, in order
RECORD_NAMES = ('rho_x', 'rho_y', 'rho_z', 'rhod_x', 'rhod_y', 'rhod_z',
                'rt_x', 'rt_y', 'rt_z', 'vt_x', 'vt_y', 'vt_z',
                'phi', 'theta', 'psi', 'wbr_x', 'wbr_y', 'wbr_z',
                'f_x', 'f_y', 'f_z', 't_x', 't_y', 't_z', 'att_err')
R_RHO_X, R_VT_Z = RECORD_NAMES.index('rho_x'), RECORD_NAMES.index('vt_z')
R_PHI, R_THETA, R_PSI = (RECORD_NAMES.index(n) for n in ('phi', 'theta', 'psi'))
R_WBR_X, R_WBR_Y, R_WBR_Z = (RECORD_NAMES.index(n) for n in ('wbr_x', 'wbr_y', 'wbr_z'))
R_F_X, R_F_Y, R_F_Z = (RECORD_NAMES.index(n) for n in ('f_x', 'f_y', 'f_z'))
R_T_X, R_T_Y, R_T_Z = (RECORD_NAMES.index(n) for n in ('t_x', 't_y', 't_z'))
R_ATT_ERR = RECORD_NAMES.index('att_err')
N_REC = len(RECORD_NAMES)

R_TRANSLATION = slice(R_RHO_X, R_VT_Z + 1)      # same order as S_TRANSLATION (12)
R_RHO = slice(R_RHO_X + S_RHO.start, R_RHO_X + S_RHO.stop)
R_RHO_DOT = slice(R_RHO_X + S_RHO_DOT.start, R_RHO_X + S_RHO_DOT.stop)
R_R_T = slice(R_RHO_X + S_R_T.start, R_RHO_X + S_R_T.stop)
R_V_T = slice(R_RHO_X + S_V_T.start, R_RHO_X + S_V_T.stop)
R_EULER = slice(R_PHI, R_PSI + 1)
R_OMEGA_BR = slice(R_WBR_X, R_WBR_Z + 1)
R_FORCE = slice(R_F_X, R_F_Z + 1)
R_TORQUE = slice(R_T_X, R_T_Z + 1)
N_TRANSLATION = S_TRANSLATION.stop - S_TRANSLATION.start

# the recorded translation block mirrors the state's, column for column
assert R_TRANSLATION.stop - R_TRANSLATION.start == N_TRANSLATION


def _fingerprint() -> int:
    """One int that changes with any scalar index, size or code above (the kernel's staleness check)."""
    h = 0
    for k, v in sorted(globals().items()):
        if k.isupper() and k != 'FINGERPRINT' and type(v) is int:
            for c in k.encode():
                h = (h * 131 + c) % (2 ** 61 - 1)
            h = (h * 1000003 + v + 1) % (2 ** 61 - 1)
    return h


FINGERPRINT = _fingerprint()
