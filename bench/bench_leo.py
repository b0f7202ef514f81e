"""Bench: LEO MPC step time against OSQP's own time and against CVXPY, the fuel-optimal MPC against
HiGHS's own time and OSQP, and plant steps per second against Basilisk.  Prints tables; nothing
is asserted.

    .venv/bin/python bench/bench_leo.py [--steps 300] [--horizons 10 20 40 80 160] [--skip-basilisk]
    .venv/bin/python bench/bench_leo.py --skip-quadratic --skip-plant   # (c), (d): docs/leo_frontier.md

(a) For each Np (Nc = 4 for Np = 10 as in config/leo.yaml, Np/4 otherwise; dt = 60 s), the
    closed loop of config/leo.yaml (plant + disturbance feed-forward + MpcController) runs for
    ``--steps`` control steps.  Per step: our wall time of ``command()``
    (info['solve_time_ms']) and OSQP's own ``info.run_time`` (update + solve + polish,
    info['osqp_run_time_ms']).  The (x0, d) of every step are then replayed through the same
    condensed QP posed in CVXPY (x0 and d as Parameters, so it is canonicalised once), with the
    OSQP backend (same tolerances, warm start) and with Clarabel.
(b) One day at 1 s RK4 steps: our compiled plant (one call, and one call per 60 s control
    step) against Basilisk (spacecraft + point mass / C20 harmonics + exponential atmosphere +
    drag + co-rotating wind) on the same case in the same run.
(c) The fuel-optimal MPC (controller.kind mpc_fuel, HiGHS, one persistent model per LP size,
    hot started) against the quadratic MPC at each horizon (the fuel MPC's plan of Np steps, its
    hold plan min(10, Np) steps, dt = 60 s): closed loop of ``--steps`` steps each; per step our
    wall time of ``command()``, of the call into HiGHS (through its C API the compiled step,
    control/fuel_fused.py; through highspy the ``Highs.run()`` call), HiGHS's own run clock over
    it, and the same LP replayed through scipy's ``milp`` (a new model per call).
    ``ORBIT_GNC_HIGHS_INTERFACE=python|c_api`` chooses the interface.
(d) Solver choice for the fuel MPC: the LPs of the shipped leo_mpc_fuel closed loop (recorded), solved
    by HiGHS (scipy milp, cold) and by OSQP (the same LP with the small quadratic term
    ``--osqp-quad`` x the fuel price on the thrust, warm started from the previous step's solution)
    at several tolerances: time, iterations, and accuracy against HiGHS's optimum.
"""
from __future__ import annotations

import argparse
import importlib.util
import os
import platform
import time
from pathlib import Path

import numpy as np

from orbit_gnc_core.control.factory import make_position_controller
from orbit_gnc_core.control.prediction import condensed_prediction
from orbit_gnc_core.leo.disturbance import DisturbanceModel
from orbit_gnc_core.leo.plant import LeoPlant
from orbit_gnc_core.scenario import load_scenario

M_PER_KM = 1000.0


def machine_header(title):
    cpu = platform.processor() or platform.machine()
    try:
        with open('/proc/cpuinfo') as fh:
            cpu = next(line.split(':', 1)[1].strip() for line in fh if line.startswith('model name'))
    except (OSError, StopIteration):
        pass
    la = os.getloadavg()
    print(f'# {title}')
    print(f'# machine: {platform.node()}, {cpu}, {os.cpu_count()} logical cpu, '
          f'Python {platform.python_version()}; load average {la[0]:.2f} {la[1]:.2f} {la[2]:.2f}')


def horizon_scenario(n_pred, n_ctrl, dt_s=60.0):
    return load_scenario('leo', {'controller': {'kind': 'mpc', 'mpc': {'np': n_pred, 'nc': n_ctrl}},
                                 'simulation': {'control_dt_s': dt_s}})


def closed_loop(sc, n_steps, kind: str = 'mpc'):
    """Plant + disturbance model + the ``kind`` controller (mpc, mpc_fuel), as
    leo.simulation.run_closed_loop, recording (x, d, out) of every step."""
    plant = LeoPlant.from_scenario(sc)
    dist = DisturbanceModel(plant.force_model)
    mpc = make_position_controller(sc, kind)
    dt = float(sc['simulation']['control_dt_s'])
    xs, ds, outs = [], [], []
    for _ in range(n_steps):
        x = plant.relative_state_hill()
        r_ref, v_ref = plant.reference_eci()
        d = dist.hill_accel(r_ref, v_ref, x)
        out = mpc.command(plant.t_s, x, d)
        plant.step(out.u_hill_N, dt)
        xs.append(x)
        ds.append(d)
        outs.append(out)
    return mpc, np.array(xs), np.array(ds), outs


def condensed_qp(sc):
    """(P, q(x0, d), A, l(x0, d), u(x0, d)) of the hard QP, from the public prediction matrices."""
    from orbit_gnc_core.control.factory import prediction_model
    mpc_cfg = sc['controller']['mpc']
    n_pred, n_ctrl = int(mpc_cfg['np']), int(mpc_cfg['nc'])
    u_max = np.asarray(sc['thrusters']['max_force_N'], dtype=float)
    pred = condensed_prediction(prediction_model(sc), n_pred, n_ctrl, u_max)
    g_km = pred.G / M_PER_KM
    q_bar = np.diag(np.tile(np.asarray(mpc_cfg['q'], dtype=float), n_pred)) * M_PER_KM**2
    r_w = pred.hold.T @ np.diag(np.tile(np.asarray(mpc_cfg['r'], dtype=float) * u_max**2, n_pred)) @ pred.hold
    hess = g_km.T @ q_bar @ g_km + r_w
    scale = float(np.max(np.abs(np.diag(hess))))
    lo = np.tile(np.asarray(mpc_cfg['output_min_m'], dtype=float), n_pred) / M_PER_KM
    hi = np.tile(np.asarray(mpc_cfg['output_max_m'], dtype=float), n_pred) / M_PER_KM
    n_w = 3 * n_ctrl

    def y_free(x0, d):
        return (pred.Fx @ x0 + pred.Fd @ d) / M_PER_KM

    return {'P': hess / scale, 'G': g_km, 'Gq': g_km.T @ q_bar / scale, 'y_free': y_free, 'lo': lo, 'hi': hi,
            'n_w': n_w, 'u_max': u_max, 'cond': float(np.linalg.cond(hess))}


class CvxpyMpc:
    """The same condensed QP as MpcController, posed in CVXPY.

    Same variables (moves W normalised by the thrust limit), same units (positions in km), same
    Hessian P and cost scaling, same constraints (|W| <= 1, y_min <= Fx x0 + Fd d + G W <= y_max);
    x0 and d are cp.Parameter so the problem is canonicalised once (DPP) and only re-filled.
    """

    def __init__(self, sc, solver):
        import cvxpy as cp
        mpc_cfg = sc['controller']['mpc']
        qp = condensed_qp(sc)
        self.x0 = cp.Parameter(6)
        self.d = cp.Parameter(3)
        self.w = cp.Variable(qp['n_w'])
        y_free = qp['y_free'](self.x0, self.d)
        cost = 0.5 * cp.quad_form(self.w, cp.psd_wrap(qp['P'])) + (qp['Gq'] @ y_free) @ self.w
        y = y_free + qp['G'] @ self.w
        self.prob = cp.Problem(cp.Minimize(cost), [self.w >= -1.0, self.w <= 1.0, y >= qp['lo'], y <= qp['hi']])
        u_max = qp['u_max']
        self.u_max = u_max
        self.solver = solver
        osqp_cfg = mpc_cfg.get('osqp', {})
        self.kwargs = ({'eps_abs': osqp_cfg.get('eps_abs', 1e-6), 'eps_rel': osqp_cfg.get('eps_rel', 1e-6),
                        'max_iter': osqp_cfg.get('max_iter', 10000), 'polish': osqp_cfg.get('polish', True),
                        'warm_start': True} if solver == 'OSQP' else {})

    def command(self, x, d):
        """(u [N], status, solver's own time [ms] or nan); the caller times the whole call."""
        import cvxpy as cp
        self.x0.value = x
        self.d.value = d
        try:
            self.prob.solve(solver=self.solver, **self.kwargs)
        except cp.error.SolverError:
            return np.full(3, np.nan), 'solver_error', np.nan
        st = self.prob.solver_stats.solve_time if self.prob.solver_stats else None
        u = self.u_max * self.w.value[:3] if self.w.value is not None else np.full(3, np.nan)
        return u, self.prob.status, (1e3 * st if st is not None else np.nan)


def tight_reference(sc, xs, ds):
    """First moves [N] of the hard QP solved from scratch by OSQP at eps 1e-10 (accuracy reference)."""
    import osqp
    import scipy.sparse as sp
    qp = condensed_qp(sc)
    n_w = qp['n_w']
    a_mat = sp.csc_matrix(np.vstack((np.eye(n_w), qp['G'])))
    out = []
    for x0, d in zip(xs, ds):
        yf = qp['y_free'](x0, d)
        solver = osqp.OSQP()
        solver.setup(P=sp.csc_matrix(np.triu(qp['P'])), q=qp['Gq'] @ yf, A=a_mat,
                     l=np.concatenate((-np.ones(n_w), qp['lo'] - yf)), u=np.concatenate((np.ones(n_w), qp['hi'] - yf)),
                     eps_abs=1e-10, eps_rel=1e-10, max_iter=200000, polish=True, verbose=False)
        res = solver.solve(raise_error=False)
        out.append(qp['u_max'] * res.x[:3] if res.info.status == 'solved' else np.full(3, np.nan))
    return np.array(out), qp['cond']


def replay_cvxpy(sc, xs, ds, solver, budget_s=15.0):
    """Wall time [ms] per step, solver-reported time [ms], first moves [N], statuses, setup [s].

    Stops after ``budget_s`` of solving (the arrays are then shorter than xs).
    """
    import warnings
    warnings.filterwarnings('ignore', message='Solution may be inaccurate')
    t0 = time.perf_counter()
    cv = CvxpyMpc(sc, solver)
    cv.command(xs[0], ds[0])                          # canonicalisation (DPP) happens here, once
    setup = time.perf_counter() - t0
    wall, own, us, stat = [], [], [], []
    for x, d in zip(xs, ds):
        t1 = time.perf_counter()
        u, s, t_own = cv.command(x, d)
        wall.append(1e3 * (time.perf_counter() - t1))
        own.append(t_own)
        us.append(u)
        stat.append(s)
        if time.perf_counter() - t0 - setup > budget_s:
            break
    return np.array(wall), np.array(own), np.array(us), stat, setup


def pct(a, p):
    a = np.asarray(a, dtype=float)
    a = a[np.isfinite(a)]
    return float(np.percentile(a, p)) if a.size else float('nan')


def med(a):
    return pct(a, 50)


def count(items):
    out = {}
    for k in items:
        out[k] = out.get(k, 0) + 1
    return ', '.join(f'{k}: {v}' for k, v in sorted(out.items()))


def bench_mpc(horizons, n_steps, dt_s, with_cvxpy):
    print(f'\n## (a) MPC step time, closed loop of config/leo.yaml, dt = {dt_s:g} s, {n_steps} steps '
          f'per horizon ({n_steps * dt_s:.0f} s simulated)')
    print('ours = wall time of MpcController.command() [ms] (info solve_time_ms); OSQP = OSQP\'s own '
          'info.run_time of the same hard-constrained solve [ms] (info osqp_run_time_ms).')
    from orbit_gnc_core.control import osqp_capi
    want = os.environ.get('ORBIT_GNC_OSQP_INTERFACE', 'c_api')
    why = osqp_capi.c_api_unavailable() if want == 'c_api' and osqp_capi.c_api() is None else None
    print(f'OSQP interface: {want}' + (f' unavailable ({why}): python' if why else '')
          + (' (the paper form\'s hard step compiled whole: control/mpc_fused.py)' if want == 'c_api' and not why
             else '') + '; ORBIT_GNC_OSQP_INTERFACE=python|c_api chooses (docs/leo_mpc_overhead.md).')
    print('"nominal" = steps where the hard QP was solved (status ok); the others found it primal '
          'infeasible and also solved the soft-constrained QP, whose time OSQP\'s figure does not hold.')
    rows, cv_rows = [], []
    for n_pred in horizons:
        n_ctrl = 4 if n_pred == 10 else max(1, n_pred // 4)
        sc = horizon_scenario(n_pred, n_ctrl, dt_s)
        _, xs, ds, outs = closed_loop(sc, n_steps)
        ours = np.array([o.info.get('solve_time_ms', np.nan) for o in outs])
        osqp_t = np.array([o.info.get('osqp_run_time_ms', np.nan) for o in outs])
        ok = np.array([o.status == 'ok' for o in outs])
        ratio = ours[ok] / osqp_t[ok]
        iters = np.array([o.info.get('iterations', 0) for o in outs])
        statuses = count(o.info.get('solver_status', '?') + ('' if o.status == 'ok' else f' -> {o.status}')
                         for o in outs)
        u_ours = np.array([o.u_hill_N for o in outs])
        nominal = np.flatnonzero(ok)
        sel = np.unique(nominal[np.linspace(0, len(nominal) - 1, min(40, len(nominal))).astype(int)])
        u_ref, cond = tight_reference(sc, xs[sel], ds[sel])
        du_ours = np.abs(u_ours[sel] - u_ref).max(axis=1)
        rows.append((n_pred, n_ctrl, int(ok.sum()), med(ours), pct(ours, 99), med(ours[ok]), pct(ours[ok], 99),
                     med(osqp_t[ok]), pct(osqp_t[ok], 99), med(ratio), pct(ratio, 99),
                     int(np.median(iters[ok])) if ok.any() else -1, statuses, cond, med(du_ours),
                     float(np.nanmax(du_ours))))
        if with_cvxpy and ok.any():
            pos = np.searchsorted(nominal, sel)
            for solver in ('OSQP', 'CLARABEL'):
                wall, own, us, stat, setup = replay_cvxpy(sc, xs[ok], ds[ok], solver)
                have = pos < len(us)
                du = np.abs(us[pos[have]] - u_ref[have]).max(axis=1)
                cv_rows.append((n_pred, n_ctrl, solver, setup, med(wall), pct(wall, 99), med(own),
                                med(wall) / med(ours[ok]), med(du), float(np.nanmax(du)) if np.isfinite(du).any() else np.nan,
                                count(stat) + ('' if len(stat) == ok.sum() else f' (time budget: {len(stat)} of {ok.sum()})')))
    print()
    print('| Np  | Nc | nominal steps | ours all med / p99 [ms] | ours nominal med / p99 [ms] | '
          'OSQP nominal med / p99 [ms] | ratio ours/OSQP med / p99 | OSQP iter med | cond(P) | |du| vs tight med / max [N] | OSQP status (steps) |')
    print('|-----|----|---------------|-------------------------|-----------------------------|'
          '-----------------------------|---------------------------|---------------|---------|-----------------------------|---------------------|')
    for r in rows:
        print(f'| {r[0]:3d} | {r[1]:2d} | {r[2]:6d} / {n_steps:<4d} | {r[3]:9.3f} / {r[4]:9.3f}   | '
              f'{r[5]:11.3f} / {r[6]:11.3f} | {r[7]:11.3f} / {r[8]:11.3f} | {r[9]:11.2f} / {r[10]:11.2f} | '
              f'{r[11]:13d} | {r[13]:7.1e} | {r[14]:11.2e} / {r[15]:11.2e} | {r[12]} |')
    print('Target: ratio <= 1.3 (Python overhead must not dominate). cond(P): condition number of the '
          'condensed Hessian. |du| vs tight: |first move - that of the same QP solved from scratch by OSQP '
          'at eps 1e-10|_inf [N], on up to 40 evenly spaced nominal steps.')
    if with_cvxpy:
        print('\nThe same QPs (the recorded x0, d of every nominal step, in order) through CVXPY, same '
              'matrices and scaling, x0 and d as cp.Parameter (canonicalised once: "setup"). '
              'wall = prob.solve() incl. parameter update [ms]; solver = solver_stats.solve_time [ms]; '
              '|du|: as above, against the eps 1e-10 solution [N]. OSQP backend with our tolerances and warm start, '
              'Clarabel with its defaults.')
        print()
        print('| Np  | Nc | CVXPY backend | setup [s] | wall med / p99 [ms]   | solver med [ms] | '
              'wall / ours (med) | |du| vs tight med / max [N] | CVXPY status (steps) |')
        print('|-----|----|---------------|-----------|-----------------------|-----------------|'
              '-------------------|-----------------------------|----------------------|')
        for r in cv_rows:
            print(f'| {r[0]:3d} | {r[1]:2d} | {r[2]:<13} | {r[3]:9.3f} | {r[4]:9.3f} / {r[5]:9.3f} | '
                  f'{r[6]:15.3f} | {r[7]:17.1f} | {r[8]:11.2e} / {r[9]:11.2e} | {r[10]} |')


def fuel_scenario(n_pred, dt_s=60.0):
    return load_scenario('leo_mpc_fuel', {'controller': {'mpc_fuel': {
        'horizon_s': n_pred * dt_s, 'hold_horizon_s': min(10, n_pred) * dt_s}},
        'simulation': {'control_dt_s': dt_s}})


def closed_loop_fuel(sc, n_steps):
    """:func:`closed_loop` of the fuel MPC."""
    return closed_loop(sc, n_steps, 'mpc_fuel')


def highs_own_ms(lp, x0, d):
    """HiGHS's own run time [ms] (getRunTime) and simplex iterations of ``lp`` from (x0, d), solved
    cold by highspy (HiGHS's own Python package, public API; scipy.optimize.milp bundles its own
    build of the same solver, whose timer scipy does not expose), default options."""
    import highspy as hc

    from orbit_gnc_core.control.hot_lp import highs_lp
    h = hc.Highs()
    h.setOptionValue('output_flag', False)
    h.passModel(highs_lp(lp, *lp.row_bounds(x0, d)))
    h.run()
    return 1e3 * h.getRunTime(), int(h.getInfo().simplex_iteration_count), h.getObjectiveValue()


def bench_fuel(horizons, n_steps, dt_s):
    print(f'\n## (c) Fuel-optimal MPC (HiGHS, persistent models) vs quadratic MPC (OSQP), closed loop of '
          f'config/leo.yaml, dt = {dt_s:g} s, {n_steps} steps per horizon')
    from orbit_gnc_core.control.highs_capi import c_api_unavailable
    from orbit_gnc_core.control.hot_lp import interface
    how = interface()
    print(f'HiGHS interface: {how}' + (' (the fuel MPC\'s step compiled whole: control/fuel_fused.py)' if how == 'c_api'
                                       else f' ({c_api_unavailable() or "ORBIT_GNC_HIGHS_INTERFACE=python"})')
          + '; ORBIT_GNC_HIGHS_INTERFACE=python|c_api chooses.')
    print('Quadratic MPC: Np as in (a); ours = command() [ms], OSQP = its info.run_time. Fuel MPC: plan of Np '
          'steps (hold plan min(10, Np)); ours = command() [ms]; call = the wall time of the call into the '
          'library [ms] (c_api: the compiled step, right-hand side to plan summary; python: highspy\'s '
          'Highs.run()); HiGHS own = HiGHS\'s run clock over that call (getRunTime) [ms]; milp = the '
          'same LP replayed through scipy.optimize.milp (a new model per call, as the controller did before) [ms]. '
          '"nominal" = steps with one LP (no re-plan: a plan adds the feasibility LPs of its bisection); '
          'ratios per nominal step, then median / p99.')
    print()
    print('| Np | quad ours med / p99 [ms] | quad OSQP med / p99 [ms] | quad ours/OSQP med | fuel nominal steps | '
          'fuel ours med / p99 [ms] | call med / p99 [ms] | HiGHS own med / p99 [ms] | ours/own med / p99 | '
          'ours/call med / p99 | milp med / p99 [ms] | milp/ours med | simplex iter med | plans | '
          'fuel settle [s] / delta-v [m/s] |')
    print('|----|---|---|---|---|---|---|---|---|---|---|---|---|---|---|')
    from orbit_gnc_core.metrics import leo_metrics
    for n_pred in horizons:
        n_ctrl = 4 if n_pred == 10 else max(1, n_pred // 4)
        _, _, _, q_outs = closed_loop(horizon_scenario(n_pred, n_ctrl, dt_s), n_steps)
        q_ours = np.array([o.info.get('solve_time_ms', np.nan) for o in q_outs])
        q_osqp = np.array([o.info.get('osqp_run_time_ms', np.nan) for o in q_outs])
        q_ok = np.array([o.status == 'ok' for o in q_outs])
        sc = fuel_scenario(n_pred, dt_s)
        ctrl, xs, ds, outs = closed_loop_fuel(sc, n_steps)
        nominal = np.array([o.status == 'ok' and not o.info.get('replanned') for o in outs])
        field = lambda key: np.array([o.info.get(key, np.nan) for o in outs])[nominal]
        ours, call, own = field('solve_time_ms'), field('solver_time_ms'), field('highs_run_time_ms')
        iters = field('simplex_iterations')
        milp = []
        for k in np.flatnonzero(nominal):
            lp = ctrl.lp_for(outs[k].info['horizon_steps'])
            t0 = time.perf_counter()
            lp.solve(xs[k], ds[k])
            milp.append(1e3 * (time.perf_counter() - t0))
        milp = np.array(milp)
        u = np.array([o.u_hill_N for o in outs])
        t = np.arange(n_steps) * dt_s
        m = leo_metrics(t, xs, u, sc['spacecraft']['mass_kg'], sc['thrusters']['max_force_N'], 5677.0, dt_s)
        settle = '-' if m['settle_time_s'] is None else f"{m['settle_time_s']:.0f}"
        r_own, r_call = ours / own, ours / call
        print(f'| {n_pred:3d} | {med(q_ours):7.3f} / {pct(q_ours, 99):7.3f} | {med(q_osqp[q_ok]):7.3f} / '
              f'{pct(q_osqp[q_ok], 99):7.3f} | {med(q_ours[q_ok] / q_osqp[q_ok]):5.2f} | {int(nominal.sum())} / {n_steps} | '
              f'{med(ours):6.3f} / {pct(ours, 99):6.3f} | {med(call):6.3f} / {pct(call, 99):6.3f} | '
              f'{med(own):6.3f} / {pct(own, 99):6.3f} | {med(r_own):5.2f} / {pct(r_own, 99):5.2f} | '
              f'{med(r_call):5.2f} / {pct(r_call, 99):5.2f} | {med(milp):6.3f} / {pct(milp, 99):6.3f} | '
              f'{med(milp / ours):5.2f} | {med(iters):6.0f} | {ctrl.stats["plans"]} | {settle} / {m["delta_v_m_s"]:.2f} |')
    print('Target (issue 11): ours within 1.3 x the solver\'s own time at every horizon.')


def _osqp_fuel(lp, quad, settings):
    import scipy.sparse as sp
    from orbit_gnc_core.control.osqp_problem import OsqpProblem
    bounded = np.flatnonzero(np.isfinite(lp.lb) | np.isfinite(lp.ub))
    select = sp.csr_matrix((np.ones(bounded.size), (np.arange(bounded.size), bounded)),
                           shape=(bounded.size, lp.n_var))
    diag = np.zeros(lp.n_var)
    diag[:6 * lp.n] = quad * lp.cost[:6 * lp.n]
    lo, hi = lp.row_bounds(np.zeros(6))
    prob = OsqpProblem(sp.diags(diag, format='csc'), sp.vstack((lp.A, select), format='csc'),
                       np.concatenate((lo, lp.lb[bounded])), np.concatenate((hi, lp.ub[bounded])), settings)
    return prob, bounded


def _row_units(lp):
    """Per row of ``lp``: metres (or m/s) per unit, to read a row residual physically."""
    n = lp.n
    dyn = np.tile(1.0 / lp.scale, n)
    term = 1.0 / lp.scale if lp.soft else np.zeros(0)
    bnd = np.full(lp.A.shape[0] - dyn.size - term.size, 1.0 / lp.scale[0])
    return np.concatenate((dyn, term, bnd))


def bench_fuel_solvers(n_steps, quad, budget_s=60.0):
    from orbit_gnc_core.control.fuel_lp import FuelLp
    sc = load_scenario('leo_mpc_fuel')
    ctrl, xs, ds, outs = closed_loop_fuel(sc, n_steps)
    steps = [k for k, o in enumerate(outs) if o.status == 'ok']
    modes = [outs[k].info['mode'] for k in steps]
    print(f'\n## (d) The fuel MPC\'s LP: HiGHS vs OSQP on the same problems ({len(steps)} steps of the shipped '
          f'leo_mpc_fuel closed loop: {modes.count("manoeuvre")} manoeuvre steps (N = '
          f'{outs[steps[0]].info["horizon_steps"]} down to 1), then {modes.count("hold")} hold steps (N = {ctrl.hold}))')
    print(f'OSQP: the same LP (variables, rows, exact penalties) plus {quad:g} x the fuel price as a quadratic '
          'weight on each thrust variable (a unique optimum), warm started from the previous step\'s solution '
          'shifted one step; accepted when status is solved / solved inaccurate. Positions in km for OSQP (in m, '
          'as HiGHS gets them, see the last row). Accuracy per step against HiGHS\'s optimum: objective gap '
          '(OSQP\'s point, variables clipped to their bounds, priced by the LP, relative), largest row residual '
          f'of that point [m, m/s], |first move - HiGHS\'s| [N]. A configuration stops after {budget_s:.0f} s.')
    ref, t_h, t_own = {}, [], []
    for k in steps:
        lp = ctrl.lp_for(outs[k].info['horizon_steps'])
        t0 = time.perf_counter()
        res = lp.solve(xs[k], ds[k])
        t_h.append(1e3 * (time.perf_counter() - t0))
        t_own.append(highs_own_ms(lp, xs[k], ds[k])[0])
        ref[k] = (lp, res.x, res.fun)
    print()
    print('| solver | settings | steps solved | time med / p99 [ms] | iterations med / max | objective gap med / max | '
          'residual max [m, m/s] | |du| med / max [N] |')
    print('|---|---|---|---|---|---|---|---|')
    print(f'| HiGHS, milp call | dual simplex, defaults | {len(steps)} / {len(steps)} | {med(t_h):.2f} / {pct(t_h, 99):.2f} | '
          f'- | 0 (reference) | - | 0 (reference) |')
    print(f'| HiGHS, own run time | same | {len(steps)} / {len(steps)} | {med(t_own):.2f} / {pct(t_own, 99):.2f} | '
          '- | - | - | - |')
    configs = [(eps, True, 1e3) for eps in (1e-3, 1e-4, 1e-5, 1e-6)] + [(1e-6, False, 1e3), (1e-4, True, 1.0)]
    for eps, polish, unit in configs:
        settings = {'eps_abs': eps, 'eps_rel': eps, 'max_iter': 20000, 'polishing': polish, 'verbose': False}
        probs, prev = {}, None
        times, its, gaps, res_max, dus, solved = [], [], [], [], [], 0
        t_start = time.perf_counter()
        for k in steps:
            lp_ref, x_ref, f_ref = ref[k]
            if lp_ref.n not in probs:
                lp = FuelLp(ctrl.model, ctrl.u_max_N, lp_ref.n, ctrl.y_min_m, ctrl.y_max_m, soft=True,
                            bound_penalty=ctrl.bound_penalty, terminal_penalty=ctrl.terminal_penalty,
                            scale=(unit, 1.0))
                probs[lp_ref.n] = (lp, *_osqp_fuel(lp, quad, settings), _row_units(lp))
            lp, prob, bounded, units = probs[lp_ref.n]
            lo, hi = lp.row_bounds(xs[k], ds[k])
            prob.update(lp.cost, np.concatenate((lo, lp.lb[bounded])), np.concatenate((hi, lp.ub[bounded])))
            if prev is not None:
                prob.warm_start(lp.shifted(prev[1], prev[0]))
            status, sol, _, it, run_time = prob.solve_raw()
            times.append(1e3 * run_time)
            its.append(it)
            if status in ('solved', 'solved inaccurate') and sol is not None and np.all(np.isfinite(sol)):
                solved += 1
                z = np.clip(sol, lp.lb, lp.ub)
                gaps.append((lp.cost @ z - f_ref) / f_ref)
                r = lp.A @ z
                res_max.append(float(np.max((np.maximum(lo - r, 0) + np.maximum(r - hi, 0)) * units)))
                dus.append(float(np.max(np.abs(lp.thrust_N(z)[0] - lp_ref.thrust_N(x_ref)[0]))))
                prev = (lp, sol)
            else:
                prev = None
            if time.perf_counter() - t_start > budget_s:
                break
        done = len(times)

        def show(v, f='.1e'):
            return format(v, f) if np.isfinite(v) else '-'
        print(f'| OSQP | eps {eps:g}, polish {polish}, positions in {"km" if unit > 1 else "m"} | {solved} / {done}'
              f'{"" if done == len(steps) else " (time budget)"} | {med(times):.2f} / {pct(times, 99):.2f} | '
              f'{med(its):.0f} / {max(its)} | {show(med(gaps))} / {show(max(gaps) if gaps else np.nan)} | '
              f'{show(max(res_max) if res_max else np.nan)} | {show(med(dus))} / {show(max(dus) if dus else np.nan)} |')


def _fidelity_module():
    path = Path(__file__).resolve().parent / 'leo_fidelity.py'
    spec = importlib.util.spec_from_file_location('leo_fidelity', path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def bench_plant(duration_s, with_basilisk):
    fid = _fidelity_module()
    sc = fid.base_scenario()
    r0, v0 = fid.initial_chaser_state(sc)
    n = int(round(duration_s))
    print(f'\n## (b) Plant steps per second: {duration_s:.0f} s at 1 s RK4 steps, no thrust, '
          f'J2 + drag on the co-rotating single-band atmosphere (the fidelity case)')
    print('Our plant always integrates the chaser/reference pair (2 bodies per step, one 12-state '
          'RK4); Basilisk integrates one spacecraft.')
    rows = []
    for case in ('gravity', 'j2_drag_corotating'):
        _, _, wall, _ = fid.propagate_ours(sc, case, r0, v0, duration_s)
        rows.append((f'ours, 1 call of LeoPlant.step ({case})', wall))
    plant = fid.our_plant(sc, 'j2_drag_corotating', r0, v0)
    t0 = time.perf_counter()
    for _ in range(n // 60):
        plant.step(np.zeros(3), 60.0)
    rows.append(('ours, LeoPlant.step per 60 s control step (j2_drag_corotating)', time.perf_counter() - t0))
    plant = fid.our_plant(sc, 'j2_drag_corotating', r0, v0)
    t0 = time.perf_counter()
    for _ in range(n):
        plant.step(np.zeros(3), 1.0)
    rows.append(('ours, LeoPlant.step per 1 s step (Python call each step)', time.perf_counter() - t0))
    if with_basilisk:
        for case in ('gravity', 'j2_drag_corotating'):
            try:
                _, _, wall, _ = fid.propagate_basilisk(sc, case, r0, v0, duration_s)
                rows.append((f'Basilisk, 1 ExecuteSimulation ({case})', wall))
            except ImportError as exc:
                rows.append((f'Basilisk not available ({exc})', np.nan))
                break
    print()
    print('| propagator                                                     | wall [s] | steps/s     |')
    print('|----------------------------------------------------------------|----------|-------------|')
    for name, wall in rows:
        print(f'| {name:<62} | {wall:8.3f} | {n / wall:11.0f} |')


def main():
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('--steps', type=int, default=300, help='control steps per horizon')
    ap.add_argument('--horizons', type=int, nargs='*', default=[10, 20, 40, 80, 160])
    ap.add_argument('--dt', type=float, default=60.0, help='controller sample time [s]')
    ap.add_argument('--duration', type=float, default=86400.0, help='plant bench duration [s]')
    ap.add_argument('--skip-cvxpy', action='store_true')
    ap.add_argument('--skip-basilisk', action='store_true')
    ap.add_argument('--skip-quadratic', action='store_true', help='skip (a), the quadratic MPC table')
    ap.add_argument('--skip-fuel', action='store_true', help='skip (c) and (d), the fuel MPC')
    ap.add_argument('--skip-plant', action='store_true', help='skip (b), the plant')
    ap.add_argument('--fuel-steps', type=int, default=120, help='steps of the leo_mpc_fuel loop replayed in (d)')
    ap.add_argument('--osqp-quad', type=float, default=1e-3, help='(d): OSQP quadratic weight / fuel price')
    a = ap.parse_args()
    import osqp
    try:
        import cvxpy
        cv = f'cvxpy {cvxpy.__version__}'
    except ImportError:
        cv, a.skip_cvxpy = 'cvxpy not installed (skipped)', True
    machine_header(f'LEO benchmarks (osqp {osqp.__version__}, {cv}, numpy {np.__version__})')
    t0 = time.perf_counter()
    if not a.skip_quadratic:
        bench_mpc(a.horizons, a.steps, a.dt, not a.skip_cvxpy)
    if not a.skip_fuel:
        bench_fuel(a.horizons, a.steps, a.dt)
        bench_fuel_solvers(a.fuel_steps, a.osqp_quad)
    if not a.skip_plant:
        bench_plant(a.duration, not a.skip_basilisk)
    print(f'\n# total {time.perf_counter() - t0:.1f} s; load average at the end {os.getloadavg()[0]:.2f}')


if __name__ == '__main__':
    main()
