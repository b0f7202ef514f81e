"""Controllers (MPC on OSQP, LQR, PD), the CW prediction model and the LP performance bounds."""
