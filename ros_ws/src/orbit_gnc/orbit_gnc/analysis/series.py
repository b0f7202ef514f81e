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


@dataclass(frozen=True)
class Spacecraft:
    """One spacecraft of a bag: its name and its two topics."""

    name: str
    state_topic: str
    thrust_topic: str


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
