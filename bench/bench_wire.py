"""What one DDS hop costs here, typed against raw CDR (orbit_gnc.ros.wire).

Prints two tables:
- codec: rclpy's (de)serialisation of nav_msgs/Odometry and
  geometry_msgs/WrenchStamped against the wire codec [us per message];
- ping-pong: round trips/s between two rclpy processes (EventsExecutor,
  reliable keep-last 10, localhost), the plant side publishing an Odometry and
  the controller side answering with a WrenchStamped, typed subscriptions
  against raw ones. This is the floor under a lockstep step: a step is one
  round trip plus the plant's and the controller's computation.

Run:  .venv/bin/python bench/bench_wire.py [--round-trips N] [--repeat K]
Nothing here is asserted; numbers depend on the machine and its load.
"""
from __future__ import annotations

import argparse
import os
import subprocess
import sys
import time
import timeit

import numpy as np


def codec_table() -> None:
    from geometry_msgs.msg import WrenchStamped
    from nav_msgs.msg import Odometry
    from rclpy.serialization import deserialize_message, serialize_message

    from orbit_gnc.ros import wire

    odom_enc, wrench_enc = wire.OdometryEncoder('hill', 'chaser'), wire.WrenchEncoder('hill')
    odom = Odometry()
    odom.header.frame_id, odom.child_frame_id = 'hill', 'chaser'
    odom_b = serialize_message(odom)
    wrench_b = serialize_message(WrenchStamped())
    rows = [
        ('Odometry decode', lambda: deserialize_message(odom_b, Odometry), lambda: wire.decode_odometry(odom_b)),
        ('Odometry encode', lambda: serialize_message(odom),
         lambda: odom_enc.pv(1, (1.0, 2.0, 3.0), (4.0, 5.0, 6.0))),
        ('WrenchStamped decode', lambda: deserialize_message(wrench_b, WrenchStamped),
         lambda: wire.decode_wrench(wrench_b)),
        ('WrenchStamped encode', lambda: serialize_message(WrenchStamped()),
         lambda: wrench_enc.encode(1, (1.0, 2.0, 3.0))),
    ]
    print('codec [us per message]')
    head = f"{'':<24}{'rclpy':>10}{'wire':>10}{'ratio':>8}"
    print(head + '\n' + '-' * len(head))
    for name, typed, raw in rows:
        t_typed = min(timeit.repeat(typed, number=2000, repeat=3)) / 2000 * 1e6
        t_raw = min(timeit.repeat(raw, number=2000, repeat=3)) / 2000 * 1e6
        print(f'{name:<24}{t_typed:>10.1f}{t_raw:>10.1f}{t_typed / t_raw:>8.0f}')


def _node(role: str, raw: bool, n: int) -> None:
    """One side of the ping-pong (run as a child process)."""
    import rclpy
    from geometry_msgs.msg import WrenchStamped
    from nav_msgs.msg import Odometry
    from rclpy.experimental import EventsExecutor
    from rclpy.serialization import serialize_message

    from orbit_gnc.ros.qos import STATE_QOS

    rclpy.init()
    node = rclpy.create_node(f'pingpong_{role}')
    ex = EventsExecutor()
    ex.add_node(node)
    odom = Odometry()
    odom.header.frame_id, odom.child_frame_id = 'hill', 'chaser'
    wrench = WrenchStamped()
    out = {'plant': serialize_message(odom) if raw else odom,
           'ctrl': serialize_message(wrench) if raw else wrench}[role]
    if role == 'ctrl':
        pub = node.create_publisher(WrenchStamped, 'pingpong_cmd', STATE_QOS)
        node.create_subscription(Odometry, 'pingpong_state', lambda _m: pub.publish(out), STATE_QOS, raw=raw)
        while rclpy.ok():
            ex.spin_once(timeout_sec=0.1)
        return
    pub = node.create_publisher(Odometry, 'pingpong_state', STATE_QOS)
    state = {'k': 0, 't0': 0.0, 'rate': None}

    def on_cmd(_m):
        state['k'] += 1
        if state['k'] == 200:  # warm-up done
            state['t0'] = time.perf_counter()
        if state['k'] == 200 + n:
            state['rate'] = n / (time.perf_counter() - state['t0'])
            return
        pub.publish(out)

    sub = node.create_subscription(WrenchStamped, 'pingpong_cmd', on_cmd, STATE_QOS, raw=raw)
    while pub.get_subscription_count() < 1 or sub.get_publisher_count() < 1:
        ex.spin_once(timeout_sec=0.05)
    time.sleep(0.5)  # let both sides finish matching
    pub.publish(out)
    deadline = time.monotonic() + 120
    while state['rate'] is None and time.monotonic() < deadline:
        ex.spin_once(timeout_sec=0.1)
    print(state['rate'] or 0.0, flush=True)


def ping_pong(raw: bool, n: int) -> float | None:
    from orbit_gnc.graph.domain import graph_environment

    env, lease = graph_environment(None)
    me = [sys.executable, os.path.abspath(__file__), '--child']
    mode = 'raw' if raw else 'typed'
    ctrl = subprocess.Popen(me + ['ctrl', mode, str(n)], env=env, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    try:
        res = subprocess.run(me + ['plant', mode, str(n)], env=env, capture_output=True, text=True,
                             timeout=180)
        return float(res.stdout.strip().splitlines()[-1]) if res.returncode == 0 else None
    finally:
        ctrl.terminate()
        ctrl.wait(timeout=10)
        if lease is not None:
            lease.release()


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if argv and argv[0] == '--child':
        _node(argv[1], argv[2] == 'raw', int(argv[3]))
        return 0
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('--round-trips', type=int, default=5000, help='timed round trips per run')
    ap.add_argument('--repeat', type=int, default=3, help='runs per cell (the machine is noisy)')
    args = ap.parse_args(argv)
    codec_table()
    print(f'\nping-pong, round trips/s (median (min-max) of {args.repeat} runs of {args.round_trips})')
    head = f"{'subscriptions':<24}{'round trips/s':>24}{'us per round trip':>20}"
    print(head + '\n' + '-' * len(head))
    for raw in (False, True):
        rates = [r for r in (ping_pong(raw, args.round_trips) for _ in range(args.repeat)) if r]
        if not rates:
            print(f"{'raw' if raw else 'typed':<24}{'failed':>24}")
            continue
        med = float(np.median(rates))
        cell = f'{med:.0f} ({min(rates):.0f}-{max(rates):.0f})'
        print(f"{'raw (orbit_gnc.ros.wire)' if raw else 'typed (rclpy messages)':<24}{cell:>24}{1e6 / med:>20.0f}",
              flush=True)
    return 0


if __name__ == '__main__':
    sys.exit(main())
