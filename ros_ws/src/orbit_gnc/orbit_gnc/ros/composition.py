"""Nodes hosted in another node's process (ROS 2 composition): the composed recorder.

``orbit-gnc launch --bag B --record-composed`` runs ``mcap_recorder_node`` inside the
plant's process, on the plant's executor, instead of as a process of its own. The
nodes still talk over DDS, but Fast DDS delivers between endpoints of one process
intra-process: no shared-memory transport and no wake-up of a third process per
message, which on two cores is most of what a separate recorder costs (measured in
docs/ros_interfaces.md, "The record's cost"). The bag is the same, message for message.

The price is isolation: the recorder then shares the plant's fate. Killing the plant's
process kills the recorder (the bag is recovered and verified afterwards, as after a
recorder's death), and the recorder can no longer be killed or paused alone. A write
failure (full disk) still ends only the recording: the recorder leaves the executor,
the plant runs on, and ``bag verify`` reports the bag incomplete.
"""
from __future__ import annotations

from rclpy.parameter import Parameter


def composed_recorder(plant) -> list:
    """The recorder to host beside ``plant`` (its ``record_bag`` parameter), or none."""
    bag = plant.params.values['record_bag']
    if not bag:
        return []
    from orbit_gnc.nodes.mcap_recorder_node import McapRecorderNode

    scenario = plant.get_parameter('scenario').value
    return [McapRecorderNode(parameter_overrides=[Parameter('output', value=bag),
                                                  Parameter('scenario_yaml', value=scenario)])]
