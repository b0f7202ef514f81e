"""The report of a bag: every topic, per spacecraft, with the run's metrics and scenario.

Read once with the project's readers (:func:`orbit_gnc.bag.io.bag_reader.open_bag`,
:func:`orbit_gnc.bag.io.decode.decode`, :func:`orbit_gnc.analysis.bag_export.flatten`);
the spacecraft are those of :func:`orbit_gnc.analysis.series.spacecraft_of` (``''`` for a
single spacecraft, ``sat1`` ... for ``/sat1/orbit/...`` in a formation), their paired
samples :func:`orbit_gnc.analysis.series.extract_all_series`, their metrics
:func:`orbit_gnc.analysis.bag_metrics.bag_metrics_by_spacecraft` (where the mission has a
bag metric set; otherwise the page says why not).

Sections:

- **Overview**: the bag, the scenario, every topic with its type and count.
- **Metrics**: one column per spacecraft.
- **Spacecraft** (one each): position and velocity per axis (the 10 m settle band, the
  MPC's lower output bound), |Δr| on a log scale (settle or approach radius), thrust per
  axis with the limits, cumulative Δv; where an attitude is recorded (GEO): the 3-2-1 angles
  and the principal angle of the body w.r.t. the orbital frame R (eq 28; R from the chaser's
  ECI orbit, as the batch kernel builds it), the body rate, the torque per axis with limits.
- **Topics**: every topic, one plot per field group that varies (position, velocity,
  quaternion, rate, force, torque, acceleration, clock, diagnostics values), units from
  the message definitions; constant groups named, not drawn; ``/rosout`` and
  ``/parameter_events`` as tables.
- **Scenario**: the YAML stored in the bag, and as loaded.

Times are header stamps (simulated time) where messages have them, else the recording
time since the first message (``/clock``, ``/diagnostics``: published on wall time).
"""
from __future__ import annotations

import math
import warnings
from operator import attrgetter
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import yaml

from orbit_gnc.analysis.bag_export import flatten
from orbit_gnc.bag.io.bag_reader import Bag, open_bag
from orbit_gnc.bag.io.decode import decode, ensure_type
from orbit_gnc.bag.io.errors import BagError
from orbit_gnc.report.page import Html, Report, Section, Table, esc, para, pre, slug
from orbit_gnc.report.specs import PALETTE, Figure, time_axis
from orbit_gnc.report.units import fmt_number, fmt_value, header

AXES = {'hill': ('x radial', 'y along-track', 'z cross-track'),
        'lvlh': ('x radial', 'y along-track', 'z cross-track'),
        'eci': ('X ECI', 'Y ECI', 'Z ECI'), 'body': ('x body', 'y body', 'z body')}
XYZ = ('x', 'y', 'z')
# type -> field groups: (title, quantity, unit, axes from 'frame' | 'child' | 'quat', paths)
GROUPS = {
    'nav_msgs/msg/Odometry': [
        ('position', 'position', 'm', 'frame', [f'pose.pose.position.{a}' for a in XYZ]),
        ('velocity', 'velocity', 'm/s', 'frame', [f'twist.twist.linear.{a}' for a in XYZ]),
        ('orientation', 'quaternion', '-', 'quat', [f'pose.pose.orientation.{a}' for a in 'xyzw']),
        ('angular rate', 'angular rate', 'rad/s', 'child', [f'twist.twist.angular.{a}' for a in XYZ]),
    ],
    'geometry_msgs/msg/WrenchStamped': [
        ('force', 'force', 'N', 'frame', [f'wrench.force.{a}' for a in XYZ]),
        ('torque', 'torque', 'N m', 'frame', [f'wrench.torque.{a}' for a in XYZ]),
    ],
    'geometry_msgs/msg/AccelStamped': [
        ('linear acceleration', 'acceleration', 'm/s²', 'frame', [f'accel.linear.{a}' for a in XYZ]),
        ('angular acceleration', 'angular acceleration', 'rad/s²', 'frame',
         [f'accel.angular.{a}' for a in XYZ]),
    ],
    'geometry_msgs/msg/TwistStamped': [
        ('linear velocity', 'velocity', 'm/s', 'frame', [f'twist.linear.{a}' for a in XYZ]),
        ('angular rate', 'angular rate', 'rad/s', 'frame', [f'twist.angular.{a}' for a in XYZ]),
    ],
    'geometry_msgs/msg/PoseStamped': [
        ('position', 'position', 'm', 'frame', [f'pose.position.{a}' for a in XYZ]),
        ('orientation', 'quaternion', '-', 'quat', [f'pose.orientation.{a}' for a in 'xyzw']),
    ],
    'geometry_msgs/msg/PointStamped': [
        ('point', 'position', 'm', 'frame', [f'point.{a}' for a in XYZ])],
}
# the plotted fields of each known type, read straight from the message (no full flatten)
GETTERS = {t: (tuple(p for g in groups for p in g[4]), attrgetter(*(p for g in groups for p in g[4])))
           for t, groups in GROUPS.items()}
LOG_LEVELS = {10: 'DEBUG', 20: 'INFO', 30: 'WARN', 40: 'ERROR', 50: 'FATAL'}
MAX_TABLE_ROWS = 500
DIAG_LEVELS = {0: 'OK', 1: 'WARN', 2: 'ERROR', 3: 'STALE'}


@dataclass
class TopicData:
    """What one topic holds, as columns."""

    topic: str
    type_name: str
    count: int = 0
    frame: str = ''
    child_frame: str = ''
    stamped: bool = False
    rows: dict = field(default_factory=dict)      # stamp or log time [ns] -> values (see paths)
    paths: tuple | None = None    # known types: rows hold tuples in this order; else {path: value}
    duplicates: int = 0
    table: list = field(default_factory=list)     # Log / ParameterEvent rows
    diag: list = field(default_factory=list)      # (log ns, [(level, name, message, {k: v})])
    error: str = ''

    def columns(self, paths) -> tuple[np.ndarray, np.ndarray]:
        """``(t [ns] sorted, values (N, len(paths)))``; NaN where a path is missing."""
        keys = sorted(self.rows)
        if self.paths is not None:
            index = {p: i for i, p in enumerate(self.paths)}
            full = np.array([self.rows[k] for k in keys], float).reshape(len(keys), len(self.paths))
            vals = np.column_stack([full[:, index[p]] if p in index else np.full(len(keys), np.nan)
                                    for p in paths]) if paths else np.empty((len(keys), 0))
        else:
            vals = np.array([[_num(self.rows[k].get(p)) for p in paths] for k in keys], float)
        return np.array(keys, dtype=np.int64), vals.reshape(len(keys), len(paths))


def _num(v) -> float:
    if isinstance(v, bool):
        return float(v)
    if isinstance(v, (int, float)):
        return float(v)
    return math.nan


def _stamp_ns(row: dict, prefix: str) -> int | None:
    sec, ns = row.get(prefix + '.sec'), row.get(prefix + '.nanosec')
    if isinstance(sec, int) and isinstance(ns, int):
        return sec * 1_000_000_000 + ns
    return None


def _param_value(v) -> str:
    kinds = {1: 'bool_value', 2: 'integer_value', 3: 'double_value', 4: 'string_value',
             5: 'byte_array_value', 6: 'bool_array_value', 7: 'integer_array_value',
             8: 'double_array_value', 9: 'string_array_value'}
    attr = kinds.get(int(getattr(v, 'type', 0)))
    if attr is None:
        return '(unset)'
    x = getattr(v, attr)
    if isinstance(x, np.ndarray):
        x = x.tolist()
    if isinstance(x, list):
        return '[' + ', '.join(fmt_number(e) if isinstance(e, (int, float)) else str(e) for e in x) + ']'
    return fmt_number(x) if isinstance(x, (int, float)) else str(x)


def read_topics(bag: Bag) -> dict[str, TopicData]:
    """Every topic of ``bag`` decoded into :class:`TopicData` (one pass)."""
    out: dict[str, TopicData] = {}
    for t in bag.topics.values():
        out[t.name] = TopicData(t.name, t.type_name)
        if t.channel is not None:
            try:
                ensure_type(t.type_name, t.channel.schema_text)
            except BagError as exc:
                out[t.name].error = str(exc)
    t0 = bag.start_ns
    for m in bag.messages():
        td = out.setdefault(m.topic, TopicData(m.topic, m.type_name))
        td.count += 1
        if td.error:
            continue
        try:
            msg = decode(m.data, m.type_name)
        except BagError as exc:
            td.error = str(exc)
            continue
        rel_ns = m.log_time_ns - t0
        if m.type_name == 'rcl_interfaces/msg/Log':
            td.table.append((rel_ns, LOG_LEVELS.get(int(msg.level), str(msg.level)), msg.name, msg.msg))
        elif m.type_name == 'rcl_interfaces/msg/ParameterEvent':
            parts = []
            for what, items in (('new', msg.new_parameters), ('changed', msg.changed_parameters)):
                parts += [f'{what} {p.name} = {_param_value(p.value)}' for p in items]
            parts += [f'deleted {p.name}' for p in msg.deleted_parameters]
            td.table.append((rel_ns, msg.node, '; '.join(parts)))
        elif m.type_name == 'diagnostic_msgs/msg/DiagnosticArray':
            td.diag.append((rel_ns, [(int(s.level), s.name, s.message, {kv.key: kv.value for kv in s.values})
                                     for s in msg.status]))
        elif m.type_name == 'rosgraph_msgs/msg/Clock':
            td.paths = ('clock',)
            td.rows[rel_ns] = (msg.clock.sec + msg.clock.nanosec * 1e-9,)
        elif m.type_name in GETTERS:      # the contract's types: only the plotted fields, as tuples
            paths, get = GETTERS[m.type_name]
            td.paths, td.stamped = paths, True
            h = msg.header
            stamp = int(h.stamp.sec) * 1_000_000_000 + int(h.stamp.nanosec)
            td.frame, td.child_frame = str(h.frame_id), str(getattr(msg, 'child_frame_id', ''))
            if stamp in td.rows:
                td.duplicates += 1
            td.rows[stamp] = get(msg)     # lockstep resends: the last one per stamp
        else:
            row = flatten(msg)
            stamp = _stamp_ns(row, 'header.stamp')
            if stamp is None:
                td.rows[rel_ns] = row
            else:
                td.stamped = True
                td.frame = str(row.get('header.frame_id', ''))
                td.child_frame = str(row.get('child_frame_id', ''))
                if stamp in td.rows:
                    td.duplicates += 1
                td.rows[stamp] = row          # lockstep resends: the last one per stamp
    return out


# --------------------------------------------------------------------------------- helpers
def _axis_names(td: TopicData, which: str, n: int) -> list[str]:
    if which == 'quat':
        return ['q_x', 'q_y', 'q_z', 'q_w']
    frame = td.child_frame if which == 'child' else td.frame
    names = AXES.get(frame)
    if names:
        return list(names[:n])
    return [f'{a} ({frame})' if frame else a for a in XYZ[:n]]


def _member_info(sc: dict | None) -> dict:
    """What the plots need from a (member) scenario: mass, limits, radii."""
    info = {'mission': None, 'mass_kg': None, 'thrust_max_N': None, 'torque_max_N_m': None,
            'radius_m': None, 'radius_name': '', 'output_min_m': None, 'dt_s': None,
            'settle_angle_deg': None, 'controller': ''}
    if not sc:
        return info
    info['mission'] = sc.get('mission')
    if 'thrusters' in sc:      # LEO
        from orbit_gnc_core.metrics import SETTLE_RADIUS_M
        info.update(mass_kg=sc.get('spacecraft', {}).get('mass_kg'),
                    thrust_max_N=sc['thrusters'].get('max_force_N'),
                    radius_m=SETTLE_RADIUS_M, radius_name='settle radius',
                    dt_s=sc.get('simulation', {}).get('control_dt_s'),
                    controller=sc.get('controller', {}).get('kind', ''))
        mpc = sc.get('controller', {}).get('mpc', {})
        if info['controller'] == 'mpc':
            info['output_min_m'] = mpc.get('output_min_m')
    elif 'chaser' in sc:       # GEO
        lim = sc.get('limits', {}) or {}
        sim = sc.get('simulation', {})
        info.update(mass_kg=sc['chaser'].get('mass_kg'), thrust_max_N=lim.get('thrust_max_N'),
                    torque_max_N_m=lim.get('torque_max_Nm'), radius_m=sim.get('approach_radius_m'),
                    radius_name='approach radius', dt_s=sim.get('dt_s'),
                    settle_angle_deg=sim.get('settle_angle_deg'))
    return info


def _limit_lines(fig: Figure, limit, unit: str, what: str) -> str:
    """Draw ±limit (one value, or one per axis); return a caption fragment."""
    if limit is None:
        return f'no {what} limit in the scenario (unlimited).'
    vals = np.broadcast_to(np.asarray(limit, float), (3,))
    if np.allclose(vals, vals[0]):
        fig.limits(f'limit ±{fmt_number(vals[0])} {unit}', vals[0], unit)
        return f'dashed: the {what} limit ±{fmt_number(vals[0])} {unit} per axis.'
    for i, v in enumerate(vals):
        fig.limits(f'limit {XYZ[i]} ±{fmt_number(v)} {unit}', v, unit)
    return f'dashed: the {what} limits per axis.'


# --------------------------------------------------------------------------------- report
def bag_report(path: str | Path, scenario: str | None = None, max_points: int = 4000) -> Report:
    """The :class:`Report` of the bag at ``path``.

    Raises
    ------
    BagError
        The bag cannot be opened or read.
    """
    from orbit_gnc.analysis.series import extract_all_series, label, spacecraft_of
    from orbit_gnc.bag.io.bag_scenario import RECORD, scenario_of

    bag = open_bag(path)
    topics = read_topics(bag)
    notes = list(bag.warnings)
    sc, crafts, members, series = None, [], {}, {}
    try:
        sc = scenario_of(bag, scenario)
    except BagError as exc:
        notes.append(f'scenario: {exc}')
    try:
        crafts = [c.name for c in spacecraft_of(bag)]
    except BagError as exc:
        notes.append(str(exc))
    if sc is not None and crafts:
        from orbit_gnc.analysis.bag_metrics import member_scenarios
        try:
            members = member_scenarios(bag, sc)
        except BagError as exc:
            notes.append(str(exc))
    try:
        series = extract_all_series(bag) if crafts else {}
    except BagError as exc:
        notes.append(str(exc))

    stamps = [max(td.rows) for td in topics.values() if td.stamped and td.rows]
    t_end = max(stamps, default=0) * 1e-9
    scale, tunit = time_axis(t_end)
    ctx = _Ctx(scale, tunit, topics)

    sc_name = (sc or {}).get('name') or (bag.metadata_record(RECORD) or {}).get('name', '?')
    mission = (sc or {}).get('mission', '?')
    rep = Report(title=f'Run report: {sc_name}', kind='bag', max_points=max_points,
                 subtitle=f'bag {Path(path).resolve()}',
                 meta=[('mission', mission), ('spacecraft', ', '.join(label(c) for c in crafts) or 'none'),
                       ('simulated', fmt_value('t_s', t_end)),
                       ('recorded', fmt_value('t_s', (bag.end_ns - bag.start_ns) * 1e-9)),
                       ('messages', f'{bag.message_count:,}'), ('topics', str(len(topics)))])

    # overview
    ov = Section('overview', 'Overview')
    for n in notes:
        ov.add(Html(f'<p class="note">note: {esc(n)}</p>'))
    ov.add(Table(['topic', 'type', 'messages', 'time base', 'first', 'last'],
                 [[Html(f'<a href="#{ctx.topic_id(t)}">{esc(t)}</a>'), td.type_name, f'{td.count:,}',
                   'header stamp' if td.stamped else 'recording',
                   *_span(td)] for t, td in sorted(topics.items())],
                 caption='Every recorded topic (click a name for its plots).'))
    rep.sections.append(ov)

    # metrics
    ms = Section('metrics', 'Metrics')
    rep.sections.append(ms)
    _metrics_section(ms, bag, scenario, crafts)

    # spacecraft summaries
    if series or crafts:
        craft_sec = Section('spacecraft', 'Spacecraft' if len(crafts) > 1 else 'Run')
        rep.sections.append(craft_sec)
        if len(series) > 1:
            craft_sec.children.append(_formation_section(ctx, series, members))
        for name in crafts:
            info = _member_info(members.get(name))
            sub = Section(f'sc-{slug(label(name))}', f'{label(name)}'
                          + (f' ({info["controller"]})' if info['controller'] else ''))
            craft_sec.children.append(sub)
            if name in series:
                _spacecraft_plots(ctx, sub, name, series[name], info)
            else:
                sub.add(para('no paired state and command samples (see the notes above).'))
            _attitude_plots(ctx, sub, name, info)

    # every topic
    ts = Section('topics', 'Topics')
    rep.sections.append(ts)
    groups: dict[str, list] = {}
    for t in sorted(topics):
        ns = t.split('/orbit/')[0] if '/orbit/' in t else ''
        groups.setdefault(ns, []).append(t)
    for ns, names in sorted(groups.items()):
        parent = ts if len(groups) == 1 else Section(f'topics-{slug(ns or "global")}',
                                                     ns.lstrip('/') or 'graph-wide topics')
        if parent is not ts:
            ts.children.append(parent)
        for t in names:
            parent.children.append(_topic_section(ctx, topics[t]))

    # scenario
    ss = Section('scenario', 'Scenario')
    rep.sections.append(ss)
    rec = bag.metadata_record(RECORD) or {}
    if rec.get('yaml'):
        ss.add(para(f"Stored in the bag ({RECORD} metadata record, scenario {rec.get('name', '?')!s}):"),
               pre(rec['yaml']))
    else:
        ss.add(para(f'The bag holds no {RECORD} record.'))
    if sc is not None:
        ss.add(pre(yaml.safe_dump(sc, sort_keys=False, default_flow_style=None, width=100),
                   'as loaded (extends resolved, defaults filled)'))
    return rep


def _span(td: TopicData) -> list[str]:
    if not td.rows and not td.table and not td.diag:
        return ['–', '–']
    if td.stamped:
        k = sorted(td.rows)
        return [fmt_value('t_s', k[0] * 1e-9), fmt_value('t_s', k[-1] * 1e-9)]
    ts = sorted(td.rows) or [r[0] for r in td.table] or [d[0] for d in td.diag]
    return [f'+{fmt_value("t_s", min(ts) * 1e-9)}', f'+{fmt_value("t_s", max(ts) * 1e-9)}']


class _Ctx:
    def __init__(self, scale, unit, topics):
        self.scale, self.unit, self.topics = scale, unit, topics
        self._ids: dict[str, str] = {}

    @property
    def t_label(self) -> str:
        return f'time [{self.unit}]'

    def t(self, ns) -> np.ndarray:
        return np.asarray(ns, float) * 1e-9 / self.scale

    def topic_id(self, topic: str) -> str:
        if topic not in self._ids:
            base = 'topic-' + slug(topic)
            used = set(self._ids.values())
            tid, k = base, 2
            while tid in used:
                tid, k = f'{base}-{k}', k + 1
            self._ids[topic] = tid
        return self._ids[topic]


def _metrics_section(sec: Section, bag: Bag, scenario: str | None, crafts: list) -> None:
    from orbit_gnc.analysis.bag_metrics import bag_metrics_by_spacecraft
    from orbit_gnc.analysis.series import label
    if not crafts:
        sec.add(para('No spacecraft state topic (…/orbit/relative_state): no metrics.'))
        return
    try:
        per = bag_metrics_by_spacecraft(bag, scenario)
    except BagError as exc:
        sec.add(Html(f'<p class="note">No bag metrics: {esc(exc)}</p>'))
        return
    except Exception as exc:  # noqa: BLE001 - the rest of the report stands without the metrics
        sec.add(Html(f'<p class="note">No bag metrics: the metric set failed on this bag '
                     f'({esc(type(exc).__name__)}: {esc(exc)})</p>'))
        return
    keys: list[str] = []
    for m in per.values():
        keys += [k for k in m if k not in keys]
    sec.add(Table(['metric'] + [label(n) for n in per],
                  [[header(k)] + [fmt_value(k, m.get(k)) for m in per.values()] for k in keys],
                  caption='orbit_gnc.analysis.bag_metrics: the metric set of the experiment, '
                          'from the recorded samples (commands saturated as the plant applies them).',
                  cls='metrics'))


def _spacecraft_plots(ctx: _Ctx, sec: Section, name: str, s, info: dict) -> None:
    state_td = ctx.topics.get(f'/{name}/orbit/relative_state' if name else '/orbit/relative_state')
    frame = state_td.frame if state_td else ''
    axes = list(AXES.get(frame, XYZ))
    tl = ctx.t_label
    t = ctx.t(np.asarray(s.state_t_s) * 1e9)
    pos, vel = s.state_x[:, :3], s.state_x[:, 3:6]
    link = 'sim'

    fig = Figure('relative position per axis', tl, f'position [m] ({frame or "frame?"})', link=link)
    fig.axes(axes, t, pos, 'm')
    cap = []
    if info['radius_m'] and info['mission'] != 'geo':
        fig.limits(f'{info["radius_name"]} ±{fmt_number(info["radius_m"])} m', info['radius_m'], 'm')
        cap.append(f'dashed: ±{fmt_number(info["radius_m"])} m ({info["radius_name"]}).')
    lo = info['output_min_m']
    if lo is not None and all(v is not None for v in lo) and np.allclose(lo, lo[0]):
        fig.hline(f'MPC lower output bound {fmt_number(lo[0])} m', lo[0], 'm', dash='dot')
        cap.append(f'dotted: the MPC lower output bound {fmt_number(lo[0])} m on every axis (eq 17).')
    fig.caption = ' '.join(cap)
    sec.add(fig)

    rng = np.linalg.norm(pos, axis=1)
    fig = Figure('|Δr|, distance to the reference (log scale)', tl, '|Δr| [m]', log_y=True, link=link)
    fig.line('|Δr|', t, np.where(rng > 0, rng, np.nan), 'm', colour=PALETTE[0])
    if info['radius_m']:
        fig.hline(f'{info["radius_name"]} {fmt_number(info["radius_m"])} m', info['radius_m'], 'm')
        fig.caption = f'dashed: the {info["radius_name"]} {fmt_number(info["radius_m"])} m.'
    sec.add(fig)

    sec.add(Figure('relative velocity per axis', tl, f'velocity [m/s] ({frame or "frame?"})', link=link)
            .axes(axes, t, vel, 'm/s'))

    tu = ctx.t(np.asarray(s.t_s) * 1e9)
    thrust_td = ctx.topics.get(f'/{name}/orbit/thrust_cmd' if name else '/orbit/thrust_cmd')
    tframe = thrust_td.frame if thrust_td else frame
    fig = Figure('commanded thrust per axis', tl, f'force [N] ({tframe or "frame?"})',
                 link=link)
    fig.axes(list(AXES.get(tframe, XYZ)), tu, s.u_hill_N, 'N', step=True)
    fig.caption = 'held over each step; ' + _limit_lines(fig, info['thrust_max_N'], 'N', 'thrust')
    sec.add(fig)

    if info['mass_kg']:
        t_s, u = np.asarray(s.t_s, float), np.asarray(s.u_hill_N, float)
        if len(t_s) > 1 and s.state_t_s[-1] == t_s[-1]:
            t_s, u = t_s[:-1], u[:-1]     # the final state's answer is never applied (as the metrics)
        if len(t_s):
            dt_last = info['dt_s'] or (t_s[-1] - t_s[-2] if len(t_s) > 1 else 0.0)
            dt = np.diff(np.append(t_s, t_s[-1] + dt_last))
            if info['mission'] == 'geo':
                lim = info['thrust_max_N']
                ua = u if lim is None else np.clip(u, -np.asarray(lim, float), np.asarray(lim, float))
                dv = np.linalg.norm(ua, axis=1) * dt / info['mass_kg']
                how = '∫|F|/m dt (as the GEO metrics)'
            else:
                from orbit_gnc_core.saturation import saturate_thrust
                ua = saturate_thrust(u, info['thrust_max_N']) if info['thrust_max_N'] is not None else u
                dv = np.sum(np.abs(ua), axis=1) * dt / info['mass_kg']
                how = 'Σ over axes of ∫|F_i|/m dt, the force applied (as the LEO metrics)'
            tc = ctx.t(np.append(t_s[0], t_s + dt) * 1e9)
            fig = Figure('cumulative Δv', tl, 'Δv [m/s]', link=link,
                         caption=f'{how}; mass {fmt_number(info["mass_kg"])} kg; total '
                                 f'{fmt_number(float(np.sum(dv)))} m/s.')
            fig.line('Δv', tc, np.append(0.0, np.cumsum(dv)), 'm/s', colour=PALETTE[3])
            sec.add(fig)


def _attitude_plots(ctx: _Ctx, sec: Section, name: str, info: dict) -> None:
    """Attitude w.r.t. the orbital frame R, body rate and torque, where an attitude is recorded."""
    from orbit_gnc_core.attitude.dynamics import orbital_frame_dcm
    from orbit_gnc_core.attitude.quaternion import (
        EulerSingularityWarning, dcm_from_quat, euler321_from_quat, principal_angle_rad, quat_from_dcm,
    )
    pre_ = f'/{name}/orbit/' if name else '/orbit/'
    att, eci, tq = (ctx.topics.get(pre_ + k) for k in ('attitude', 'chaser_eci', 'torque_cmd'))
    tl, link = ctx.t_label, 'sim'
    if att is not None and att.rows:
        qp = [f'pose.pose.orientation.{a}' for a in 'xyzw']
        wp = [f'twist.twist.angular.{a}' for a in XYZ]
        k_att, q_w = att.columns(qp + wp)
        q, w = q_w[:, :4], q_w[:, 4:]
        if np.allclose(q, q[0]) and np.allclose(w, 0.0):
            sec.add(para(f'{pre_}attitude is constant (q = {", ".join(fmt_number(v) for v in q[0])}, '
                         'zero rate): no attitude model in this run; not drawn.'))
        else:
            if eci is not None and eci.rows:
                rp = [f'pose.pose.position.{a}' for a in XYZ] + [f'twist.twist.linear.{a}' for a in XYZ]
                k_eci, rv = eci.columns(rp)
                common, ia, ie = np.intersect1d(k_att, k_eci, return_indices=True)
                c_ri = orbital_frame_dcm(rv[ie, :3], rv[ie, 3:])
                a_br = dcm_from_quat(q[ia]) @ np.swapaxes(c_ri, -1, -2)
                q_br = quat_from_dcm(a_br)
                with warnings.catch_warnings():
                    warnings.simplefilter('ignore', EulerSingularityWarning)
                    eul = np.degrees(euler321_from_quat(q_br))
                tt = ctx.t(common)
                sec.add(Figure('attitude w.r.t. orbital frame R, 3-2-1 angles', tl,
                               'angle [deg]', link=link,
                               caption='eq 28: body w.r.t. R (x along-track, y -orbit normal, z nadir of the '
                                       "chaser's orbit, from its ECI state); near |θ| = 90 deg φ and ψ "
                                       'are ill-conditioned.')
                        .axes(['φ (roll)', 'θ (pitch)', 'ψ (yaw)'], tt, eul, 'deg'))
                alpha = np.degrees(principal_angle_rad(q_br))
                fig = Figure('attitude error: principal angle to R', tl, 'angle [deg]',
                             log_y=True, link=link, caption='rotation angle α of body w.r.t. R (eq 7), '
                                                            'log scale.')
                fig.line('α', tt, np.where(alpha > 0, alpha, np.nan), 'deg', colour=PALETTE[3])
                if info['settle_angle_deg']:
                    fig.hline(f'settle angle {fmt_number(info["settle_angle_deg"])} deg',
                              info['settle_angle_deg'], 'deg')
                    fig.caption += f' dashed: settled below {fmt_number(info["settle_angle_deg"])} deg.'
                sec.add(fig)
            else:
                sec.add(Figure('attitude quaternion (body from ECI)', tl, 'quaternion [-]', link=link)
                        .axes(['q_x', 'q_y', 'q_z', 'q_w'], ctx.t(k_att), q, ''))
            sec.add(Figure('body rate ω_BI (body axes)', tl, 'rate [deg/s]', link=link)
                    .axes(list(AXES['body']), ctx.t(k_att), np.degrees(w), 'deg/s'))
    if tq is not None and tq.rows:
        k, v = tq.columns([f'wrench.torque.{a}' for a in XYZ])
        fig = Figure('commanded torque per axis', tl,
                     f'torque [N m] ({tq.frame or "frame?"})', link=link)
        fig.axes(list(AXES.get(tq.frame, XYZ)), ctx.t(k), v, 'N m', step=True)
        fig.caption = 'held over each step; ' + _limit_lines(fig, info['torque_max_N_m'], 'N m', 'torque')
        sec.add(fig)


def _formation_section(ctx: _Ctx, series: dict, members: dict) -> Section:
    from orbit_gnc.analysis.series import label
    sec = Section('formation', 'All spacecraft together')
    tl = ctx.t_label
    fig = Figure('|Δr| of every spacecraft (log scale)', tl, '|Δr| [m]', log_y=True, link='sim')
    for i, (name, s) in enumerate(series.items()):
        rng = np.linalg.norm(s.state_x[:, :3], axis=1)
        fig.line(label(name), ctx.t(np.asarray(s.state_t_s) * 1e9), np.where(rng > 0, rng, np.nan), 'm',
                 colour=PALETTE[i % len(PALETTE)])
    radius = {_member_info(m)['radius_m'] for m in members.values()} - {None}
    if len(radius) == 1:
        r = radius.pop()
        fig.hline(f'settle radius {fmt_number(r)} m', r, 'm')
    sec.add(fig)
    fig = Figure('|F| commanded, every spacecraft', tl, '|F| [N]', link='sim',
                 caption='as each controller asked; the plant applies at most its per-axis limit '
                         '(see each spacecraft).')
    for i, (name, s) in enumerate(series.items()):
        fig.line(label(name), ctx.t(np.asarray(s.t_s) * 1e9), np.linalg.norm(s.u_hill_N, axis=1), 'N',
                 step=True, colour=PALETTE[i % len(PALETTE)])
    sec.add(fig)
    return sec


def _topic_section(ctx: _Ctx, td: TopicData) -> Section:
    sec = Section(ctx.topic_id(td.topic), td.topic)
    facts = [f'{td.type_name}', f'{td.count:,} messages']
    if td.frame:
        facts.append(f'frame {td.frame}' + (f' → {td.child_frame}' if td.child_frame else ''))
    if td.duplicates:
        facts.append(f'{td.duplicates} resent stamps (the last message of each kept)')
    sec.add(Html(f'<p class="note">{esc("; ".join(facts))}</p>'))
    if td.error:
        return sec.add(Html(f'<p class="note">not decoded: {esc(td.error)}</p>'))
    if td.type_name == 'rcl_interfaces/msg/Log':
        return sec.add(_rows_table(['recording time', 'level', 'node', 'message'], td.table))
    if td.type_name == 'rcl_interfaces/msg/ParameterEvent':
        return sec.add(_rows_table(['recording time', 'node', 'parameters'], td.table))
    if td.type_name == 'diagnostic_msgs/msg/DiagnosticArray':
        return _diagnostics(ctx, sec, td)
    if td.type_name == 'rosgraph_msgs/msg/Clock':
        k, v = td.columns(['clock'])
        if len(k):
            rec = np.asarray(k, float) * 1e-9
            fig = Figure('simulated time against recording time', 'recording time [s]', 'clock [s]')
            fig.line('/clock', rec, v[:, 0], 's', colour=PALETTE[0])
            span = rec[-1] - rec[0]
            if span > 0:
                fig.caption = (f'slope = real-time factor: {fmt_number((v[-1, 0] - v[0, 0]) / span)} '
                               'simulated seconds per second over the recording.')
            sec.add(fig)
        return sec
    groups = GROUPS.get(td.type_name) or _generic_groups(td)
    if not td.rows:
        return sec.add(para('no message.'))
    constant = []
    for title, quantity, unit, which, paths in groups:
        k, v = td.columns(paths)
        if np.all(np.isnan(v)):
            continue
        if np.all(np.nan_to_num(v) == np.nan_to_num(v[0])):
            constant.append(f'{title} = ({", ".join(fmt_number(float(x)) for x in v[0])})'
                            + (f' {unit}' if unit != '-' else ''))
            continue
        x, xl = (ctx.t(k), ctx.t_label) if td.stamped else (np.asarray(k, float) * 1e-9,
                                                             'recording time [s]')
        frame = td.child_frame if which == 'child' else td.frame
        ylabel = f'{quantity} [{unit}]' + (f' ({frame})' if frame and which != 'quat' else '')
        names = _axis_names(td, which, len(paths)) if which in ('frame', 'child', 'quat') else \
            [p.split('.')[-1] for p in paths]
        fig = Figure(f'{td.topic}: {title}', xl, ylabel, link='sim' if td.stamped else None)
        fig.axes(names, x, v, '' if unit == '-' else unit, step=td.type_name.endswith('WrenchStamped'))
        sec.add(fig)
    if constant:
        sec.add(Html(f'<p class="note">constant over the run (not drawn): {esc("; ".join(constant))}</p>'))
    return sec


def _generic_groups(td: TopicData) -> list:
    """Numeric fields of an unknown type, grouped by parent path; unit unknown."""
    sample = next(iter(td.rows.values()), {})
    groups: dict[str, list] = {}
    for p, v in sample.items():
        if p.startswith('header.') or isinstance(v, str) or not isinstance(v, (int, float)):
            continue
        groups.setdefault(p.rsplit('.', 1)[0] if '.' in p else p, []).append(p)
    return [(g, g, 'as recorded', 'fields', ps[:12]) for g, ps in groups.items()]


def _rows_table(headers: list, rows: list) -> Table:
    shown = rows[:MAX_TABLE_ROWS]
    cells = [[f'+{fmt_value("t_s", r[0] * 1e-9)}', *[str(c) for c in r[1:]]] for r in shown]
    cap = f'{len(rows):,} messages' + (f' (first {MAX_TABLE_ROWS} shown)' if len(rows) > len(shown) else '')
    return Table(headers, cells, caption=cap)


def _diag_unit(key: str) -> str:
    from orbit_gnc.report.units import split_key
    return split_key(key)[1] or 'count'


def _diagnostics(ctx: _Ctx, sec: Section, td: TopicData) -> Section:
    by_name: dict[str, list] = {}
    for rel_ns, statuses in td.diag:
        for level, name, message, values in statuses:
            by_name.setdefault(name, []).append((rel_ns, level, message, values))
    if not by_name:
        return sec.add(para('no status.'))
    for name, samples in sorted(by_name.items()):
        last = samples[-1]
        level = DIAG_LEVELS.get(last[1], '?')
        sec.add(Table(['key', 'last value'],
                      [['level', f'{last[1]} ({level})'],
                       ['message', last[2]]] + [[k, v] for k, v in last[3].items()],
                      caption=f'{name}: last of {len(samples)} statuses'))
        series: dict[str, dict] = {}
        for rel_ns, level, _, values in samples:
            series.setdefault('level', {})[rel_ns] = float(level)
            for k, v in values.items():
                parts = v.split()
                try:
                    nums = [float(p) for p in parts]
                except ValueError:
                    continue
                if not nums:
                    continue
                for i, x in enumerate(nums):
                    series.setdefault(k if len(nums) == 1 else f'{k}[{i}]', {})[rel_ns] = x
        if len(samples) < 2:
            continue
        by_unit: dict[str, list] = {}
        for k in series:
            by_unit.setdefault(_diag_unit(k.split('[')[0]) if k != 'level' else 'level', []).append(k)
        for unit, keys in by_unit.items():
            fig = Figure(f'{name}: {"status level" if unit == "level" else "values in " + unit}',
                         'recording time [s]',
                         'level [0 OK, 1 WARN, 2 ERROR, 3 STALE]' if unit == 'level' else f'value [{unit}]')
            for i, k in enumerate(keys):
                pts = sorted(series[k].items())
                fig.line(k, np.array([p[0] for p in pts]) * 1e-9, [p[1] for p in pts],
                         '' if unit in ('level', 'count') else unit, step=True,
                         colour=PALETTE[i % len(PALETTE)])
            fig.caption = 'published on wall time (not the simulated clock).'
            sec.add(fig)
    return sec
