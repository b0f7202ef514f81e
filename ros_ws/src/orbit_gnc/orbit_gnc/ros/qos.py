"""QoS profiles of the graph, chosen once so every node and tool agrees.

Nothing the graph publishes may be lost without a count, so every topic is
reliable with KEEP_ALL history: a reader that falls behind (a recorder
under load, a controller paused for a moment) makes the writer's history
fill, and the writer then blocks instead of overwriting (measured with
rmw_fastrtps: ``publish`` blocks, then raises ``RCLError`` "cannot publish
data" when the history stays full; ``orbit_gnc.ros.flow`` turns that into
back-pressure in lockstep and into a counted drop in real time). Volatile
durability: a late joiner must not act on an old state. /clock is
published reliable, which is compatible with the best-effort subscription
rclpy's TimeSource makes (a best-effort reader never blocks the writer).
"""
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

STATE_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_ALL, depth=1,
    reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE)
COMMAND_QOS = STATE_QOS
CLOCK_QOS = STATE_QOS
DIAGNOSTICS_QOS = STATE_QOS
