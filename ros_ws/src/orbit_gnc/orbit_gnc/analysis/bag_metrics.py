"""The metric set of the run in a bag, per spacecraft, computed by the core as in process.

The mission of each spacecraft (its member scenario's ``mission:`` key) picks the set.

**LEO** (``experiment leo``): the core's ``orbit_gnc_core.metrics.leo_metrics`` on
the samples at the control instants, with the mass and per-axis thrust limit of the
scenario, the reference period 2*pi/n (n the mean motion at the reference radius),
the last command held for one control period, and the recorded commands saturated
by the plant's own rule (``orbit_gnc_core.saturation``, which ``LeoPlant.saturate``
applies): ``/orbit/thrust_cmd`` holds what the controller asked, the metrics are of
the force applied.

**GEO** (``launch geo_approach``, ``experiment geo``): the mission's metrics
``orbit_gnc_core.geo.metrics.trajectory_metrics`` (what ``GeoMission.metrics`` and
the launch summary call) on the kernel states rebuilt from the recorded topics
(:func:`geo_states`), the kernel parameter row of the scenario's plant
(:func:`geo_params`) and the recorded commands clipped per axis at the plant's
limits as ``GeoPlant.step`` clips them (force in LVLH axes, torque in body axes);
the final state's answer is never applied, as in process.

Every spacecraft of the bag (:func:`orbit_gnc.analysis.series.spacecraft_of`)
gets its own metrics, with the mass and thrust limit of its member of the
stored scenario (``orbit_gnc_core.formation.members``; a plain scenario is
one member named ``''``). :func:`bag_metrics` keeps the single-spacecraft
result a flat dict; with several spacecraft it is keyed by name.
"""
from __future__ import annotations

import math

import numpy as np

from orbit_gnc.analysis.series import (GeoSeries, LeoSeries, bag_missions, extract_series,
                                       spacecraft_of)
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


def scenario_members(bag: Bag, scenario: str | None = None) -> dict[str, dict]:
    """Spacecraft name -> member scenario of ``bag`` (``{}`` where the bag stores none).

    Raises
    ------
    BagError
        ``scenario`` is given and does not load, or the scenario lacks a recorded spacecraft.
    """
    try:
        return member_scenarios(bag, scenario_of(bag, scenario))
    except BagError:
        if scenario:
            raise        # a scenario asked for by name must load
        return {}


def _require_leo(sc: dict) -> None:
    if 'thrusters' not in sc or 'spacecraft' not in sc:
        raise BagError(f"scenario {sc.get('name', '?')!r} is not a LEO scenario")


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


def _require_geo(sc: dict) -> None:
    if sc.get('mission') != 'geo' or 'chaser' not in sc or 'limits' not in sc:
        raise BagError(f"scenario {sc.get('name', '?')!r} is not a GEO scenario")


def geo_params(sc: dict) -> np.ndarray:
    """The kernel parameter row (``P_COLS``) of the plant a graph run of ``sc`` builds.

    The plant node's case is the scenario's ``graph`` case (its node parameters
    default to it), so this is ``GeoPlant.from_scenario(sc).p``: mass, inertia,
    lever arm, coupling and attitude-law codes (gains overridden by a params file
    change the commands, which are recorded, not what the metrics read here).
    """
    from orbit_gnc_core.geo.plant import GeoPlant
    return GeoPlant.from_scenario(sc).p.copy()


def geo_states(series: GeoSeries) -> np.ndarray:
    """(N+1, N_STATE) kernel states (layout ``orbit_gnc_core.geo.layout``) of the recorded samples.

    rho and its inertial rate in ECI from their LVLH form (``relative_state``) with the
    target's ECI orbit (``reference_eci``, published as the plant's own r_T, v_T) by the
    core's :func:`orbit_gnc_core.geo.orbit.from_lvlh` (round-off of the LVLH rotation:
    ~1e-16 of |rho|); q and omega from ``attitude``. The wheel momentum is not
    recorded: zero here (the metrics never read it).
    """
    from orbit_gnc_core.geo import layout as L
    from orbit_gnc_core.geo.orbit import from_lvlh
    s = series
    y = np.zeros((len(s.t_s), L.N_STATE))
    y[:, L.S_RHO], y[:, L.S_RHO_DOT] = from_lvlh(s.rho_m, s.rho_dot_m_s, s.r_target_eci_m,
                                                 s.v_target_eci_m_s)
    y[:, L.S_R_T], y[:, L.S_V_T] = s.r_target_eci_m, s.v_target_eci_m_s
    y[:, L.S_Q], y[:, L.S_OMEGA] = s.q_xyzw, s.omega_body_rad_s
    return y


def geo_limits(sc: dict) -> tuple[float, float]:
    """(per-axis force limit [N], per-axis torque limit [N m]) of the GEO plant (inf: none)."""
    from orbit_gnc_core.geo.scenario import limit_si
    lim = sc.get('limits') or {}
    return limit_si(lim.get('thrust_max_N')), limit_si(lim.get('torque_max_Nm'))


def geo_applied(series: GeoSeries, sc: dict) -> tuple[np.ndarray, np.ndarray]:
    """(force LVLH [N], torque body [N m]), (N, 3) each: the commands answering t_0..t_N-1
    as the plant applies them (``GeoPlant.step``: the force clipped per ECI axis by the core's
    ``applied_force_lvlh``, the torque per body axis).

    Raises
    ------
    BagError
        A state t_0..t_N-1 with no recorded force or torque command.
    """
    from orbit_gnc_core.geo.plant import applied_force_lvlh
    f_max, t_max = geo_limits(sc)
    out = []
    for what, cmd, limit in (('thrust_cmd', series.force_N, f_max),
                             ('torque_cmd', series.torque_Nm, t_max)):
        cmd = cmd[:-1]
        missing = np.nonzero(np.isnan(cmd).any(axis=1))[0]
        if missing.size:
            raise BagError(f'no {what} answers the state stamped {series.t_s[missing[0]]:.9g} s '
                           f'({missing.size} of {len(cmd)} steps unanswered)')
        out.append(cmd)
    force = np.array([applied_force_lvlh(f, r, v, f_max) for f, r, v in
                      zip(out[0], series.r_target_eci_m[:-1], series.v_target_eci_m_s[:-1])])
    return force.reshape(-1, 3), np.clip(out[1], -t_max, t_max)


def geo_spacecraft_metrics(series: GeoSeries, sc: dict, scenario_name: str = '') -> dict:
    """The GEO metric dict (``orbit_gnc_core.geo.layout.METRIC_NAMES``, as the launch summary)
    of one spacecraft's recorded samples, plus ``scenario`` and ``samples`` (steps).

    Raises
    ------
    BagError
        Fewer than two states, a state stamp with no ``reference_eci`` or ``attitude``
        message, or a step with no command.
    """
    from orbit_gnc_core.geo.metrics import trajectory_metrics
    _require_geo(sc)
    s = series
    if len(s.t_s) < 2:
        raise BagError(f'{len(s.t_s)} state sample(s): no step to compute GEO metrics on')
    for what, rows in (('reference_eci', s.r_target_eci_m), ('attitude', s.q_xyzw)):
        gap = np.nonzero(np.isnan(rows).any(axis=1))[0]
        if gap.size:
            raise BagError(f'no {what} message stamped {s.t_s[gap[0]]:.9g} s, as the state '
                           f'({gap.size} of {len(s.t_s)} states)')
    force, torque = geo_applied(s, sc)
    m = trajectory_metrics(sc, geo_params(sc), s.t_s, geo_states(s), force, torque)
    m.update({'scenario': scenario_name or sc.get('name', ''), 'samples': int(len(s.t_s) - 1)})
    return m


def bag_metrics_by_spacecraft(bag: Bag, scenario: str | None = None) -> dict[str, dict]:
    """Spacecraft name -> metric dict, for every spacecraft of ``bag`` (one pass over it).

    Each spacecraft's mission (its member scenario's ``mission:``) picks the metric set:
    :func:`spacecraft_metrics` (leo) or :func:`geo_spacecraft_metrics` (geo).
    """
    sc = scenario_of(bag, scenario)
    members = member_scenarios(bag, sc)
    missions = bag_missions(bag, members)
    unknown = sorted(set(missions.values()) - set(METRIC_SETS))
    if unknown:
        raise BagError(f"scenario {sc.get('name', '?')!r}: no bag metric set for mission "
                       f"{', '.join(unknown)} (known: {', '.join(METRIC_SETS)})")
    for name, mission in missions.items():
        (_require_geo if mission == 'geo' else _require_leo)(members[name])
    series = extract_series(bag, missions)
    return {name: METRIC_SETS[missions[name]](series[name], members[name], sc.get('name', ''))
            for name in series}


def as_result(per: dict[str, dict]) -> dict:
    """What ``bag metrics`` reports: the metric dict of a single spacecraft, else ``per``."""
    return next(iter(per.values())) if len(per) == 1 else per


def bag_metrics(bag: Bag, scenario: str | None = None) -> dict:
    """The metric dict of the run in ``bag``; with several spacecraft, name -> metric dict."""
    return as_result(bag_metrics_by_spacecraft(bag, scenario))



# mission -> the function of one spacecraft's metrics
METRIC_SETS = {'leo': spacecraft_metrics, 'geo': geo_spacecraft_metrics}
