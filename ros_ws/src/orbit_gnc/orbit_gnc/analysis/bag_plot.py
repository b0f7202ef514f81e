"""Figures of a recorded run, per spacecraft, by mission, in the shared style.

Every figure is drawn with :mod:`orbit_gnc_core.figstyle` (``apply_style``, the
controller's colour ``color_for``, ``time_axis``, ``LIMIT_STYLE`` for limits and
bounds, ``BAND_STYLE`` for settle/approach regions) and written as PNG
(``save_figure``) and PDF. Limits, radii and masses come from the spacecraft's
member of the stored scenario (or ``--scenario``); without one the figures are
drawn without them (and the cumulative delta-v, which needs the mass, is left out).

LEO spacecraft (``mission: leo``), Hill axes (``HILL_AXES``):

- ``position_error``: dx, dy, dz [m] vs time, the +-10 m settle band
  (``orbit_gnc_core.metrics.SETTLE_RADIUS_M``) and the MPC's output bounds
  (``controller.<kind>.output_min_m`` / ``output_max_m``, eq 17) where the scenario has them;
- ``velocity_error``: the relative velocity per Hill axis [m/s] vs time;
- ``position_norm``: |dr| [m] on a log scale, the 10 m settle band;
- ``thrust``: commanded Fx, Fy, Fz [N], the per-axis thrust limit as lines;
- ``delta_v``: cumulative delta-v [m/s] of the force applied (commands saturated by
  ``orbit_gnc_core.saturation``; sum over axes of |F_i|/m dt, as the LEO metric).

GEO spacecraft (``mission: geo``), target LVLH axes (x radial, y along-track, z
orbit normal) and body axes (``BODY_AXES``):

- ``range``: |rho| [m] on a log scale with the approach radius;
- ``relative_position``: rho per LVLH axis [m];
- ``attitude``: the attitude error alpha [deg] (principal angle of the body w.r.t.
  the chaser's orbital frame R, the kernel's ``C_ALPHA`` that the metrics read) on a
  log scale with the settle angle, and the body rate omega_BI per body axis [deg/s];
- ``torque``: commanded torque per body axis [N m] with the limits;
- ``thrust``: commanded force per ECI axis [N] (where the PD law saturates) with the limits;
- ``delta_v``: cumulative delta-v [m/s], integral of |F|/m dt of the applied force
  (as ``orbit_gnc_core.geo.metrics``).

A single-spacecraft bag gets the files in the output folder; a bag of several
spacecraft (``/<ns>/orbit/...`` topics) gets one subfolder per spacecraft, named by
its namespace (``chaser`` for the plain topics).
"""
from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import numpy as np

from orbit_gnc.analysis.bag_metrics import scenario_members
from orbit_gnc.analysis.series import GeoSeries, LeoSeries, bag_missions, extract_series, label
from orbit_gnc.bag.io.bag_reader import Bag
from orbit_gnc.bag.io.errors import BagError

LVLH_AXES = ('x (radial)', 'y (along-track)', 'z (orbit normal)')   # target LVLH (geo.orbit.lvlh_dcm)
LEO_FIGURES = ('position_error', 'velocity_error', 'position_norm', 'thrust', 'delta_v')
GEO_FIGURES = ('range', 'relative_position', 'attitude', 'torque', 'thrust', 'delta_v')


def _pyplot():
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    from orbit_gnc_core.figstyle import apply_style
    apply_style(plt)
    return plt


def plot_bag(bag: Bag, out_dir: str | Path, thrust_max_N=None, *, scenario: str | None = None,
             members: Mapping[str, dict] | None = None) -> list[Path]:
    """Draw the figures into ``out_dir``; return the written paths (PNG and PDF of each).

    Parameters
    ----------
    thrust_max_N : float, (3,) array_like or mapping, optional
        Thrust limit [N] drawn on the thrust figure instead of the scenario's: one for
        every spacecraft, or spacecraft name -> limit.
    scenario : str, optional
        Scenario name or path when the bag stores none (``bag plot --scenario``).
    members : mapping, optional
        Spacecraft name -> member scenario (default: from the bag, :func:`scenario_members`).
    """
    plt = _pyplot()
    members = dict(scenario_members(bag, scenario) if members is None else members)
    missions = bag_missions(bag, members)
    series = extract_series(bag, missions)
    out = Path(out_dir)
    written: list[Path] = []
    for index, (name, s) in enumerate(series.items()):
        limit = thrust_max_N.get(name) if isinstance(thrust_max_N, Mapping) else thrust_max_N
        info = figure_info(members.get(name), s.mission, limit)
        folder = out if len(series) == 1 else out / label(name)
        figs = (geo_figures if s.mission == 'geo' else leo_figures)(plt, s, info, index)
        written += _save_all(figs, folder)
    if not written:  # pragma: no cover
        raise BagError('no figure written')
    return written


def _save_all(figs: dict, folder: Path) -> list[Path]:
    from orbit_gnc_core.figstyle import save_figure
    folder.mkdir(parents=True, exist_ok=True)
    paths = []
    for name, fig in figs.items():
        pdf = folder / f'{name}.pdf'
        fig.savefig(pdf)
        paths += [save_figure(fig, folder / f'{name}.png'), pdf]   # save_figure closes it
    return paths


# ------------------------------------------------------------------------------ scenario facts
def _command_figure(plt, t, values, info, limit_key, title, axis_titles, what, colour, tlabel):
    """A command per axis (step, held over the control step) with its limit lines.

    ``what``: (symbol, unit, limit name), e.g. ('F', 'N', 'thrust limit').
    """
    symbol, unit, limit_name = what
    limit = _limits3(info[limit_key])
    fig, axs = _axes3(plt, title + _unlimited(limit, info))
    for i, ax in enumerate(axs):
        ax.step(t, values[:, i], where='post', color=colour)
        _limit_lines(ax, None if limit is None else limit[i], limit_name)
        ax.set_ylabel(f'${symbol}_{"xyz"[i]}$ [{unit}]')
        ax.set_title(axis_titles[i], loc='left')
    if limit is not None:
        axs[0].legend(loc='best')
    axs[-1].set_xlabel(tlabel)
    return fig


def _force_eci(s) -> np.ndarray:
    """(N, 3) commanded force [N] of a GeoSeries in ECI axes (NaN where none was recorded)."""
    from orbit_gnc_core.geo.orbit import lvlh_vector_to_eci
    f, r, v = (np.asarray(a, dtype=float) for a in (s.force_N, s.r_target_eci_m, s.v_target_eci_m_s))
    out = np.full_like(f, np.nan)
    ok = np.isfinite(f).all(axis=1) & np.isfinite(r).all(axis=1) & np.isfinite(v).all(axis=1)
    if ok.any():
        out[ok] = lvlh_vector_to_eci(f[ok], r[ok], v[ok])
    return out


def figure_info(sc: dict | None, mission: str, thrust_max_N=None) -> dict:
    """What the figures read from a (member) scenario; None where it has no value."""
    info = {'mission': mission, 'mass_kg': None, 'thrust_max_N': None, 'torque_max_N_m': None,
            'dt_s': None, 'controller': '', 'output_min_m': None, 'output_max_m': None,
            'approach_radius_m': None, 'settle_angle_deg': None, 'params': None}
    sc = sc or {}
    if mission == 'geo':
        info['controller'] = 'pd'    # the GEO approach flies the PD laws (eq 26-29)
        if 'chaser' in sc and 'limits' in sc:
            from orbit_gnc.analysis.bag_metrics import geo_limits, geo_params
            f_max, t_max = geo_limits(sc)
            sim = sc.get('simulation', {})
            info.update(mass_kg=float(sc['chaser']['mass_kg']), thrust_max_N=f_max,
                        torque_max_N_m=t_max, dt_s=sim.get('dt_s'),
                        approach_radius_m=sim.get('approach_radius_m'),
                        settle_angle_deg=sim.get('settle_angle_deg'), params=geo_params(sc))
    elif 'thrusters' in sc:
        ctl = sc.get('controller', {}) or {}
        kind = str(ctl.get('kind', ''))
        info.update(mass_kg=sc.get('spacecraft', {}).get('mass_kg'),
                    thrust_max_N=sc['thrusters'].get('max_force_N'),
                    dt_s=sc.get('simulation', {}).get('control_dt_s'), controller=kind)
        if kind.startswith('mpc'):
            section = ctl.get(kind) if isinstance(ctl.get(kind), dict) else ctl.get('mpc', {})
            info.update(output_min_m=(section or {}).get('output_min_m'),
                        output_max_m=(section or {}).get('output_max_m'))
    if thrust_max_N is not None:
        info['thrust_max_N'] = thrust_max_N
    return info


def _limits3(limit) -> np.ndarray | None:
    """Per-axis limit (3,) or None (none given, or unlimited on every axis)."""
    if limit is None:
        return None
    vals = np.broadcast_to(np.asarray(limit, dtype=float), (3,))
    return None if not np.isfinite(vals).any() else vals


def _time(t_s, t0: float):
    """(times in the readable unit, axis label) from the shared ``time_axis``."""
    from orbit_gnc_core.figstyle import time_axis
    t = np.asarray(t_s, dtype=float) - t0
    scale, unit = time_axis(float(t[-1]) if len(t) else 0.0)
    return t / scale, f'time [{unit}]', scale


def _held_intervals(t_s: np.ndarray, dt_last_s) -> np.ndarray:
    """Step lengths [s] of commands held from each t_k (the last one: ``dt_last_s``)."""
    if len(t_s) < 2:
        return np.full(len(t_s), float(dt_last_s or 0.0))
    dt = np.diff(t_s)
    return np.append(dt, float(dt_last_s) if dt_last_s else dt[-1])


def _band_floor(values, threshold, tiny: float) -> float:
    """Lower edge of a log-scale band below ``threshold``: under the data and the threshold."""
    v = np.asarray(values, float)
    low = float(np.nanmin(v)) / 2 if np.isfinite(v).any() else float(threshold) / 10
    return max(tiny, min(low, float(threshold) / 10))


def _limit_lines(ax, value, text: str | None = None) -> None:
    from orbit_gnc_core.figstyle import LIMIT_STYLE
    if value is not None and np.isfinite(value):
        for sign in (1, -1):
            ax.axhline(sign * value, **LIMIT_STYLE, label=text if sign == 1 else None)


def _unlimited(limit, info: dict) -> str:
    """Title suffix when no limit line is drawn."""
    if limit is not None:
        return ''
    return ' (no limit in the scenario)' if info['mass_kg'] else ' (no scenario: no limit known)'


def _axes3(plt, title: str):
    fig, axs = plt.subplots(3, 1, figsize=(6.4, 5.6), sharex=True, layout='constrained')
    fig.suptitle(title)
    return fig, axs


# ------------------------------------------------------------------------------ LEO
def leo_figures(plt, s: LeoSeries, info: dict, index: int = 0) -> dict:
    """Figure name -> matplotlib figure of one LEO spacecraft (see the module docstring)."""
    from orbit_gnc_core.figstyle import BAND_STYLE, HILL_AXES, LIMIT_STYLE, color_for
    from orbit_gnc_core.metrics import SETTLE_RADIUS_M
    colour = color_for(info['controller'], index)
    t0 = float(s.state_t_s[0])
    t, tlabel, scale = _time(s.state_t_s, t0)
    tu = (np.asarray(s.t_s, float) - t0) / scale
    figs = {}
    band = SETTLE_RADIUS_M

    fig, axs = _axes3(plt, 'position error, Hill frame')
    lo, hi = info['output_min_m'], info['output_max_m']
    for i, ax in enumerate(axs):
        ax.plot(t, s.state_x[:, i], color=colour)
        ylim = ax.get_ylim()
        ax.axhspan(-band, band, **BAND_STYLE, label=f'±{band:g} m settle band')
        for j, bounds in enumerate((lo, hi)):
            if bounds is not None and i < len(bounds) and bounds[i] is not None:
                ax.axhline(float(bounds[i]), **LIMIT_STYLE,
                           label='MPC output bound (eq 17)' if j == 0 or lo is None else None)
        ax.set_ylim(min(ylim[0], -2 * band), max(ylim[1], 2 * band))   # bounds far off stay off
        ax.set_ylabel(f'$\\Delta {"xyz"[i]}$ [m]')
        ax.set_title(HILL_AXES[i], loc='left')
    axs[0].legend(loc='best')
    axs[-1].set_xlabel(tlabel)
    figs['position_error'] = fig

    fig, axs = _axes3(plt, 'velocity error, Hill frame')
    for i, ax in enumerate(axs):
        ax.plot(t, s.state_x[:, 3 + i], color=colour)
        ax.set_ylabel(f'$\\Delta \\dot {"xyz"[i]}$ [m/s]')
        ax.set_title(HILL_AXES[i], loc='left')
    axs[-1].set_xlabel(tlabel)
    figs['velocity_error'] = fig

    fig, ax = plt.subplots(figsize=(6.4, 3.0))
    norm = np.linalg.norm(s.state_x[:, :3], axis=1)
    # Exact zeros (the start of a run at the reference) are left out, not floored: a floor
    # draws flat lines that are not in the data.
    ax.semilogy(t, np.where(norm > 0, norm, np.nan), color=colour, label='$|\\Delta r|$')
    ax.axhspan(_band_floor(norm, band, 1e-6), band, **BAND_STYLE,
               label=f'settled: below {band:g} m')
    ax.set_xlabel(tlabel)
    ax.set_ylabel('$|\\Delta r|$ [m]')
    ax.set_title('distance to the reference, Hill frame', loc='left')
    ax.legend(loc='best')
    figs['position_norm'] = fig

    figs['thrust'] = _command_figure(plt, tu, s.u_hill_N, info, 'thrust_max_N', 'commanded thrust, Hill frame',
                                     HILL_AXES, ('F', 'N', 'thrust limit'), colour, tlabel)

    if info['mass_kg']:
        from orbit_gnc_core.saturation import saturate_thrust
        t_s, u = np.asarray(s.t_s, float), np.asarray(s.u_hill_N, float)
        if len(t_s) > 1 and s.state_t_s[-1] == t_s[-1]:
            t_s, u = t_s[:-1], u[:-1]     # the final state's answer is never applied (as the metrics)
        if len(t_s):
            if info['thrust_max_N'] is not None:
                u = saturate_thrust(u, info['thrust_max_N'])
            dt = _held_intervals(t_s, info['dt_s'])
            dv = np.append(0.0, np.cumsum(np.sum(np.abs(u), axis=1) * dt)) / float(info['mass_kg'])
            figs['delta_v'] = _delta_v_figure(
                plt, (np.append(t_s, t_s[-1] + dt[-1]) - t0) / scale, dv, tlabel, colour,
                'sum over Hill axes of $|F_i|/m$, force applied')
    return figs


def _delta_v_figure(plt, t, dv, tlabel: str, colour: str, how: str):
    fig, ax = plt.subplots(figsize=(6.4, 3.0))
    ax.plot(t, dv, color=colour, label=f'total {dv[-1]:.4g} m/s')
    ax.set_xlabel(tlabel)
    ax.set_ylabel('$\\Delta v$ [m/s]')
    ax.set_title(f'cumulative $\\Delta v$ ({how})', loc='left')
    ax.legend(loc='best')
    return fig


# ------------------------------------------------------------------------------ GEO
def geo_attitude_error_rad(s: GeoSeries, params=None) -> np.ndarray:
    """(N+1,) attitude error alpha [rad]: the principal angle of the body w.r.t. the chaser's
    orbital frame R, as the GEO metrics read it (the kernel's torque law, ``C_ALPHA``).

    ``params``: the kernel parameter row (:func:`orbit_gnc.analysis.bag_metrics.geo_params`);
    alpha reads none of it but the mass, so a unit-mass row stands in without a scenario.
    """
    from orbit_gnc.analysis.bag_metrics import geo_states
    from orbit_gnc_core.geo import kernel as K
    from orbit_gnc_core.geo import layout as L
    p = np.zeros(L.P_COLS) if params is None else np.asarray(params, float)
    if params is None:
        p[L.P_MASS] = 1.0
    zero = np.zeros(3)
    out = np.full(len(s.t_s), np.nan)
    for k, y in enumerate(geo_states(s)):
        if np.all(np.isfinite(y)):
            out[k] = K.torque_law_one(y, p, zero)[0][L.C_ALPHA]
    return out


def geo_figures(plt, s: GeoSeries, info: dict, index: int = 0) -> dict:
    """Figure name -> matplotlib figure of one GEO spacecraft (see the module docstring)."""
    from orbit_gnc_core.figstyle import BAND_STYLE, BODY_AXES, color_for
    colour = color_for(info['controller'], index)
    t0 = float(s.t_s[0])
    t, tlabel, scale = _time(s.t_s, t0)
    figs = {}

    fig, ax = plt.subplots(figsize=(6.4, 3.0))
    rng = s.range_m
    ax.semilogy(t, np.where(rng > 0, rng, np.nan), color=colour, label=r'$|\rho|$')
    radius = info['approach_radius_m']
    if radius:
        ax.axhspan(_band_floor(rng, radius, 1e-6), float(radius), **BAND_STYLE,
                   label=f'approached: below {float(radius):g} m')
    ax.set_xlabel(tlabel)
    ax.set_ylabel(r'$|\rho|$ [m]')
    ax.set_title('range to the target', loc='left')
    ax.legend(loc='best')
    figs['range'] = fig

    fig, axs = _axes3(plt, 'relative position, target LVLH frame')
    for i, ax in enumerate(axs):
        ax.plot(t, s.rho_m[:, i], color=colour)
        ax.set_ylabel(f'$\\rho_{"xyz"[i]}$ [m]')
        ax.set_title(f'{LVLH_AXES[i]}, LVLH', loc='left')
    axs[-1].set_xlabel(tlabel)
    figs['relative_position'] = fig

    fig, (ax_a, ax_w) = plt.subplots(2, 1, figsize=(6.4, 5.0), sharex=True, layout='constrained')
    fig.suptitle('attitude')
    alpha = np.degrees(geo_attitude_error_rad(s, info['params']))
    ax_a.semilogy(t, np.where(alpha > 0, alpha, np.nan), color=colour, label=r'$\alpha$')   # no floor
    settle = info['settle_angle_deg']
    if settle:
        ax_a.axhspan(_band_floor(alpha, settle, 1e-9), float(settle), **BAND_STYLE,
                     label=f'settled: below {float(settle):g} deg')
    ax_a.set_ylabel(r'$\alpha$ [deg]')
    ax_a.set_title('attitude error: principal angle of body w.r.t. orbital frame R', loc='left')
    ax_a.legend(loc='best')
    for i in range(3):
        ax_w.plot(t, np.degrees(s.omega_body_rad_s[:, i]), color=f'C{i}', label=BODY_AXES[i])
    ax_w.set_ylabel(r'$\omega_{BI}$ [deg/s]')
    ax_w.set_title('body rate, body axes', loc='left')
    ax_w.legend(loc='best')
    ax_w.set_xlabel(tlabel)
    figs['attitude'] = fig

    figs['torque'] = _command_figure(plt, t, s.torque_Nm, info, 'torque_max_N_m', 'commanded torque, body axes',
                                     BODY_AXES, ('T', 'N m', 'torque limit'), colour, tlabel)

    # Per ECI axis: the axes the PD force law acts and saturates on (eq 26-27), and the plant too.
    f_eci = _force_eci(s)
    figs['thrust'] = _command_figure(plt, t, f_eci, info, 'thrust_max_N', 'commanded force, ECI axes',
                                     ('X ECI', 'Y ECI', 'Z ECI'), ('F', 'N', 'thrust limit'), colour, tlabel)

    if info['mass_kg'] and len(s.t_s) > 1:
        t_s = np.asarray(s.t_s, float)
        f = np.nan_to_num(f_eci[:-1])                  # the final state's answer is never applied
        lim = info['thrust_max_N']
        if lim is not None:
            f = np.clip(f, -lim, lim)                   # per ECI axis, as GeoPlant.step applies it
        dt = np.diff(t_s)
        dv = np.append(0.0, np.cumsum(np.linalg.norm(f, axis=1) * dt)) / float(info['mass_kg'])
        figs['delta_v'] = _delta_v_figure(plt, t, dv, tlabel, colour, r'$\int |F|/m\,dt$, force applied')
    return figs
