"""Monte Carlo campaign: N dispersed cases of the GEO approach, flown on the mission's batch port.

Case k draws its dispersions from ``numpy.random.default_rng(seed_k)`` with
``seed_k = SeedSequence(seed).spawn(N)[k].generate_state(1)[0]``; the seeds are saved,
so :func:`run_case` reruns one case alone and gets the same numbers.

Dispersed (1-sigma Gaussian, ``campaign.sigma`` of the YAML): initial 3-2-1 angles and
Euler-angle rates, initial relative position and velocity, mass (fraction), and every
gain (fraction, multiplicative).
"""
from __future__ import annotations

import numpy as np

from ..geo.scenario import mu_si
from ..geo.simulation import initial_state, param_row, spec_from_scenario
from ..missions.geo import MISSION
from ..geo import layout as L
from ..validation import require_int_range


def case_seeds(seed: int, n: int) -> list[int]:
    ss = np.random.SeedSequence(int(seed)).spawn(require_int_range('cases', n, 1))
    return [int(s.generate_state(1)[0]) for s in ss]


def case_inputs(sc: dict, case_seed: int, gain_unit: str | None = None):
    """(y0 (N_STATE,), params (P_COLS,), draws dict) of one case."""
    cfg = sc['campaign']
    unit = gain_unit or cfg['gain_unit']
    spec = spec_from_scenario(sc, 'mc', gains=cfg['gains'], gain_unit=unit, coupling=cfg['coupling'],
                              attitude_case=cfg['attitude_case'],
                              attitude_control=cfg['attitude_control'])
    s = cfg['sigma']
    rng = np.random.default_rng(int(case_seed))
    d_eul = rng.normal(0.0, s['attitude_deg'], 3)
    d_rate = rng.normal(0.0, s['rate_deg_s'], 3)
    d_pos = rng.normal(0.0, s['position_m'], 3)
    d_vel = rng.normal(0.0, s['velocity_m_s'], 3)
    f_mass = 1.0 + rng.normal(0.0, s['mass_fraction'])
    f_gain = 1.0 + rng.normal(0.0, s['gain_fraction'], L.N_GAINS)
    spec.euler_deg = spec.euler_deg + d_eul
    spec.euler_rates_deg_s = spec.euler_rates_deg_s + d_rate
    spec.rho_offset_m = d_pos
    spec.rho_dot_offset_m_s = d_vel
    spec.mass_kg = float(sc['chaser']['mass_kg']) * f_mass
    p = param_row(sc, spec)
    p[L.P_GAINS] *= f_gain
    draws = dict(d_euler_deg=d_eul.tolist(), d_rate_deg_s=d_rate.tolist(), d_pos_m=d_pos.tolist(),
                 d_vel_m_s=d_vel.tolist(), mass_factor=float(f_mass), gain_factors=f_gain.tolist())
    return initial_state(sc, spec), p, draws


class CampaignProblem:
    """Picklable batch function rows -> metrics; a row is [y0 (N_STATE), params (P_COLS)]."""

    def __init__(self, sc: dict, duration_s: float, dt_s: float):
        sim = sc['simulation']
        self.kw = dict(mu=mu_si(sc), dt_s=float(dt_s), duration_s=float(duration_s),
                       record_every=10**9, approach_radius_m=sim['approach_radius_m'],
                       settle_angle_deg=sim['settle_angle_deg'],
                       diverge_radius_m=sim['diverge_radius_m'])

    def __call__(self, rows: np.ndarray) -> np.ndarray:
        _, m, _ = MISSION.batch.simulate(rows[:, :L.N_STATE], rows[:, L.N_STATE:], **self.kw)
        return m


def run_campaign(sc: dict, *, cases: int | None = None, seed: int | None = None,
                 evaluator=None, gain_unit: str | None = None, duration_s: float | None = None):
    """Run all cases; returns dict(seeds, metrics (N, M), draws, stats)."""
    cfg = sc['campaign']
    n = int(cases or cfg['cases'])
    seeds = case_seeds(cfg['seed'] if seed is None else seed, n)
    rows, draws = [], []
    for s in seeds:
        y0, p, d = case_inputs(sc, s, gain_unit)
        rows.append(np.concatenate([y0, p]))
        draws.append(d)
    prob = CampaignProblem(sc, duration_s or cfg['duration_s'], cfg['dt_s'])
    rows = np.stack(rows)
    metrics = evaluator(rows) if evaluator is not None else prob(rows)
    return dict(seeds=seeds, metrics=metrics, draws=draws, stats=aggregate(metrics), problem=prob)


def run_case(sc: dict, case_seed: int, gain_unit: str | None = None, duration_s: float | None = None):
    """Rerun one case alone from its saved seed; returns its metric row."""
    cfg = sc['campaign']
    y0, p, _ = case_inputs(sc, case_seed, gain_unit)
    prob = CampaignProblem(sc, duration_s or cfg['duration_s'], cfg['dt_s'])
    return prob(np.concatenate([y0, p])[None])[0]


def aggregate(metrics: np.ndarray) -> dict:
    """Per metric: mean, std, p5, p50, p95, min, max over the cases where it is defined."""
    out = {'cases': int(len(metrics)), 'diverged': int(np.sum(metrics[:, L.M_DIVERGED] > 0)),
           'approached': int(np.sum(np.isfinite(metrics[:, L.M_APPROACH_TIME])))}
    for k, name in enumerate(L.METRIC_NAMES):
        if name in ('diverged', 'euler_singular_steps'):
            continue
        v = metrics[:, k][np.isfinite(metrics[:, k])]
        if v.size == 0:
            out[name] = None
            continue
        out[name] = dict(mean=float(v.mean()), std=float(v.std()), p5=float(np.percentile(v, 5)),
                         p50=float(np.median(v)), p95=float(np.percentile(v, 95)),
                         min=float(v.min()), max=float(v.max()), n=int(v.size))
    return out
