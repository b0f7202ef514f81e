# LEO orbit correction (paper 000, Yasini, Roshanian & Taghavipour), base scenario.
# SI units; angles in degrees only here, at the edge (names say _deg).
mission: leo                  # orbit_gnc_core.missions.leo: plant, laws, parameters, schema
description: LEO orbit correction around a 500 km sun-synchronous-like reference orbit
constants: {}                 # overrides of orbit_gnc_core.constants.EarthConstants (mu_m3_s2, r_eq_m, j2, omega_rad_s)
orbit:                        # reference orbit, tables 1-2
  altitude_m: 500000.0        # above the equatorial radius; the paper's 620 km variant: --altitude 620000
  eccentricity: 0.0
  inclination_deg: 97.0
  raan_deg: 75.0
  arg_perigee_deg: 55.0
  true_anomaly_deg: 0.0
reference_model: j2           # what the reference orbit feels: keplerian | j2 | j2_drag (see docs/leo_model.md)
spacecraft:                   # table 3
  mass_kg: 100.0
  drag_coefficient: 2.5
  area_m2: 1.3
atmosphere:
  model: vallado              # vallado (piecewise table 8-4) | single_band (band holding the reference altitude)
  corotating: true            # drag on the velocity relative to an atmosphere rotating with the Earth
initial_state_hill:           # chaser relative to the reference, Hill frame (x radial, y along-track, z normal)
  position_m: [1000.0, 1000.0, 1000.0]
  velocity_m_s: [0.0, 0.0, 0.0]
simulation:
  duration_s: 22800.0         # about 4 orbits of 5677 s
  control_dt_s: 60.0          # controller sample time (ZOH). The paper gives none: 60 s is the shortest
                              # at which its Np = 10 horizon (600 s) converges; 10 s and 30 s diverge (docs/leo_model.md)
  plant_step_s: 1.0           # RK4 substep of the truth model
  integrator: rk4             # rk4 (lockstep, deterministic) | dop853 (adaptive reference)
thrusters:
  max_force_N: [0.2, 0.2, 0.2]   # one thruster per Hill axis
controller:
  kind: mpc                   # mpc | lqr | lqr_saturated | pd | mpc_fuel
  mpc:
    np: 10                    # prediction horizon [steps]
    nc: 4                     # control horizon [steps]; inputs held after nc
    q: [0.015, 0.015, 0.015]  # output weight [1/m^2]
    r: [0.08, 0.08, 0.08]     # input weight [1/N^2]
    output_min_m: [0.0, 0.0, 0.0]         # eq 17: no altitude loss (0 <= dx) and the others
    output_max_m: [5000.0, 5000.0, 5000.0]  # eq 17 dx_max, dy_max, dz_max (paper gives no values)
    discretisation: zoh       # zoh (exact) | euler (the paper's eq 10)
    feedforward: true         # eq 18: disturbance feed-forward from the controller's J2 + drag model
    soft_penalty: 0.05        # soft fallback: price of a bound violation relative to one step's output weight
    terminal: none            # none (the paper's form: inputs held after nc) | riccati (after nc the terminal
                              # LQR, and its cost to go as terminal cost: stable for every horizon;
                              # docs/leo_stable_mpc.md, scenario leo_mpc_stable)
    terminal_region_m: 1000.0 # riccati: the terminal LQR is the most aggressive one whose invariant set
                              # (thrust within limits) holds every position within this box, at rest
    soft: fallback            # fallback (hard QP, then the soft QP if infeasible) | l1 (one exact-penalty QP)
    l1_penalty: 3.0           # l1: price of 1 km of bound violation (QP cost normalised to a unit Hessian);
                              # 5 and more chase the infeasible dy, dz >= 0 and diverge (docs/leo_stable_mpc.md)
    osqp:
      eps_abs: 1.0e-6
      eps_rel: 1.0e-6
      max_iter: 10000
      # No polishing (OSQP's default). On this normalised QP it buys little accuracy:
      # the first move's distance to the eps 1e-10 solution (bench/bench_leo.py) is
      # 2.5e-7 vs 1.6e-7 N median at Np 10, 3.6e-6 N both ways at Np 20, 1.1e-4 vs
      # 5.9e-5 N at Np 80 (limit 0.2 N), while it costs a third of each solve
      # (Np 10: 18 vs 27 us a step). The paper case keeps its 3,420 s and 16.0 m/s.
      polishing: false
      # Convergence checked every 10 iterations (OSQP's default: 25): most steps
      # converge within 10 (38 vs 30 us a solve, with polishing, when measured).
      check_termination: 10
  mpc_fuel:                   # fuel-optimal MPC (L1 delta-v cost, deadline), control/mpc_fuel.py
    horizon_s: 3600.0         # longest plan [s] (60 steps at 60 s): holds the paper's manoeuvre
                              # (deadline 3,120 s) from the first step
    hold_horizon_s: 600.0     # after the deadline: receding plan that is at rest at the origin this far ahead [s]
    time_factor: 1.2          # deadline = 1.2 x the fewest steps that can null the state (LP, hard bounds):
                              # settle 3,060 s (1.23 x the LP minimum time), delta-v 7.58 m/s (1.08 x the LP bound)
    output_min_m: [0.0, null, null]       # eq 17's no-altitude-loss bound dx >= 0 (exact L1 penalty). The dy, dz >= 0
                                          # bounds cannot hold from the paper's start at 0.2 N (LP: the least-violation
                                          # plans go 575 to 600 m below dy = 0) and pricing them costs 14.1 m/s instead
                                          # of 7.6, settle 3,840 s (run mpc_fuel_eq17_all, docs/leo_frontier.md)
    output_max_m: [5000.0, 5000.0, 5000.0]  # eq 17 dx_max, dy_max, dz_max, as controller.mpc
    feedforward: true         # eq 18: the disturbance estimate held over the horizon
    bound_penalty_m_s_per_m: 0.1     # exact penalty: m/s of delta-v per m of bound violation (above the LP's
                                     # multipliers, about 0.005 from the paper's start: the bound holds when it can)
    bound_slack: per_step     # per_step: the price on the sum of the plan's violations; peak: on each side's
                              # largest violation over the plan (the excursion; run mpc_fuel_eq17_peak)
    terminal_penalty_m_s_per_m: 0.1  # exact penalty per m (and per mm/s) of terminal miss (multipliers about 0.007
                                     # per m and 0.0035 per mm/s near the minimum time)
    replan_miss_m: 1.0        # a terminal miss above this (position [m], or velocity x dt) plans a new deadline
  lqr:
    feedforward: false        # the paper's LQR has no disturbance feed-forward
  pd:
    kp_N_per_m: [2.0e-4, 2.0e-4, 2.0e-4]
    kd_N_s_per_m: [2.0e-2, 2.0e-2, 2.0e-2]
