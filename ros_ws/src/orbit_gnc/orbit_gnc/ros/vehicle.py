"""One spacecraft of the plant node: its mission plant, signal publishers and command inputs.

Topic names are relative (``orbit/relative_state``, or ``sat1/orbit/relative_state``
for a formation member), so the node's namespace and remapping apply as in any ROS
package. Each signal goes out as CDR bytes (:mod:`orbit_gnc.ros.wire`); each command
input is checked (:class:`~orbit_gnc.ros.commands.CommandChecker`) against its
port's frame and field.
"""
from __future__ import annotations

from geometry_msgs.msg import AccelStamped, WrenchStamped
from nav_msgs.msg import Odometry

from orbit_gnc.ros import wire
from orbit_gnc.ros.commands import CommandChecker
from orbit_gnc.ros.conversions import ns_to_stamp, set_vector3
from orbit_gnc.ros.flow import FlowPublisher
from orbit_gnc.ros.qos import COMMAND_QOS, STATE_QOS
from orbit_gnc_core.formation import namespaced


class Vehicle:
    """Publishers and command subscriptions of one plant (``member`` '' for a single spacecraft).

    ``controllers``: the gate names of this vehicle's command ports (``position`` or
    ``sat1/position``), each mapped to its :class:`~orbit_gnc_core.ports.CommandPort`.
    """

    def __init__(self, node, member: str, plant, flow, roles, on_command, on_malformed):
        self.member, self.plant = member, plant
        self.pubs, self.enc = {}, {}
        for sig in plant.signals:
            msg_type = AccelStamped if sig.kind == 'accel' else Odometry
            topic = namespaced(member, sig.name)
            self.pubs[sig.name] = FlowPublisher(node, node.create_publisher(msg_type, topic, STATE_QOS), flow)
            if sig.kind == 'accel':
                msg = AccelStamped()
                msg.header.frame_id = sig.frame
                self.enc[sig.name] = msg
            else:
                self.enc[sig.name] = wire.OdometryEncoder(sig.frame, sig.child_frame)
        self.essential = [s for s in plant.signals if s.law_input]
        self.optional = [s for s in plant.signals if not s.law_input]
        self.ports, self.checkers, self.subs = {}, {}, {}
        for port in plant.commands:
            if port.role not in roles:
                continue
            name = f'{member}/{port.role}' if member else port.role
            self.ports[name] = port
            self.checkers[name] = CommandChecker(port.frame, port.field)
            self.subs[name] = wire.subscribe(
                node, WrenchStamped, namespaced(member, port.topic),
                lambda m, n=name: on_command(n, m), COMMAND_QOS,
                on_malformed=lambda exc, n=name: on_malformed(n, exc))

    @property
    def controllers(self) -> list[str]:
        return list(self.ports)

    def role_of(self, name: str) -> str:
        return self.ports[name].role

    def publish(self, sig, t_ns: int) -> None:
        """Publish signal ``sig`` of the plant at ``t_ns``."""
        value = self.plant.read(sig.name)
        if sig.kind == 'pv':
            data = self.enc[sig.name].pv(t_ns, value[:3], value[3:])
        elif sig.kind == 'attitude':
            data = self.enc[sig.name].attitude(t_ns, *value)
        else:
            data = self.enc[sig.name]
            ns_to_stamp(t_ns, data.header.stamp)
            set_vector3(data.accel.linear, value)
        self.pubs[sig.name].publish(data)

    def publishers(self):
        return list(self.pubs.values())
