"""attitude_pd_node: the attitude controller of any mission, as a ROS node.

The scenario's mission (``orbit_gnc_core.missions``) gives the law (a quaternion-error
PD hold, a PD torque law on Euler angles, ...) and its parameters; this node subscribes to the law's inputs (``orbit/attitude``, ...)
and answers each attitude with one ``orbit/torque_cmd`` (geometry_msgs/WrenchStamped,
frame ``body``). Gains, limits and the command may change at run time (used from the
next state on). See :mod:`orbit_gnc.ros.law_node`.
"""
from __future__ import annotations

from orbit_gnc.ros.law_node import LawNode
from orbit_gnc.ros.spin import run


class AttitudePdNode(LawNode):
    """Attitude (and what else the law reads) in, torque command out."""

    def __init__(self):
        super().__init__('attitude_pd_node', 'attitude')


def main(args=None) -> int:
    return run(AttitudePdNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
