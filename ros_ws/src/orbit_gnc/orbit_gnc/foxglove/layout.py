"""The Foxglove layouts shipped with the package: plots of the states and commands, and the scene.

A layout is the JSON the Foxglove app imports (*Layouts > Import from file*):
``configById`` (one config per panel) and ``layout`` (the split tree). Three are
shipped, written by :func:`build` (``python -m orbit_gnc.foxglove.layout``
regenerates them; ``test/test_foxglove.py`` checks the files equal it):

- ``layout.json``: one spacecraft in a ``hill`` frame (``leo_mpc``, ``leo_lqr``);
- ``layout_geo.json``: one spacecraft in ``lvlh``, with attitude and torque (``geo_approach``);
- ``layout_formation.json``: ``sat1`` ... ``sat4`` in ``hill`` (``leo_formation``), one plot tab each.

Panels: a 3-D view that follows the relative frame (the chaser trails, markers,
thrust arrows and body axes of ``/foxglove/scene/chaser``), a 3-D view in ``eci``
(Earth and the reference orbit of ``/foxglove/scene/earth``), plots of the relative
position, velocity and thrust per axis on the header stamp (simulated time), and the
raw ``/diagnostics``.
"""
from __future__ import annotations

import json
from pathlib import Path

from orbit_gnc.foxglove.server import CHASER_TOPIC, EARTH_TOPIC, TF_TOPIC

HERE = Path(__file__).resolve().parent
FILES = {'leo': 'layout.json', 'geo': 'layout_geo.json', 'formation': 'layout_formation.json'}
AXES = ('x', 'y', 'z')
COLORS = ('#e5484d', '#30a46c', '#3e63dd', '#f5a524')


def path_of(kind: str) -> Path:
    return HERE / FILES[kind]


def kind_for(sc: dict) -> str:
    """Which shipped layout fits a scenario: formation, the GEO one, or the default."""
    if sc.get('formation'):
        return 'formation'
    return 'geo' if sc.get('mission') == 'geo' else 'leo'


def _topic(ns: str, signal: str) -> str:
    return f'/{ns}/orbit/{signal}' if ns else f'/orbit/{signal}'


def _plot(title: str, series: list[tuple[str, str]]) -> dict:
    return {'paths': [{'value': value, 'label': label, 'enabled': True,
                       'timestampMethod': 'headerStamp', 'color': COLORS[i % len(COLORS)]}
                      for i, (value, label) in enumerate(series)],
            'foxglovePanelTitle': title, 'showLegend': True, 'legendDisplay': 'floating',
            'showXAxisLabels': True, 'showYAxisLabels': True, 'isSynced': True,
            'xAxisVal': 'timestamp'}


def _plots(ns: str, frame: str, attitude: bool) -> dict:
    """{panel id: config} of one spacecraft's plots."""
    tag = ns or 'chaser'
    rel, thrust = _topic(ns, 'relative_state'), _topic(ns, 'thrust_cmd')
    out = {
        f'Plot!{tag}_position': _plot(f'{tag}: relative position [m] ({frame})',
                                      [(f'{rel}.pose.pose.position.{a}', a) for a in AXES]),
        f'Plot!{tag}_velocity': _plot(f'{tag}: relative velocity [m/s] ({frame})',
                                      [(f'{rel}.twist.twist.linear.{a}', a) for a in AXES]),
        f'Plot!{tag}_thrust': _plot(f'{tag}: thrust command [N] ({frame})',
                                    [(f'{thrust}.wrench.force.{a}', a) for a in AXES]),
    }
    if attitude:
        att, torque = _topic(ns, 'attitude'), _topic(ns, 'torque_cmd')
        out[f'Plot!{tag}_attitude'] = _plot(
            f'{tag}: attitude quaternion (body in eci)',
            [(f'{att}.pose.pose.orientation.{a}', a) for a in ('x', 'y', 'z', 'w')])
        out[f'Plot!{tag}_rate'] = _plot(f'{tag}: body rate [rad/s] (body)',
                                        [(f'{att}.twist.twist.angular.{a}', a) for a in AXES])
        out[f'Plot!{tag}_torque'] = _plot(f'{tag}: torque command [N m] (body)',
                                          [(f'{torque}.wrench.torque.{a}', a) for a in AXES])
    return out


def _split(ids: list, direction: str):
    """Nested two-way splits giving each of ``ids`` an equal share."""
    if len(ids) == 1:
        return ids[0]
    return {'first': ids[0], 'second': _split(ids[1:], direction), 'direction': direction,
            'splitPercentage': 100.0 / len(ids)}


def _three_d(follow: str, mode: str, distance_m: float, near_m: float, far_m: float,
             topics: list[str], title: str) -> dict:
    return {
        'foxglovePanelTitle': title,
        'followTf': follow, 'followMode': mode,
        'cameraState': {'distance': distance_m, 'perspective': True, 'phi': 60.0,
                        'thetaOffset': 45.0, 'targetOffset': [0.0, 0.0, 0.0],
                        'target': [0.0, 0.0, 0.0], 'targetOrientation': [0.0, 0.0, 0.0, 1.0],
                        'fovy': 45.0, 'near': near_m, 'far': far_m},
        'scene': {'backgroundColor': '#0b0d12', 'enableStats': False,
                  'transforms': {'showLabel': True, 'axisScale': 1.0, 'lineWidth': 1.0}},
        'transforms': {},
        'topics': {t: {'visible': True} for t in topics},
        'layers': {},
        'publish': {'type': 'point'},
    }


def build(kind: str, members: tuple[str, ...] | None = None) -> dict:
    """The layout ``kind`` ('leo', 'geo' or 'formation'; ``members`` for a formation)."""
    frame = 'lvlh' if kind == 'geo' else 'hill'
    attitude = kind == 'geo'
    if members is None:
        members = ('sat1', 'sat2', 'sat3', 'sat4') if kind == 'formation' else ('',)
    config = {
        '3D!relative': _three_d(frame, 'follow-pose', 4000.0, 0.01, 1.0e8, [CHASER_TOPIC, TF_TOPIC],
                                f'relative motion ({frame}: x radial, y along-track, z normal)'),
        '3D!eci': _three_d('eci', 'follow-none', 4.0e7, 1000.0, 1.0e9,
                           [EARTH_TOPIC, CHASER_TOPIC, TF_TOPIC], 'Earth and reference orbit (eci)'),
        'RawMessages!diagnostics': {'topicPath': '/diagnostics', 'expansion': 'all',
                                    'foxglovePanelTitle': 'diagnostics'},
    }
    scenes = _split(['3D!relative', '3D!eci'], 'column')
    if len(members) == 1:
        plots = _plots(members[0], frame, attitude)
        config.update(plots)
        right = _split(list(plots) + ['RawMessages!diagnostics'], 'column')
    else:
        tabs = []
        for ns in members:
            plots = _plots(ns, frame, attitude)
            config.update(plots)
            tabs.append({'title': ns, 'layout': _split(list(plots), 'column')})
        config['Tab!members'] = {'activeTabIdx': 0, 'tabs': tabs}
        right = {'first': 'Tab!members', 'second': 'RawMessages!diagnostics',
                 'direction': 'column', 'splitPercentage': 80.0}
    return {'configById': config, 'globalVariables': {}, 'userNodes': {},
            'playbackConfig': {'speed': 1.0},
            'layout': {'first': scenes, 'second': right, 'direction': 'row',
                       'splitPercentage': 55.0}}


def text(kind: str) -> str:
    return json.dumps(build(kind), indent=2) + '\n'


def write_all() -> list[Path]:
    """(Re)write the shipped layout files."""
    out = []
    for kind in FILES:
        path = path_of(kind)
        path.write_text(text(kind), encoding='utf-8')
        out.append(path)
    return out


if __name__ == '__main__':  # pragma: no cover
    for p in write_all():
        print(p)
