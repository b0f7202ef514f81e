"""Publishing under flow control: back-pressure in lockstep, a counted drop in real time.

With the KEEP_ALL profiles of :mod:`orbit_gnc.ros.qos`, rmw_fastrtps blocks a
``publish`` while a reliable reader (the recorder, a controller) has not
acknowledged the writer's history, and raises ``RCLError`` (a RuntimeError)
when that lasts. A lockstep plant must never run ahead of its record, so it
publishes again until the sample is taken or ``max_wait_s`` passes; a
real-time plant must keep its period, so it drops the sample and counts it.
Either way nothing is lost silently: ``waits`` and ``dropped`` are reported
on /diagnostics and in the run's result.
"""
from __future__ import annotations

import time


class FlowControl:
    """Counters and policy shared by every publisher of one node.

    Parameters
    ----------
    blocking : True: retry a refused publish (lockstep); False: count it as dropped (real time)
    max_wait_s : wall-clock limit of one blocked publish before it counts as dropped [s]
    """

    def __init__(self, blocking: bool, max_wait_s: float = 60.0):
        self.blocking = blocking
        self.max_wait_s = max_wait_s
        self.waits = 0        # publishes that had to wait for a slow reader
        self.dropped = 0      # samples never handed to DDS
        self.dropped_by_topic: dict[str, int] = {}

    def publish(self, pub: 'FlowPublisher', data) -> bool:
        """Publish ``data`` (a message or CDR bytes) on ``pub``; False when it was dropped."""
        try:
            pub.pub.publish(data)
            return True
        except RuntimeError:
            if not self.blocking or not pub.context_ok():
                return self._drop(pub)
        self.waits += 1
        deadline = time.monotonic() + self.max_wait_s
        while time.monotonic() < deadline:
            try:
                pub.pub.publish(data)
                return True
            except RuntimeError:
                if not pub.context_ok():
                    break
        return self._drop(pub)

    def _drop(self, pub) -> bool:
        self.dropped += 1
        self.dropped_by_topic[pub.topic_name] = self.dropped_by_topic.get(pub.topic_name, 0) + 1
        return False


class FlowPublisher:
    """A publisher whose ``publish`` goes through a :class:`FlowControl`."""

    def __init__(self, node, pub, flow: FlowControl):
        self._node = node
        self.pub = pub
        self.flow = flow
        self.topic_name = pub.topic_name

    def publish(self, data) -> bool:
        return self.flow.publish(self, data)

    def context_ok(self) -> bool:
        return self._node.context.ok()

    def __getattr__(self, name):  # get_subscription_count, wait_for_all_acked, ...
        return getattr(self.pub, name)


def flow_publisher(node, msg_type, topic: str, qos, flow: FlowControl | None = None) -> FlowPublisher:
    """``node.create_publisher`` whose publish waits for slow readers (a controller's answer:
    the lockstep plant waits for it anyway, so waiting is never worse than failing)."""
    return FlowPublisher(node, node.create_publisher(msg_type, topic, qos),
                         flow if flow is not None else FlowControl(blocking=True))
