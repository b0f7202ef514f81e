"""The plant node's own parameters (any mission): stepping, waits, sources, outputs.

The mission adds its plant parameters (limits, model choices) through
:meth:`orbit_gnc_core.ports.Mission.params` (role ``plant``).
"""
from __future__ import annotations

from orbit_gnc.ros.params import ParamSpec


def plant_node_specs(dt_s: float, duration_s: float, roles) -> list[ParamSpec]:
    roles = list(roles)
    return [
        ParamSpec('mode', 'lockstep', 'lockstep: wait for every controller each step; '
                  'realtime: wall-clock timer with zero-order hold', choices=('lockstep', 'realtime'),
                  read_only=True),
        ParamSpec('rate_factor', 1.0, 'realtime mode: simulated seconds per wall second',
                  lo=0.01, hi=100000.0),
        ParamSpec('duration_s', duration_s, 'simulated run length [s]',
                  lo=0.0, hi=1.0e8, read_only=True),
        ParamSpec('control_dt_s', dt_s, 'control step (ZOH) [s]', lo=1.0e-3, hi=3600.0, read_only=True),
        ParamSpec('controllers', roles, 'control roles the plant waits for each lockstep step',
                  choices=('position', 'attitude'), read_only=True),
        ParamSpec('command_timeout_s', 5.0, 'lockstep: wall-clock wait for a command before the '
                  'plant coasts and declares the controller lost; realtime: longest wait for the '
                  "controllers' first answers before the clock starts [s]", lo=1.0e-3, hi=600.0),
        ParamSpec('lost_wait_s', 0.2, 'lockstep: wall-clock wait per step for a lost controller [s]',
                  lo=0.0, hi=600.0),
        ParamSpec('respawn_wait_s', 0.0, 'lockstep: wall-clock hold for a controller whose node '
                  'left the graph, awaiting its respawn, before the plant coasts on it [s]; '
                  '0: coast at once', lo=0.0, hi=3600.0, read_only=True),
        ParamSpec('resend_period_s', 0.5, 'lockstep (and realtime, before its clock starts): '
                  'wall-clock wait before the state is sent once more (first samples may be lost '
                  'while endpoints match) [s]', lo=1.0e-3, hi=600.0),
        ParamSpec('stale_timeout_s', 2.0 * dt_s, 'realtime: a command older than this (sim time) '
                  'is dropped and the plant coasts [s]', lo=0.0, hi=1.0e6),
        ParamSpec('wait_for_subscribers', 0, 'extra subscribers of the relative state to wait for '
                  'before the first step', lo=0, hi=64, read_only=True),
        ParamSpec('record_node', '', "the recorder's node name: the plant starts only once it has "
                  'matched every topic of the graph, and lockstep never runs ahead of it '
                  "(empty: no recorder)", read_only=True),
        ParamSpec('record_bag', '', 'composed recording: host mcap_recorder_node in this process, '
                  'recording every topic to this bag folder (intra-process delivery; the recorder '
                  "then shares the plant's fate); empty: none (a recorder process, if any, is "
                  'named by record_node)', read_only=True),
        ParamSpec('position_source', 'orbit_mpc_node', 'the only node whose thrust commands are '
                  'obeyed (others are refused, counted and reported)', read_only=True),
        ParamSpec('attitude_source', 'attitude_pd_node', 'the only node whose torque commands are '
                  'obeyed', read_only=True),
        ParamSpec('publish_max_wait_s', 60.0, 'lockstep: longest wall-clock wait for a slow reader '
                  '(the recorder) before a sample counts as dropped [s]', lo=0.0, hi=3600.0,
                  read_only=True),
        ParamSpec('discovery_timeout_s', 60.0, 'give up if the graph is not complete after this [s]',
                  lo=0.1, hi=3600.0, read_only=True),
        ParamSpec('quiet_signals', [''], 'signals not published even when read (e.g. chaser_eci, '
                  'disturbance_accel); the inputs of a law are always published', kind='string[]'),
        ParamSpec('diagnostics_period_s', 1.0, 'wall-clock period of /diagnostics [s]',
                  lo=0.01, hi=3600.0, read_only=True),
        ParamSpec('result_path', '', 'if set, write the run summary (JSON) there and stream the '
                  'trajectory beside it (<result_path>.f64, orbit_gnc.ros.trajectory_log)',
                  read_only=True),
    ]
