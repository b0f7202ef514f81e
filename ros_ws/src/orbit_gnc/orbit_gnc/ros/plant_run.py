"""The plant node's record of a run: the streamed trajectory of each spacecraft and the summary.

One :class:`~orbit_gnc.ros.trajectory_log.TrajectoryLog` per spacecraft
(``<result>.f64``; ``<result>.<member>.f64`` for a formation member), with the
mission plant's named blocks; ``result.json`` holds the summary and the layouts
(:func:`orbit_gnc.ros.trajectory_log.load_result` rebuilds the arrays).
"""
from __future__ import annotations

import json
import time
from pathlib import Path

from rclpy.duration import Duration

from orbit_gnc.ros.trajectory_log import TrajectoryLog


class PlantRecord:
    """Trajectory logs of the plant's vehicles; nothing is kept without ``result_path``."""

    def __init__(self, result_path: str, vehicles, now):
        self.path = result_path
        self.now = now
        self.logs = {}
        if not result_path:
            return
        single = len(vehicles) == 1
        for v in vehicles:
            suffix = '.f64' if single else f'.{v.member}.f64'
            blocks = [('t_s', 1), *v.plant.log_blocks(), ('wall_s', 1)]
            log = TrajectoryLog(Path(result_path).with_suffix(suffix), blocks)
            log.append((v.plant.t_s,), *v.plant.log_row(None), (now(),))
            self.logs[v.member] = (v, log)

    def progress(self, k: int, n: int, dt_s: float) -> None:
        """``<result>.progress``: 'k n dt_s', replaced whole (a reader never sees half a line)."""
        if not self.path:
            return
        target = Path(self.path).with_suffix('.progress')
        tmp = target.with_suffix('.progress.tmp')
        tmp.write_text(f'{k} {n} {dt_s!r}')
        tmp.replace(target)

    def append(self, vehicle, applied: dict) -> None:
        entry = self.logs.get(vehicle.member)
        if entry is not None:
            entry[1].append((vehicle.plant.t_s,), *vehicle.plant.log_row(applied), (self.now(),))

    def close(self, summary: dict) -> None:
        """Close the logs and write ``result.json`` (single spacecraft: flat; else ``members``)."""
        if not self.path or not self.logs:
            return
        layouts = {}
        for member, (v, log) in self.logs.items():
            log.close()
            layouts[member] = {'per_step_blocks': v.plant.per_step_blocks(), **log.layout(),
                               **v.plant.result_extras()}
        result = dict(summary)
        if list(layouts) == ['']:
            result.update(layouts[''])
        else:
            result['members'] = layouts
        with open(self.path, 'w', encoding='utf-8') as fh:
            json.dump(result, fh)


def finish_wait(node, budget_s: float) -> None:
    """Let every reader acknowledge what ``node`` published before the process exits.

    Unacknowledged reliable samples die with the writer. Acks ride on the writer's
    heartbeats (up to seconds apart), so the wait is bounded by ``budget_s`` [s] in all;
    topics still unacknowledged are kept in ``node.unacked_topics`` and logged.
    """
    deadline = time.monotonic() + budget_s
    node.unacked_topics = []
    for pub in node.all_publishers():
        left = max(deadline - time.monotonic(), 0.0)
        if not pub.wait_for_all_acked(Duration(seconds=left)):
            node.unacked_topics.append(pub.topic_name)
    if node.unacked_topics:
        node.get_logger().warn(f'not all samples acknowledged on {node.unacked_topics} '
                               f'within {budget_s:g} s')
