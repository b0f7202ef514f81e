"""Time series of the LEO contract topics, extracted from a bag.

``/orbit/relative_state`` (nav_msgs/Odometry, Hill frame) gives the state
samples x_hill = [dx, dy, dz, dvx, dvy, dvz] [m, m/s] at header stamps t_k;
``/orbit/thrust_cmd`` (geometry_msgs/WrenchStamped) gives the force [N]
answering the state stamped t_k. Lockstep resends can repeat a stamp, so
each stream keeps the last message per stamp.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from orbit_gnc.bag.bag_reader import Bag
from orbit_gnc.bag.decode import decode
from orbit_gnc.bag.errors import BagError

STATE_TOPIC = '/orbit/relative_state'
THRUST_TOPIC = '/orbit/thrust_cmd'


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


def extract_leo_series(bag: Bag) -> LeoSeries:
    """Read and pair state and thrust samples by stamp.

    Raises
    ------
    BagError
        If the bag lacks the state topic or no state has a command.
    """
    topics = bag.topics
    if STATE_TOPIC not in topics:
        raise BagError(f'{bag.path}: no {STATE_TOPIC} topic in the bag')
    states: dict[int, list[float]] = {}
    thrusts: dict[int, list[float]] = {}
    for m in bag.messages({STATE_TOPIC, THRUST_TOPIC}):
        msg = decode(m.data, m.type_name)
        if m.topic == STATE_TOPIC:
            p, v = msg.pose.pose.position, msg.twist.twist.linear
            states[_stamp_ns(msg.header)] = [p.x, p.y, p.z, v.x, v.y, v.z]
        else:
            f = msg.wrench.force
            thrusts[_stamp_ns(msg.header)] = [f.x, f.y, f.z]
    st = sorted(states)
    paired = [k for k in st if k in thrusts]
    if not paired:
        raise BagError(f'{bag.path}: no {THRUST_TOPIC} message answers a state stamp')
    return LeoSeries(
        t_s=np.array(paired, dtype=float) * 1e-9,
        x_hill=np.array([states[k] for k in paired], dtype=float),
        u_hill_N=np.array([thrusts[k] for k in paired], dtype=float),
        state_t_s=np.array(st, dtype=float) * 1e-9,
        state_x=np.array([states[k] for k in st], dtype=float))
