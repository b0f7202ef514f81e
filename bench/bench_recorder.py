"""Recorder throughput: messages/s and MB/s that mcap_recorder_node keeps without a drop.

A publisher process emits the per-step topics of a lockstep LEO run
(``/orbit/relative_state``, ``/orbit/attitude``, ``/orbit/chaser_eci``
Odometry; ``/orbit/thrust_cmd``, ``/orbit/torque_cmd`` WrenchStamped;
``/clock``) at a given step rate for a fixed time, all reliable. The
recorder records them; the bag is then counted. A row passes when every
published message is in the bag.

Usage::

    .venv/bin/python bench/bench_recorder.py [--rates 500 1000 2000 3000] [--seconds 5]

Target (issue 4): 2,000 steps/s x 6 topics = 12,000 msg/s with zero loss.
"""
from __future__ import annotations

import argparse
import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

TOPICS = [
    ('/orbit/relative_state', 'nav_msgs.msg', 'Odometry'),
    ('/orbit/attitude', 'nav_msgs.msg', 'Odometry'),
    ('/orbit/chaser_eci', 'nav_msgs.msg', 'Odometry'),
    ('/orbit/thrust_cmd', 'geometry_msgs.msg', 'WrenchStamped'),
    ('/orbit/torque_cmd', 'geometry_msgs.msg', 'WrenchStamped'),
    ('/clock', 'rosgraph_msgs.msg', 'Clock'),
]


def publisher(rate_hz: float, seconds: float) -> int:
    """Publish every topic once per step at ``rate_hz`` steps/s for ``seconds``."""
    import importlib

    import rclpy
    from rclpy.node import Node
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from rclpy.serialization import serialize_message

    rclpy.init()
    node = Node('bench_recorder_publisher')
    qos = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)
    pubs, frames = [], []
    for name, mod, cls in TOPICS:
        msg_cls = getattr(importlib.import_module(mod), cls)
        pubs.append(node.create_publisher(msg_cls, name, qos))
        # 256 distinct payloads per topic so compression sees realistic data.
        variants = []
        for k in range(256):
            m = msg_cls()
            if hasattr(m, 'header'):
                m.header.stamp.sec, m.header.stamp.nanosec = k, k * 1000
                m.header.frame_id = 'hill'
            if hasattr(m, 'pose'):
                m.pose.pose.position.x = 1000.0 / (k + 1)
                m.twist.twist.linear.y = k * 1e-3
            if hasattr(m, 'wrench'):
                m.wrench.force.x = -k * 1e-4
            if hasattr(m, 'clock'):
                m.clock.sec = k
            variants.append(serialize_message(m))
        frames.append(variants)
    deadline = time.monotonic() + 60
    while any(p.get_subscription_count() == 0 for p in pubs):
        if time.monotonic() > deadline:
            print(json.dumps({'error': 'recorder never subscribed'}), flush=True)
            return 1
        time.sleep(0.02)
    time.sleep(0.3)  # let the last matches settle on both sides
    steps = int(rate_hz * seconds)
    sent_bytes = 0
    t0 = time.perf_counter()
    for k in range(steps):
        for pub, variants in zip(pubs, frames):
            data = variants[k & 255]
            pub.publish(data)
            sent_bytes += len(data)
        target = t0 + (k + 1) / rate_hz
        while time.perf_counter() < target:
            pass
    elapsed = time.perf_counter() - t0
    time.sleep(1.0)  # reliable writers drain
    print(json.dumps({'steps': steps, 'messages': steps * len(pubs), 'bytes': sent_bytes,
                      'elapsed_s': elapsed}), flush=True)
    node.destroy_node()
    rclpy.shutdown()
    return 0


def _cpu_s(pid: int) -> float:
    """User+system CPU time of ``pid`` [s] from /proc (0 if gone)."""
    try:
        fields = Path(f'/proc/{pid}/stat').read_text().rsplit(')', 1)[1].split()
        return (int(fields[11]) + int(fields[12])) / os.sysconf('SC_CLK_TCK')
    except (OSError, IndexError, ValueError):
        return 0.0


def run_point(rate_hz: float, seconds: float, domain: int, workdir: Path) -> dict:
    """Record one publisher run at ``rate_hz`` steps/s; return the measured row."""
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain), ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
    bag = workdir / f'bench_{int(rate_hz)}'
    exe = shutil.which('mcap_recorder_node')
    rec_cmd = ([exe] if exe else [sys.executable, '-m', 'orbit_gnc.nodes.mcap_recorder_node'])
    rec_cmd += ['--ros-args', '-p', f'output:={bag}', '-p', 'topic_regex:=^/(orbit/|clock$)']
    rec = subprocess.Popen(rec_cmd, env=env, stdout=subprocess.DEVNULL,
                           stderr=subprocess.DEVNULL)
    cpu0 = 0.0
    try:
        pub = subprocess.run([sys.executable, __file__, '--publish', str(rate_hz), str(seconds)],
                             env=env, capture_output=True, text=True, timeout=seconds + 180)
        cpu1 = _cpu_s(rec.pid)
    finally:
        rec.send_signal(signal.SIGINT)
        try:
            rec.wait(timeout=60)
        except subprocess.TimeoutExpired:
            rec.kill()
    sent = json.loads(pub.stdout.strip().splitlines()[-1])
    from orbit_gnc.bag.io.bag_reader import open_bag
    b = open_bag(bag)
    got = b.message_count
    size = sum(f.path.stat().st_size for f in b.files)
    elapsed = sent['elapsed_s']
    return {
        'steps_per_s': rate_hz, 'achieved_steps_per_s': sent['steps'] / elapsed,
        'sent': sent['messages'], 'recorded': got, 'lost': sent['messages'] - got,
        'msgs_per_s': got / elapsed, 'payload_MB_per_s': sent['bytes'] / elapsed / 1e6,
        'file_MB': size / 1e6, 'recorder_cpu_pct': 100.0 * (cpu1 - cpu0) / elapsed,
    }


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if argv[:1] == ['--publish']:
        return publisher(float(argv[1]), float(argv[2]))
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('--rates', type=float, nargs='+', default=[500, 1000, 2000, 3000],
                    help='step rates to try [steps/s]')
    ap.add_argument('--seconds', type=float, default=5.0, help='publishing time per rate [s]')
    ap.add_argument('--domain', type=int, default=100 + os.getpid() % 100)
    args = ap.parse_args(argv)
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for rate in args.rates:
            rows.append(run_point(rate, args.seconds, args.domain, Path(tmp)))
            r = rows[-1]
            print(f'  {rate:.0f} steps/s: {r["recorded"]}/{r["sent"]}', file=sys.stderr)
    head = (f'{"steps/s":>8} {"achieved":>9} {"topics":>6} {"sent":>8} {"recorded":>9} '
            f'{"lost":>5} {"msg/s":>8} {"MB/s":>6} {"file MB":>8} {"rec CPU%":>8}  verdict')
    print(f'mcap_recorder_node throughput ({len(TOPICS)} topics per step, '
          f'{args.seconds:g} s per rate, reliable QoS, zstd chunks)')
    print(head)
    print('-' * len(head))
    for r in rows:
        verdict = 'no loss' if r['lost'] == 0 else 'LOSS'
        print(f'{r["steps_per_s"]:>8.0f} {r["achieved_steps_per_s"]:>9.0f} {len(TOPICS):>6} '
              f'{r["sent"]:>8} {r["recorded"]:>9} {r["lost"]:>5} {r["msgs_per_s"]:>8.0f} '
              f'{r["payload_MB_per_s"]:>6.2f} {r["file_MB"]:>8.2f} '
              f'{r["recorder_cpu_pct"]:>8.0f}  {verdict}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
