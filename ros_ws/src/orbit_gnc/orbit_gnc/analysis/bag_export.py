"""Export every topic of a bag to CSV (one file per topic, flattened fields).

Column names are dotted field paths (``pose.pose.position.x``); units are
those of the interface contract (SI: m, m/s, N, s). Two leading columns give
the receive time ``log_time_ns`` and, for stamped messages, ``stamp_s`` [s].
Variable-length fields (e.g. diagnostic status lists) are written as JSON.
A ``leo_samples.csv`` with the paired state/command samples is added when
the LEO topics are present (``leo_samples_<spacecraft>.csv`` each when the
bag holds several spacecraft); a GEO spacecraft (``mission: geo`` in the stored
scenario, or its ``attitude`` and ``reference_eci`` topics) gets ``geo_samples.csv``
instead: its :class:`orbit_gnc.analysis.series.GeoSeries` columns, one row per state.
"""
from __future__ import annotations

import csv
import dataclasses
import json
from pathlib import Path

import numpy as np

from orbit_gnc.analysis.bag_metrics import scenario_members
from orbit_gnc.analysis.series import bag_missions, extract_series, label
from orbit_gnc.bag.io.bag_reader import Bag
from orbit_gnc.bag.io.decode import decode, ensure_type
from orbit_gnc.bag.io.errors import BagError


def _jsonable(value):
    if dataclasses.is_dataclass(value):
        return {f.name: _jsonable(getattr(value, f.name)) for f in dataclasses.fields(value)
                if not f.name.startswith('_')}
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    return value


def flatten(msg, prefix: str = '') -> dict[str, object]:
    """Flatten a rosbags message to ``{dotted.name: scalar}``."""
    out: dict[str, object] = {}
    for f in dataclasses.fields(msg):
        if f.name.startswith('_'):
            continue
        value = getattr(msg, f.name)
        key = f'{prefix}{f.name}'
        if dataclasses.is_dataclass(value):
            out.update(flatten(value, key + '.'))
        elif isinstance(value, np.ndarray) and value.ndim == 1 and value.size <= 64:
            for i, v in enumerate(value.tolist()):
                out[f'{key}.{i}'] = v
        elif isinstance(value, (list, tuple, np.ndarray)):
            out[key] = json.dumps(_jsonable(value))
        else:
            out[key] = value
    return out


def _file_name(topic: str) -> str:
    return topic.strip('/').replace('/', '__') or 'root'


def export_csv(bag: Bag, out_dir: str | Path) -> list[Path]:
    """Write the CSV files into ``out_dir`` and return their paths."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    writers: dict[str, tuple] = {}
    paths: list[Path] = []
    try:
        for t in bag.topics.values():
            if t.channel is not None:
                ensure_type(t.type_name, t.channel.schema_text)
        for m in bag.messages():
            row = flatten(decode(m.data, m.type_name))
            stamp = None
            if 'header.stamp.sec' in row:
                stamp = row['header.stamp.sec'] + row['header.stamp.nanosec'] * 1e-9
            elif 'clock.sec' in row:
                stamp = row['clock.sec'] + row['clock.nanosec'] * 1e-9
            if m.topic not in writers:
                path = out / f'{_file_name(m.topic)}.csv'
                fh = path.open('w', newline='', encoding='utf-8')
                w = csv.writer(fh)
                w.writerow(['log_time_ns', 'stamp_s', *row.keys()])
                writers[m.topic] = (fh, w)
                paths.append(path)
            writers[m.topic][1].writerow([m.log_time_ns, '' if stamp is None else repr(stamp),
                                          *row.values()])
    finally:
        for fh, _ in writers.values():
            fh.close()
    try:
        series = extract_series(bag, bag_missions(bag, scenario_members(bag)))
    except BagError:   # no state topic, or no command pairs with a state
        series = {}
    for name, s in series.items():
        path = out / (f'{s.mission}_samples.csv' if len(series) == 1
                      else f"{s.mission}_samples_{label(name).replace('/', '__')}.csv")
        if s.mission == 'geo':
            header = ['t_s', *(f'rho_{a}_m' for a in 'xyz'), *(f'rho_dot_{a}_m_s' for a in 'xyz'),
                      *(f'r_target_eci_{a}_m' for a in 'xyz'),
                      *(f'v_target_eci_{a}_m_s' for a in 'xyz'), *(f'q_{a}' for a in 'xyzw'),
                      *(f'omega_body_{a}_rad_s' for a in 'xyz'), *(f'force_{a}_N' for a in 'xyz'),
                      *(f'torque_{a}_Nm' for a in 'xyz')]
            data = np.column_stack([s.t_s, s.rho_m, s.rho_dot_m_s, s.r_target_eci_m,
                                    s.v_target_eci_m_s, s.q_xyzw, s.omega_body_rad_s, s.force_N,
                                    s.torque_Nm])
        else:
            header = ['t_s', 'x_m', 'y_m', 'z_m', 'vx_m_s', 'vy_m_s', 'vz_m_s',
                      'ux_N', 'uy_N', 'uz_N']
            data = np.column_stack([s.t_s, s.x_hill, s.u_hill_N])
        np.savetxt(path, data, delimiter=',', header=','.join(header), comments='', fmt='%.17g')
        paths.append(path)
    return paths
