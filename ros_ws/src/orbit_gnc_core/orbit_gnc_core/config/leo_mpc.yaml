# The paper's MPC run (Np = 10, Nc = 4, Q, R of table 3), as a ROS graph or in-process.
extends: leo
description: LEO orbit correction with constrained MPC (OSQP)
controller:
  kind: mpc
