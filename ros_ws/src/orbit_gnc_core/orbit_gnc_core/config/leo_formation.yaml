# Four chasers around one reference orbit, each with its own initial error and its own
# controller, each under its own namespace (/sat1/orbit/...), all stepping in lockstep
# on one /clock. A member is the base scenario (leo) with the member's overrides.
# sat1 is the paper's MPC case: it equals leo_mpc bit for bit.
extends: leo
description: LEO formation of four chasers (two MPC, two LQR) around one reference orbit
formation:
  - name: sat1
    controller: {kind: mpc}
  - name: sat2
    controller: {kind: mpc}
    initial_state_hill: {position_m: [800.0, 500.0, -500.0], velocity_m_s: [0.0, 0.0, 0.0]}
  - name: sat3
    controller: {kind: lqr}
    initial_state_hill: {position_m: [20.0, -30.0, 10.0], velocity_m_s: [0.0, 0.0, 0.0]}
  - name: sat4
    controller: {kind: lqr}
    initial_state_hill: {position_m: [-10.0, 40.0, -20.0], velocity_m_s: [0.0, 0.0, 0.0]}
