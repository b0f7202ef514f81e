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
# A real-time controller's subscription to the states it answers (law node parameter
# state_queue: latest): depth 1, so a controller that fell behind answers the newest state,
# not a queue of states the plant has already stepped past (their answers would all be stale).
# The states it never sees are counted by the node (states_skipped).
LATEST_STATE_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST, depth=1,
    reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE)
CLOCK_QOS = STATE_QOS
DIAGNOSTICS_QOS = STATE_QOS
