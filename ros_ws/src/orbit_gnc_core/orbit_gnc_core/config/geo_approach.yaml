# GEO final approach (Kosari & Beglari 2017, paper 001): the one source of truth for the
# orbits, spacecraft, gains, limits, initial attitude cases, PSO and Monte Carlo defaults.
# Units are in the key names; angles in degrees and lengths in km only where the paper's
# tables are (converted to SI by orbit_gnc_core.geo.scenario).
name: geo_approach
mission: geo                     # orbit_gnc_core.missions.geo
constants:
  mu_km3_s2: 398601.2            # paper eq 1 [27]; = constants.MU_EARTH_GEO_PAPER_M3_S2
target_orbit:                    # table 2
  a_km: 42164.16
  e: 0.001
  i_deg: 0.0
  argp_deg: 25.0
  raan_deg: 60.0
  nu_deg: 34.0
chaser:                          # table 3; the orbit reading that reproduces R_rel0 to 0.06 m
  delta_a_km: 60.0               # semi-major axis below the target's, same e, i, omega, RAAN, nu
  mass_kg: 1082.578
  inertia_kg_m2: [3770.0, 730.0, 4020.0]   # principal Ixx, Iyy, Izz
  # Body-fixed controlled point (e.g. docking port / navigation reference) for the
  # physically consistent lever-arm coupling; not in the paper: a corner of a 2 m bus.
  lever_arm_body_m: [1.0, 1.0, 1.0]
  wheel_momentum0_Nms: [0.0, 0.0, 0.0]
initial_attitude:                # table 4: 3-2-1 angles of body w.r.t. the orbital frame and
  calm:                          # their *Euler-angle* rates (converted to body rates)
    euler_deg: [0.5, 0.5, 0.5]             # [phi, theta, psi]
    euler_rates_deg_s: [0.01, 0.01, 0.01]
  tumbling:
    euler_deg: [3.0, 2.5, 4.0]
    euler_rates_deg_s: [2.5, 2.5, 2.5]
gains:
  # The paper gives no units for the force gains. per_km: K_PF in N/km, K_DF in N s/km
  # (default: ~109 N peak, days-long drift phase); per_m: N/m and N s/m (~109 kN, ~10 min).
  unit: per_km
  decoupled:                     # table 5, axes X_I, Y_I, Z_I
    kp_force: [1.0, 2.0, 5.6327]
    kd_force: [27.7729, 34.5266, 11.4669]
  coupled:                       # table 6
    kp_force: [3.5922, 1.0, 8.8521]
    kd_force: [29.9713, 20.9254, 16.4534]
  attitude:                      # table 7, read as N m/rad and N m s/rad
    kp_torque_Nm_per_rad: [15.0, 25.0, 15.0]
    kd_torque_Nms_per_rad: [69.7920, 93.3668, 57.5926]
limits:
  thrust_max_N: null             # per axis; null = unlimited (the paper states none)
  torque_max_Nm: null            # per axis; null = unlimited
model:
  coupling: lever_arm            # none | paper | lever_arm (default of tune and campaign)
  attitude_control: euler321     # off | euler321 (eq 29) | quaternion
  # omega_RI (eq 12): true adds the held thrust's out-of-plane part (-r a_h/h about z_R: the
  # orbital frame turns when thrust leaves the plane); false = the paper's printed
  # omega_RI = [0, -h/r^2, 0] (eq 13-14). One switch for the plant's paper coupling and the
  # torque law, in the batch kernel, the in-process loop and the node graph alike.
  # docs/geo_model_choices.md: it decides whether the tumbling paper-coupling run converges.
  orbital_rate_thrust_term: true
simulation:
  dt_s: 1.0                      # RK4 step (and control ZOH period)
  approach_radius_m: 100.0       # approach = |rho| below this, and it stays
  settle_angle_deg: 1.0          # attitude settled = principal angle to R below this, and stays
  diverge_radius_m: 1.0e8        # |rho| beyond this (or non-finite) = diverged, masked
  euler_warn_deg: 85.0           # |theta| beyond this = flagged near the 3-2-1 singularity
  per_m:                         # horizon and figure sampling per gain reading
    duration_s: 3000.0
    record_every_steps: 2
  per_km:
    duration_s: 1036800.0        # 12 days
    record_every_steps: 600
graph:                           # the case `orbit-gnc launch geo_approach` runs, and the default of
  gains: coupled                 # orbit_gnc_core.geo.closed_loop.run_closed_loop_geo (its reference)
  gain_unit: per_m               # per_m: ~10 min approach, fits a short graph run; per_km: 12 days
  coupling: lever_arm
  attitude_case: calm
  attitude_control: euler321     # euler321 (eq 28-29) | quaternion | off
  duration_s: 3000.0             # (orbital_rate_thrust_term: default model.orbital_rate_thrust_term)
pso:                             # table 1 defaults; w = (n_max - n)/n_max (print: N, typo)
  particles: 500
  iterations: 50
  c0: 1.0
  c1: 2.0
  c2: 2.0
  seed: 0
  velocity_max_fraction: 0.5     # |v| per dimension below this fraction of the bound width
  coupling: lever_arm            # both objectives
  attitude_control: euler321     # both objectives
  gain_unit: per_m               # paper objective; per_km needs a 12-day horizon (pso/objective.py)
  attitude_case: calm            # paper objective (physical: pso.physical.attitude_case)
  duration_s: 2000.0             # paper objective (physical: pso.physical.duration_s)
  dt_s: 1.0                      # paper objective (physical: pso.physical.dt_s)
  bounds:                        # paper objective: [min, max] in the gain_unit reading, per axis
    kp_force: [0.1, 20.0]
    kd_force: [1.0, 100.0]
    kp_torque: [1.0, 100.0]
    kd_torque: [5.0, 300.0]
  objective:
    kind: physical               # physical | paper (the objective before issue 11: old results
                                 # reproduce bit for bit; its optimum sits on the bounds above)
    # paper objective: J = dv + w_t t_app/1000 s + w_e |rho_T|/100 m + w_a alpha_T/deg, with the
    # keys above (gain_unit, coupling, attitude_case, duration_s, dt_s, bounds) and no limits
    w_time_per_1000s: 10.0       # m/s per 1000 s of approach time (horizon if never reached)
    w_final_error_per_100m: 100.0 # m/s per 100 m of final range
    w_attitude_per_deg: 1.0      # m/s per deg of final attitude error
  physical:                      # objective.kind physical: the bus's actuators, the mission's terms
    thrust_max_N: 22.0           # per axis: one 22 N bipropellant thruster per direction (a GEO bus's RCS)
    torque_max_Nm: 0.2           # per axis: a 0.2 N m reaction wheel (a GEO bus's class)
    attitude_case: tumbling      # the attitude gains only matter with something to do (table 4)
    duration_s: 5400.0           # horizon per evaluation [s]: 1.6x the 22 N minimum time (~3400 s for 60 km)
    dt_s: 1.0                    # RK4 step and control period [s]
    search: log                  # log: the swarm flies log10 of the gains (bounds span decades) | linear
    bounds:                      # [min, max], SI: N/m, N s/m, N m/rad, N m s/rad (no gain_unit reading)
      kp_force: [0.1, 20.0]      # the linear region of the 22 N loop: 22/kp = 1.1 m to 220 m
      kd_force: [0.01, 10000.0]  # above ~2 m/dt = 2165 N s/m the 1 s hold is unstable in the linear region
      kp_torque: [0.01, 1000.0]
      kd_torque: [0.1, 10000.0]  # hold limit 2 I/dt: 7540, 1460, 8040 N m s/rad
    weights:                     # J [m/s] = sum of these terms
      w_delta_v: 1.0             # m/s per m/s of delta-v (the unit of J)
      w_time_per_h: 40.0         # m/s per hour of approach time (|rho| < approach_radius_m and stays;
                                 # the horizon if never)
      w_miss_per_km: 100.0       # m/s per km of final range, when the approach radius is not reached
      w_settle_per_h: 50.0       # m/s per hour of attitude settle time (settle_angle_deg; horizon if never)
      w_attitude_per_deg: 1.0    # m/s per deg of final attitude error
      w_torque_impulse_per_kNms: 10.0  # m/s per 1000 N m s of torque impulse (wheel effort)
      w_thruster_cycle: 0.1      # m/s per full swing of the thrust command (2 thrust_max_N of
                                 # force variation: valve cycling; charges the chattering of high gains)
      w_wheel_cycle: 0.1         # m/s per full swing of the torque command (2 torque_max_Nm)
campaign:
  cases: 64
  seed: 1
  gain_unit: per_m
  coupling: lever_arm
  attitude_case: calm
  attitude_control: euler321
  gains: coupled
  duration_s: 3000.0
  dt_s: 1.0
  sigma:                         # 1-sigma Gaussian dispersions
    attitude_deg: 1.0
    rate_deg_s: 0.01
    position_m: 500.0
    velocity_m_s: 0.1
    mass_fraction: 0.02
    gain_fraction: 0.05
