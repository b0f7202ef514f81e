# Fuel-optimal MPC (L1 delta-v cost, shrinking horizon to a deadline, then station keeping),
# as a ROS graph (orbit-gnc launch leo_mpc_fuel) or in-process. Defaults: config/leo.yaml, controller.mpc_fuel.
extends: leo
description: LEO orbit correction with the fuel-optimal MPC (HiGHS LP)
controller:
  kind: mpc_fuel
