"""mcap_recorder_node: record topics to a rosbag2-layout MCAP bag.

Subscribes with ``raw=True`` so each message is stored as the exact CDR bytes
received (no deserialize / re-serialize on the hot path), discovers topics
as their publishers appear, and writes through :class:`BagWriter`. The
EventsExecutor is used because the default executor drops messages at the
12,000 msg/s of a 2,000 steps/s lockstep run (measured: ~60 % delivered).

Parameters (all read-only: they shape the bag and cannot change mid-run)
------------------------------------------------------------------------
output : str
    Bag folder (created). Default ``rosbag2_YYYY_MM_DD-HH_MM_SS``.
topics : str[]
    Topics to record; empty = all (subject to ``topic_regex``).
topic_regex : str
    Record topics whose name matches (``re.search``); empty = no filter.
exclude_regex : str
    Never record topics whose name matches.
max_bag_size : int
    Split files at this size [B]; 0 = never.
max_bag_duration : float
    Split files spanning this much time [s]; 0 = never.
compression : str
    Chunk compression: zstd | lz4 | none.
chunk_size : int
    Uncompressed chunk size [B].
chunk_interval : float
    Longest time [s] a non-empty chunk stays in memory (bounds SIGKILL loss).
discovery_period : float
    Graph polling period for new topics [s].
qos_depth : int
    Subscription queue depth of best-effort topics [messages] (reliable ones keep all:
    the writer waits for the recorder rather than lose a sample).
scenario_yaml : str
    Scenario name or YAML path; its text is stored in the bag
    (``orbit_gnc_scenario`` metadata record) for ``bag metrics``.
"""
from __future__ import annotations

import re
import sys
import time
from pathlib import Path

import rclpy
from rcl_interfaces.msg import ParameterType
from rclpy.node import Node
from rclpy.task import Future
from rclpy.qos import (
    DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy,
)

from orbit_gnc.bag.io.errors import BagError
from orbit_gnc.bag.io.mcap_bag_writer import COMPRESSIONS, BagWriter
from orbit_gnc.bag.io.qos_yaml import profile_to_dict
from orbit_gnc.bag.io.topic_record import TopicRecord
from orbit_gnc.bag.io.type_hash import type_hash
from orbit_gnc.ros.raw_types import message_class, read_only_descriptor
from orbit_gnc.ros.spin import run

MAX_INT = 2**62




def _load_scenario_text(name_or_path: str) -> dict[str, str]:
    """Return ``{'name', 'yaml'}`` for the scenario record (text kept verbatim)."""
    path = Path(name_or_path)
    if not path.is_file():
        import orbit_gnc_core
        path = Path(orbit_gnc_core.__file__).parent / 'config' / f'{name_or_path}.yaml'
    if not path.is_file():
        raise BagError(f"parameter 'scenario_yaml' = {name_or_path!r}: no such scenario")
    return {'name': path.stem, 'path': str(path.resolve()),
            'yaml': path.read_text(encoding='utf-8')}


class McapRecorderNode(Node):
    """Record discovered topics into a rosbag2 MCAP bag (see module docstring)."""

    def __init__(self, **kwargs) -> None:
        super().__init__('mcap_recorder_node', **kwargs)
        s, i, d = ParameterType.PARAMETER_STRING, ParameterType.PARAMETER_INTEGER, \
            ParameterType.PARAMETER_DOUBLE
        default_out = time.strftime('rosbag2_%Y_%m_%d-%H_%M_%S')
        p = self.declare_parameter
        self.output = p('output', default_out, read_only_descriptor(
            'bag folder to create (rosbag2 layout: metadata.yaml + NAME_N.mcap)', s)).value
        self.topic_list = list(p('topics', [''], read_only_descriptor(
            'topics to record; empty = all', ParameterType.PARAMETER_STRING_ARRAY)).value)
        self.topic_list = [t for t in self.topic_list if t]
        self.topic_regex = p('topic_regex', '', read_only_descriptor(
            'record only topics matching this regular expression (re.search)', s)).value
        self.exclude_regex = p('exclude_regex', '', read_only_descriptor(
            'never record topics matching this regular expression', s)).value
        max_size = p('max_bag_size', 0, read_only_descriptor(
            'split files at this size [B]; 0 = never', i, int_range=(0, MAX_INT))).value
        max_duration = p('max_bag_duration', 0.0, read_only_descriptor(
            'split files spanning this duration [s]; 0 = never', d,
            float_range=(0.0, 1.0e9))).value
        compression = p('compression', 'zstd', read_only_descriptor(
            f'chunk compression, one of {sorted(COMPRESSIONS)}', s)).value
        chunk_size = p('chunk_size', 1 << 20, read_only_descriptor(
            'uncompressed MCAP chunk size [B]', i, int_range=(4096, 1 << 30))).value
        chunk_interval = p('chunk_interval', 1.0, read_only_descriptor(
            'longest time a non-empty chunk is held in memory [s]', d,
            float_range=(0.01, 3600.0))).value
        self.discovery_period = p('discovery_period', 0.1, read_only_descriptor(
            'graph polling period for new topics [s]', d, float_range=(0.01, 10.0))).value
        self.qos_depth = p('qos_depth', 10000, read_only_descriptor(
            'subscription queue depth [messages]', i, int_range=(1, 1_000_000))).value
        scenario = p('scenario_yaml', '', read_only_descriptor(
            'scenario name or YAML path stored in the bag (orbit_gnc_scenario record)', s)).value

        if compression not in COMPRESSIONS:
            raise BagError(f"parameter 'compression' = {compression!r} not in "
                           f'{sorted(COMPRESSIONS)}')
        for pname, rx in (('topic_regex', self.topic_regex), ('exclude_regex',
                                                               self.exclude_regex)):
            try:
                re.compile(rx)
            except re.error as exc:
                raise BagError(f"parameter '{pname}' = {rx!r}: invalid regex ({exc})") from None
        self._include = re.compile(self.topic_regex) if self.topic_regex else None
        self._exclude = re.compile(self.exclude_regex) if self.exclude_regex else None
        self.writer = BagWriter(self.output, max_bag_size_bytes=max_size,
                                max_bag_duration_s=max_duration, compression=compression,
                                chunk_size_bytes=chunk_size, chunk_interval_s=chunk_interval,
                                scenario=_load_scenario_text(scenario) if scenario else None)
        self._recorded: dict[str, object] = {}
        self._closed = False
        self.done_future = Future()  # completed only by a write failure (_fail)
        self.exit_code = 0
        # Polled from main()'s spin loop, not a timer: rclpy 7.1.6's
        # EventsExecutor neither fires timers nor returns from spin() reliably
        # (measured here), while spin_once() slices work with both executors.
        self._next_poll_s = 0.0
        self.poll()
        self.get_logger().info(f'recording to {self.output}')

    # -- discovery -----------------------------------------------------------
    def _wanted(self, topic: str) -> bool:
        if self.topic_list and topic not in self.topic_list:
            return False
        if any(part.startswith('_') for part in topic.split('/')):
            return False   # hidden topics, as rosbag2 --all
        if self._include is not None and not self._include.search(topic):
            return False
        return not (self._exclude is not None and self._exclude.search(topic))

    def on_slice(self) -> None:
        """Run :meth:`poll` when ``discovery_period`` has elapsed."""
        now = time.monotonic()
        if now >= self._next_poll_s and not self.done_future.done():
            self._next_poll_s = now + self.discovery_period
            try:
                self.poll()
            except Exception as exc:  # noqa: BLE001 - a stale chunk's flush on a full disk, ...
                self._fail(exc)

    def poll(self) -> None:
        """Subscribe to new wanted topics; close a chunk left open too long."""
        self.writer.flush_stale()
        for topic, types in self.get_topic_names_and_types():
            if topic in self._recorded or not types or not self._wanted(topic):
                continue
            pubs = self.get_publishers_info_by_topic(topic)
            if not pubs:
                continue   # only subscribers so far; rosbag2 waits for a publisher too
            self._subscribe(topic, types[0], pubs)

    def _subscribe(self, topic: str, type_name: str, pubs) -> None:
        try:
            msg_class = message_class(type_name)
        except (ImportError, AttributeError, ValueError):
            self.get_logger().warning(f'cannot record {topic}: type {type_name} not installed')
            self._recorded[topic] = None
            return
        profiles = [profile_to_dict(pub.qos_profile) for pub in pubs]
        # rosbag2's adaptation: reliable / transient_local only if every
        # publisher offers it, so that no publisher is left unmatched.
        reliable = all(pub.qos_profile.reliability == ReliabilityPolicy.RELIABLE for pub in pubs)
        latched = all(pub.qos_profile.durability == DurabilityPolicy.TRANSIENT_LOCAL
                      for pub in pubs)
        # Reliable topics: KEEP_ALL, so a recorder that falls behind makes the writer wait
        # (flow control) instead of losing samples; best effort: a deep keep-last queue.
        qos = QoSProfile(
            history=HistoryPolicy.KEEP_ALL if reliable else HistoryPolicy.KEEP_LAST,
            depth=self.qos_depth,
            reliability=ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT,
            durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE)
        hash_text = str(pubs[0].topic_type_hash) or type_hash(type_name)
        if not hash_text.startswith('RIHS'):
            hash_text = type_hash(type_name)
        index = self.writer.add_topic(TopicRecord(topic, type_name, profiles, hash_text))
        write = self.writer.write
        now_ns = time.time_ns

        def on_message(data: bytes, _index=index) -> None:
            # Hot path: raw CDR bytes straight into the current chunk.
            try:
                write(_index, now_ns(), data)
            except Exception as exc:  # noqa: BLE001 - full disk, lost mount, a writer fault:
                # stop recording and say so once. Composed into the plant's process the recorder
                # shares the plant's executor, and nothing it does may end the plant's run.
                self._fail(exc)

        self._recorded[topic] = self.create_subscription(
            msg_class, topic, on_message, qos, raw=True)
        self.get_logger().info(f'subscribed to {topic} [{type_name}]')

    # -- shutdown ------------------------------------------------------------
    def _fail(self, exc: Exception) -> None:
        """A write failed: end the node (exit 1) with one line; the launcher reports it."""
        if self.done_future.done():
            return
        self.exit_code = 1
        why = str(exc) if isinstance(exc, OSError) else f'{type(exc).__name__}: {exc}'
        print(f'mcap_recorder_node: cannot write {self.output}: {why}', file=sys.stderr, flush=True)
        self.done_future.set_result(None)

    def drain(self, executor, quiet_s: float = 0.3, max_s: float = 5.0) -> None:
        """After a stop request: take what DDS still holds until ``quiet_s`` passes without a message."""
        end = time.monotonic() + max_s
        last, quiet_since = self.writer.message_count, time.monotonic()
        while time.monotonic() < end and time.monotonic() - quiet_since < quiet_s:
            executor.spin_once(timeout_sec=0.05)
            if self.writer.message_count != last:
                last, quiet_since = self.writer.message_count, time.monotonic()

    def finish(self) -> None:
        """Finalise the bag (summary, footer, metadata.yaml); idempotent."""
        if self._closed:
            return
        self._closed = True
        try:
            self.writer.close()
        except OSError as exc:
            print(f'mcap_recorder_node: cannot finish {self.output}: {exc} '
                  f"(run 'orbit-gnc bag recover' once there is space)", file=sys.stderr, flush=True)
            self.exit_code = 1
            return
        counts = ', '.join(f'{t.name}: {n}' for t, n in zip(self.writer.topics,
                                                             self.writer.total_counts))
        print(f'[mcap_recorder_node] closed {self.output}: {self.writer.message_count} '
              f'messages ({counts})', file=sys.stderr, flush=True)


def main(args: list[str] | None = None) -> int:
    """Run the recorder until SIGINT/SIGTERM, then finalise the bag (``finish``)."""
    # 50 ms slices: SIGINT/SIGTERM end the loop within one slice, and new
    # topics are discovered (on_slice) between them.
    return run(McapRecorderNode, args, slice_s=0.05,
               startup_errors=(BagError, rclpy.exceptions.InvalidParameterValueException))


if __name__ == '__main__':
    sys.exit(main())
