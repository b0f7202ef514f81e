"""Wall-clock marks along the lockstep critical path, for ``bench/bench_graph.py --trace``.

With ``ORBIT_GNC_TRACE_DIR`` set, a node records ``(label, time.perf_counter())``
at fixed points of each step and writes them to ``<dir>/<node>.json`` when it
ends. ``perf_counter`` is CLOCK_MONOTONIC on Linux, shared by all processes,
so the plant's and the controller's marks merge into one timeline
(:func:`segments`). Unset, :meth:`StepTrace.mark` is a no-op.
"""
from __future__ import annotations

import json
import os
import time
from pathlib import Path

import numpy as np


class StepTrace:
    def __init__(self, node_name: str):
        directory = os.environ.get('ORBIT_GNC_TRACE_DIR')
        self.path = Path(directory) / f'{node_name}.json' if directory else None
        self.marks: list = []
        self.mark = self._record if self.path else self._ignore

    def _record(self, label: str) -> None:
        self.marks.append((label, time.perf_counter()))

    @staticmethod
    def _ignore(label: str) -> None:
        pass

    def dump(self) -> None:
        if self.path is not None:
            self.path.write_text(json.dumps(self.marks))


# The critical path of one lockstep step, in order (plant, then controller, then plant).
PATH = ('state_publish', 'state_sent', 'state_in', 'command_publish', 'command_sent', 'command_in',
        'step_start', 'next_state_publish')


def segments(*mark_files, skip: int = 50) -> dict[str, float]:
    """Median duration [us] of each segment of :data:`PATH`, from merged mark files.

    A step is cut at each ``state_publish``; ``next_state_publish`` is the
    next step's. The first ``skip`` steps (start-up) are left out.
    """
    marks = sorted((m for f in mark_files for m in json.loads(Path(f).read_text())), key=lambda m: m[1])
    steps, current = [], None
    for label, t in marks:
        if label == 'state_publish':
            if current is not None:
                current.setdefault('next_state_publish', t)
                steps.append(current)
            current = {}
        if current is not None:
            current.setdefault(label, t)
    out = {}
    for a, b in zip(PATH, PATH[1:]):
        d = [s[b] - s[a] for s in steps[skip:] if a in s and b in s]
        if d:
            out[f'{a} -> {b}'] = float(np.median(d)) * 1e6
    periods = [s['next_state_publish'] - s['state_publish'] for s in steps[skip:]
               if 'state_publish' in s and 'next_state_publish' in s]
    if periods:
        out['step period'] = float(np.median(periods)) * 1e6
    return out
