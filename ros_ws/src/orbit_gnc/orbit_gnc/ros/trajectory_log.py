"""The plant's trajectory, streamed to disk one row per sample (memory stays flat).

A run of 1,000,000 steps kept as Python lists cost ~0.8 kB a step; here each
sample is one row of float64 appended to ``<result>.f64`` through a buffered
file, and ``result.json`` holds only the summary and the column layout.
:func:`load_result` rebuilds the arrays the metrics need.

Row k (k = 0..N): ``t_s``, the relative state at t_k (6), then the command
applied over [t_{k-1}, t_k] (NaN in row 0), then optional blocks (torque,
the full GEO kernel state) and the wall-clock time of the step [s].
"""
from __future__ import annotations

import json
import struct
from pathlib import Path

import numpy as np


class TrajectoryLog:
    """Append-only float64 rows with named column blocks.

    Parameters
    ----------
    path : the row file (``.f64``), created (truncated)
    blocks : [(name, width)] in row order, e.g. [('t_s', 1), ('x_hill', 6), ('u_hill_N', 3)]
    """

    def __init__(self, path: str | Path, blocks: list[tuple[str, int]]):
        self.path = Path(path)
        self.blocks = list(blocks)
        self.width = sum(w for _, w in self.blocks)
        self._pack = struct.Struct(f'<{self.width}d').pack
        self._fh = open(self.path, 'wb', buffering=1 << 16)
        self.rows = 0

    def append(self, *values) -> None:
        """One row: a flat sequence of floats per block, in block order."""
        flat = []
        for v in values:
            flat.extend(v)
        self._fh.write(self._pack(*flat))
        self.rows += 1

    def close(self) -> None:
        if not self._fh.closed:
            self._fh.close()

    def layout(self) -> dict:
        return {'trajectory_file': self.path.name, 'trajectory_rows': self.rows,
                'trajectory_blocks': [[n, w] for n, w in self.blocks]}


def read_rows(path: str | Path, blocks) -> dict[str, np.ndarray]:
    """The row file as {block name: (rows, width) array}."""
    width = sum(w for _, w in blocks)
    data = np.fromfile(path, dtype='<f8')
    rows = data[: (data.size // width) * width].reshape(-1, width)
    out, col = {}, 0
    for name, w in blocks:
        out[name] = rows[:, col:col + w]
        col += w
    return out


def load_result(path: str | Path) -> dict:
    """``result.json`` with its trajectory: t_s (N+1), states (N+1, 6), commands (N, 3), ..."""
    path = Path(path)
    result = json.loads(path.read_text(encoding='utf-8'))
    for member, layout in result.get('members', {}).items():   # a formation: each spacecraft
        result['members'][member] = _load_layout(path, {**layout, 'mode': result.get('mode')})
    return _load_layout(path, result)


def _load_layout(path: Path, result: dict) -> dict:
    if 'trajectory_file' not in result:
        return result
    cols = read_rows(path.parent / result['trajectory_file'], result['trajectory_blocks'])
    result['t_s'] = cols.pop('t_s')[:, 0]
    wall = cols.pop('wall_s', None)
    if wall is not None and result.get('mode') == 'realtime':
        result['step_period_wall_s'] = np.diff(wall[1:, 0])
    for name, values in cols.items():
        # Commands act over a step: row 0 carries none.
        result[name] = values[1:] if name in result.get('per_step_blocks', ()) else values
    return result
