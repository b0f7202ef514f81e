# The stable quadratic MPC (issue 11): the paper's weights and horizon (Np = 10, Nc = 4, dt 60 s),
# with the terminal LQR and its cost to go after the control horizon (docs/leo_stable_mpc.md).
extends: leo
description: LEO orbit correction with the stable quadratic MPC (terminal Riccati ingredients, OSQP)
controller:
  kind: mpc
  mpc:
    terminal: riccati
    soft: l1                  # exact penalty (docs/leo_stable_mpc.md: bounds exact whenever the plan can keep them)
