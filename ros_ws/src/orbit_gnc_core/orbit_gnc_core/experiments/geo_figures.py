"""Figures of ``orbit-gnc experiment geo`` (paper 001, figures 1-13, and the extra kinds).

Every figure goes through :mod:`orbit_gnc_core.figstyle` (150 dpi, one font size, time
axes in s/min/h/d).  Three rules keep them readable over the 12-day per_km horizon:

* a run that diverges never sets an axis: the axes are scaled on the runs that stay
  bounded, the diverged run is drawn clipped and a note says when it left;
* a trace that oscillates faster than the axis can show (the ~1.8 h PD loop over 12 d)
  is drawn twice: raw over a first window (one day), and as its min/max envelope over
  bins of the whole horizon (no decimation, so no aliasing);
* a length axis is in m below 10 km and in km above (per axis, per panel).

Wheel momentum is not a record column: it follows exactly from the recorded attitude,
because the wheels exchange momentum with the body only, so the total angular momentum
``A_BI^T (I omega_BI + h_w)`` is constant (no external torque in the paper's runs):
``h_w = A_BI H_I - I omega_BI`` (:func:`wheel_momentum`, equal to the kernel's state at
the end of the horizon to 1e-4 N m s).
"""
from __future__ import annotations

import numpy as np

from .. import figstyle as FS
from ..attitude.dynamics import orbital_frame_dcm, orbital_rate_R
from ..attitude.quaternion import dcm_from_euler321
from ..geo import layout as L
from ..geo.orbit import to_lvlh
from .geo_cases import READING_SUFFIX

ECI_AXES = ('X_I', 'Y_I', 'Z_I')
MODELS = ('paper', 'lever_arm')
MODEL_TITLE = {'paper': 'paper coupling (eq 22 as printed)', 'lever_arm': 'lever-arm coupling'}
CASE_STYLE = {'decoupled_calm': ('k', '-', 'decoupled (table 5)'),
              'coupled_calm': ('tab:blue', '--', 'coupled, calm start'),
              'coupled_tumbling': ('tab:red', ':', 'coupled, tumbling start')}
ATT_TEXT = {'attctl': 'attitude controlled', 'attfree': 'attitude uncontrolled'}
ATT_SHORT = {'attctl': 'att. ctl', 'attfree': 'att. free'}   # in legends
AXIS_COLOURS = ('tab:blue', 'tab:orange', 'tab:green')
WINDOW_S = 86400.0            # raw-trace window of the long horizon
ENVELOPE_BINS = 32            # bins of the min/max envelope over the whole horizon


def wheel_momentum(rec: np.ndarray, inertia, mass_kg: float, thrust_term: bool, h0=(0.0, 0.0, 0.0)):
    """(n, 3) reaction-wheel momentum [N m s, body axes] at every record of one run.

    From the recorded 3-2-1 angles (body w.r.t. R), omega_BR, the translation and the held
    force: A_BI = A_BR C_RI, omega_BI = omega_BR + A_BR omega_RI (eq 6, 12, 15; with the
    thrust term when the run used it), and the conserved total momentum H_I of t = 0.
    """
    inertia = np.asarray(inertia, float)
    r_c = rec[:, L.R_R_T] - rec[:, L.R_RHO]
    v_c = rec[:, L.R_V_T] - rec[:, L.R_RHO_DOT]
    a_br = np.moveaxis(dcm_from_euler321(rec[:, L.R_PHI], rec[:, L.R_THETA], rec[:, L.R_PSI]), (0, 1), (-2, -1))
    a_bi = a_br @ orbital_frame_dcm(r_c, v_c)
    w_ri = orbital_rate_R(r_c, v_c, rec[:, L.R_FORCE] / mass_kg if thrust_term else None)
    w_bi = rec[:, L.R_OMEGA_BR] + np.einsum('nij,nj->ni', a_br, w_ri)
    h_i = a_bi[0].T @ (inertia * w_bi[0] + np.asarray(h0, float))
    return np.einsum('nij,j->ni', a_bi, h_i) - inertia * w_bi


def cumulative_delta_v(t_s: np.ndarray, force: np.ndarray, mass_kg: float) -> np.ndarray:
    """(n,) delta-v [m/s] to each record: sum |F| dt / m over the held samples (the metric's
    rule on the recorded samples; exact when every step is recorded)."""
    fn = np.linalg.norm(force, axis=1)
    step = np.diff(t_s)
    inc = np.where(np.isfinite(fn[:-1]), fn[:-1] * step / mass_kg, np.nan)
    return np.concatenate([[0.0], np.cumsum(inc)])


def _length_unit(values) -> tuple[float, str]:
    """(metres per unit, unit): m below 10 km, km above (markdown.distance's rule)."""
    v = np.asarray(values, float)
    big = np.nanmax(np.abs(v)) if np.isfinite(v).any() else 0.0
    return (1e3, 'km') if big >= 1e4 else (1.0, 'm')


def _envelope(t, y, t_end, bins=ENVELOPE_BINS):
    """(bin centres, min, max) of ``y`` over equal time bins of [0, t_end] (NaN bins dropped)."""
    edges = np.linspace(0.0, t_end, bins + 1)
    k = np.clip(np.searchsorted(edges, t, side='right') - 1, 0, bins - 1)
    lo = np.full(bins, np.nan)
    hi = np.full(bins, np.nan)
    ok = np.isfinite(y)
    np.fmin.at(lo, k[ok], y[ok])
    np.fmax.at(hi, k[ok], y[ok])
    c = 0.5 * (edges[:-1] + edges[1:])
    keep = np.isfinite(lo)
    return c[keep], lo[keep], hi[keep]


class _Figures:
    """The batch of the figure gain unit (one omega_RI reading), its 600 s detail and the scenario."""

    def __init__(self, out, batch, detail, unit, sc, day=None):
        import matplotlib
        matplotlib.use('Agg')
        import matplotlib.pyplot as plt
        FS.apply_style(plt)
        self.plt = plt
        self.out = out
        self.specs, self.res = batch
        self.detail = detail
        self.unit = unit
        self.sc = sc
        self.idx = {s.name.replace(READING_SUFFIX['printed'], ''): b for b, s in enumerate(self.specs)}
        self.t = self.res.t_s
        self.span = float(self.t[-1])
        self.mass = float(sc['chaser']['mass_kg'])
        self.inertia = sc['chaser']['inertia_kg_m2']
        self.thrust_max = sc['limits'].get('thrust_max_N')
        self.torque_max = sc['limits'].get('torque_max_Nm')
        phys = sc.get('pso', {}).get('physical', {})
        self.ref_thrust = phys.get('thrust_max_N')
        self.ref_torque = phys.get('torque_max_Nm')
        self.approach_m = float(sc['simulation']['approach_radius_m'])
        self.settle_deg = float(sc['simulation']['settle_angle_deg'])
        self.long = self.span > 3 * WINDOW_S
        self.day = day if (day is not None and self.long) else None
        self.written = []

    # ------------------------------------------------------------------ helpers
    def name(self, case, att, model):
        mdl = 'none' if case == 'decoupled_calm' else model
        return f'{case}_{att}__{mdl}__{self.unit}'

    def runs_of(self, model):
        """Every case x attitude run of ``model``: (name, colour, line style, case label, attitude key)."""
        for case, (c, _, lab) in CASE_STYLE.items():
            for att, ls in (('attctl', '-'), ('attfree', '--')):
                yield self.name(case, att, model), c, ls, lab, att

    def rec(self, name, cols, detail=False):
        r = self.detail if detail else self.res
        return r.records[self.idx[name]][:, cols]

    def window(self, name, cols):
        """(t, values) over the first window: the finer day batch when there is one."""
        if self.day is not None:
            return self.day.t_s, self.day.records[self.idx[name]][:, cols]
        w_end = min(WINDOW_S, self.span) if self.long else self.span
        m = self.t <= w_end
        return self.t[m], self.rec(name, cols)[m]

    def diverged(self, name):
        return bool(self.res.metrics[self.idx[name], L.M_DIVERGED])

    def diverge_time(self, name, detail=False):
        r = (self.detail if detail else self.res).records[self.idx[name]]
        ok = np.isfinite(r[:, L.R_RHO_X])
        t = (self.detail if detail else self.res).t_s
        return float(t[ok][-1]) if ok.any() else 0.0

    def save(self, fig, fname, caption):
        FS.save_figure(fig, self.out / fname)
        self.written.append((fname, caption))

    def tlabel(self, span):
        scale, u = FS.time_axis(span)
        return scale, f'time [{u}]'

    def limit_lines(self, ax, limit, ref, what, unit, data=None):
        """+-limit (enforced), or the reference bus actuator (not enforced) unless it is off the
        data's scale (more than 5x its largest value: then a note says so)."""
        if limit is not None:
            ax.axhline(limit, label=f'limit {limit:g} {unit}', **FS.LIMIT_STYLE)
            ax.axhline(-limit, **FS.LIMIT_STYLE)
        elif ref is not None:
            big = max((float(np.nanmax(np.abs(d))) for d in (data or []) if np.isfinite(d).any()), default=ref)
            if ref > 5 * big:
                ax.text(0.01, 0.02, f'{ref:g} {unit} {what} off scale (peak {big:.2g} {unit})',
                        transform=ax.transAxes, fontsize=7.5, color='0.3')
                return
            style = dict(FS.LIMIT_STYLE, ls=':')
            ax.axhline(ref, label=f'{ref:g} {unit} {what} (not enforced)', **style)
            ax.axhline(-ref, **style)

    @staticmethod
    def _log_y(ax):
        """Decades labelled, no minor ticks (matplotlib otherwise lays out every minor tick label)."""
        from matplotlib.ticker import LogLocator, NullLocator
        ax.yaxis.set_major_locator(LogLocator(base=10.0, numticks=8))
        ax.yaxis.set_minor_locator(NullLocator())

    def _clip_note(self, ax, notes, top=False, right=False):
        if notes:
            ax.text(0.99 if right else 0.01, 0.98 if top else 0.02, '\n'.join(notes), transform=ax.transAxes,
                    fontsize=7.5, color='tab:red', va='top' if top else 'bottom', ha='right' if right else 'left',
                    bbox=dict(fc='white', ec='none', alpha=0.8))

    def _bounded_limits(self, ax, values, pad=0.08):
        v = np.concatenate([np.ravel(x) for x in values]) if values else np.array([])
        v = v[np.isfinite(v)]
        if v.size:
            lo, hi = float(v.min()), float(v.max())
            span = hi - lo or max(abs(hi), 1e-9)
            ax.set_ylim(lo - pad * span, hi + pad * span)

    # ------------------------------------------------------------------ figures
    def relative_position(self):
        for att, first in (('attctl', 1), ('attfree', 6)):
            for k, axis in enumerate(ECI_AXES):
                rows = 2 if self.long else 1
                fig, axs = self.plt.subplots(rows, 2, figsize=(11, 3.6 * rows), squeeze=False)
                for col, model in enumerate(MODELS):
                    names = {case: self.name(case, att, model) for case in CASE_STYLE}
                    bounded = [n for n in names.values() if not self.diverged(n)]
                    scale, lu = _length_unit([self.rec(n, L.R_RHO)[:, k] for n in bounded] or [0.0])
                    notes = [f'{CASE_STYLE[c][2]}: diverges at {_t_text(self.diverge_time(n))} '
                             f'(|rho| > {self.sc["simulation"]["diverge_radius_m"] / 1e3:g} km), clipped'
                             for c, n in names.items() if self.diverged(n)]
                    # raw traces over the first window
                    ax = axs[0, col]
                    for case, n in names.items():
                        c, ls, lab = CASE_STYLE[case]
                        tw, v = self.window(n, L.R_RHO)
                        ts, tl = self.tlabel(float(tw[-1]))
                        ax.plot(tw / ts, v[:, k] / scale, color=c, ls=ls, label=lab)
                    self._bounded_limits(ax, [self.window(n, L.R_RHO)[1][:, k] / scale for n in bounded])
                    ax.set_xlabel(tl)
                    ax.set_ylabel(f'rho {axis} [{lu}]')
                    ax.set_title(f'{MODEL_TITLE[model]}' + (', first day' if self.long else ''))
                    ax.legend(loc='upper right')
                    self._clip_note(ax, notes)
                    if self.long:
                        ax = axs[1, col]
                        ts, tl = self.tlabel(self.span)
                        for case, n in names.items():
                            if self.diverged(n):
                                continue
                            c, ls, lab = CASE_STYLE[case]
                            tc, lo, hi = _envelope(self.t, self.rec(n, L.R_RHO)[:, k] / scale, self.span)
                            ax.fill_between(tc / ts, lo, hi, color=c, alpha=0.15, lw=0)
                            ax.plot(tc / ts, hi, color=c, ls=ls, lw=1.0, label=f'{lab}: min/max')
                            ax.plot(tc / ts, lo, color=c, ls=ls, lw=1.0)
                        ax.set_xlabel(tl)
                        ax.set_ylabel(f'rho {axis} [{lu}]')
                        ax.set_title(f'whole horizon: envelope over {self.span / ENVELOPE_BINS / 3600:.0f} h bins')
                        ax.legend(loc='upper right')
                        self._clip_note(ax, [x.replace(', clipped', ', not drawn') for x in notes])
                fig.suptitle(f'Fig {first + k}: relative position rho = R_T - R_C, {axis} axis, '
                             f'{ATT_TEXT[att]} ({self.unit} gains)')
                fig.tight_layout()
                self.save(fig, f'fig{first + k:02d}_rel_pos_{axis[0].lower()}_{att}.png',
                          f'Fig {first + k}: relative position along {axis} (ECI), {ATT_TEXT[att]}, '
                          f'{self.unit} gains; left the paper coupling, right the lever-arm coupling'
                          + ('; top: the first day, bottom: the min/max envelope over the whole horizon'
                             if self.long else '') + '.')

    def body_rates(self):
        for fig_n, att, case, long in ((4, 'attctl', 'coupled_calm', False),
                                       (5, 'attctl', 'coupled_tumbling', False),
                                       (9, 'attfree', 'coupled_calm', True),
                                       (10, 'attfree', 'coupled_tumbling', False)):
            fig, axs = self.plt.subplots(1, 2, figsize=(11, 3.8))
            for ax, model in zip(axs, MODELS):
                n = self.name(case, att, model)
                if long:
                    x, w = self.t, self.rec(n, L.R_OMEGA_BR)
                else:
                    x, w = self.detail.t_s, self.rec(n, L.R_OMEGA_BR, detail=True)
                ts, tl = self.tlabel(float(x[-1]))
                for j, lab in enumerate(FS.BODY_AXES):
                    ax.plot(x / ts, np.degrees(w[:, j]), color=AXIS_COLOURS[j], label=f'omega_BR, {lab}')
                ax.set_xlabel(tl)
                ax.set_ylabel('omega_BR [deg/s]')
                ax.set_title(MODEL_TITLE[model])
                ax.legend(loc='upper right')
                if self.diverged(n):
                    dt_ = self.diverge_time(n, detail=not long)
                    self._clip_note(ax, [f'diverges at {_t_text(dt_)}'
                                         + ('' if dt_ < float(x[-1]) else ', after this window')])
            start = case.replace('coupled_', '')
            fig.suptitle(f'Fig {fig_n}: body rate relative to the orbital frame, {start} start, {ATT_TEXT[att]}')
            fig.tight_layout()
            span = 'the whole horizon' if long else f'the first {self.detail.t_s[-1]:.0f} s (every step)'
            self.save(fig, f'fig{fig_n:02d}_omega_br_{case}_{att}.png',
                      f'Fig {fig_n}: body rates omega_BR (body axes) over {span}, {start} start, {ATT_TEXT[att]}.')

    def force_magnitude(self):
        for fig_n, att in ((11, 'attctl'), (12, 'attfree')):
            fig, axs = self.plt.subplots(1, 2, figsize=(11, 3.8))
            ts, tl = self.tlabel(self.span)
            for ax, start in zip(axs, ('calm', 'tumbling')):
                runs = [('decoupled (table 5)', self.name('decoupled_calm', att, 'paper'), 'k', '-')]
                runs += [(f'coupled, {MODEL_TITLE[m]}', self.name(f'coupled_{start}', att, m), c, ls)
                         for m, c, ls in (('paper', 'tab:red', ':'), ('lever_arm', 'tab:blue', '--'))]
                notes = []
                for lab, n, c, ls in runs:
                    f = np.linalg.norm(self.rec(n, L.R_FORCE), axis=1)
                    if self.long and not self.diverged(n):
                        tc, _, hi = _envelope(self.t, f, self.span)
                        ax.semilogy(tc / ts, hi, color=c, ls=ls, label=lab + ' (max per bin)')
                    else:
                        ax.semilogy(self.t / ts, f, color=c, ls=ls, label=lab)
                    if self.diverged(n):
                        notes.append(f'{lab}: diverges at {_t_text(self.diverge_time(n))}')
                if self.ref_thrust is not None and self.thrust_max is None:
                    ax.axhline(self.ref_thrust, label=f'{self.ref_thrust:g} N bus thruster (not enforced)',
                               **dict(FS.LIMIT_STYLE, ls=':'))
                elif self.thrust_max is not None:
                    ax.axhline(self.thrust_max * np.sqrt(3), label='per-axis limit x sqrt(3)', **FS.LIMIT_STYLE)
                ax.set_xlabel(tl)
                self._log_y(ax)
                ax.set_ylabel('|F_C| [N]')
                ax.set_title(f'{start} start')
                ax.legend(loc='lower left', fontsize=7.5)
                self._clip_note(ax, notes, top=True, right=True)
            fig.suptitle(f'Fig {fig_n}: control force magnitude, {ATT_TEXT[att]} ({self.unit} gains)')
            fig.tight_layout()
            self.save(fig, f'fig{fig_n:02d}_force_{att}.png',
                      f'Fig {fig_n}: control force magnitude (log), {ATT_TEXT[att]}, calm (left) and tumbling '
                      f'(right) start' + (f', largest value per {self.span / ENVELOPE_BINS / 3600:.0f} h bin'
                                          if self.long else '') + '.')

    def trajectory(self):
        """In-plane LVLH trajectory in one unit: the first day finely sampled, then the whole horizon
        as points (no straight chords between samples far apart on a fast loop)."""
        from matplotlib.collections import LineCollection

        fig, axs = self.plt.subplots(1, 2 if self.long else 1, figsize=(12, 5) if self.long else (6.5, 5),
                                     squeeze=False)
        axs = axs[0]

        def lvlh(n, source):
            r = source.records[self.idx[n]]
            pos, _ = to_lvlh(r[:, L.R_RHO], r[:, L.R_RHO_DOT], r[:, L.R_R_T], r[:, L.R_V_T])
            return pos

        calm = self.name('coupled_calm', 'attctl', 'lever_arm')
        dec = self.name('decoupled_calm', 'attctl', 'lever_arm')
        first = self.day if self.day is not None else self.res
        p_first = lvlh(calm, first)
        p_all = lvlh(calm, self.res)
        scale, lu = _length_unit([p_all[:, :2]])
        oop = max(float(np.nanmax(np.abs(lvlh(n, self.res)[:, 2])))
                  for n in (calm, self.name('coupled_tumbling', 'attctl', 'lever_arm')))
        lim = float(np.nanmax(np.abs(p_all[:, :2]))) / scale * 1.05
        # left: the first day (or the whole of a short horizon), a line coloured by time
        ax = axs[0]
        t1 = first.t_s
        ts, tu = FS.time_axis(float(t1[-1]))
        q = p_first / scale
        lc = LineCollection(np.stack([q[:-1, [1, 0]], q[1:, [1, 0]]], axis=1), cmap='viridis', lw=1.0)
        lc.set_array(t1[:-1] / ts)
        ax.add_collection(lc)
        d = lvlh(dec, first) / scale
        ax.plot(d[:, 1], d[:, 0], color='0.55', lw=0.6, label='decoupled (table 5)', zorder=0)
        ax.plot(q[0, 1], q[0, 0], 'o', color='tab:red', label='start')
        ax.plot(0, 0, '*', color='k', ms=11, label='target')
        fig.colorbar(lc, ax=ax, label=f'time [{tu}]')
        ax.set_title('coupled, calm start' + (': first day' if self.day is not None or self.long else ''))
        if self.long:   # right: the whole horizon, points coloured by time
            ax2 = axs[1]
            ts2, tu2 = FS.time_axis(self.span)
            sc2 = ax2.scatter(p_all[:, 1] / scale, p_all[:, 0] / scale, c=self.t / ts2, s=3, cmap='viridis')
            ax2.plot(0, 0, '*', color='k', ms=11, label='target')
            fig.colorbar(sc2, ax=ax2, label=f'time [{tu2}]')
            ax2.set_title(f'whole horizon, one point every {_t_text(float(self.t[1] - self.t[0]))}')
        for a in axs:
            a.set_xlim(-lim, lim)
            a.set_ylim(-lim, lim)
            a.set_aspect('equal')
            a.set_xlabel(f'along-track [{lu}]')
            a.set_ylabel(f'radial [{lu}]')
            a.legend(loc='upper right')
        fig.suptitle(f'Fig 13: rho in the target LVLH frame, in-plane (lever-arm, attitude controlled, {self.unit})')
        fig.tight_layout()
        self.save(fig, 'fig13_trajectory_lvlh.png',
                  f'Fig 13: relative trajectory in the target LVLH frame, lever-arm coupling, attitude controlled, '
                  f'both axes in {lu}, coloured by time'
                  + (': left the first day, right the whole horizon. The ' if self.long else '. The ')
                  + f'cross-track part stays below {oop:.2g} m, too small to draw at this scale (fig 3 and 8 '
                  'show it in m).')

    def range_log(self):
        fig, axs = self.plt.subplots(1, 2, figsize=(11, 4), sharey=True)
        ts, tl = self.tlabel(self.span)
        for ax, model in zip(axs, MODELS):
            notes = []
            for n, c, ls, lab, att in self.runs_of(model):
                rng = np.linalg.norm(self.rec(n, L.R_RHO), axis=1)
                tc, _, hi = (_envelope(self.t, rng, self.span) if self.long and not self.diverged(n)
                             else (self.t, None, rng))
                ax.semilogy(tc / ts, hi, color=c, ls=ls, lw=1.2, label=f'{lab}, {ATT_SHORT[att]}')
                if self.diverged(n):
                    td = self.diverge_time(n)
                    ax.plot(td / ts, rng[np.isfinite(rng)][-1], 'x', color=c, ms=8)
                    notes.append(f'{lab}, {ATT_TEXT[att]}: diverges at {_t_text(td)} (x)')
            ax.axhline(self.approach_m, label=f'approach radius {self.approach_m:g} m', **FS.LIMIT_STYLE)
            self._log_y(ax)
            ax.set_xlabel(tl)
            ax.set_ylabel('|rho| [m]')
            ax.set_title(MODEL_TITLE[model])
            ax.legend(loc='upper right', ncol=2, fontsize=7)
            self._clip_note(ax, notes)
        fig.suptitle(f'Fig 14: range |rho| (log) against the approach radius ({self.unit} gains)')
        fig.tight_layout()
        self.save(fig, 'fig14_range_log.png',
                  f'Fig 14: range |rho| of the centre of mass on a log scale with the {self.approach_m:g} m approach '
                  'radius, every case, attitude controlled (solid) and uncontrolled (dashed)'
                  + (f'; largest value per {self.span / ENVELOPE_BINS / 3600:.0f} h bin' if self.long else '')
                  + '. (The approach time is measured on the controlled point, within 1.8 m of it.)')

    def attitude(self):
        fig, axs = self.plt.subplots(1, 2, figsize=(11, 4))
        ax = axs[0]
        td = self.detail.t_s
        ts, tl = self.tlabel(float(td[-1]))
        for case in ('coupled_calm', 'coupled_tumbling'):
            c, _, lab = CASE_STYLE[case]
            for model, ls in (('paper', ':'), ('lever_arm', '-')):
                n = self.name(case, 'attctl', model)
                ax.semilogy(td / ts, np.degrees(self.rec(n, L.R_ATT_ERR, detail=True)), color=c, ls=ls,
                            label=f'{lab}, {model}')
        ax.axhline(self.settle_deg, label=f'settled: {self.settle_deg:g} deg', **FS.LIMIT_STYLE)
        self._log_y(ax)
        ax.set_xlabel(tl)
        ax.set_ylabel('attitude error angle [deg]')
        ax.set_title(f'attitude controlled, first {td[-1]:.0f} s')
        ax.legend(loc='upper right')
        ax = axs[1]
        for case in ('coupled_calm', 'coupled_tumbling'):
            c, _, lab = CASE_STYLE[case]
            tw, a = self.window(self.name(case, 'attfree', 'lever_arm'), L.R_ATT_ERR)
            ts, tl = self.tlabel(float(tw[-1]))
            ax.plot(tw / ts, np.degrees(a), color=c, label=lab)
        ax.set_xlabel(tl)
        ax.set_ylabel('attitude error angle [deg]')
        ax.set_title('attitude uncontrolled (lever-arm)' + (', first day' if self.long else ''))
        ax.legend(loc='lower right')
        fig.suptitle('Fig 15: principal angle between the body and the orbital frame R')
        fig.tight_layout()
        self.save(fig, 'fig15_attitude_error.png',
                  'Fig 15: attitude error (principal angle of A_BR): left attitude controlled over the first '
                  f'{td[-1]:.0f} s (log, with the {self.settle_deg:g} deg settle line), right uncontrolled'
                  + (' over the first day (it tumbles freely from then on).' if self.long else '.'))
        fig, axs = self.plt.subplots(1, 2, figsize=(11, 3.8))
        ts, tl = self.tlabel(float(td[-1]))
        for ax, case in zip(axs, ('coupled_calm', 'coupled_tumbling')):
            n = self.name(case, 'attctl', 'lever_arm')
            e = np.degrees(self.rec(n, L.R_EULER, detail=True))
            for j, lab in enumerate(('phi (roll)', 'theta (pitch)', 'psi (yaw)')):
                ax.plot(td / ts, e[:, j], color=AXIS_COLOURS[j], label=lab)
            ax.set_xlabel(tl)
            ax.set_ylabel('3-2-1 angle to R [deg]')
            ax.set_title(CASE_STYLE[case][2])
            ax.legend(loc='upper right')
        fig.suptitle('Fig 16: 3-2-1 Euler angles of the body w.r.t. the orbital frame, attitude controlled '
                     '(lever-arm)')
        fig.tight_layout()
        self.save(fig, 'fig16_euler_angles.png',
                  f'Fig 16: 3-2-1 Euler angles (eq 28) over the first {td[-1]:.0f} s, attitude controlled, calm '
                  '(left) and tumbling (right) start.')

    def torque(self):
        td = self.detail.t_s
        ts, tl = self.tlabel(float(td[-1]))
        fig, axs = self.plt.subplots(1, 3, figsize=(13, 3.8))
        for j, ax in enumerate(axs):
            vals = []
            for case in ('coupled_calm', 'coupled_tumbling'):
                c, ls, lab = CASE_STYLE[case]
                tq = self.rec(self.name(case, 'attctl', 'lever_arm'), L.R_TORQUE, detail=True)[:, j]
                vals.append(tq)
                ax.plot(td / ts, tq, color=c, ls=ls, label=lab)
            self.limit_lines(ax, self.torque_max, self.ref_torque, 'bus wheel', 'N m', vals)
            ax.set_xlabel(tl)
            ax.set_ylabel(f'T_C {FS.BODY_AXES[j]} [N m]')
            ax.set_title(FS.BODY_AXES[j])
            ax.legend(loc='upper right')
        lim = f'limit {self.torque_max:g} N m per axis' if self.torque_max is not None else 'no torque limit set'
        fig.suptitle(f'Fig 17: control torque per body axis, attitude controlled, lever-arm, first '
                     f'{td[-1]:.0f} s ({lim})')
        fig.tight_layout()
        self.save(fig, 'fig17_torque_axes.png',
                  f'Fig 17: reaction-wheel torque per body axis over the first {td[-1]:.0f} s (every step), '
                  f'calm and tumbling start; {lim}'
                  + (f', dotted: a {self.ref_torque:g} N m GEO wheel for scale' if self.torque_max is None
                     and self.ref_torque else '') + '.')

    def wheels(self):
        fig, axs = self.plt.subplots(1, 2, figsize=(11, 4))
        h0 = self.sc['chaser'].get('wheel_momentum0_Nms', [0.0, 0.0, 0.0])
        check = []
        for ax, (detail, t) in zip(axs, ((True, self.detail.t_s), (False, self.t))):
            ts, tl = self.tlabel(float(t[-1]))
            for case, ls in (('coupled_calm', '--'), ('coupled_tumbling', '-')):
                n = self.name(case, 'attctl', 'lever_arm')
                b = self.idx[n]
                rec = (self.detail if detail else self.res).records[b]
                hw = wheel_momentum(rec, self.inertia, self.mass, self.specs[b].orbital_rate_thrust_term, h0)
                if not detail:
                    check.append(float(np.max(np.abs(hw[-1] - self.res.y_final[b, L.S_H_WHEEL]))))
                for j, lab in enumerate(FS.BODY_AXES):
                    ax.plot(t / ts, hw[:, j], color=AXIS_COLOURS[j], ls=ls,
                            label=f'{CASE_STYLE[case][2].split(", ")[1]}: {lab}')
            ax.set_xlabel(tl)
            ax.set_ylabel('wheel momentum h_w [N m s]')
            ax.set_title(f'first {t[-1]:.0f} s' if detail else 'whole horizon')
        handles, labels = axs[0].get_legend_handles_labels()
        fig.legend(handles, labels, loc='lower center', ncol=6, fontsize=7.5)
        fig.suptitle('Fig 18: reaction-wheel momentum per body axis, attitude controlled (lever-arm)')
        fig.tight_layout(rect=(0, 0.07, 1, 1))
        self.save(fig, 'fig18_wheel_momentum.png',
                  'Fig 18: reaction-wheel momentum per body axis, calm (dashed) and tumbling (solid) start, '
                  'from the conserved total angular momentum (equal to the integrated state at the end to '
                  f'{max(check):.1g} N m s).')

    def force_axes(self):
        rows = 2 if self.long else 1
        fig, axs = self.plt.subplots(rows, 3, figsize=(13, 3.6 * rows), squeeze=False)
        runs = [('decoupled_calm', self.name('decoupled_calm', 'attctl', 'lever_arm')),
                ('coupled_calm', self.name('coupled_calm', 'attctl', 'lever_arm')),
                ('coupled_tumbling', self.name('coupled_tumbling', 'attctl', 'lever_arm'))]
        for j in range(3):
            ax = axs[0, j]
            vals = []
            for case, n in runs:
                c, ls, lab = CASE_STYLE[case]
                tw, f = self.window(n, L.R_FORCE)
                ts, tl = self.tlabel(float(tw[-1]))
                vals.append(f[:, j])
                ax.plot(tw / ts, f[:, j], color=c, ls=ls, label=lab)
            self.limit_lines(ax, self.thrust_max, self.ref_thrust, 'bus thruster', 'N', vals)
            ax.set_xlabel(tl)
            ax.set_ylabel(f'F_C {ECI_AXES[j]} [N]')
            ax.set_title(f'{ECI_AXES[j]}' + (', first day' if self.long else ''))
            ax.legend(loc='upper right', fontsize=7)
            if self.long:
                ax = axs[1, j]
                ts, tl = self.tlabel(self.span)
                for case, n in runs:
                    c, ls, lab = CASE_STYLE[case]
                    tc, lo, hi = _envelope(self.t, self.rec(n, L.R_FORCE)[:, j], self.span)
                    ax.fill_between(tc / ts, lo, hi, color=c, alpha=0.15, lw=0)
                    ax.plot(tc / ts, hi, color=c, ls=ls, lw=1.0, label=f'{lab}: min/max')
                    ax.plot(tc / ts, lo, color=c, ls=ls, lw=1.0)
                self.limit_lines(ax, self.thrust_max, self.ref_thrust, 'bus thruster', 'N', vals)
                ax.set_xlabel(tl)
                ax.set_ylabel(f'F_C {ECI_AXES[j]} [N]')
                ax.set_title('whole horizon: envelope')
                ax.legend(loc='upper right', fontsize=7)
        lim = f'limit {self.thrust_max:g} N per axis' if self.thrust_max is not None else 'no thrust limit set'
        fig.suptitle(f'Fig 19: control force per ECI axis, attitude controlled, lever-arm ({self.unit} gains, {lim})')
        fig.tight_layout()
        self.save(fig, 'fig19_force_axes.png',
                  f'Fig 19: control force per ECI axis, attitude controlled, lever-arm coupling; {lim}'
                  + (f', dotted: a {self.ref_thrust:g} N GEO thruster for scale' if self.thrust_max is None
                     and self.ref_thrust else '') + '.')

    def delta_v(self):
        fig, axs = self.plt.subplots(1, 2, figsize=(11, 4), sharey=True)
        ts, tl = self.tlabel(self.span)
        for ax, model in zip(axs, MODELS):
            notes = []
            for n, c, ls, lab, att in self.runs_of(model):
                if self.diverged(n):
                    notes.append(f'{lab}, {ATT_TEXT[att]}: diverges at {_t_text(self.diverge_time(n))}, '
                                 'not drawn')
                    continue
                dv = cumulative_delta_v(self.t, self.rec(n, L.R_FORCE), self.mass)
                ax.plot(self.t / ts, dv, color=c, ls=ls, label=f'{lab}, {ATT_SHORT[att]}')
                ax.plot(self.span / ts, self.res.metrics[self.idx[n], L.M_DELTA_V], 'o', color=c, ms=4)
            ax.set_xlabel(tl)
            ax.set_ylabel('cumulative delta-v [m/s]')
            ax.set_title(MODEL_TITLE[model])
            ax.legend(loc='lower right', fontsize=7)
            self._clip_note(ax, notes, top=True)
        fig.suptitle(f'Fig 20: cumulative delta-v ({self.unit} gains)')
        fig.tight_layout()
        step = float(self.t[1] - self.t[0]) if self.t.size > 1 else 0.0
        self.save(fig, 'fig20_delta_v.png',
                  f'Fig 20: cumulative delta-v, sum of |F| dt / m over the force sampled every {_t_text(step)} '
                  '(dots: the exact total of every step).')


def _t_text(s: float) -> str:
    from .markdown import duration
    return duration(s)


def draw_figures(out, batch, detail, unit, sc, day=None) -> list[tuple[str, str]]:
    """Write every PNG into ``out``; returns [(file name, caption)] in figure order.

    ``batch`` = (specs, BatchResult) of the figure unit; ``detail``: the same runs over the
    first minutes, every step recorded; ``day``: the same runs over the first day at a finer
    record step than ``batch`` (optional: the first-day windows then use ``batch``).
    """
    f = _Figures(out, batch, detail, unit, sc, day)
    f.relative_position()
    f.body_rates()
    f.force_magnitude()
    f.trajectory()
    f.range_log()
    f.attitude()
    f.torque()
    f.wheels()
    f.force_axes()
    f.delta_v()
    order = {name: k for k, name in enumerate(sorted(n for n, _ in f.written))}
    return sorted(f.written, key=lambda nc: order[nc[0]])
