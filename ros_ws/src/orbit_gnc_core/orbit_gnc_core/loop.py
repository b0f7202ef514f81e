"""The in-process closed loop over the mission ports: what the node graph must equal.

Each step, for each spacecraft: the plant's signals at t_k go to each law in role
order (position first: the attitude law may read the held thrust), then the plant
integrates to t_k+1 with the commands held. The same objects, inputs and order as
``orbit_sim_node`` and the controller nodes, so a lockstep graph run equals this
loop bit for bit (``test_graph_formation.py``, ``test_graph_lockstep.py``).

A plant whose state fails (``Plant.failure``: non-finite, below the Earth's surface)
ends the run after the step that broke it, for every spacecraft, as the plant node does.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .formation import members
from .missions import mission_of


@dataclass
class MemberRun:
    """One spacecraft's run: rows at t_0..t_N; per-step blocks hold N rows (commands)."""

    name: str
    scenario: dict
    t_s: np.ndarray
    blocks: dict          # {block name: array}, as the plant node's result holds them
    extras: dict          # the plant's result extras (e.g. GEO kernel parameters)
    status: list          # the position law's status per step
    failure: dict | None = None   # {'step', 't_s', 'member', 'reason'}: the run stopped there

    def result(self) -> dict:
        """The plant node's result layout (``t_s`` and the blocks), for the mission's metrics."""
        return {'t_s': self.t_s, **self.blocks, **self.extras}


def _defaults(mission, role: str, sc: dict) -> dict:
    case = {s.name: s.default for s in mission.case_params(role, sc)}
    return {**case, **{s.name: s.default for s in mission.params(role, sc, case)}}


def run_loop(sc: dict, duration_s: float | None = None, progress=None) -> list[MemberRun]:
    """Run every spacecraft of ``sc`` for ``duration_s`` [s] (default: the scenario's)."""
    runs = []
    for name, msc in members(sc):
        mission = mission_of(msc)
        plant = mission.build_plant(msc, _defaults(mission, 'plant', msc))
        roles = mission.roles(msc)
        laws = {r: mission.build_law(r, msc, _defaults(mission, r, msc)) for r in roles}
        dt, length = mission.timing(msc, _defaults(mission, 'plant', msc))
        runs.append((name, msc, plant, laws, mission))
    n = int(round((duration_s if duration_s is not None else length) / dt))
    logs = [dict(rows=[[0.0, *_flat(r[2].log_row(None))]], status=[]) for r in runs]
    failure = None
    for k in range(n):
        for (name, msc, plant, laws, mission), log in zip(runs, logs):
            outputs, applied = control_step(mission, plant, laws, dt)
            log['status'].append(outputs['position'].status if 'position' in outputs else 'ok')
            log['rows'].append([plant.t_s, *_flat(plant.log_row(applied))])
        if progress is not None:
            progress.update(1)
        failure = first_failure([(r[0], r[2]) for r in runs], k + 1)
        if failure is not None:
            break
    return [_member_run(r[0], r[1], r[2], log, failure) for r, log in zip(runs, logs)]


def first_failure(named_plants, step: int) -> dict | None:
    """The first plant whose state failed after ``step`` steps, as the run's failure record:
    ``{'step', 't_s', 'member', 'reason'}`` (member '' for a single spacecraft); None if none."""
    for name, plant in named_plants:
        reason = plant.failure()
        if reason is not None:
            return {'step': step, 't_s': plant.t_s, 'member': name, 'reason': reason}
    return None


def control_step(mission, plant, laws: dict, dt_s: float):
    """One step of one spacecraft: each law in role order, then the plant with the commands held.

    A law input named as a command topic (``thrust_cmd``) is that role's command of this
    step, as the attitude node receives the position node's command over DDS. Returns
    ({role: LawOutput}, {role: applied command}).
    """
    topics = {c.topic: c.role for c in mission.commands}
    t = plant.t_s
    commands, outputs = {}, {}
    for role, law in laws.items():
        values = {i: commands[topics[i]] if i in topics else plant.read(i) for i in law.inputs}
        out = law.command(t, values)
        commands[role] = np.asarray(out.value, dtype=float)
        outputs[role] = out
        law.idle()
    plant.prepare_step(dt_s)
    return outputs, plant.step(commands, dt_s)


def failure_line(f: dict) -> str:
    """One line naming a failure record of :func:`first_failure`: step, time, spacecraft, reason."""
    who = f" ({f['member']})" if f.get('member') else ''
    return (f"plant state failed at step {f['step']} (t = {f['t_s']:g} s){who}: {f['reason']}; "
            'the run was stopped there')


def _flat(row) -> list[float]:
    out = []
    for block in row:
        out.extend(block)
    return out


def _member_run(name, msc, plant, log, failure=None) -> MemberRun:
    rows = np.asarray(log['rows'], dtype=float)
    blocks, col = {}, 1
    per_step = set(plant.per_step_blocks())
    for block, width in plant.log_blocks():
        values = rows[:, col:col + width]
        blocks[block] = values[1:] if block in per_step else values
        col += width
    return MemberRun(name, msc, rows[:, 0], blocks, plant.result_extras(), log['status'], failure)
