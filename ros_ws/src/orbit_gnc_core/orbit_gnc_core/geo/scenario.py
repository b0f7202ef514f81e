"""Loader for the GEO scenario YAML (``config/geo_approach.yaml``).

:func:`orbit_gnc_core.scenario.load_scenario` of the packaged file (or a path: ``extends``,
overrides and the schema of :mod:`orbit_gnc_core.scenario_schema`), then the GEO checks with
one-line :class:`ParameterError` messages.  Values stay in the file's units; the
``*_si`` helpers convert at this edge.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ..constants import MU_EARTH_GEO_PAPER_M3_S2
from ..scenario import load_scenario
from ..validation import ParameterError, require_choice, require_positive, require_vector

CONFIG_DIR = Path(__file__).resolve().parent.parent / 'config'
GAIN_UNITS = {'per_m': 1.0, 'per_km': 1.0e-3}   # factor to N/m (resp. N s/m)
COUPLINGS = ('none', 'paper', 'lever_arm')
ATTITUDE_CONTROLS = ('off', 'euler321', 'quaternion')


def load_geo_scenario(name_or_path: str | Path = 'geo_approach', overrides: dict | None = None) -> dict:
    """Load and validate the GEO scenario; ``overrides`` is deep-merged on top."""
    p = Path(name_or_path)
    path = p if p.suffix in ('.yaml', '.yml') else CONFIG_DIR / f'{name_or_path}.yaml'
    if not path.exists():
        raise ParameterError(f'scenario={str(name_or_path)!r} is invalid: no file {path}')
    # The one loader: extends, overrides, then the schema (orbit_gnc_core.scenario_schema).
    sc = load_scenario(name_or_path, overrides)
    if sc.get('mission') != 'geo':
        raise ParameterError(f'scenario={str(name_or_path)!r} is invalid: not a GEO approach scenario '
                             f'(needs target_orbit, chaser, initial_attitude, gains, ...; see geo_approach)')
    validate(sc)
    return sc


def validate(sc: dict) -> None:
    """Raise ParameterError naming the first bad entry."""
    mu = require_positive('constants.mu_km3_s2', sc['constants']['mu_km3_s2'])
    if not math.isclose(mu * 1e9, MU_EARTH_GEO_PAPER_M3_S2, rel_tol=1e-12):
        pass  # an override is allowed; the packaged file equals the paper's value
    ch = sc['chaser']
    require_positive('chaser.mass_kg', ch['mass_kg'])
    inertia = require_vector('chaser.inertia_kg_m2', ch['inertia_kg_m2'], 3)
    if np.any(inertia <= 0):
        raise ParameterError(f'chaser.inertia_kg_m2={inertia.tolist()} is invalid: must be > 0')
    require_choice('gains.unit', sc['gains']['unit'], GAIN_UNITS)
    require_choice('model.coupling', sc['model']['coupling'], COUPLINGS)
    require_choice('model.attitude_control', sc['model']['attitude_control'], ATTITUDE_CONTROLS)
    for key in ('decoupled', 'coupled'):
        for g in ('kp_force', 'kd_force'):
            v = require_vector(f'gains.{key}.{g}', sc['gains'][key][g], 3)
            if np.any(v < 0):
                raise ParameterError(f'gains.{key}.{g}={v.tolist()} is invalid: must be >= 0')
    e = float(sc['target_orbit']['e'])
    if not 0.0 <= e < 1.0:
        raise ParameterError(f'target_orbit.e={e!r} is invalid: allowed [0, 1)')
    for name in ('thrust_max_N', 'torque_max_Nm'):
        v = sc['limits'].get(name)
        if v is not None:
            require_positive(f'limits.{name}', v)
    require_positive('simulation.dt_s', sc['simulation']['dt_s'])
    for case in sc['initial_attitude'].values():
        require_vector('initial_attitude.euler_deg', case['euler_deg'], 3)
        require_vector('initial_attitude.euler_rates_deg_s', case['euler_rates_deg_s'], 3)


def mu_si(sc: dict) -> float:
    return float(sc['constants']['mu_km3_s2']) * 1e9


def target_elements_si(sc: dict) -> dict:
    t = sc['target_orbit']
    d = math.radians
    return dict(a_m=float(t['a_km']) * 1e3, e=float(t['e']), i_rad=d(t['i_deg']),
                raan_rad=d(t['raan_deg']), argp_rad=d(t['argp_deg']), nu_rad=d(t['nu_deg']))


def force_gains_si(values, unit: str) -> np.ndarray:
    """Table gains to SI under a unit reading: per_km divides by 1000 (N/km -> N/m)."""
    require_choice('gain_unit', unit, GAIN_UNITS)
    return np.asarray(values, dtype=float) * GAIN_UNITS[unit]


def limit_si(value) -> float:
    return math.inf if value is None else float(value)
