"""foxglove_bridge_node: serve the running graph to the Foxglove app (``orbit-gnc launch --foxglove``).

Every topic of the graph is advertised as a ROS 2 channel (``cdr`` encoding, the
``ros2msg`` definition text rosbag2 stores) as soon as it has a publisher, plus
the 3-D scene (``/foxglove/tf``, ``/foxglove/scene/earth``, ``/foxglove/scene/chaser``:
``orbit_gnc.foxglove.scene``). The node subscribes to a topic only while a Foxglove
client subscribes to its channel (or to the scene, for the scene's inputs), raw
(the CDR bytes go out unchanged), **best effort, keep last** ``qos_depth``: a best-effort
reader is never waited for by a reliable writer, so a slow viewer loses samples of the
view, never holds up the plant. The plant does not wait for this node either (it is
neither a controller nor its ``record_node``). It runs at a lower CPU priority
(``nice`` +10), so that on a loaded machine the lockstep loop goes first.

Note: a plant publishes its optional topics (``chaser_eci``, ``disturbance_accel``)
only while someone reads them, so a client watching them (or the scene, which reads
``chaser_eci``) adds those publishes to each step.

Parameters (read-only)
----------------------
port : int
    WebSocket port (0: any free port, logged). Default 8765.
host : str
    Address to listen on. Default 127.0.0.1 (this machine only).
scene_rate_hz : float
    Frames, scene and server time are published at most this often [Hz of wall clock].
discovery_period : float
    Graph polling period for new topics, and how soon a client's subscription is
    followed [s].
qos_depth : int
    Keep-last depth of each best-effort subscription [messages].
trail_points : int
    Points of a chaser trail kept before it is thinned by half.
"""
from __future__ import annotations

import os
import sys
import time

from rcl_interfaces.msg import ParameterType
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from orbit_gnc.foxglove.server import PortError
from orbit_gnc.ros.raw_types import message_class, read_only_descriptor
from orbit_gnc.ros.spin import run

NICE = 10




class FoxgloveBridgeNode(Node):
    """Advertise the graph's topics to Foxglove clients, forward what they watch."""

    def __init__(self, **kwargs) -> None:
        super().__init__('foxglove_bridge_node', **kwargs)
        s, i, d = (ParameterType.PARAMETER_STRING, ParameterType.PARAMETER_INTEGER,
                   ParameterType.PARAMETER_DOUBLE)
        p = self.declare_parameter
        port = p('port', 8765, read_only_descriptor('WebSocket port (0: any free one)', i,
                                           int_range=(0, 65535))).value
        host = p('host', '127.0.0.1', read_only_descriptor('address to listen on', s)).value
        rate = p('scene_rate_hz', 20.0, read_only_descriptor(
            'frames, scene and server time at most this often [Hz]', d,
            float_range=(0.1, 1000.0))).value
        self.discovery_period = p('discovery_period', 0.2, read_only_descriptor(
            'graph polling period [s]', d, float_range=(0.01, 10.0))).value
        self.qos_depth = p('qos_depth', 100, read_only_descriptor(
            'keep-last depth of each best-effort subscription [messages]', i,
            int_range=(1, 100000))).value
        trail = p('trail_points', 20000, read_only_descriptor(
            'trail points kept before thinning', i, int_range=(10, 10_000_000))).value

        from orbit_gnc.foxglove.server import LiveView
        self.view = LiveView(port, host, name='orbit_gnc graph', scene_rate_hz=rate,
                             trail_points=trail)
        self.types: dict[str, str] = {}
        self.skipped: set[str] = set()
        self.subs: dict[str, object] = {}
        self._next_poll = 0.0
        self.poll()
        self.get_logger().info(f'Foxglove: open connection {self.view.url} '
                               '(see docs/foxglove.md)')
        print(f'[foxglove_bridge_node] serving on {self.view.url}', file=sys.stderr, flush=True)

    # -- discovery and subscriptions ------------------------------------------------
    def on_slice(self) -> None:
        now = time.monotonic()
        if now >= self._next_poll or self.view.listener.changed.is_set():
            self._next_poll = now + self.discovery_period
            self.view.listener.changed.clear()
            self.poll()
        self.view.tick()

    def poll(self) -> None:
        """Advertise new topics; subscribe to the wanted ones, drop the others."""
        from orbit_gnc.bag.io.errors import BagError
        from orbit_gnc.bag.io.msg_definition import full_definition

        for topic, types in self.get_topic_names_and_types():
            if topic in self.types or topic in self.skipped or not types:
                continue
            if any(part.startswith('_') for part in topic.split('/')):
                continue   # hidden topics, as the recorder
            if not self.get_publishers_info_by_topic(topic):
                continue   # only readers so far
            try:
                message_class(types[0])
                schema = full_definition(types[0])
            except (ImportError, AttributeError, ValueError, BagError) as exc:
                self.get_logger().warning(f'not served: {topic} [{types[0]}]: {exc}')
                self.skipped.add(topic)
                continue
            self.types[topic] = types[0]
            self.view.add_topic(topic, types[0], schema)
        wanted = self.view.wanted() & set(self.types)
        for topic in sorted(set(self.subs) - wanted):
            self.destroy_subscription(self.subs.pop(topic))
        for topic in sorted(wanted - set(self.subs)):
            self._subscribe(topic)

    def _subscribe(self, topic: str) -> None:
        qos = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=self.qos_depth,
                         reliability=ReliabilityPolicy.BEST_EFFORT,
                         durability=DurabilityPolicy.VOLATILE)
        forward = self.view.forward

        def on_message(data: bytes, _topic=topic) -> None:
            forward(_topic, data)

        self.subs[topic] = self.create_subscription(
            message_class(self.types[topic]), topic, on_message, qos, raw=True)

    def finish(self) -> None:
        self.view.close()
        print(f'[foxglove_bridge_node] stopped ({self.view.forwarded} messages forwarded)',
              file=sys.stderr, flush=True)


def main(args: list[str] | None = None) -> int:
    """Serve until SIGINT/SIGTERM; exit 2 with one line if the port is invalid or busy."""
    try:
        os.nice(NICE)   # the lockstep plant and controllers go first on a busy machine
    except OSError:
        pass
    return run(FoxgloveBridgeNode, args, slice_s=0.05, startup_errors=(PortError,))


if __name__ == '__main__':
    sys.exit(main())
