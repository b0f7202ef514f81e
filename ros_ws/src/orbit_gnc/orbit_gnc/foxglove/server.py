"""The Foxglove side of a live view: one WebSocket server, a channel per ROS topic, the scene.

:class:`LiveView` is used by ``foxglove_bridge_node`` (a running graph) and by
``orbit-gnc bag play --foxglove`` (a bag). It knows nothing of DDS: it is given
raw CDR bytes per topic (:meth:`LiveView.forward`) and sends them unchanged on a
ROS 2 channel (``cdr`` encoding, ``ros2msg`` schema: the full definition text
rosbag2 stores, ``orbit_gnc.bag.io.msg_definition``), and it feeds the states
and commands it understands to :class:`orbit_gnc.foxglove.scene.Scene`, whose
frame transforms and scene updates it publishes at most ``scene_rate_hz`` [Hz]
of wall clock (``foxglove.FrameTransforms`` on ``/foxglove/tf``,
``foxglove.SceneUpdate`` on ``/foxglove/scene/earth`` and
``/foxglove/scene/chaser``).

One time base: every message's log time is simulated time, the header stamp of
a state or command (``Odometry``, ``*Stamped``, ``/clock``), else the latest such
stamp; the server's time (Foxglove's ``Time`` capability) is that too.

Which topics are wanted is the clients' choice: :meth:`LiveView.wanted` names the
topics some client subscribes to, plus the scene's inputs while a client watches
the scene, so the graph side subscribes to nothing nobody looks at.
"""
from __future__ import annotations

import errno
import socket
import struct
import threading
import time

from orbit_gnc.ros.raw_types import stamp_ns

DEFAULT_PORT = 8765
DEFAULT_HOST = '127.0.0.1'
TF_TOPIC = '/foxglove/tf'
EARTH_TOPIC = '/foxglove/scene/earth'
CHASER_TOPIC = '/foxglove/scene/chaser'
SCENE_TOPICS = (TF_TOPIC, EARTH_TOPIC, CHASER_TOPIC)


class PortError(ValueError):
    """The port is invalid or busy (one line naming it)."""


def check_port(port, host: str = DEFAULT_HOST) -> int:
    """Return ``port`` if a server can listen there; raise :class:`PortError` (one line) if not.

    0 is allowed (the system picks a free port). The check binds and releases the
    port, so it can still be taken in between; the server's own bind then fails
    with the same kind of line.
    """
    if isinstance(port, bool) or not isinstance(port, int) or not 0 <= port <= 65535:
        raise PortError(f'--foxglove {port!r} is invalid: allowed a port number in [0, 65535]')
    if port == 0:
        return 0
    try:
        infos = socket.getaddrinfo(host, port, type=socket.SOCK_STREAM)
    except socket.gaierror as exc:
        raise PortError(f'--foxglove host {host!r} is invalid: {exc.strerror}') from None
    family, _, _, _, addr = infos[0]
    with socket.socket(family, socket.SOCK_STREAM) as s:
        # As the server binds (SO_REUSEADDR): only a listening socket makes the port busy,
        # not the closed connections of a previous run still in TIME_WAIT.
        s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            s.bind(addr)
        except OSError as exc:
            if exc.errno == errno.EADDRINUSE:
                raise PortError(f'--foxglove {port}: port {port} on {host} is in use') from None
            raise PortError(f'--foxglove {port}: cannot listen on {host}:{port} '
                            f'({exc.strerror or exc})') from None
    return port


def parse_port(text, host: str = DEFAULT_HOST, pick_free: bool = False) -> int:
    """``--foxglove PORT`` as given on a command line: checked (:func:`check_port`).

    ``pick_free``: 0 becomes a free port chosen now (so it can be printed before the
    server that takes it starts).
    """
    raw = str(text).strip()
    if not raw.isdigit():
        raise PortError(f'--foxglove {text!r} is invalid: allowed a port number in [0, 65535]')
    port = check_port(int(raw), host)
    if port == 0 and pick_free:
        with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
            s.bind((host, 0))
            port = s.getsockname()[1]
    return port


def is_step_type(topic: str, type_name: str) -> bool:
    """A message whose first field is its sim-time stamp (a state, a command, /clock)."""
    if type_name == 'rosgraph_msgs/msg/Clock':
        return True
    short = type_name.rsplit('/', 1)[-1]
    return short == 'Odometry' or short.endswith('Stamped')



def split_topic(topic: str) -> tuple[str, str]:
    """``/sat1/orbit/thrust_cmd`` -> (``sat1``, ``thrust_cmd``); ``/orbit/x`` -> ('', ``x``)."""
    parts = topic.strip('/').split('/')
    if len(parts) >= 2 and parts[-2] == 'orbit':
        return '/'.join(parts[:-2]), parts[-1]
    return '', ''


class _Listener:
    """foxglove ServerListener: count subscribers per channel (called from the server's thread)."""

    def __init__(self):
        self.lock = threading.Lock()
        self.counts: dict[int, int] = {}
        self.changed = threading.Event()

    def on_subscribe(self, client, channel) -> None:
        with self.lock:
            self.counts[channel.id] = self.counts.get(channel.id, 0) + 1
        self.changed.set()

    def on_unsubscribe(self, client, channel) -> None:
        with self.lock:
            n = self.counts.get(channel.id, 0) - 1
            if n > 0:
                self.counts[channel.id] = n
            else:
                self.counts.pop(channel.id, None)
        self.changed.set()

    def subscribed(self) -> set[int]:
        with self.lock:
            return set(self.counts)


class LiveView:
    """A Foxglove WebSocket server with ROS 2 channels and the orbit scene.

    Raises :class:`PortError` if the port is invalid or busy.
    """

    def __init__(self, port: int = DEFAULT_PORT, host: str = DEFAULT_HOST,
                 name: str = 'orbit_gnc', scene_rate_hz: float = 20.0,
                 trail_points: int = 20000):
        import foxglove
        from foxglove.channels import FrameTransformsChannel, SceneUpdateChannel
        from foxglove.websocket import Capability

        from orbit_gnc.foxglove.scene import Scene

        check_port(port, host)
        self._foxglove = foxglove
        self.context = foxglove.Context()   # our channels only, never the SDK's global ones
        self.listener = _Listener()
        try:
            self.server = foxglove.start_server(
                name=name, host=host, port=port, capabilities=[Capability.Time],
                supported_encodings=['cdr'], server_listener=self.listener, context=self.context)
        except Exception as exc:  # noqa: BLE001 - the SDK's bind error: one line
            text = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
            raise PortError(f'--foxglove {port}: cannot listen on {host}:{port} ({text})') from None
        self.port = self.server.port
        self.host = host
        self.channels: dict[str, object] = {}       # topic -> foxglove.Channel
        self._topic_of: dict[int, str] = {}         # channel id -> topic
        self._step: dict[str, bool] = {}
        self._scene_feed: dict[str, object] = {}    # topic -> callable(data)
        self.scene = Scene(trail_points=trail_points)
        self.tf = FrameTransformsChannel(TF_TOPIC, context=self.context)
        self.earth = SceneUpdateChannel(EARTH_TOPIC, context=self.context)
        self.chaser = SceneUpdateChannel(CHASER_TOPIC, context=self.context)
        for ch in (self.tf, self.earth, self.chaser):
            self._topic_of[ch.id()] = ch.topic()
        self.sim_ns = 0
        self._period_s = 1.0 / scene_rate_hz if scene_rate_hz > 0 else float('inf')
        self._next_scene = 0.0
        self.forwarded = 0

    @property
    def url(self) -> str:
        host = 'localhost' if self.host in ('127.0.0.1', '::1', 'localhost') else self.host
        return f'ws://{host}:{self.port}'

    # -- channels --------------------------------------------------------------------
    def add_topic(self, topic: str, type_name: str, schema_text: str) -> None:
        """Advertise ``topic`` as a ROS 2 channel (``cdr``, schema ``ros2msg`` text)."""
        if topic in self.channels:
            return
        schema = self._foxglove.Schema(name=type_name, encoding='ros2msg',
                                       data=schema_text.encode('utf-8'))
        ch = self._foxglove.Channel(topic, schema=schema, message_encoding='cdr',
                                    context=self.context)
        self.channels[topic] = ch
        self._topic_of[ch.id()] = topic
        self._step[topic] = is_step_type(topic, type_name)
        feed = self.scene.feed_for(*split_topic(topic), type_name)
        if feed is not None:
            self._scene_feed[topic] = feed

    def scene_inputs(self) -> set[str]:
        return set(self._scene_feed)

    def wanted(self) -> set[str]:
        """Topics a client subscribes to, plus the scene's inputs while the scene is watched."""
        topics = {self._topic_of[cid] for cid in self.listener.subscribed() if cid in self._topic_of}
        if topics & set(SCENE_TOPICS):
            topics |= set(self._scene_feed)
        return topics - set(SCENE_TOPICS)

    def watched(self) -> bool:
        """Some client subscribes to something."""
        return bool(self.listener.subscribed())

    # -- data ------------------------------------------------------------------------
    def forward(self, topic: str, data: bytes) -> None:
        """One message of ``topic`` (raw CDR): to its channel, and to the scene."""
        try:
            if self._step.get(topic):
                t = stamp_ns(data)
                if t > self.sim_ns:
                    self.sim_ns = t
            else:
                t = self.sim_ns
            ch = self.channels.get(topic)
            if ch is not None:
                ch.log(bytes(data), log_time=max(t, 0))
                self.forwarded += 1
            feed = self._scene_feed.get(topic)
            if feed is not None:
                feed(data)
        except (struct.error, ValueError):
            pass   # a malformed message: the graph's own nodes count those; the view skips it

    def tick(self, force: bool = False) -> bool:
        """Publish the server time, and the frames and scene to whoever watches them,
        at most once per scene period (``force``: now)."""
        now = time.monotonic()
        if not force and now < self._next_scene:
            return False
        self._next_scene = now + self._period_s
        watched = self.listener.subscribed()
        if not watched and not force:
            return False   # nobody watches: nothing to send
        t = max(self.sim_ns, 0)
        self.server.broadcast_time(t)
        if self.tf.id() in watched:
            tfs = self.scene.transforms(t)
            if tfs is not None:
                self.tf.log(tfs, log_time=t)
        if self.earth.id() in watched:   # resent every period: a client that joins late sees it
            self.earth.log(self.scene.earth_update(t), log_time=t)
        if self.chaser.id() in watched:
            update = self.scene.chaser_update(t)
            if update is not None:
                self.chaser.log(update, log_time=t)
        return True

    def close(self) -> None:
        try:
            self.tick(force=True)
        except Exception:  # noqa: BLE001 - closing anyway
            pass
        self.server.stop()
