# The fuel-optimal MPC with every eq 17 bound priced on its largest violation (issue 11: "violations
# minimal otherwise", over the closed loop). From the paper's start at 0.2 N no plan keeps dy >= 0;
# priced per m of each side's peak, the shrinking-horizon plan minimises the manoeuvre's excursion
# itself, and the closed loop ends at the least excursion the LP allows for its own manoeuvre time
# (docs/leo_frontier.md, "The fuel MPC priced on the peak").
extends: leo
description: LEO orbit correction with the fuel-optimal MPC, every eq 17 bound priced on its peak violation
controller:
  kind: mpc_fuel
  mpc_fuel:
    output_min_m: [0.0, 0.0, 0.0]      # eq 17's three lower bounds, as controller.mpc
    bound_slack: peak
    bound_penalty_m_s_per_m: 1.0       # per m of each side's peak (the price scan: docs/leo_frontier.md)
    terminal_penalty_m_s_per_m: 10.0   # above the bound's price, so that no plan buys a smaller excursion with
                                       # a terminal miss (which plans the deadline anew)
