"""Replay a bag over DDS (``orbit-gnc bag play``), as ``ros2 bag play`` does.

Each topic is re-published with the recorded offered QoS (reliability,
durability; keep-last history with a deep queue so a burst is not dropped),
the raw CDR bytes unchanged, at the recorded log-time spacing divided by
``rate``. Before the first message the player waits until every topic has
a matched subscriber (or ``wait_s`` passes): DDS discovery takes a moment
and messages sent before a match are lost. With ``clock`` it publishes
``/clock`` (rosgraph_msgs/Clock) carrying the bag time at ``clock_hz``,
and the recorded ``/clock`` (if any) is not replayed, so sim-time nodes
follow one clock.
"""
from __future__ import annotations

import importlib
import sys
import time
from dataclasses import dataclass

from orbit_gnc.bag.bag_reader import Bag
from orbit_gnc.bag.errors import BagError
from orbit_gnc.bag.qos_yaml import DURABILITY, RELIABILITY, code_of, parse_profiles

PLAY_DEPTH = 1000


@dataclass
class PlayOptions:
    """Options of :func:`play`.

    Attributes
    ----------
    rate : float
        Playback speed factor (2 = twice as fast).
    topics : list of str or None
        Topics to play (None = all).
    loop : bool
        Start over at the end.
    clock : bool
        Publish /clock with the bag time.
    clock_hz : float
        /clock publishing rate [Hz].
    wait_s : float
        Longest wait for subscribers before the first message [s].
    """

    rate: float = 1.0
    topics: list[str] | None = None
    loop: bool = False
    clock: bool = False
    clock_hz: float = 100.0
    wait_s: float = 10.0


def _qos(qos_text: str):
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
    profiles = parse_profiles(qos_text)
    reliable = bool(profiles) and all(
        code_of(RELIABILITY, p.get('reliability', 'reliable')) == 1 for p in profiles)
    latched = bool(profiles) and all(
        code_of(DURABILITY, p.get('durability', 'volatile')) == 1 for p in profiles)
    if not profiles:
        reliable = True
    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST, depth=PLAY_DEPTH,
        reliability=ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT,
        durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE)


def _msg_class(type_name: str):
    pkg, kind, name = type_name.split('/')
    return getattr(importlib.import_module(f'{pkg}.{kind}'), name)


def play(bag: Bag, opts: PlayOptions, log=print) -> int:
    """Publish the bag; return the number of messages published.

    Raises
    ------
    BagError
        Unknown topic, unimportable type, or a non-positive rate.
    """
    import rclpy
    from rclpy.node import Node
    if opts.rate <= 0:
        raise BagError(f'--rate {opts.rate}: must be > 0')
    topics = bag.topics
    wanted = set(opts.topics) if opts.topics else set(topics)
    if missing := wanted - set(topics):
        raise BagError(f'topics not in the bag: {sorted(missing)}')
    if opts.clock:
        wanted.discard('/clock')
    rclpy.init()
    node = Node('orbit_gnc_bag_player')
    try:
        pubs = {}
        for name in sorted(wanted):
            t = topics[name]
            try:
                cls = _msg_class(t.type_name)
            except (ImportError, AttributeError, ValueError):
                raise BagError(f'type {t.type_name} of {name} is not installed') from None
            pubs[name] = node.create_publisher(cls, name, _qos(t.qos_text))
        clock_pub = None
        if opts.clock:
            from rclpy.qos import QoSProfile
            from rosgraph_msgs.msg import Clock
            clock_pub = node.create_publisher(Clock, '/clock', QoSProfile(depth=10))
        _wait_for_subscribers(pubs, opts.wait_s, log)
        sent = 0
        while True:
            sent += _play_once(bag, pubs, clock_pub, opts)
            if not opts.loop or not rclpy.ok():
                break
        # Reliable writers still hold unacknowledged samples: give them time.
        if rclpy.ok():
            time.sleep(0.5)
        return sent
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


def _wait_for_subscribers(pubs: dict, wait_s: float, log) -> None:
    deadline = time.monotonic() + wait_s
    while time.monotonic() < deadline:
        if all(p.get_subscription_count() > 0 for p in pubs.values()):
            return
        time.sleep(0.02)
    lonely = sorted(n for n, p in pubs.items() if p.get_subscription_count() == 0)
    if lonely:
        log(f'no subscriber after {wait_s:g} s on {lonely}; playing anyway', file=sys.stderr)


def _play_once(bag: Bag, pubs: dict, clock_pub, opts: PlayOptions) -> int:
    import rclpy
    from rosgraph_msgs.msg import Clock
    start_wall = time.monotonic()
    first_ns = None
    next_clock_wall = start_wall
    clock_period = 1.0 / opts.clock_hz if opts.clock_hz > 0 else float('inf')
    sent = 0
    for m in bag.messages(set(pubs)):
        if not rclpy.ok():
            break   # Ctrl-C / SIGTERM: rclpy's handler shut the context down
        if first_ns is None:
            # Start the clock at the first message, not before opening the
            # file: reading the first chunk takes a while, and a late start
            # would burst the first messages past a subscriber's queue.
            first_ns = m.log_time_ns
            start_wall = next_clock_wall = time.monotonic()
        due = start_wall + (m.log_time_ns - first_ns) * 1e-9 / opts.rate
        while True:
            now = time.monotonic()
            if clock_pub is not None and now >= next_clock_wall:
                bag_ns = first_ns + int((now - start_wall) * opts.rate * 1e9)
                msg = Clock()
                msg.clock.sec, msg.clock.nanosec = divmod(min(bag_ns, m.log_time_ns),
                                                          1_000_000_000)
                clock_pub.publish(msg)
                next_clock_wall = now + clock_period
            if now >= due or not rclpy.ok():
                break
            time.sleep(min(due - now, max(0.0, next_clock_wall - now), 0.01)
                       if clock_pub is not None else min(due - now, 0.01))
        if not rclpy.ok():
            break
        pubs[m.topic].publish(m.data)
        sent += 1
    return sent
