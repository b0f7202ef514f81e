"""Robustness of the LEO MPCs: disturbance cases and the horizon/sample-time grid, in-process.

``disturbance_table(sc)`` runs one controller (the scenario's ``controller.kind``, or the
``kind`` given: the quadratic MPC ``mpc``, the fuel MPC ``mpc_fuel``) through the cases of
issue 11 and returns one row per case: converged, settle time, delta-v, the
largest eq 17 bound violation, the final and the largest position error.

- ``drop_k``: the first k commands never reach the plant (zero thrust); the controller
  does not know (it keeps its own plan).
- ``push_k``: the first k commands are replaced by a worst-case push: the full 0.2 N on
  each axis, opposite to what the controller asked (away from the reference where it
  asked for nothing). From the paper's start, the MPC asks for -0.2 N on every axis, so
  step 0's push is +0.2 N on every axis: away from the reference.
- ``drag_plus20`` / ``drag_minus20``: the plant's drag coefficient is 1.2 (0.8) times the
  one in the controller's disturbance model (its feed-forward, eq 18).
- ``misalign_x2`` etc.: the plant applies the thrust rotated by 2 degrees about a Hill
  axis (the thrusters burn what was commanded, within their 0.2 N limit; the force lands
  2 degrees off).

``horizon_grid(sc)`` runs the MPC at every horizon of the experiment's sweep
(``experiments.leo.HORIZONS`` and the scenario's own) at dt 10, 30 and 60 s.

The loop is :func:`orbit_gnc_core.leo.simulation.run_closed_loop`'s, with wrappers
around the plant, the controller and its disturbance model, never edits of them;
:func:`run_case` with no perturbation equals ``run_closed_loop`` bit for bit (tested).

    python -m orbit_gnc_core.experiments.leo_robustness [--scenario leo_mpc leo_mpc_stable leo_mpc_fuel_peak] [--grid]
"""
from __future__ import annotations

import argparse
from dataclasses import dataclass

import numpy as np

from ..control.factory import make_position_controller
from ..control.mpc import MpcController
from ..leo.disturbance import DisturbanceModel
from ..leo.plant import LeoPlant
from ..leo.simulation import Trajectory
from ..loop import first_failure
from ..metrics import SETTLE_RADIUS_M, delta_v_m_s, settle_time_s
from ..scenario import deep_merge, load_scenario

GRID_DT_S = (10.0, 30.0, 60.0)
PUSH_N = 0.2            # the worst-case push [N] per axis (the thruster limit)
MISALIGN_DEG = 2.0
DRAG_ERROR = 0.2
STEPS_K = (1, 2, 5)


def build_controller(sc: dict, kind: str | None = None):
    """The scenario's ``kind`` controller (default: its ``controller.kind``)."""
    return make_position_controller(sc, kind or sc['controller']['kind'])   # the one YAML -> controller map


def build_mpc(sc: dict) -> MpcController:
    """The scenario's quadratic MPC, with every ``controller.mpc`` key (terminal, soft included)."""
    return build_controller(sc, 'mpc')


# What each kind of case does (report.md's legend; the module docstring says the same at length).
CASE_KINDS = {
    'nominal': 'no disturbance',
    'drop': 'the first k commands never reach the plant (zero thrust); the controller does not know',
    'push': f'the first k commands replaced by {PUSH_N:g} N on each axis, opposite to the command',
    'drag': (f"the plant's drag coefficient {1 - DRAG_ERROR:g} or {1 + DRAG_ERROR:g} times the controller's "
             'disturbance model (its eq 18 feed-forward)'),
    'misalign': f"the plant applies the thrusters' force rotated by {MISALIGN_DEG:g} degrees about that Hill axis",
}


# -- wrappers -----------------------------------------------------------------
class CommandOverride:
    """The controller, with its first ``k`` commands lost (``drop``) or reversed at full thrust (``push``)."""

    def __init__(self, controller, k: int, mode: str, push_N: float = PUSH_N):
        if mode not in ('drop', 'push'):
            raise ValueError(f"mode={mode!r} is invalid: allowed 'drop', 'push'")
        self.controller, self.k, self.mode, self.push_N = controller, int(k), mode, float(push_N)
        self._n = 0

    def command(self, t_s, x_hill, a_dist_hill=None):
        out = self.controller.command(t_s, x_hill, a_dist_hill)
        self._n += 1
        if self._n > self.k:
            return out
        u = np.asarray(out.u_hill_N, dtype=float)
        if self.mode == 'drop':
            new = np.zeros(3)
        else:
            away = np.where(np.asarray(x_hill[:3]) >= 0.0, 1.0, -1.0)
            new = self.push_N * np.where(u != 0.0, -np.sign(u), away)
        info = {**out.info, 'override': self.mode, 'commanded_N': u.tolist()}
        return type(out)(new, f'{self.mode}_override', info)


class MisalignedPlant:
    """A LEO plant whose thrusters push ``angle_deg`` off: applied = R (sat u), R about a Hill axis.

    The inner plant is built with per-axis limits raised by the rotation's worst case so that
    its own clip never binds; this wrapper clips to the real limits first (the thrusters),
    then rotates (the misaligned mounting).
    """

    def __init__(self, sc: dict, angle_deg: float, axis: int):
        limits = np.asarray(sc['thrusters']['max_force_N'], dtype=float)
        a = np.radians(angle_deg)
        raised = deep_merge(sc, {'thrusters': {'max_force_N': (limits * (np.cos(a) + 2.0 * abs(np.sin(a)))
                                                               * (1.0 + 1e-9)).tolist()}})
        self.inner = LeoPlant.from_scenario(raised)
        self.max_force_N = limits
        c, s = np.cos(a), np.sin(a)
        i, j = [(1, 2), (2, 0), (0, 1)][axis]
        self.R = np.eye(3)
        self.R[i, i], self.R[i, j], self.R[j, i], self.R[j, j] = c, -s, s, c

    def __getattr__(self, name):
        return getattr(self.inner, name)

    def saturate(self, u_hill_N):
        from ..saturation import saturate_thrust
        return saturate_thrust(np.asarray(u_hill_N, dtype=float).reshape(3), self.max_force_N)

    def step(self, u_hill_N, dt_s):
        return self.inner.step(self.R @ self.saturate(u_hill_N), dt_s)


# -- the loop -------------------------------------------------------------------
def run_case(sc: dict, controller, plant=None, disturbance=None, duration_s: float | None = None) -> Trajectory:
    """``run_closed_loop`` with the plant and the controller's disturbance model given.

    ``plant`` (default: the scenario's) and ``disturbance`` (default: a model of the plant's
    own forces, as ``run_closed_loop``) may differ: the controller's model error.
    ``u_hill_N`` holds what the thrusters gave (after their limit, before any misalignment).
    """
    plant = LeoPlant.from_scenario(sc) if plant is None else plant
    dist = DisturbanceModel(plant.force_model) if disturbance is None else disturbance
    dt = float(sc['simulation']['control_dt_s'])
    n_steps = int(round((duration_s or sc['simulation']['duration_s']) / dt))
    t, xs, us, ucmd, stat, solve, infos = [], [], [], [], [], [], []
    failure = None
    for k in range(n_steps):
        x = plant.relative_state_hill()
        r_ref, v_ref = plant.reference_eci()
        out = controller.command(plant.t_s, x, dist.hill_accel(r_ref, v_ref, x))
        applied = plant.saturate(out.u_hill_N)
        t.append(plant.t_s)
        xs.append(x)
        ucmd.append(np.asarray(out.u_hill_N, dtype=float))
        us.append(applied)
        stat.append(out.status)
        solve.append(out.info.get('solve_time_ms', np.nan))
        infos.append(out.info)
        plant.step(applied, dt)
        failure = first_failure([('', plant)], k + 1)
        if failure is not None:   # as run_closed_loop and the node graph: the run stops here
            break
    return Trajectory(np.array(t), np.array(xs), np.array(us), np.array(ucmd), stat,
                      np.array(solve), plant.relative_state_hill(), infos, failure)


# -- metrics ----------------------------------------------------------------------
def bound_violation_m(x_hill, mpc_cfg) -> np.ndarray:
    """Per sample, the largest excursion [m] of a position outside eq 17's bounds (0 inside)."""
    pos = np.asarray(x_hill)[:, :3]
    lo = mpc_cfg.get('output_min_m') or [None] * 3
    hi = mpc_cfg.get('output_max_m') or [None] * 3
    lo = np.array([-np.inf if v is None else v for v in lo], dtype=float)
    hi = np.array([np.inf if v is None else v for v in hi], dtype=float)
    return np.maximum(0.0, np.maximum(np.max(lo - pos, axis=1), np.max(pos - hi, axis=1)))


@dataclass
class Row:
    case: str
    converged: bool
    settle_time_s: float | None
    delta_v_m_s: float
    max_violation_m: float
    final_error_m: float
    max_error_m: float

    def as_dict(self) -> dict:
        return dict(self.__dict__)


def row_of(case: str, sc: dict, traj: Trajectory) -> Row:
    dt = float(sc['simulation']['control_dt_s'])
    settle = settle_time_s(traj.t_s, traj.x_hill)
    final = float(np.linalg.norm(traj.x_final_hill[:3]))
    err = np.linalg.norm(traj.x_hill[:, :3], axis=1)
    return Row(case, settle is not None and final < SETTLE_RADIUS_M, settle,
               delta_v_m_s(traj.t_s, traj.u_hill_N, sc['spacecraft']['mass_kg'], dt),
               float(np.max(bound_violation_m(traj.x_hill, sc['controller']['mpc']))),
               final, float(max(err.max(), final)))


# -- the tables ---------------------------------------------------------------------
def disturbance_cases(sc: dict, kind: str = 'mpc') -> dict:
    """case name -> (plant, controller, disturbance model) factories' results for ``sc``, with
    its ``kind`` controller (``mpc``: the quadratic MPC, ``mpc_fuel``: the fuel MPC)."""
    def build():
        return build_controller(sc, kind)

    cases = {'nominal': lambda: (None, build(), None)}
    for k in STEPS_K:
        cases[f'drop_{k}'] = lambda k=k: (None, CommandOverride(build(), k, 'drop'), None)
        cases[f'push_{k}'] = lambda k=k: (None, CommandOverride(build(), k, 'push'), None)
    cd = sc['spacecraft']['drag_coefficient']
    for name, factor in (('drag_plus20', 1.0 + DRAG_ERROR), ('drag_minus20', 1.0 - DRAG_ERROR)):
        plant_sc = deep_merge(sc, {'spacecraft': {'drag_coefficient': cd * factor}})
        cases[name] = lambda p=plant_sc: (LeoPlant.from_scenario(p), build(),
                                          DisturbanceModel.from_scenario(sc))
    for axis, label in enumerate('xyz'):
        cases[f'misalign_{label}{MISALIGN_DEG:g}deg'] = lambda a=axis: (MisalignedPlant(sc, MISALIGN_DEG, a),
                                                                          build(), None)
    return cases


def disturbance_table(sc: dict, cases=None, keep=False, progress=None, kind: str = 'mpc') -> list:
    """One :class:`Row` per disturbance case (``cases``: a subset of names) of the ``kind``
    controller; ``keep``: (row, traj) pairs.

    ``progress``: a tqdm-like bar, told each case's name and advanced by one after it."""
    table = []
    for name, make in disturbance_cases(sc, kind).items():
        if cases is not None and name not in cases:
            continue
        if progress is not None:
            progress.set_description(name)
        plant, controller, dist = make()
        traj = run_case(sc, controller, plant, dist)
        row = row_of(name, sc, traj)
        table.append((row, traj) if keep else row)
        if progress is not None:
            progress.update(1)
    return table


def grid_horizons(sc: dict) -> list:
    from .leo import HORIZONS   # the experiment's sweep
    own = (sc['controller']['mpc']['np'], sc['controller']['mpc']['nc'])
    return [own] + [h for h in HORIZONS if h != own]


def horizon_grid(sc: dict, dts=GRID_DT_S, horizons=None) -> list:
    """One :class:`Row` (case 'dt<dt>_np<np>_nc<nc>') per sweep horizon and sample time."""
    rows = []
    for dt in dts:
        for n_p, n_c in horizons or grid_horizons(sc):
            case = deep_merge(sc, {'simulation': {'control_dt_s': dt},
                                   'controller': {'mpc': {'np': n_p, 'nc': n_c}}})
            rows.append(row_of(f'dt{dt:g}_np{n_p}_nc{n_c}', case, run_case(case, build_mpc(case))))
    return rows


def violation_over_time(sc: dict, traj: Trajectory, every_s: float = 600.0) -> list:
    """(t [s], largest eq 17 violation [m] over the window ending at t) every ``every_s``."""
    v = bound_violation_m(traj.x_hill, sc['controller']['mpc'])
    dt = float(sc['simulation']['control_dt_s'])
    n = max(1, int(round(every_s / dt)))
    return [(float(traj.t_s[min(i + n, len(v)) - 1] + dt), float(v[i:i + n].max())) for i in range(0, len(v), n)]


def markdown(rows: list) -> str:
    lines = ['| case | converged | settle [s] | delta-v [m/s] | max violation [m] | final error [m] | max error [m] |',
             '| --- | --- | ---: | ---: | ---: | ---: | ---: |']
    for r in rows:
        settle = '-' if r.settle_time_s is None else f'{r.settle_time_s:,.0f}'
        lines.append(f'| {r.case} | {"yes" if r.converged else "**no**"} | {settle} | {r.delta_v_m_s:.2f} | '
                     f'{r.max_violation_m:,.1f} | {r.final_error_m:.3g} | {r.max_error_m:.4g} |')
    return '\n'.join(lines)


def violation_markdown(columns: dict, every_s: float = 600.0, until_s: float = 7200.0) -> str:
    """Largest eq 17 violation [m] per ``every_s`` window, one column per run ({name: (sc, traj)})."""
    series = {name: violation_over_time(sc, traj, every_s) for name, (sc, traj) in columns.items()}
    names = list(series)
    lines = ['| window end [s] | ' + ' | '.join(names) + ' |', '| ---: |' + ' ---: |' * len(names)]
    n = int(round(until_s / every_s))
    for i in range(n):
        t = series[names[0]][i][0]
        lines.append(f'| {t:,.0f} | ' + ' | '.join(f'{series[k][i][1]:,.1f}' for k in names) + ' |')
    rest = ' | '.join(f'{max(v for _, v in series[k][n:]):,.3g}' for k in names)
    lines.append(f'| after {until_s:,.0f} (max) | {rest} |')
    return '\n'.join(lines)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--scenario', nargs='+', default=['leo_mpc', 'leo_mpc_stable'],
                        help='scenarios, each flown with its controller.kind (mpc or mpc_fuel)')
    parser.add_argument('--grid', action='store_true', help='also the horizon x sample-time grid')
    parser.add_argument('--cases', nargs='*', default=None, help='a subset of the disturbance cases')
    args = parser.parse_args(argv)
    nominal = {}
    for name in args.scenario:
        sc = load_scenario(name)
        print(f'## {name}: disturbance cases\n')
        pairs = disturbance_table(sc, args.cases, keep=True, kind=sc['controller']['kind'])
        print(markdown([r for r, _ in pairs]) + '\n')
        nominal.update({name: (sc, t) for r, t in pairs if r.case == 'nominal'})
        if args.grid:
            print(f'## {name}: horizons x sample times\n')
            print(markdown(horizon_grid(sc)) + '\n')
    if nominal:
        print('## eq 17 violation over time, nominal runs\n')
        print(violation_markdown(nominal))
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
