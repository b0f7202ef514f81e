"""The LEO metric set of ``experiment leo``, computed from a recorded bag, per spacecraft.

Same functions and inputs as the in-process experiment: the core's
``orbit_gnc_core.metrics.leo_metrics`` on the samples at the control
instants, with the mass and per-axis thrust limit of the scenario, the
reference period 2*pi/n (n the mean motion at the reference radius), the
last command held for one control period, and the recorded commands
saturated by the plant's own rule (``orbit_gnc_core.saturation``, which
``LeoPlant.saturate`` applies): ``/orbit/thrust_cmd`` holds what the
controller asked, the metrics are of the force applied.

Every spacecraft of the bag (:func:`orbit_gnc.analysis.series.spacecraft_of`)
gets its own metrics, with the mass and thrust limit of its member of the
stored scenario (``orbit_gnc_core.formation.members``; a plain scenario is
one member named ``''``). :func:`bag_metrics` keeps the single-spacecraft
result a flat dict; with several spacecraft it is keyed by name.
"""
from __future__ import annotations

import math

from orbit_gnc.analysis.series import LeoSeries, extract_all_series, spacecraft_of
from orbit_gnc.bag.io.bag_reader import Bag
from orbit_gnc.bag.io.bag_scenario import scenario_of
from orbit_gnc.bag.io.errors import BagError


def reference_period_s(sc: dict) -> float:
    """Reference orbit period [s], as ``experiment leo`` computes it."""
    from orbit_gnc_core.constants import earth_constants
    from orbit_gnc_core.control.cw_model import mean_motion
    from orbit_gnc_core.control.factory import reference_radius_m
    e = earth_constants(sc.get('constants'))
    return 2.0 * math.pi / mean_motion(e.mu_m3_s2, reference_radius_m(sc))


def member_scenarios(bag: Bag, sc: dict) -> dict[str, dict]:
    """Spacecraft name of ``bag`` -> the scenario of that member of ``sc``.

    A bag of one spacecraft pairs with a scenario of one member whatever
    their names; otherwise names must match (``sat1`` records
    ``/sat1/orbit/...``).

    Raises
    ------
    BagError
        A recorded spacecraft that is no member of ``sc``.
    """
    from orbit_gnc_core.formation import members as formation_members
    crafts = [c.name for c in spacecraft_of(bag)]
    members = formation_members(sc)
    if len(crafts) == 1 and len(members) == 1:
        return {crafts[0]: members[0][1]}
    by_name = dict(members)
    missing = [c for c in crafts if c not in by_name]
    if missing:
        raise BagError(f"scenario {sc.get('name', '?')!r} has no member "
                       f"{', '.join(repr(c) for c in missing)} (members: "
                       f"{', '.join(repr(n) for n, _ in members)})")
    return {c: by_name[c] for c in crafts}


def _require_leo(sc: dict) -> None:
    if 'thrusters' not in sc or 'spacecraft' not in sc:
        raise BagError(f"scenario {sc.get('name', '?')!r} is not a LEO scenario: bag metrics computes the "
                       "LEO metric set (for geo_approach use the launch summary or `experiment geo`)")


def spacecraft_metrics(series: LeoSeries, sc: dict, scenario_name: str = '') -> dict:
    """The metric dict (keys of results.json) of one spacecraft's recorded samples.

    Parameters
    ----------
    series : LeoSeries
        Its samples (:func:`orbit_gnc.analysis.series.extract_all_series`).
    sc : dict
        Its (member) scenario: ``spacecraft.mass_kg``, ``thrusters.max_force_N``,
        ``simulation.control_dt_s``, orbit and constants.
    """
    from orbit_gnc_core.metrics import leo_metrics
    from orbit_gnc_core.saturation import saturate_thrust
    _require_leo(sc)
    # The plant publishes N+1 states for N steps: the last one is the final
    # state x(t_N), answered by the controller but never applied. The
    # in-process Trajectory holds the first N samples only, so drop it.
    s = series
    t_s, x_hill, u_cmd = s.t_s, s.x_hill, s.u_hill_N
    if len(t_s) > 1 and s.state_t_s[-1] == t_s[-1]:
        t_s, x_hill, u_cmd = t_s[:-1], x_hill[:-1], u_cmd[:-1]
    limit = sc['thrusters']['max_force_N']
    m = leo_metrics(t_s, x_hill, saturate_thrust(u_cmd, limit), sc['spacecraft']['mass_kg'],
                    limit, reference_period_s(sc), sc['simulation']['control_dt_s'])
    m.update({'scenario': scenario_name or sc.get('name', ''), 'samples': int(len(t_s)),
              'controller': sc.get('controller', {}).get('kind', '')})
    return m


def bag_metrics_by_spacecraft(bag: Bag, scenario: str | None = None) -> dict[str, dict]:
    """Spacecraft name -> metric dict, for every spacecraft of ``bag`` (one pass over it)."""
    sc = scenario_of(bag, scenario)
    _require_leo(sc)
    members = member_scenarios(bag, sc)
    series = extract_all_series(bag)
    return {name: spacecraft_metrics(series[name], members[name], sc.get('name', ''))
            for name in series}


def as_result(per: dict[str, dict]) -> dict:
    """What ``bag metrics`` reports: the metric dict of a single spacecraft, else ``per``."""
    return next(iter(per.values())) if len(per) == 1 else per


def bag_metrics(bag: Bag, scenario: str | None = None) -> dict:
    """The metric dict of the run in ``bag``; with several spacecraft, name -> metric dict."""
    return as_result(bag_metrics_by_spacecraft(bag, scenario))

