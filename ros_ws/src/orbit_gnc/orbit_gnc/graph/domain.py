"""A free ROS_DOMAIN_ID per run and localhost-only discovery, for a shared machine.

Two runs on one domain see each other's topics and mix their lockstep
traffic. ``pick_free_domain_id`` therefore reserves an id with an exclusive
file lock (held for the life of the returned object, so concurrent launches
and test processes never pick the same id) and skips ids whose first
participant unicast port (RTPS: 7400 + 250*id + 10) is already bound by
someone else's DDS participant.
"""
from __future__ import annotations

import fcntl
import os
import random
import socket
import tempfile
from pathlib import Path

# 0 is everyone's default; above 101 the RTPS ports can collide with the
# ephemeral range on Linux (REP/ROS docs: "choose 0-101").
DOMAIN_RANGE = range(1, 102)
LOCK_DIR = Path(tempfile.gettempdir()) / 'orbit_gnc_domains'
# A 5 s participant lease instead of Fast DDS's 20 s: a dead node is dropped sooner (see the file).
FASTDDS_PROFILE = Path(__file__).resolve().parent / 'fastdds_profile.xml'


def rtps_unicast_port(domain_id: int, participant_id: int = 0) -> int:
    return 7400 + 250 * domain_id + 10 + 2 * participant_id


def _port_free(port: int) -> bool:
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    try:
        s.bind(('127.0.0.1', port))
        return True
    except OSError:
        return False
    finally:
        s.close()


class DomainLease:
    """An exclusive claim on one domain id; release() or process exit frees it."""

    def __init__(self, domain_id: int, fh):
        self.domain_id = domain_id
        self._fh = fh

    def release(self) -> None:
        if self._fh is not None:
            fcntl.flock(self._fh, fcntl.LOCK_UN)
            self._fh.close()
            self._fh = None


def pick_free_domain_id(rng: random.Random | None = None) -> DomainLease:
    """Reserve a domain id nobody on this machine is using (see module docstring)."""
    LOCK_DIR.mkdir(parents=True, exist_ok=True)
    ids = list(DOMAIN_RANGE)
    (rng or random.Random()).shuffle(ids)
    for domain_id in ids:
        fh = open(LOCK_DIR / f'{domain_id}.lock', 'w')
        try:
            fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            fh.close()
            continue
        if _port_free(rtps_unicast_port(domain_id)):
            return DomainLease(domain_id, fh)
        fcntl.flock(fh, fcntl.LOCK_UN)
        fh.close()
    raise RuntimeError('no free ROS_DOMAIN_ID in 1..101 on this machine')


def domain_port_free(domain_id: int) -> bool:
    """True when no DDS participant holds the domain's first unicast port on this machine."""
    return _port_free(rtps_unicast_port(domain_id))


def graph_environment(domain_id: int | None = None, base: dict | None = None):
    """Environment for a run: ROS_DOMAIN_ID and localhost discovery unless already set.

    Returns (env, lease); ``lease`` is None when the user's ROS_DOMAIN_ID (or
    ``domain_id``) is used, else the DomainLease to release after the run.
    """
    env = dict(os.environ if base is None else base)
    lease = None
    if domain_id is not None:
        env['ROS_DOMAIN_ID'] = str(domain_id)
    elif 'ROS_DOMAIN_ID' not in env:
        lease = pick_free_domain_id()
        env['ROS_DOMAIN_ID'] = str(lease.domain_id)
    env.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    env.setdefault('FASTRTPS_DEFAULT_PROFILES_FILE', str(FASTDDS_PROFILE))
    return env, lease


def apply_discovery_defaults() -> None:
    """For the inspection tools: localhost discovery unless the user chose otherwise."""
    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')


_PROBE = '''
import sys, time, rclpy
rclpy.init()
node = rclpy.create_node('orbit_gnc_domain_probe')
end = time.monotonic() + float(sys.argv[1])
names = set()
while time.monotonic() < end:
    names |= {ns.rstrip('/') + '/' + n for n, ns in node.get_node_names_and_namespaces()
              if n != 'orbit_gnc_domain_probe'}
    time.sleep(0.1)
print('\\n'.join(sorted(names)))
node.destroy_node()
rclpy.try_shutdown()
'''


def nodes_on_domain(env: dict, wait_s: float = 3.0) -> list[str]:
    """Names of the ROS nodes discovered within ``wait_s`` on ``env``'s ROS_DOMAIN_ID.

    Runs in a child process, so the launcher itself never joins the graph.
    """
    import subprocess
    import sys

    out = subprocess.run([sys.executable, '-c', _PROBE, str(wait_s)], env=env, capture_output=True,
                         text=True, timeout=wait_s + 30)
    if out.returncode != 0:
        raise RuntimeError(f'domain probe failed: {(out.stderr.strip().splitlines() or ["?"])[-1]}')
    return [ln for ln in out.stdout.splitlines() if ln.strip()]
