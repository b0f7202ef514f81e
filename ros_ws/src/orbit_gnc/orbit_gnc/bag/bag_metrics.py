"""The LEO metric set of ``experiment leo``, computed from a recorded bag.

Same function and inputs as the in-process experiment
(``orbit_gnc_core.metrics.leo_metrics``): samples at the control instants,
mass and per-axis thrust limit of the scenario, reference period
2*pi/n with n the mean motion at the reference radius, the last command
held for one control period, and the recorded commands saturated as the
plant applies them.
"""
from __future__ import annotations

import math

import numpy as np

from orbit_gnc.bag.bag_reader import Bag
from orbit_gnc.bag.bag_scenario import scenario_of
from orbit_gnc.bag.errors import BagError
from orbit_gnc.bag.series import extract_leo_series


def reference_period_s(sc: dict) -> float:
    """Reference orbit period [s], as ``experiment leo`` computes it."""
    from orbit_gnc_core.constants import earth_constants
    from orbit_gnc_core.control.cw_model import mean_motion
    from orbit_gnc_core.control.factory import reference_radius_m
    e = earth_constants(sc.get('constants'))
    return 2.0 * math.pi / mean_motion(e.mu_m3_s2, reference_radius_m(sc))


def applied_thrust_N(u_cmd_N: np.ndarray, max_force_N) -> np.ndarray:
    """The force the plant applies for recorded commands [N].

    ``/orbit/thrust_cmd`` holds what the controller asked; orbit_sim_node (like
    ``LeoPlant.saturate`` in-process) zeroes a non-finite command and clips
    each axis to the thruster limit. The metrics of ``experiment leo`` are
    computed on the applied force, so the bag side must apply the same rule.
    """
    u = np.asarray(u_cmd_N, dtype=float)
    limit = np.broadcast_to(np.asarray(max_force_N, dtype=float), (3,))
    out = np.clip(u, -limit, limit)
    out[~np.all(np.isfinite(u), axis=1)] = 0.0
    return out


def bag_metrics(bag: Bag, scenario: str | None = None) -> dict:
    """Return the metric dict (keys of results.json) of the run in ``bag``."""
    from orbit_gnc_core.metrics import leo_metrics
    sc = scenario_of(bag, scenario)
    if 'thrusters' not in sc or 'spacecraft' not in sc:
        raise BagError(f"scenario {sc.get('name', '?')!r} is not a LEO scenario: bag metrics computes the "
                       "LEO metric set (for geo_approach use the launch summary or `experiment geo`)")
    s = extract_leo_series(bag)
    # The plant publishes N+1 states for N steps: the last one is the final
    # state x(t_N), answered by the controller but never applied. The
    # in-process Trajectory holds the first N samples only, so drop it.
    t_s, x_hill, u_cmd = s.t_s, s.x_hill, s.u_hill_N
    if len(t_s) > 1 and s.state_t_s[-1] == t_s[-1]:
        t_s, x_hill, u_cmd = t_s[:-1], x_hill[:-1], u_cmd[:-1]
    u = applied_thrust_N(u_cmd, sc['thrusters']['max_force_N'])
    m = leo_metrics(t_s, x_hill, u, sc['spacecraft']['mass_kg'],
                    sc['thrusters']['max_force_N'], reference_period_s(sc),
                    sc['simulation']['control_dt_s'])
    m.update({'scenario': sc.get('name', ''), 'samples': int(len(t_s)),
              'controller': sc.get('controller', {}).get('kind', '')})
    return m
