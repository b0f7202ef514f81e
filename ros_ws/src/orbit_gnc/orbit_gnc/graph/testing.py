"""Helpers for the DDS tests and the benchmark: a private domain, an observer node, process search.

Tests never assert on timing: they wait for events (discovery, messages)
with generous deadlines, so they hold on a loaded two-core machine.
"""
from __future__ import annotations

import os
import subprocess
import sys
import time
from contextlib import contextmanager
from pathlib import Path

from orbit_gnc.graph.domain import FASTDDS_PROFILE, pick_free_domain_id

LOCALHOST_ENV = {'ROS_AUTOMATIC_DISCOVERY_RANGE': 'LOCALHOST', 'PYTHONUNBUFFERED': '1',
                 'FASTRTPS_DEFAULT_PROFILES_FILE': str(FASTDDS_PROFILE)}


@contextmanager
def private_domain():
    """Reserve a free domain id for one test module; yields the id."""
    lease = pick_free_domain_id()
    try:
        yield lease.domain_id
    finally:
        lease.release()


def graph_env(domain_id: int, **extra) -> dict:
    env = dict(os.environ)
    env.update(LOCALHOST_ENV)
    env['ROS_DOMAIN_ID'] = str(domain_id)
    env.update({k: str(v) for k, v in extra.items()})
    return env


def bin_path(name: str) -> str:
    return str(Path(sys.executable).parent / name)


def pids_with(marker: str) -> list[int]:
    """PIDs of live processes whose command line contains ``marker``."""
    found = []
    for entry in Path('/proc').iterdir():
        if not entry.name.isdigit() or int(entry.name) == os.getpid():
            continue
        try:
            cmd = (entry / 'cmdline').read_bytes().replace(b'\0', b' ').decode(errors='replace')
            state = (entry / 'stat').read_text().split(') ', 1)[1][0]
        except (OSError, IndexError):
            continue
        if marker in cmd and state != 'Z':
            found.append(int(entry.name))
    return found


def wait_until(predicate, timeout_s: float = 60.0, poll_s: float = 0.05):
    end = time.monotonic() + timeout_s
    while time.monotonic() < end:
        value = predicate()
        if value:
            return value
        time.sleep(poll_s)
    return predicate()


def start_node(exe: str, params: dict, env: dict, log_path, extra_args=()) -> subprocess.Popen:
    """Start one node process with ``-p`` parameters (its output to ``log_path``);
    ``extra_args`` follow them (e.g. ``['-r', '__ns:=/sat1']``)."""
    from orbit_gnc.graph.bringup import _ros_args

    log = open(log_path, 'wb')
    proc = subprocess.Popen([bin_path(exe)] + _ros_args(params) + list(extra_args), env=env, stdout=log,
                            stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL, start_new_session=True)
    log.close()
    return proc


def stop(proc: subprocess.Popen, grace_s: float = 10.0) -> int:
    import signal

    if proc.poll() is None:
        proc.send_signal(signal.SIGINT)
        try:
            proc.wait(timeout=grace_s)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()
    return proc.returncode


class Observer:
    """An rclpy node in the test process that records messages and can publish."""

    def __init__(self, domain_id: int, name: str = 'test_observer'):
        import rclpy
        from rclpy.context import Context

        os.environ.update(LOCALHOST_ENV)
        self.context = Context()
        rclpy.init(context=self.context, domain_id=domain_id)
        self.node = rclpy.create_node(name, context=self.context)
        from rclpy.executors import SingleThreadedExecutor
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.inbox: dict = {}

    def record(self, msg_type, topic: str, qos=None, callback=None):
        from orbit_gnc.ros.qos import STATE_QOS

        box = self.inbox.setdefault(topic, [])

        def on_msg(m):
            box.append(m)
            if callback is not None:
                callback(m)

        return self.node.create_subscription(msg_type, topic, on_msg, qos or STATE_QOS)

    def spin_until(self, predicate, timeout_s: float = 60.0):
        end = time.monotonic() + timeout_s
        while time.monotonic() < end:
            value = predicate()
            if value:
                return value
            self.executor.spin_once(timeout_sec=0.05)
        return predicate()

    def publish_until(self, pub, msg, predicate, timeout_s: float = 60.0, period_s: float = 0.5):
        """Publish ``msg`` every ``period_s`` until ``predicate()`` holds, or ``timeout_s`` passes.

        Discovery can report a peer before DDS has matched its writer with our
        reader, and a reliable sample sent then is lost; resending a state is
        safe because the nodes answer a repeated stamp from their cache.
        """
        end = time.monotonic() + timeout_s
        while time.monotonic() < end:
            pub.publish(msg)
            value = self.spin_until(predicate, period_s)
            if value:
                return value
        return predicate()

    def close(self) -> None:
        self.node.destroy_node()
        self.context.try_shutdown()
