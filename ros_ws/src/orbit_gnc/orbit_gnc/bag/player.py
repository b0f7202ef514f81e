"""Replay a bag over DDS (``orbit-gnc bag play``), as ``ros2 bag play`` does, and lockstep.

Timed mode (default). Each topic is re-published with the recorded offered
QoS (reliability, durability), the raw CDR bytes unchanged, at the recorded
log-time spacing divided by ``rate``. A reliable topic is published with
``KEEP_ALL`` history: a sample stays in the writer until every matched
reliable reader has acknowledged it, so a reader with a lossless (keep-all)
queue, as the controllers' state subscriptions are, gets every message even
when it stalls. Messages that fall behind schedule are sent back to back.
A publish that fails (the writer's history is full: a reader ~10,000 samples
behind, measured here) is retried while waiting for acknowledgements for up
to ``step_timeout_s``, then counted as undelivered; at the end the player
waits (up to ``step_timeout_s``) until every reliable sample is acknowledged
and counts the topics that still hold unacknowledged ones. Nothing is lost
without a number in the report. (A best-effort topic is offered best
effort, as recorded: loss there is the QoS's choice.)

Before the first message the player waits until every topic has a matched
subscriber (or ``wait_s`` passes): DDS discovery takes a moment and messages
sent before a match reach nobody (counted as ``unmatched``). With ``clock``
it publishes ``/clock`` (rosgraph_msgs/Clock) in **simulated time**, the time
base of the messages' headers: the latest header stamp played (states,
commands, the recorded ``/clock``; the recorded log times are the recorder's
wall clock, ~1.8e9 s), sent ahead of the first message of each new stamp and
repeated at ``clock_hz``; the recorded ``/clock`` (if any) is not replayed, so
sim-time nodes follow one clock, on the same time base as the headers.

With ``foxglove_port`` the replay is also served to the Foxglove app
(:class:`orbit_gnc.foxglove.server.LiveView`): every topic of the bag as a ROS 2
channel with its recorded schema, each message sent as it is played (and the
live answers as they come), plus the 3-D scene; playback starts once every DDS
topic is matched or a Foxglove client has subscribed (or ``wait_s`` passes).

Lockstep mode (``lockstep``). The per-step topics (states: Odometry,
``*Stamped`` and ``/clock``; the answer topics excluded) are grouped by
header stamp; step k's messages are published together (in recorded order;
with ``clock`` a ``/clock`` carrying the step's stamp goes first, the
recorded one is dropped), then the player waits until each answer topic
(``/orbit/thrust_cmd``, ``/orbit/torque_cmd``: those of the bag that a live
node publishes) delivers a message stamped exactly t_k, before step k+1.
After ``step_timeout_s`` [s] of wall clock the step is counted unanswered
and the next one goes. Step 0 is resent every ``resend_period_s`` until
answered (up to ``wait_s``): a reader can be matched before the answering
node's writer has matched it back, and the nodes answer a repeated stamp
from their cache, so a resend never changes what they compute.

``compare``: the answers are also collected in timed mode (where step 0 is
the same handshake, then the timing starts), and each answer is compared with
the recorded message of the same topic and stamp: the report holds the
count and the largest absolute difference per topic (0.0: bit for bit).
"""
from __future__ import annotations

import sys
import time
from collections import Counter
from dataclasses import dataclass, field

from orbit_gnc.bag.io.bag_reader import Bag
from orbit_gnc.bag.io.errors import BagError
from orbit_gnc.bag.io.qos_yaml import DURABILITY, RELIABILITY, code_of, parse_profiles
from orbit_gnc.ros.raw_types import message_class, stamp_ns as header_stamp_ns

# Keep-last depth of a best-effort topic (keep-all means nothing there).
PLAY_DEPTH = 1000
# Commands a live node publishes in answer to a state: not replayed in lockstep / compare.
ANSWER_TOPICS = ('/orbit/thrust_cmd', '/orbit/torque_cmd')
CLOCK_TOPIC = '/clock'
# Extra wait for the remaining answer topics once the states are matched and one
# answer topic has a publisher (a bag of the full graph replayed into one node) [s].
ANSWER_GRACE_S = 3.0


@dataclass
class PlayOptions:
    """Options of :func:`play`.

    Attributes
    ----------
    rate : float
        Playback speed factor (2 = twice as fast); timed mode only.
    topics : list of str or None
        Topics to play (None = all; in lockstep / compare mode all but the answers).
    loop : bool
        Start over at the end (timed mode only).
    clock : bool
        Publish /clock in simulated time: the latest header stamp played, at each new
        stamp and at ``clock_hz`` (timed), or the step's header stamp once per step
        (lockstep).
    clock_hz : float
        /clock publishing rate in timed mode [Hz].
    wait_s : float
        Longest wait for subscribers (and answer publishers) before the first message [s].
    lockstep : bool
        One step at a time, each waiting for its answers.
    step_timeout_s : float
        Lockstep: wall-clock wait for a step's answers before it counts as unanswered [s].
        Timed: how long a failed publish is retried, and the final wait for acknowledgements
        and answers [s].
    compare : bool
        Compare the answers with the recorded ones (implied answer collection).
    answer_topics : list of str or None
        Topics that answer a step (None = those of ``ANSWER_TOPICS`` in the bag that a
        live node publishes).
    resend_period_s : float
        Handshake (step 0) resend period [s].
    foxglove_port : int or None
        Also serve the replay to Foxglove on this WebSocket port (None: no).
    foxglove_host : str
        Address the Foxglove server listens on.
    progress : bool
        Show a progress bar on stderr: steps (lockstep) or messages played (timed).
    """

    rate: float = 1.0
    topics: list[str] | None = None
    loop: bool = False
    clock: bool = False
    clock_hz: float = 100.0
    wait_s: float = 10.0
    lockstep: bool = False
    step_timeout_s: float = 5.0
    compare: bool = False
    answer_topics: list[str] | None = None
    resend_period_s: float = 0.5
    foxglove_port: int | None = None
    foxglove_host: str = '127.0.0.1'
    progress: bool = False      # a tqdm bar on stderr (the CLI: when it is a terminal)


@dataclass
class PlayReport:
    """What a :func:`play` run delivered.

    ``published`` counts successful publishes (resends included), ``undelivered``
    publishes that failed after retrying, ``unmatched`` messages published while
    their topic had no matched subscriber, ``unacked_topics`` reliable topics with
    samples still unacknowledged at the end. ``steps``/``answered``/``unanswered``
    are set when answers are watched (lockstep or compare); ``compare`` maps an
    answer topic to ``{count, missing_recorded, max_abs_diff, max_abs_diff_stamp_ns,
    identical}``.
    """

    mode: str = 'timed'
    published: int = 0
    undelivered: int = 0
    undelivered_by_topic: dict = field(default_factory=dict)
    unmatched: int = 0
    unacked_topics: list = field(default_factory=list)
    answer_topics: list = field(default_factory=list)
    steps: int = 0
    answered: int = 0
    unanswered: int = 0
    unanswered_stamps_ns: list = field(default_factory=list)
    late_answers: int = 0
    malformed_answers: int = 0
    skipped_topics: list = field(default_factory=list)
    wall_s: float = 0.0
    steps_per_s: float = 0.0
    compare: dict = field(default_factory=dict)

    @property
    def complete(self) -> bool:
        """Every message delivered and (if watched) every step answered."""
        return self.undelivered == 0 and self.unanswered == 0 and not self.unacked_topics

    def to_dict(self) -> dict:
        from dataclasses import asdict
        d = asdict(self)
        d['unanswered_stamps_ns'] = d['unanswered_stamps_ns'][:100]
        d['complete'] = self.complete
        return d

    def lines(self) -> list[str]:
        out = [f'{self.mode}: published {self.published} messages, {self.undelivered} undelivered'
               + (f' {dict(self.undelivered_by_topic)}' if self.undelivered else '')
               + f', {self.unmatched} with no subscriber matched']
        if self.unacked_topics:
            out.append(f'unacknowledged samples left on {self.unacked_topics}')
        if self.answer_topics:
            rate = f', {self.steps_per_s:.0f} steps/s' if self.mode == 'lockstep' else ''
            out.append(f'steps: {self.steps}, answered {self.answered}, unanswered '
                       f'{self.unanswered} (answers on {", ".join(self.answer_topics)}; '
                       f'{self.wall_s:.2f} s wall{rate})')
            if self.unanswered_stamps_ns:
                shown = ', '.join(f'{ns * 1e-9:.9g}' for ns in self.unanswered_stamps_ns[:10])
                more = ' ...' if len(self.unanswered_stamps_ns) > 10 else ''
                out.append(f'unanswered stamps [s]: {shown}{more}')
            if self.late_answers:
                out.append(f'{self.late_answers} answers came after their step timed out')
        if self.skipped_topics:
            out.append(f'not replayed in lockstep (no per-step stamp): {self.skipped_topics}')
        for topic, c in self.compare.items():
            unit = 'N m' if 'torque' in topic else 'N'
            if not c['count']:
                out.append(f'compare {topic}: no answer to compare')
                continue
            verdict = 'bit for bit' if c['identical'] else (
                f"at t = {c['max_abs_diff_stamp_ns'] * 1e-9:.9g} s")
            out.append(f"compare {topic}: {c['count']} answers vs recorded, max |replayed - "
                       f"recorded| = {c['max_abs_diff']:.3g} {unit} ({verdict})"
                       + (f", {c['missing_recorded']} with no recorded message"
                          if c['missing_recorded'] else ''))
        return out


def _qos(qos_text: str):
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
    profiles = parse_profiles(qos_text)
    reliable = bool(profiles) and all(
        code_of(RELIABILITY, p.get('reliability', 'reliable')) == 1 for p in profiles)
    latched = bool(profiles) and all(
        code_of(DURABILITY, p.get('durability', 'volatile')) == 1 for p in profiles)
    if not profiles:
        reliable = True
    durability = DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE
    if reliable:   # lossless toward a reliable reader: a sample waits for its acknowledgement
        return QoSProfile(history=HistoryPolicy.KEEP_ALL, reliability=ReliabilityPolicy.RELIABLE,
                          durability=durability)
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=PLAY_DEPTH,
                      reliability=ReliabilityPolicy.BEST_EFFORT, durability=durability)


def _answer_qos():
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
    return QoSProfile(history=HistoryPolicy.KEEP_ALL, reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.VOLATILE)


def _is_step_topic(name: str, type_name: str) -> bool:
    """A per-step input: a header-stamped state (Odometry, ``*Stamped``) or /clock."""
    if name == CLOCK_TOPIC:
        return type_name == 'rosgraph_msgs/msg/Clock'
    short = type_name.rsplit('/', 1)[-1]
    return short == 'Odometry' or short.endswith('Stamped')



def _progress_bar(bag: Bag, session, opts: PlayOptions):
    """A tqdm bar on stderr over the steps (lockstep) or the messages played (timed); None if off."""
    if not opts.progress:
        return None
    from tqdm import tqdm
    if opts.lockstep:   # run_lockstep sets the total once it has grouped the steps
        total, unit = None, 'step'
    else:
        total, unit = sum(bag.topics[n].count for n in session.pubs if n in bag.topics), 'msg'
    return tqdm(total=total, unit=unit, desc='play', file=sys.stderr, leave=False, dynamic_ncols=True)


def play(bag: Bag, opts: PlayOptions, log=print) -> PlayReport:
    """Publish the bag (timed or lockstep); return what was delivered and answered.

    Raises
    ------
    BagError
        Unknown topic, unimportable type, a non-positive rate or timeout, an
        option that does not go with lockstep, or no live answer publisher.
    """
    import rclpy
    from rclpy.node import Node
    if opts.rate <= 0:
        raise BagError(f'--rate {opts.rate}: must be > 0')
    if opts.step_timeout_s <= 0:
        raise BagError(f'--step-timeout {opts.step_timeout_s}: must be > 0')
    if opts.lockstep and opts.loop:
        raise BagError('--loop does not go with --lockstep (a controller ignores the restarted stamps)')
    topics = bag.topics
    watch = opts.lockstep or opts.compare
    if opts.answer_topics and (missing := set(opts.answer_topics) - set(topics)):
        raise BagError(f'answer topics not in the bag: {sorted(missing)}')
    if opts.topics and (missing := set(opts.topics) - set(topics)):
        raise BagError(f'topics not in the bag: {sorted(missing)}')
    candidates = []
    if watch:
        candidates = list(opts.answer_topics or
                          [t for t in ANSWER_TOPICS if t in topics and t not in (opts.topics or ())])
        if not candidates:
            raise BagError('no answer topic: the bag has none of '
                           f'{list(ANSWER_TOPICS)} (or all are played); name them with --answer-topics')
    wanted = set(opts.topics) if opts.topics else set(topics) - set(candidates)
    wanted -= set(candidates)
    report = PlayReport(mode='lockstep' if opts.lockstep else 'timed')
    if opts.lockstep:
        skipped = sorted(n for n in wanted if not _is_step_topic(n, topics[n].type_name))
        report.skipped_topics = skipped
        wanted -= set(skipped)
    if opts.clock:
        wanted.discard(CLOCK_TOPIC)
    view = _live_view(bag, opts, log) if opts.foxglove_port is not None else None
    rclpy.init()
    node = Node('orbit_gnc_bag_player')
    session = None
    try:
        session = _Session(node, bag, opts, report, log)
        session.view = view
        for name in sorted(wanted):
            t = topics[name]
            try:
                cls = message_class(t.type_name)
            except (ImportError, AttributeError, ValueError):
                raise BagError(f'type {t.type_name} of {name} is not installed') from None
            session.pubs[name] = node.create_publisher(cls, name, _qos(t.qos_text))
        if opts.clock:
            from rclpy.qos import QoSProfile
            from rosgraph_msgs.msg import Clock
            session.clock_pub = node.create_publisher(Clock, CLOCK_TOPIC, QoSProfile(depth=10))
        for name in candidates:
            session.watch(name)
        session.wait_for_graph(required=bool(opts.answer_topics))
        t0 = time.monotonic()
        session.bar = _progress_bar(bag, session, opts)
        try:
            if opts.lockstep:
                session.run_lockstep()
            else:
                while True:
                    session.run_timed()
                    if not opts.loop or not rclpy.ok():
                        break
        finally:
            if session.bar is not None:
                session.bar.close()
        report.wall_s = time.monotonic() - t0
        if report.steps and report.wall_s > 0:
            report.steps_per_s = report.steps / report.wall_s
        session.finish()
        if opts.compare:
            session.compare()
        return report
    finally:
        if view is not None:
            view.close()
        if session is not None:
            session.executor.shutdown(timeout_sec=0.0)
        node.destroy_node()
        rclpy.try_shutdown()


def _live_view(bag: Bag, opts: PlayOptions, log):
    """The Foxglove server of a replay, every topic of the bag advertised with its schema."""
    from orbit_gnc.bag.io.msg_definition import full_definition
    from orbit_gnc.foxglove.server import LiveView, PortError
    try:
        view = LiveView(opts.foxglove_port, opts.foxglove_host, name=f'orbit_gnc bag {bag.path.name}')
    except PortError as exc:
        raise BagError(str(exc)) from None
    for name, t in sorted(bag.topics.items()):
        ch = t.channel
        text = ch.schema_text if ch is not None and ch.schema_encoding == 'ros2msg' else ''
        if not text:
            try:
                text = full_definition(t.type_name)
            except BagError:
                log(f'foxglove: {name} [{t.type_name}] has no schema; not served', file=sys.stderr)
                continue
        view.add_topic(name, t.type_name, text)
    log(f'foxglove: open connection {view.url} in the Foxglove app', file=sys.stderr)
    return view


class _Session:
    """Publishers, answer subscriptions and counters of one :func:`play` run."""

    def __init__(self, node, bag: Bag, opts: PlayOptions, report: PlayReport, log):
        from orbit_gnc.ros.spin import make_executor
        self.node, self.bag, self.opts, self.report, self.log = node, bag, opts, report, log
        self.pubs: dict = {}
        self.clock_pub = None
        self.answers: dict[str, dict[int, tuple]] = {}
        self.subs: dict = {}
        self.executor = make_executor()
        self.executor.add_node(node)
        self.failed = Counter()
        self.step_stamps: list[int] = []   # stamps of the played steps, in order
        self.waiting_ns: int | None = None
        self.view = None                   # orbit_gnc.foxglove.server.LiveView (or None)
        self.bar = None                    # tqdm progress bar (PlayOptions.progress)

    # -- answers ---------------------------------------------------------------
    def watch(self, topic: str) -> None:
        from geometry_msgs.msg import WrenchStamped

        from orbit_gnc.ros import wire
        box = self.answers.setdefault(topic, {})

        def on_raw(buf: bytes) -> None:
            if self.view is not None:
                self.view.forward(topic, buf)
            try:
                s = wire.decode_wrench(buf)
            except (wire.WireError, Exception):  # noqa: BLE001 - counted, never raised
                self.report.malformed_answers += 1
                return
            box.setdefault(s.stamp_ns, s.force + s.torque)

        self.subs[topic] = self.node.create_subscription(WrenchStamped, topic, on_raw,
                                                         _answer_qos(), raw=True)

    def _answered(self, stamp_ns: int) -> bool:
        return all(stamp_ns in box for box in self.answers.values())

    def _spin_until(self, predicate, timeout_s: float) -> bool:
        import rclpy
        end = time.monotonic() + timeout_s
        while not predicate():
            left = end - time.monotonic()
            if left <= 0 or not rclpy.ok():
                return predicate()
            self.executor.spin_once(timeout_sec=min(left, 0.05))
        return True

    # -- start-up --------------------------------------------------------------
    def wait_for_graph(self, required: bool) -> None:
        """Subscribers on every played topic; a live publisher on each answer topic."""
        deadline = time.monotonic() + self.opts.wait_s
        grace_end = None
        pubs = dict(self.pubs)
        if self.clock_pub is not None:
            pubs.setdefault(CLOCK_TOPIC, self.clock_pub)
        while time.monotonic() < deadline:
            states_ok = all(p.get_subscription_count() > 0 for p in pubs.values())
            live = [t for t, s in self.subs.items() if s.get_publisher_count() > 0]
            if states_ok and len(live) == len(self.subs):
                break
            if self.view is not None:
                self.view.tick()
                if not self.subs and self.view.watched():
                    break   # a Foxglove client watches: play for it
            # With answers watched, step 0 is resent until answered (every input a node
            # needs is then matched): a topic nobody reads (/clock with no sim-time node)
            # or an answer topic nobody publishes is given a grace period, not wait_s.
            some = any(p.get_subscription_count() > 0 for p in pubs.values())
            if some and live and (len(live) == len(self.subs) or not required):
                grace_end = grace_end or time.monotonic() + ANSWER_GRACE_S
                if time.monotonic() >= grace_end:
                    break
            self.executor.spin_once(timeout_sec=0.02)
        lonely = sorted(n for n, p in pubs.items() if p.get_subscription_count() == 0)
        if lonely and not (self.view is not None and self.view.watched()):
            self.log(f'no subscriber on {lonely}; playing anyway',
                     file=sys.stderr)
        silent = [t for t, s in self.subs.items() if s.get_publisher_count() == 0]
        if silent and not required:
            if len(silent) == len(self.subs):
                raise BagError(f'no live node publishes {silent} after {self.opts.wait_s:g} s: '
                               'start the controller first (or raise --wait)')
            self.log(f'no live publisher of {silent}: not waiting for them', file=sys.stderr)
            for t in silent:
                self.node.destroy_subscription(self.subs.pop(t))
                self.answers.pop(t)
        self.report.answer_topics = sorted(self.subs)

    # -- publishing --------------------------------------------------------------
    def publish(self, topic: str, pub, data: bytes) -> bool:
        """Publish once; on failure wait for acknowledgements and retry, then count it."""
        import rclpy
        from rclpy.duration import Duration
        if pub.get_subscription_count() == 0:
            self.report.unmatched += 1
        deadline = None
        while True:
            try:
                pub.publish(data)
                self.report.published += 1
                if self.view is not None:
                    self.view.forward(topic, data)
                    self.view.tick()
                return True
            except Exception as exc:  # noqa: BLE001 - rclpy's RCLError: the writer's history is full
                now = time.monotonic()
                deadline = deadline or now + self.opts.step_timeout_s
                if now >= deadline or not rclpy.ok():
                    self.failed[topic] += 1
                    self.report.undelivered += 1
                    self.report.undelivered_by_topic = dict(self.failed)
                    if self.failed[topic] == 1:
                        self.log(f'{topic}: publish failed for {self.opts.step_timeout_s:g} s, '
                                 f'message counted as undelivered ({exc})', file=sys.stderr)
                    return False
                pub.wait_for_all_acked(Duration(seconds=min(0.1, deadline - now)))
                self.executor.spin_once(timeout_sec=0.0)

    def _publish_clock(self, stamp_ns: int) -> None:
        from orbit_gnc.ros import wire
        self.publish(CLOCK_TOPIC, self.clock_pub, wire.clock_bytes(stamp_ns))

    def _publish_step(self, stamp_ns: int, msgs) -> None:
        if self.clock_pub is not None:
            self._publish_clock(stamp_ns)
        for topic, data in msgs:
            self.publish(topic, self.pubs[topic], data)

    def _handshake(self, stamp_ns: int, msgs) -> bool:
        """Send step 0 until it is answered (resent every resend_period_s, up to wait_s)."""
        end = time.monotonic() + max(self.opts.wait_s, self.opts.step_timeout_s)
        while True:
            self._publish_step(stamp_ns, msgs)
            left = end - time.monotonic()
            if self._spin_until(lambda: self._answered(stamp_ns),
                                min(self.opts.resend_period_s, max(left, 0.0))):
                return True
            if time.monotonic() >= end:
                return False

    def _steps(self):
        """(stamp, [(topic, data)]) per step, in stamp order, of the played per-step topics."""
        groups: dict[int, list] = {}
        for m in self.bag.messages(set(self.pubs)):
            try:
                stamp = header_stamp_ns(m.data)
            except Exception:  # noqa: BLE001 - too short to hold a stamp
                raise BagError(f'{m.topic}: a message too short for a stamp') from None
            group = groups.setdefault(stamp, [])
            if (m.topic, m.data) not in group:   # a state the plant resent: once is enough
                group.append((m.topic, m.data))
        return sorted(groups.items())

    # -- the two modes -----------------------------------------------------------
    def run_lockstep(self) -> None:
        import rclpy
        steps = self._steps()
        if not steps:
            raise BagError('lockstep: no per-step (stamped) message to play')
        if self.bar is not None:
            self.bar.reset(total=len(steps))
        rep = self.report
        for k, (stamp, msgs) in enumerate(steps):
            if not rclpy.ok():
                break
            self.step_stamps.append(stamp)
            if self.bar is not None:
                self.bar.update(1)
            if k == 0 and self.answers:
                ok = self._handshake(stamp, msgs)
            else:
                self._publish_step(stamp, msgs)
                ok = self._spin_until(lambda: self._answered(stamp), self.opts.step_timeout_s)
            rep.steps += 1
            if ok:
                rep.answered += 1
            else:
                rep.unanswered += 1
                rep.unanswered_stamps_ns.append(stamp)

    def run_timed(self) -> None:
        import rclpy

        from orbit_gnc.ros import wire
        opts = self.opts
        clock_pub = self.clock_pub
        clock_period = 1.0 / opts.clock_hz if opts.clock_hz > 0 else float('inf')
        # Simulated time: the header stamps of the per-step topics (and a recorded /clock),
        # read from the bag even where they are not played (--topics, the dropped /clock).
        stamped = {n for n, t in self.bag.topics.items() if _is_step_topic(n, t.type_name)}
        clock_only = stamped - set(self.pubs) if clock_pub is not None else set()
        if clock_pub is not None and not stamped:
            self.log('no header-stamped topic in the bag: /clock is not published', file=sys.stderr)
        messages = iter(self.bag.messages(set(self.pubs) | clock_only))
        first_ns = None
        start_wall = next_clock_wall = time.monotonic()
        sim_ns = None
        seen = set()
        pending = None
        if self.answers:  # the handshake: the first step's messages, until answered
            head, pending = [], None
            for m in messages:
                if m.topic in clock_only:
                    continue
                if (head and header_stamp_ns(m.data) != header_stamp_ns(head[0].data)) or \
                        not _is_step_topic(m.topic, m.type_name):
                    pending = m
                    break
                head.append(m)
            if head:
                stamp0 = header_stamp_ns(head[0].data)
                seen.add(stamp0)
                self.step_stamps.append(stamp0)
                self._handshake(stamp0, [(m.topic, m.data) for m in head])
                sim_ns = stamp0
                first_ns = head[0].log_time_ns
                start_wall = next_clock_wall = time.monotonic()

        def rest():
            if pending is not None:
                yield pending
            yield from messages

        for m in rest():
            if not rclpy.ok():
                break   # Ctrl-C / SIGTERM: rclpy's handler shut the context down
            if first_ns is None:
                # Start the clock at the first message, not before opening the
                # file: reading the first chunk takes a while.
                first_ns = m.log_time_ns
                start_wall = next_clock_wall = time.monotonic()
            due = start_wall + (m.log_time_ns - first_ns) * 1e-9 / opts.rate
            while True:
                now = time.monotonic()
                if clock_pub is not None and sim_ns is not None and now >= next_clock_wall:
                    clock_pub.publish(wire.clock_bytes(sim_ns))
                    next_clock_wall = now + clock_period
                if now >= due or not rclpy.ok():
                    break
                wait = min(due - now, 0.01)
                if clock_pub is not None:
                    wait = min(wait, max(0.0, next_clock_wall - now))
                if self.view is not None:
                    self.view.tick()
                if self.answers:
                    self.executor.spin_once(timeout_sec=wait)
                else:
                    time.sleep(wait)
            if not rclpy.ok():
                break
            stamp = header_stamp_ns(m.data) if m.topic in stamped else None
            if stamp is not None and (sim_ns is None or stamp > sim_ns):
                sim_ns = stamp
                if clock_pub is not None:   # the new time first, then what is stamped with it
                    self._publish_clock(sim_ns)
                    next_clock_wall = time.monotonic() + clock_period
            if m.topic in clock_only:
                continue
            self.publish(m.topic, self.pubs[m.topic], m.data)
            if self.bar is not None:
                self.bar.update(1)
            if self.answers and _is_step_topic(m.topic, m.type_name):
                if stamp not in seen:
                    seen.add(stamp)
                    self.step_stamps.append(stamp)

    def finish(self) -> None:
        """Wait for the last answers (when watched) and the acknowledgements; count what is left."""
        import rclpy
        from rclpy.duration import Duration
        from rclpy.qos import ReliabilityPolicy
        if not rclpy.ok():
            return
        rep = self.report
        if self.answers and not self.opts.lockstep:
            # Timed: the answers trail the states; wait while they keep coming.
            last_total = -1
            while rclpy.ok():
                total = sum(len(b) for b in self.answers.values())
                if all(self._answered(s) for s in self.step_stamps) or total == last_total:
                    break
                last_total = total
                self._spin_until(lambda: sum(len(b) for b in self.answers.values()) > total,
                                 self.opts.step_timeout_s)
            rep.steps = len(self.step_stamps)
            missing = [s for s in self.step_stamps if not self._answered(s)]
            rep.unanswered = len(missing)
            rep.unanswered_stamps_ns = missing
            rep.answered = rep.steps - rep.unanswered
        elif self.answers:
            self.executor.spin_once(timeout_sec=0.0)
            rep.late_answers = sum(1 for s in set(rep.unanswered_stamps_ns) if self._answered(s))
        if self.answers and rep.unanswered == 0:
            return  # an answer proves its step was delivered
        # Otherwise wait for the reliable acknowledgements (the reader's ACKNACK follows
        # the writer's heartbeat, every 3 s by Fast DDS's default: this takes up to ~3 s).
        end = time.monotonic() + self.opts.step_timeout_s
        pubs = dict(self.pubs)
        if self.clock_pub is not None:
            pubs[CLOCK_TOPIC] = self.clock_pub
        for topic, pub in sorted(pubs.items()):
            if pub.qos_profile.reliability != ReliabilityPolicy.RELIABLE:
                continue
            left = max(0.0, end - time.monotonic())
            if not pub.wait_for_all_acked(Duration(seconds=left)):
                rep.unacked_topics.append(topic)

    def compare(self) -> None:
        """Each answer against the recorded message of the same topic and stamp."""
        import numpy as np

        from orbit_gnc.ros import wire
        recorded: dict[str, dict[int, tuple]] = {t: {} for t in self.answers}
        for m in self.bag.messages(set(self.answers)):
            s = wire.decode_wrench(m.data)
            recorded[m.topic].setdefault(s.stamp_ns, s.force + s.torque)
        played = set(self.step_stamps)
        for topic, box in sorted(self.answers.items()):
            rec = recorded[topic]
            stamps = sorted(s for s in box if s in played)
            both = [s for s in stamps if s in rec]
            c = {'count': len(both), 'missing_recorded': len(stamps) - len(both),
                 'max_abs_diff': 0.0, 'max_abs_diff_stamp_ns': None, 'identical': True}
            if both:
                a = np.array([box[s] for s in both], dtype=float)
                b = np.array([rec[s] for s in both], dtype=float)
                diff = np.abs(a - b).max(axis=1)
                i = int(np.argmax(diff))
                c.update(max_abs_diff=float(diff[i]), max_abs_diff_stamp_ns=both[i],
                         identical=bool(np.array_equal(a, b)))
            self.report.compare[topic] = c
