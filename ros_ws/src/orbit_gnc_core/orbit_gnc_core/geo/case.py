"""The one closed-loop GEO case that the lockstep loop and the node graph run.

A case picks the gains table, the gain-unit reading, the coupling model, the initial
attitude, the attitude law and the reading of the orbital-frame rate; its defaults are
the scenario's ``graph`` section (``config/geo_approach.yaml``), any key may be overridden.
``orbital_rate_thrust_term`` defaults to the scenario's ``model.orbital_rate_thrust_term``
(one switch: it sets omega_RI in the plant's coupling and in the torque law alike).
"""
from __future__ import annotations

from ..validation import ParameterError, require_choice, require_positive
from .scenario import ATTITUDE_CONTROLS, COUPLINGS, GAIN_UNITS
from .simulation import RunSpec, model_thrust_term, spec_from_scenario

CASE_KEYS = ('gains', 'gain_unit', 'coupling', 'attitude_case', 'attitude_control',
             'orbital_rate_thrust_term', 'duration_s')
DEFAULT_CASE = dict(gains='coupled', gain_unit='per_m', coupling='lever_arm', attitude_case='calm',
                    attitude_control='euler321', orbital_rate_thrust_term=True, duration_s=3000.0)


def resolve_case(sc: dict, case: dict | None = None) -> dict:
    """``DEFAULT_CASE`` < scenario ``model`` (the omega_RI reading) < ``graph`` section < ``case``,
    validated (one-line errors)."""
    out = {**DEFAULT_CASE, 'orbital_rate_thrust_term': model_thrust_term(sc), **sc.get('graph', {}),
           **(case or {})}
    unknown = sorted(set(out) - set(CASE_KEYS))
    if unknown:
        raise ParameterError(f'case keys {unknown} are invalid: allowed {list(CASE_KEYS)}')
    require_choice('case.gains', out['gains'], ('decoupled', 'coupled'))
    require_choice('case.gain_unit', out['gain_unit'], GAIN_UNITS)
    require_choice('case.coupling', out['coupling'], COUPLINGS)
    require_choice('case.attitude_case', out['attitude_case'], sc['initial_attitude'])
    require_choice('case.attitude_control', out['attitude_control'], ATTITUDE_CONTROLS)
    if not isinstance(out['orbital_rate_thrust_term'], bool):
        raise ParameterError(f"case.orbital_rate_thrust_term={out['orbital_rate_thrust_term']!r} "
                             f"is invalid: allowed true or false")
    out['duration_s'] = float(require_positive('case.duration_s', out['duration_s']))
    return out


def case_spec(sc: dict, case: dict) -> RunSpec:
    """The batch kernel's RunSpec of a resolved case (same gains, model and start)."""
    return spec_from_scenario(sc, 'graph_case', gains=case['gains'], gain_unit=case['gain_unit'],
                              coupling=case['coupling'], attitude_case=case['attitude_case'],
                              attitude_control=case['attitude_control'],
                              orbital_rate_thrust_term=case['orbital_rate_thrust_term'])
