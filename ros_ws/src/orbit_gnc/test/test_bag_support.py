"""Shared helpers for the bag and recorder tests (no tests here).

Run as a script it is the test publisher process: it publishes contract
topics (``/orbit/relative_state`` Odometry, ``/orbit/thrust_cmd``
WrenchStamped, ``/clock``, ``/orbit/disturbance_accel``, ``/diagnostics``)
after the recorder (or any subscriber) has matched every topic, then
prints one JSON line with the published counts.
"""
from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
PYTHON = sys.executable


_LEASES: list = []   # domain leases held until the test process exits


def ros_env(domain_id: int | None = None) -> dict[str, str]:
    """Environment with a private DDS domain and localhost-only discovery.

    Without ``domain_id``, a domain is leased (``orbit_gnc.graph.domain``: a lock file and a
    free port, the launcher's own picker) and held until the test process exits, so no other
    graph on the machine (another test run beside this one, a launch) shares it. A domain
    derived from the pid once did: a concurrent run's formation bag recorded this module's
    test topics, and its verify reported them empty.
    """
    if domain_id is None:
        from orbit_gnc.graph.domain import pick_free_domain_id
        lease = pick_free_domain_id()
        _LEASES.append(lease)
        domain_id = lease.domain_id
    env = dict(os.environ)
    env['ROS_DOMAIN_ID'] = str(domain_id)
    env['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    env.pop('ROS_LOCALHOST_ONLY', None)
    env['PYTHONUNBUFFERED'] = '1'
    return env


def recorder_cmd(bag: Path, *params: str) -> list[str]:
    """Command line of the recorder node with ``-p`` parameters."""
    exe = shutil.which('mcap_recorder_node')
    base = [exe] if exe else [PYTHON, '-m', 'orbit_gnc.nodes.mcap_recorder_node']
    args = ['--ros-args', '-p', f'output:={bag}']
    for p in params:
        args += ['-p', p]
    return base + args


def cli_cmd(*args: str) -> list[str]:
    """``orbit-gnc ARGS`` run with this interpreter (the venv may not be on PATH)."""
    return [PYTHON, '-m', 'orbit_gnc.cli.main', *args]


def publisher_cmd(count: int, rate_hz: float, *extra: str) -> list[str]:
    """Command line of this file as the test publisher."""
    return [PYTHON, str(HERE / 'test_bag_support.py'), str(count), str(rate_hz), *extra]


def stop(proc: subprocess.Popen, sig: int = signal.SIGINT, timeout_s: float = 30.0) -> int:
    """Send ``sig`` and wait; kill on timeout. Return the exit code."""
    if proc.poll() is None:
        proc.send_signal(sig)
    try:
        return proc.wait(timeout=timeout_s)
    except subprocess.TimeoutExpired:
        proc.kill()
        return proc.wait()


def wait_for_line(proc: subprocess.Popen, needle: str, timeout_s: float = 60.0) -> str:
    """Read ``proc.stdout`` until a line containing ``needle``; return what was read."""
    import select
    seen = []
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline and proc.poll() is None:
        ready, _, _ = select.select([proc.stdout], [], [], 0.1)
        if ready:
            line = proc.stdout.readline()
            seen.append(line)
            if needle in line:
                return ''.join(seen)
    raise AssertionError(f'{needle!r} not seen within {timeout_s} s: {"".join(seen)}')


# -- the publisher process ----------------------------------------------------
TOPICS = {
    '/orbit/relative_state': ('nav_msgs.msg', 'Odometry'),
    '/orbit/thrust_cmd': ('geometry_msgs.msg', 'WrenchStamped'),
    '/clock': ('rosgraph_msgs.msg', 'Clock'),
    '/orbit/disturbance_accel': ('geometry_msgs.msg', 'AccelStamped'),
    '/diagnostics': ('diagnostic_msgs.msg', 'DiagnosticArray'),
}


def mpc_node_cmd(*params: str) -> list[str]:
    exe = shutil.which('orbit_mpc_node')
    base = [exe] if exe else [sys.executable, '-m', 'orbit_gnc.nodes.orbit_mpc_node']
    args = ['--ros-args']
    for p in params:
        args += ['-p', p]
    return base + args


def replay_states_through_controller(bag: Path, out: Path, domain_id: int | None, rate: float | None,
                                     scenario: str = 'leo_lqr', controller: str = 'lqr') -> dict:
    """Play a bag's /orbit/relative_state into a fresh orbit_mpc_node, record its commands.

    Returns {stamp_ns: [Fx, Fy, Fz]} of the /orbit/thrust_cmd messages recorded.
    """
    from orbit_gnc.bag.io.bag_reader import open_bag
    from orbit_gnc.bag.io.decode import decode

    env = ros_env(domain_id)
    ctrl = subprocess.Popen(mpc_node_cmd(f'scenario:={scenario}', f'controller:={controller}'), env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    rec = subprocess.Popen(recorder_cmd(out, 'topics:=[/orbit/thrust_cmd]'),
                           env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        # The recorder subscribes once the node's publisher is discovered; the
        # match itself completes a moment later (localhost: well under 1 s).
        wait_for_line(rec, 'subscribed to /orbit/thrust_cmd', 60.0)
        time.sleep(1.0)
        extra = ['--rate', str(rate)] if rate is not None else []
        res = subprocess.run(cli_cmd('bag', 'play', str(bag), '--topics', '/orbit/relative_state',
                                     '--wait', '60', *extra),
                             env=env, capture_output=True, text=True, timeout=120)
        assert res.returncode == 0, res.stderr
    finally:
        stop(rec, signal.SIGINT)
        stop(ctrl, signal.SIGINT)
    got = {}
    for m in open_bag(out).messages({'/orbit/thrust_cmd'}):
        msg = decode(m.data, m.type_name)
        f = msg.wrench.force
        got[msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec] = [f.x, f.y, f.z]
    return got


def replay_until_complete(bag: Path, tmp: Path, stamps, domain_id: int, rate: float | None) -> dict:
    """One :func:`replay_states_through_controller` into ``tmp / 'replayed'`` (``stamps`` unused).

    No retry: it hid states lost in the controller's keep-last queue while it
    stalled (issue 9). The player now publishes keep-all, the state queues are
    reliable, and a state a controller never answers is counted
    (``states_skipped``); callers assert completeness and equality.
    """
    return replay_states_through_controller(bag, tmp / 'replayed', domain_id, rate)


def make_messages(k: int, dt_s: float):
    """Deterministic message set of step ``k`` (values encode k for checks)."""
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
    from geometry_msgs.msg import AccelStamped, WrenchStamped
    from nav_msgs.msg import Odometry
    from rosgraph_msgs.msg import Clock
    t_ns = int(round(k * dt_s * 1e9))
    sec, nsec = divmod(t_ns, 1_000_000_000)
    odo = Odometry()
    odo.header.stamp.sec, odo.header.stamp.nanosec = sec, nsec
    odo.header.frame_id, odo.child_frame_id = 'hill', 'chaser'
    odo.pose.pose.position.x = 1000.0 - k
    odo.pose.pose.position.y = 1000.0 - 0.5 * k
    odo.pose.pose.position.z = 1000.0 - 0.25 * k
    odo.twist.twist.linear.x = -1.0
    odo.pose.pose.orientation.w = 1.0
    thr = WrenchStamped()
    thr.header = odo.header
    thr.wrench.force.x = -0.001 * k
    thr.wrench.force.y = 0.002
    thr.wrench.force.z = -0.003
    clk = Clock()
    clk.clock.sec, clk.clock.nanosec = sec, nsec
    acc = AccelStamped()
    acc.header = odo.header
    acc.accel.linear.x = 1e-6 * k
    diag = DiagnosticArray()
    diag.header = odo.header
    diag.status = [DiagnosticStatus(name='mpc', message='ok',
                                    values=[KeyValue(key='k', value=str(k))])]
    return {'/orbit/relative_state': odo, '/orbit/thrust_cmd': thr, '/clock': clk,
            '/orbit/disturbance_accel': acc, '/diagnostics': diag}


def publisher_main(argv: list[str]) -> int:
    """``test_bag_support.py COUNT RATE_HZ [--subs N] [--topics a,b]``."""
    import importlib

    import rclpy
    from rclpy.node import Node
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    from rclpy.serialization import serialize_message

    count, rate = int(argv[0]), float(argv[1])
    subs_wanted = int(argv[argv.index('--subs') + 1]) if '--subs' in argv else 1
    names = (argv[argv.index('--topics') + 1].split(',') if '--topics' in argv
             else list(TOPICS))
    rclpy.init()
    node = Node('bag_test_publisher')
    pubs = {}
    for name in names:
        mod, cls = TOPICS[name]
        qos = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.VOLATILE)
        if name == '/diagnostics':
            qos = QoSProfile(depth=50, reliability=ReliabilityPolicy.BEST_EFFORT)
        pubs[name] = node.create_publisher(getattr(importlib.import_module(mod), cls), name, qos)
    deadline = time.monotonic() + 60.0
    while any(p.get_subscription_count() < subs_wanted for p in pubs.values()):
        if time.monotonic() > deadline:
            print(json.dumps({'error': 'no subscriber'}), flush=True)
            return 1
        time.sleep(0.02)
    # Pre-serialise so publishing is cheap and the rate is what we ask for.
    frames = [{n: serialize_message(m) for n, m in make_messages(k, 0.01).items() if n in pubs}
              for k in range(count)]
    t0 = time.perf_counter()
    for k, frame in enumerate(frames):
        for name, data in frame.items():
            pubs[name].publish(data)
        if rate > 0:
            target = t0 + (k + 1) / rate
            while time.perf_counter() < target:
                time.sleep(max(0.0, min(0.001, target - time.perf_counter())))
    elapsed = time.perf_counter() - t0
    time.sleep(0.5)   # let reliable writers drain before the process exits
    print(json.dumps({'counts': {n: count for n in pubs}, 'elapsed_s': elapsed}), flush=True)
    node.destroy_node()
    rclpy.shutdown()
    return 0


if __name__ == '__main__':
    sys.exit(publisher_main(sys.argv[1:]))
