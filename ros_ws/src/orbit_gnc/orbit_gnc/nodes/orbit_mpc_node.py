"""orbit_mpc_node: the position controller of any mission, as a ROS node.

The scenario's mission (``orbit_gnc_core.missions``) gives the law (an MPC, LQR or PD
position law, a PD force law, ...) and its parameters; this node
subscribes to the law's inputs (``orbit/relative_state``, ...) and answers each state
with one ``orbit/thrust_cmd`` (geometry_msgs/WrenchStamped) stamped with the state's
stamp. See :mod:`orbit_gnc.ros.law_node` for the pairing, the resend cache, the
skipped-state counter and /diagnostics.
"""
from __future__ import annotations

from orbit_gnc.ros.law_node import LawNode
from orbit_gnc.ros.spin import run


class OrbitMpcNode(LawNode):
    """Relative state (and what else the law reads) in, thrust command out."""

    def __init__(self):
        super().__init__('orbit_mpc_node', 'position')


def main(args=None) -> int:
    return run(OrbitMpcNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
