"""Time series of the LEO contract topics, extracted from a bag, per spacecraft.

``/orbit/relative_state`` (nav_msgs/Odometry, Hill frame) gives the state
samples x_hill = [dx, dy, dz, dvx, dvy, dvz] [m, m/s] at header stamps t_k;
``/orbit/thrust_cmd`` (geometry_msgs/WrenchStamped) gives the force [N]
answering the state stamped t_k. Lockstep resends can repeat a stamp, so
each stream keeps the last message per stamp.

A single-spacecraft run records those topics as they are; a formation run
records them once per spacecraft under its namespace
(``/sat1/orbit/relative_state``, ``/sat1/orbit/thrust_cmd``, ...). Every topic
matching ``^(/<ns>)?/orbit/relative_state$`` is one spacecraft, named by its
namespace without the leading slash (``''`` for the plain topic, shown as
``chaser``); its commands are ``<ns>/orbit/thrust_cmd``.

What is read depends on the mission (the scenario's ``mission:`` key, see
:func:`bag_missions`): a LEO spacecraft gives a :class:`LeoSeries` (the state and
thrust pairs above, :func:`extract_all_series`), a GEO spacecraft a
:class:`GeoSeries` (:func:`extract_geo_series`): also ``<ns>/orbit/reference_eci``
(the target's ECI orbit, the LVLH origin), ``<ns>/orbit/attitude`` (q body from ECI,
body rate) and ``<ns>/orbit/torque_cmd``. :func:`extract_series` picks per spacecraft.
"""
from __future__ import annotations

import re
from dataclasses import dataclass

import numpy as np

from orbit_gnc.bag.io.bag_reader import Bag
from orbit_gnc.bag.io.decode import decode
from orbit_gnc.bag.io.errors import BagError

# A single spacecraft's topics; a formation member's are ``/<ns>`` + these.
STATE_TOPIC = '/orbit/relative_state'
THRUST_TOPIC = '/orbit/thrust_cmd'
# GEO (mission geo) adds these.
REFERENCE_TOPIC = '/orbit/reference_eci'
ATTITUDE_TOPIC = '/orbit/attitude'
TORQUE_TOPIC = '/orbit/torque_cmd'
# ``<ns>`` may be nested (``/team/sat1``); each part a ROS name token.
_STATE_RE = re.compile(r'^(?P<ns>(?:/[A-Za-z_][A-Za-z0-9_]*)*)' + re.escape(STATE_TOPIC) + '$')


def _stamp_ns(header) -> int:
    return int(header.stamp.sec) * 1_000_000_000 + int(header.stamp.nanosec)


@dataclass
class LeoSeries:
    """Paired samples at the control instants.

    Attributes
    ----------
    t_s : (N,) ndarray
        Sample times [s] (header stamps of the state).
    x_hill : (N, 6) ndarray
        Relative state in the Hill frame [m, m/s].
    u_hill_N : (N, 3) ndarray
        Commanded thrust answering each state, Hill axes [N].
    state_t_s, state_x : ndarray
        Every distinct state sample (including a final one with no command).
    """

    t_s: np.ndarray
    x_hill: np.ndarray
    u_hill_N: np.ndarray
    state_t_s: np.ndarray
    state_x: np.ndarray

    mission = 'leo'


@dataclass(frozen=True)
class Spacecraft:
    """One spacecraft of a bag: its name and its two topics."""

    name: str
    state_topic: str
    thrust_topic: str

    def topic(self, contract_topic: str) -> str:
        """This spacecraft's name of a contract topic (``/orbit/attitude`` -> ``/sat1/orbit/attitude``)."""
        return self.state_topic[:-len(STATE_TOPIC)] + contract_topic


def label(name: str) -> str:
    """A spacecraft's name for tables, folders and file names (``chaser`` for ``''``)."""
    return name or 'chaser'


def spacecraft_of(bag: Bag) -> list[Spacecraft]:
    """Every spacecraft recorded in ``bag``, sorted by name (``''`` first).

    Raises
    ------
    BagError
        If no topic is a ``relative_state`` topic.
    """
    found = []
    for topic in bag.topics:
        match = _STATE_RE.match(topic)
        if match:
            ns = match.group('ns')
            found.append(Spacecraft(ns.lstrip('/'), topic, ns + THRUST_TOPIC))
    if not found:
        raise BagError(f'{bag.path}: no {STATE_TOPIC} topic in the bag')
    return sorted(found, key=lambda s: s.name)


def extract_all_series(bag: Bag, names: set[str] | None = None) -> dict[str, LeoSeries]:
    """Read the bag once; return spacecraft name -> its paired samples.

    Parameters
    ----------
    names : set of str, optional
        Only these spacecraft (default: all).

    Raises
    ------
    BagError
        If the bag lacks a state topic, or a spacecraft has no command that
        answers one of its states.
    """
    crafts = [c for c in spacecraft_of(bag) if names is None or c.name in names]
    states = {c.state_topic: {} for c in crafts}
    thrusts = {c.thrust_topic: {} for c in crafts}
    for m in bag.messages(set(states) | set(thrusts)):
        msg = decode(m.data, m.type_name)
        if m.topic in states:
            p, v = msg.pose.pose.position, msg.twist.twist.linear
            states[m.topic][_stamp_ns(msg.header)] = [p.x, p.y, p.z, v.x, v.y, v.z]
        else:
            f = msg.wrench.force
            thrusts[m.topic][_stamp_ns(msg.header)] = [f.x, f.y, f.z]
    return {c.name: _pair(bag, c, states[c.state_topic], thrusts[c.thrust_topic])
            for c in crafts}


def _pair(bag: Bag, craft: Spacecraft, states: dict, thrusts: dict) -> LeoSeries:
    st = sorted(states)
    paired = [k for k in st if k in thrusts]
    if not paired:
        raise BagError(f'{bag.path}: no {craft.thrust_topic} message answers a state stamp')
    return LeoSeries(
        t_s=np.array(paired, dtype=float) * 1e-9,
        x_hill=np.array([states[k] for k in paired], dtype=float),
        u_hill_N=np.array([thrusts[k] for k in paired], dtype=float),
        state_t_s=np.array(st, dtype=float) * 1e-9,
        state_x=np.array([states[k] for k in st], dtype=float))


def extract_leo_series(bag: Bag, spacecraft: str | None = None) -> LeoSeries:
    """The paired samples of one spacecraft (the only one when ``spacecraft`` is None).

    Raises
    ------
    BagError
        As :func:`extract_all_series`; also if ``spacecraft`` is None and the
        bag holds several, or names one it does not hold.
    """
    crafts = [c.name for c in spacecraft_of(bag)]
    if spacecraft is None:
        if len(crafts) > 1:
            raise BagError(f'{bag.path}: {len(crafts)} spacecraft recorded '
                           f'({", ".join(crafts)}): name one')
        spacecraft = crafts[0]
    if spacecraft not in crafts:
        raise BagError(f'{bag.path}: no spacecraft {spacecraft!r} (recorded: '
                       f'{", ".join(repr(c) for c in crafts)})')
    return extract_all_series(bag, {spacecraft})[spacecraft]


@dataclass
class GeoSeries:
    """A GEO spacecraft's samples at the state stamps t_0..t_N (``mission: geo``).

    Every array has one row per distinct stamp of ``relative_state`` (the plant's
    states, the final one included); a topic with no message at a stamp gives NaN
    there. The command rows answer the state of their stamp and are held over
    [t_k, t_k+1); the final state's answer is never applied.

    Attributes
    ----------
    t_s : (N+1,) ndarray
        State stamps [s] (simulated time).
    rho_m, rho_dot_m_s : (N+1, 3) ndarray
        Chaser relative to the target, target LVLH axes (x radial, y along-track,
        z orbit normal) [m], and its rate seen in that rotating frame [m/s].
    r_target_eci_m, v_target_eci_m_s : (N+1, 3) ndarray
        The target's (LVLH origin's) ECI position [m] and velocity [m/s].
    q_xyzw : (N+1, 4) ndarray
        Chaser attitude, q body from ECI, scalar last.
    omega_body_rad_s : (N+1, 3) ndarray
        Body rate w.r.t. inertial space, body axes [rad/s].
    force_N : (N+1, 3) ndarray
        Commanded force, target LVLH axes [N] (``thrust_cmd``; NaN: none recorded).
    torque_Nm : (N+1, 3) ndarray
        Commanded torque, body axes [N m] (``torque_cmd``; NaN: none recorded).
    """

    t_s: np.ndarray
    rho_m: np.ndarray
    rho_dot_m_s: np.ndarray
    r_target_eci_m: np.ndarray
    v_target_eci_m_s: np.ndarray
    q_xyzw: np.ndarray
    omega_body_rad_s: np.ndarray
    force_N: np.ndarray
    torque_Nm: np.ndarray

    mission = 'geo'

    @property
    def range_m(self) -> np.ndarray:
        """|rho| [m] at each state stamp."""
        return np.linalg.norm(self.rho_m, axis=1)


def _rows(samples: dict, stamps: list, width: int) -> np.ndarray:
    nan = [float('nan')] * width
    return np.array([samples.get(k, nan) for k in stamps], dtype=float).reshape(len(stamps), width)


def extract_geo_series(bag: Bag, names: set[str] | None = None) -> dict[str, GeoSeries]:
    """Read the bag once; return spacecraft name -> its :class:`GeoSeries`.

    Raises
    ------
    BagError
        If the bag lacks a state topic, or a spacecraft has no ``reference_eci``
        or ``attitude`` message (not a GEO recording).
    """
    crafts = [c for c in spacecraft_of(bag) if names is None or c.name in names]
    odometry = {c.topic(t): {} for c in crafts for t in (STATE_TOPIC, REFERENCE_TOPIC, ATTITUDE_TOPIC)}
    wrench = {c.topic(t): {} for c in crafts for t in (THRUST_TOPIC, TORQUE_TOPIC)}
    for m in bag.messages(set(odometry) | set(wrench)):
        msg = decode(m.data, m.type_name)
        k = _stamp_ns(msg.header)
        if m.topic in odometry:
            if m.topic.endswith(ATTITUDE_TOPIC):
                q, w = msg.pose.pose.orientation, msg.twist.twist.angular
                odometry[m.topic][k] = [q.x, q.y, q.z, q.w, w.x, w.y, w.z]
            else:
                p, v = msg.pose.pose.position, msg.twist.twist.linear
                odometry[m.topic][k] = [p.x, p.y, p.z, v.x, v.y, v.z]
        elif m.topic.endswith(TORQUE_TOPIC):
            t = msg.wrench.torque
            wrench[m.topic][k] = [t.x, t.y, t.z]
        else:
            f = msg.wrench.force
            wrench[m.topic][k] = [f.x, f.y, f.z]
    out = {}
    for c in crafts:
        st = sorted(odometry[c.state_topic])
        for t in (REFERENCE_TOPIC, ATTITUDE_TOPIC):
            if not odometry[c.topic(t)]:
                raise BagError(f'{bag.path}: no {c.topic(t)} message: not a GEO recording')
        x, ref = _rows(odometry[c.state_topic], st, 6), _rows(odometry[c.topic(REFERENCE_TOPIC)], st, 6)
        att = _rows(odometry[c.topic(ATTITUDE_TOPIC)], st, 7)
        out[c.name] = GeoSeries(
            t_s=np.array(st, dtype=float) / 1e9, rho_m=x[:, :3], rho_dot_m_s=x[:, 3:],
            r_target_eci_m=ref[:, :3], v_target_eci_m_s=ref[:, 3:], q_xyzw=att[:, :4],
            omega_body_rad_s=att[:, 4:], force_N=_rows(wrench[c.thrust_topic], st, 3),
            torque_Nm=_rows(wrench[c.topic(TORQUE_TOPIC)], st, 3))
    return out


def bag_missions(bag: Bag, members: dict[str, dict] | None = None) -> dict[str, str]:
    """Spacecraft name -> its mission (``leo`` or ``geo``).

    Parameters
    ----------
    members : dict, optional
        Spacecraft name -> its (member) scenario
        (:func:`orbit_gnc.analysis.bag_metrics.member_scenarios`): the mission is the
        scenario's ``mission:`` key. Without one (a bag with no stored scenario), a
        spacecraft that recorded ``attitude`` and ``reference_eci`` is ``geo``, else ``leo``.
    """
    out = {}
    for c in spacecraft_of(bag):
        sc = (members or {}).get(c.name)
        if sc and sc.get('mission'):
            out[c.name] = str(sc['mission'])
        else:
            geo = all(c.topic(t) in bag.topics for t in (ATTITUDE_TOPIC, REFERENCE_TOPIC))
            out[c.name] = 'geo' if geo else 'leo'
    return out


def extract_series(bag: Bag, missions: dict[str, str] | None = None) -> dict[str, LeoSeries | GeoSeries]:
    """Spacecraft name -> its samples, a :class:`LeoSeries` or a :class:`GeoSeries` by mission.

    Parameters
    ----------
    missions : dict, optional
        Spacecraft name -> mission (:func:`bag_missions`; default: from the topics).

    Raises
    ------
    BagError
        As :func:`extract_all_series` and :func:`extract_geo_series`, or a mission
        with no series here.
    """
    missions = missions or bag_missions(bag)
    unknown = sorted({m for m in missions.values()} - {'leo', 'geo'})
    if unknown:
        raise BagError(f'{bag.path}: no bag series for mission {", ".join(unknown)} (known: leo, geo)')
    geo = {n for n, m in missions.items() if m == 'geo'}
    leo = set(missions) - geo
    out: dict = {}
    if leo:
        out.update(extract_all_series(bag, leo))
    if geo:
        out.update(extract_geo_series(bag, geo))
    return {c.name: out[c.name] for c in spacecraft_of(bag) if c.name in out}
