"""The scenario schema: every key of a scenario YAML, its type, allowed range and unit.

One place that says what a scenario may contain. :func:`orbit_gnc_core.scenario.load_scenario`
calls :func:`validate_scenario` on the merged result (after ``extends`` and the
overrides), so a typo'd key, a string where a number is expected, NaN/Inf, a value
out of range or a vector of the wrong length is refused before any work starts,
with ONE line naming the key, the value and what is allowed::

    scenario leo_mpc: unknown key 'controller.kindd' (did you mean 'kind'?)
    scenario my.yaml: orbit.altitude_m='500 km' is invalid: must be a number; allowed a number in m, > 0 and <= 1e+08

Two schemas: :data:`LEO_SCHEMA` (``config/leo*.yaml``, paper 000) and :data:`GEO_SCHEMA`
(``config/geo_approach.yaml``, paper 001); a scenario is checked against the one
whose top-level keys it shares most. The schema only reads: values are never
converted or filled in, so a shipped scenario loads exactly as written. The
deeper checks that need the physics (positive-definite weights, feasible
horizons) stay where the objects are built (``validation.py`` helpers).
"""
from __future__ import annotations

import difflib
import re
import math
from dataclasses import dataclass, field
from typing import Any


class ScenarioError(ValueError):
    """An invalid scenario (one-line message naming the key, the value and what is allowed)."""


class ScenarioNotFoundError(ScenarioError, FileNotFoundError):
    """No scenario of that name or path (both a ValueError and, as before, a FileNotFoundError)."""


def _g(x: float) -> str:
    return f'{x:g}'


@dataclass(frozen=True)
class Num:
    """A finite number (``integer``: a whole number) in ``unit``, within [lo, hi] (open ends optional)."""

    unit: str = ''
    lo: float | None = None
    hi: float | None = None
    lo_open: bool = False
    hi_open: bool = False
    integer: bool = False
    required: bool = True
    nullable: bool = False
    doc: str = ''

    def range_text(self) -> str:
        parts = []
        if self.lo is not None:
            parts.append(('> ' if self.lo_open else '>= ') + _g(self.lo))
        if self.hi is not None:
            parts.append(('< ' if self.hi_open else '<= ') + _g(self.hi))
        return ' and '.join(parts) if parts else 'finite'

    def describe(self) -> str:
        kind = 'an integer' if self.integer else 'a number'
        unit = f' in {self.unit}' if self.unit else ''
        null = ' or null' if self.nullable else ''
        return f'{kind}{unit}, {self.range_text()}{null}'

    def problem(self, v) -> str | None:
        """None if the scalar ``v`` is allowed, else why not."""
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            return 'must be an integer' if self.integer else 'must be a number'
        if not math.isfinite(v):
            return 'must be finite'
        if self.integer and not float(v).is_integer():
            return 'must be an integer'
        if self.lo is not None and (v < self.lo or (self.lo_open and v == self.lo)):
            return 'out of range'
        if self.hi is not None and (v > self.hi or (self.hi_open and v == self.hi)):
            return 'out of range'
        return None


@dataclass(frozen=True)
class Vec:
    """A list of ``length`` numbers, each allowed by ``item`` (``matrix``: or a length x length matrix)."""

    length: int
    item: Num = Num()
    matrix: bool = False
    none_items: bool = False      # an entry may be null (unbounded)
    required: bool = True
    nullable: bool = False
    doc: str = ''

    def describe(self) -> str:
        unit = f' in {self.item.unit}' if self.item.unit else ''
        mat = f' (or a {self.length}x{self.length} matrix)' if self.matrix else ''
        none = ' or null' if self.none_items else ''
        null = '; or null' if self.nullable else ''
        return f'{self.length} numbers{unit}{mat}, each {self.item.range_text()}{none}{null}'


@dataclass(frozen=True)
class Choice:
    choices: tuple
    required: bool = True
    nullable: bool = False
    doc: str = ''

    def describe(self) -> str:
        return 'one of ' + ', '.join(map(str, self.choices)) + (' or null' if self.nullable else '')


@dataclass(frozen=True)
class Bool:
    required: bool = True
    doc: str = ''
    nullable: bool = False

    def describe(self) -> str:
        return 'true or false'


@dataclass(frozen=True)
class Str:
    required: bool = True
    doc: str = ''
    nullable: bool = False

    def describe(self) -> str:
        return 'a string'


@dataclass(frozen=True)
class Map:
    """A mapping with the given ``fields``; or, with ``values``, any names each holding ``values``."""

    fields: dict = field(default_factory=dict)
    values: Any = None
    min_entries: int = 0
    required: bool = True
    nullable: bool = False
    doc: str = ''

    def describe(self) -> str:
        if self.values is not None:
            return 'a mapping of names to entries'
        return 'a mapping with keys ' + ', '.join(self.fields)


def _opt(spec):
    """The same field, not required."""
    return type(spec)(**{**spec.__dict__, 'required': False})


# --- shared pieces -----------------------------------------------------------
MISSION_FIELD = Str(doc='the mission folder that builds the plant and laws (orbit_gnc_core.missions)')
ANGLE = Num('deg', -360.0, 360.0)
POS = Num('', 0.0, lo_open=True)
NONNEG = Num('', 0.0)
GAIN_UNIT = Choice(('per_m', 'per_km'), doc='reading of the force gains: per_m = N/m, N s/m; per_km = N/km, N s/km')
COUPLING = Choice(('none', 'paper', 'lever_arm'), doc='translation-attitude coupling model')
ATT_CONTROL = Choice(('off', 'euler321', 'quaternion'), doc='attitude law: off, eq 29 on 3-2-1 angles, quaternion PD')
GAINS_TABLE = Choice(('decoupled', 'coupled'), doc='gains table: decoupled = table 5, coupled = table 6')


def _vec3(unit: str, lo=None, hi=None, lo_open=False, **kw) -> Vec:
    return Vec(3, Num(unit, lo, hi, lo_open=lo_open), **kw)


# --- LEO (paper 000, config/leo.yaml and the scenarios extending it) -------------
OSQP_SETTINGS = Map({
    'eps_abs': Num('-', 0.0, required=False, doc='absolute tolerance'),
    'eps_rel': Num('-', 0.0, required=False, doc='relative tolerance'),
    'eps_prim_inf': Num('-', 0.0, required=False),
    'eps_dual_inf': Num('-', 0.0, required=False),
    'max_iter': Num('iterations', 1, integer=True, required=False),
    'polishing': Bool(required=False),
    'polish_refine_iter': Num('iterations', 0, integer=True, required=False),
    'check_termination': Num('iterations', 0, integer=True, required=False),
    'rho': Num('-', 0.0, lo_open=True, required=False),
    'sigma': Num('-', 0.0, lo_open=True, required=False),
    'alpha': Num('-', 0.0, 2.0, lo_open=True, hi_open=True, required=False),
    'delta': Num('-', 0.0, lo_open=True, required=False),
    'scaling': Num('iterations', 0, integer=True, required=False),
    'adaptive_rho': Bool(required=False),
    'adaptive_rho_interval': Num('iterations', 0, integer=True, required=False),
    'adaptive_rho_tolerance': Num('-', 1.0, required=False),
    'adaptive_rho_fraction': Num('-', 0.0, lo_open=True, required=False),
    'warm_starting': Bool(required=False),
    'scaled_termination': Bool(required=False),
    'check_dualgap': Bool(required=False),
    'time_limit': Num('s', 0.0, required=False),
    'rho_is_vec': Bool(required=False),
    'linsys_solver': Str(required=False),
}, required=False, doc='OSQP solver settings (passed to osqp)')

LEO_SCHEMA = Map({
    'name': Str(required=False, doc='set by the loader to the file stem'),
    'mission': MISSION_FIELD,
    'description': Str(required=False),
    'constants': Map({
        'mu_m3_s2': Num('m^3/s^2', 0.0, lo_open=True, required=False, doc='Earth gravitational parameter'),
        'r_eq_m': Num('m', 0.0, lo_open=True, required=False, doc='Earth equatorial radius'),
        'j2': Num('-', 0.0, 1.0, hi_open=True, required=False, doc='second zonal harmonic'),
        'omega_rad_s': Num('rad/s', -1.0, 1.0, required=False, doc='Earth rotation rate'),
    }, required=False, nullable=True, doc='overrides of orbit_gnc_core.constants.EarthConstants'),
    'orbit': Map({
        'altitude_m': Num('m', 0.0, 1.0e8, lo_open=True, doc='reference altitude above the equatorial radius'),
        'eccentricity': Num('-', 0.0, 1.0, hi_open=True, required=False),
        'inclination_deg': Num('deg', 0.0, 180.0),
        'raan_deg': ANGLE,
        'arg_perigee_deg': ANGLE,
        'true_anomaly_deg': _opt(ANGLE),
    }, doc='reference orbit (tables 1-2)'),
    'reference_model': Choice(('keplerian', 'j2', 'j2_drag'), required=False,
                              doc='what the reference orbit feels'),
    'spacecraft': Map({
        'mass_kg': Num('kg', 0.0, lo_open=True),
        'drag_coefficient': Num('-', 0.0, 100.0),
        'area_m2': Num('m^2', 0.0, 1.0e4),
    }),
    'atmosphere': Map({
        'model': Choice(('vallado', 'single_band'), required=False),
        'corotating': Bool(required=False),
    }, required=False),
    'initial_state_hill': Map({
        'position_m': _vec3('m', doc='chaser relative to the reference, Hill axes'),
        'velocity_m_s': _vec3('m/s'),
    }),
    'simulation': Map({
        'duration_s': Num('s', 0.0, 1.0e8, lo_open=True, doc='simulated run length'),
        'control_dt_s': Num('s', 1.0e-3, 3600.0, doc='controller sample time (ZOH)'),
        'plant_step_s': Num('s', 0.0, 3600.0, lo_open=True, required=False, doc='RK4 substep of the truth model'),
        'integrator': Choice(('rk4', 'rk4_numpy', 'dop853'), required=False),
    }),
    'thrusters': Map({
        'max_force_N': _vec3('N', 0.0, doc='per-axis thrust limit, Hill axes'),
    }),
    'controller': Map({
        'kind': Choice(('mpc', 'lqr', 'lqr_saturated', 'pd', 'mpc_fuel', 'none'), required=False),
        'mpc': Map({
            'np': Num('steps', 1, 2000, integer=True, required=False, doc='prediction horizon'),
            'nc': Num('steps', 1, 2000, integer=True, required=False, doc='control horizon, <= np'),
            'q': Vec(3, Num('1/m^2', 0.0), matrix=True, required=False, doc='output weight'),
            'r': Vec(3, Num('1/N^2', 0.0, lo_open=True), matrix=True, required=False, doc='input weight'),
            'output_min_m': Vec(3, Num('m'), none_items=True, required=False, nullable=True),
            'output_max_m': Vec(3, Num('m'), none_items=True, required=False, nullable=True),
            'discretisation': Choice(('zoh', 'euler'), required=False),
            'feedforward': Bool(required=False),
            'soft_penalty': Num('-', 0.0, lo_open=True, required=False),
            'terminal': Choice(('none', 'riccati'), required=False,
                               doc="none: the paper's form; riccati: terminal LQR and cost (stable)"),
            'terminal_region_m': Num('m', 0.0, 1.0e7, lo_open=True, required=False,
                                     doc='riccati: position box (at rest) inside the terminal set'),
            'soft': Choice(('fallback', 'l1'), required=False,
                           doc='fallback: hard QP then soft QP; l1: one exact-penalty QP'),
            'l1_penalty': Num('-', 0.0, lo_open=True, required=False,
                              doc='l1: price of 1 km of bound violation (normalised QP cost)'),
            'osqp': OSQP_SETTINGS,
        }, required=False),
        'mpc_fuel': Map({
            'horizon_s': Num('s', 0.0, 1.0e6, lo_open=True, doc='longest plan (whole controller steps)'),
            'hold_horizon_s': Num('s', 0.0, 1.0e6, lo_open=True, doc='station-keeping plan after the deadline, <= horizon_s'),
            'time_factor': Num('-', 1.0, 100.0, doc='deadline = time_factor x the fewest steps that can null the state'),
            'output_min_m': Vec(3, Num('m'), none_items=True, nullable=True, doc='eq 17 lower bounds (soft, exact penalty)'),
            'output_max_m': Vec(3, Num('m'), none_items=True, nullable=True, doc='eq 17 upper bounds (soft, exact penalty)'),
            'feedforward': Bool(doc='eq 18: disturbance estimate held over the horizon'),
            'bound_penalty_m_s_per_m': Num('(m/s)/m', 0.0, lo_open=True, doc='exact penalty of an output-bound violation'),
            'bound_slack': Choice(('per_step', 'peak'),
                                  doc='per_step: the price on the sum of violations; peak: on each side\'s largest'),
            'terminal_penalty_m_s_per_m': Num('(m/s)/m', 0.0, lo_open=True,
                                              doc='exact penalty of a terminal miss per m (velocity: per mm/s)'),
            'replan_miss_m': Num('m', 0.0, lo_open=True, doc='terminal miss that plans a new deadline'),
        }, required=False, doc='fuel-optimal MPC (controller.kind mpc_fuel), control/mpc_fuel.py'),
        'lqr': Map({'feedforward': Bool(required=False)}, required=False),
        'pd': Map({
            'kp_N_per_m': _vec3('N/m', 0.0),
            'kd_N_s_per_m': _vec3('N s/m', 0.0),
        }, required=False),
    }),
    'attitude': Map({   # optional attitude loop of a LEO graph (read by attitude_pd_node)
        'controller': Map({
            'q_cmd': Vec(4, Num('-', -1.0, 1.0), required=False, doc='commanded quaternion (x, y, z, w)'),
            'kp_N_m': _vec3('N m', 0.0, 1.0e6, required=False),
            'kd_N_m_s': _vec3('N m s/rad', 0.0, 1.0e6, required=False),
            'torque_max_N_m': _vec3('N m', 0.0, 1.0e3, required=False),
        }, required=False),
    }, required=False),
})

# --- GEO (paper 001, config/geo_approach.yaml) -----------------------------------
_CASE_COMMON = {
    'gain_unit': GAIN_UNIT,
    'coupling': COUPLING,
    'attitude_case': Str(doc='a key of initial_attitude'),
    'attitude_control': ATT_CONTROL,
    'duration_s': Num('s', 0.0, 1.0e8, lo_open=True),
    'dt_s': Num('s', 0.0, 3600.0, lo_open=True),
}
_BOUND = Vec(2, Num('table unit', 0.0), doc='[min, max] of a gain, min < max')

GEO_SCHEMA = Map({
    'name': Str(required=False),
    'mission': MISSION_FIELD,
    'description': Str(required=False),
    'constants': Map({'mu_km3_s2': Num('km^3/s^2', 0.0, lo_open=True)}),
    'target_orbit': Map({
        'a_km': Num('km', 0.0, lo_open=True),
        'e': Num('-', 0.0, 1.0, hi_open=True),
        'i_deg': Num('deg', 0.0, 180.0),
        'argp_deg': ANGLE,
        'raan_deg': ANGLE,
        'nu_deg': ANGLE,
    }),
    'chaser': Map({
        'delta_a_km': Num('km', doc='semi-major axis below the target, < target_orbit.a_km'),
        'mass_kg': Num('kg', 0.0, lo_open=True),
        'inertia_kg_m2': _vec3('kg m^2', 0.0, lo_open=True, doc='principal Ixx, Iyy, Izz'),
        'lever_arm_body_m': _vec3('m'),
        'wheel_momentum0_Nms': _vec3('N m s', required=False),
    }),
    'initial_attitude': Map(values=Map({
        'euler_deg': _vec3('deg', -360.0, 360.0),
        'euler_rates_deg_s': _vec3('deg/s', -1.0e3, 1.0e3),
    }), min_entries=1, doc='named initial attitude cases (table 4)'),
    'gains': Map({
        'unit': GAIN_UNIT,
        'decoupled': Map({'kp_force': _vec3('N/km or N/m (gains.unit)', 0.0),
                          'kd_force': _vec3('N s/km or N s/m (gains.unit)', 0.0)}),
        'coupled': Map({'kp_force': _vec3('N/km or N/m (gains.unit)', 0.0),
                        'kd_force': _vec3('N s/km or N s/m (gains.unit)', 0.0)}),
        'attitude': Map({'kp_torque_Nm_per_rad': _vec3('N m/rad', 0.0),
                         'kd_torque_Nms_per_rad': _vec3('N m s/rad', 0.0)}),
    }),
    'limits': Map({
        'thrust_max_N': Num('N', 0.0, lo_open=True, nullable=True, required=False),
        'torque_max_Nm': Num('N m', 0.0, lo_open=True, nullable=True, required=False),
    }, required=False),
    'model': Map({'coupling': COUPLING, 'attitude_control': ATT_CONTROL,
                  'orbital_rate_thrust_term': Bool(required=False, doc='omega_RI (eq 12) includes the '
                                                   "held thrust's out-of-plane part (default true)")}),
    'simulation': Map({
        'dt_s': Num('s', 0.0, 3600.0, lo_open=True, doc='RK4 step and control period'),
        'approach_radius_m': Num('m', 0.0, lo_open=True),
        'settle_angle_deg': Num('deg', 0.0, 180.0, lo_open=True),
        'diverge_radius_m': Num('m', 0.0, lo_open=True),
        'euler_warn_deg': Num('deg', 0.0, 90.0, lo_open=True),
        'per_m': Map({'duration_s': Num('s', 0.0, 1.0e8, lo_open=True),
                      'record_every_steps': Num('steps', 1, integer=True)}),
        'per_km': Map({'duration_s': Num('s', 0.0, 1.0e8, lo_open=True),
                       'record_every_steps': Num('steps', 1, integer=True)}),
    }),
    'graph': Map({
        'gains': _opt(GAINS_TABLE),
        **{k: _opt(v) for k, v in _CASE_COMMON.items() if k != 'dt_s'},
        'orbital_rate_thrust_term': Bool(required=False, doc='default: model.orbital_rate_thrust_term'),
    }, required=False, doc='the case `orbit-gnc launch geo_approach` runs'),
    'pso': Map({
        'particles': Num('particles', 2, integer=True),
        'iterations': Num('iterations', 1, integer=True),
        'c0': Num('-', 0.0),
        'c1': Num('-', 0.0),
        'c2': Num('-', 0.0),
        'seed': Num('-', 0, integer=True),
        'velocity_max_fraction': Num('-', 0.0, 1.0, lo_open=True),
        **_CASE_COMMON,
        'bounds': Map({'kp_force': _BOUND, 'kd_force': _BOUND, 'kp_torque': _BOUND, 'kd_torque': _BOUND}),
        'objective': Map({
            'kind': Choice(('physical', 'paper'), required=False, doc='default physical'),
            'w_time_per_1000s': Num('m/s per 1000 s', 0.0),
            'w_final_error_per_100m': Num('m/s per 100 m', 0.0),
            'w_attitude_per_deg': Num('m/s per deg', 0.0),
        }),
        'physical': Map({
            'thrust_max_N': Num('N', 0.0, lo_open=True),
            'torque_max_Nm': Num('N m', 0.0, lo_open=True),
            'attitude_case': Str(doc='a key of initial_attitude'),
            'duration_s': Num('s', 0.0, 1.0e8, lo_open=True),
            'dt_s': Num('s', 0.0, 3600.0, lo_open=True),
            'search': Choice(('log', 'linear'), required=False),
            'bounds': Map({k: Vec(2, Num('SI', 0.0, lo_open=True), doc='[min, max] of a gain, SI, min < max')
                           for k in ('kp_force', 'kd_force', 'kp_torque', 'kd_torque')}),
            'weights': Map({
                'w_delta_v': Num('m/s per m/s', 0.0),
                'w_time_per_h': Num('m/s per h', 0.0),
                'w_miss_per_km': Num('m/s per km', 0.0),
                'w_settle_per_h': Num('m/s per h', 0.0),
                'w_attitude_per_deg': Num('m/s per deg', 0.0),
                'w_torque_impulse_per_kNms': Num('m/s per 1000 N m s', 0.0),
                'w_thruster_cycle': Num('m/s per full swing', 0.0),
                'w_wheel_cycle': Num('m/s per full swing', 0.0),
            }),
        }, required=False, doc='the physical tuning objective (pso.objective.kind: physical)'),
    }, required=False),
    'campaign': Map({
        'cases': Num('cases', 1, integer=True),
        'seed': Num('-', 0, integer=True),
        'gains': GAINS_TABLE,
        **_CASE_COMMON,
        'sigma': Map({
            'attitude_deg': Num('deg', 0.0),
            'rate_deg_s': Num('deg/s', 0.0),
            'position_m': Num('m', 0.0),
            'velocity_m_s': Num('m/s', 0.0),
            'mass_fraction': Num('-', 0.0, 1.0),
            'gain_fraction': Num('-', 0.0, 1.0),
        }, doc='1-sigma Gaussian dispersions'),
    }, required=False),
})

_COMMON_TOP = {'name', 'description', 'constants', 'simulation'}
NAME_RE = re.compile(r'^[A-Za-z][A-Za-z0-9_]*$')


def schema_kind(sc: dict) -> str:
    """The scenario's mission (``mission:``), e.g. 'leo' or 'geo'."""
    return str(sc.get('mission', ''))


def validate_scenario(sc: dict, name: str = 'scenario') -> None:
    """Raise :class:`ScenarioError` (one line) for the first key of ``sc`` the schema refuses.

    ``mission:`` picks the schema (its mission's ``schema`` and ``check_scenario``);
    with ``formation:``, every member (the scenario with the member's overrides) is
    checked as a scenario of its own.
    """
    from .missions import available_missions, get_mission

    if not isinstance(sc, dict):
        raise ScenarioError(f'scenario {name}: top level must be a mapping, got {type(sc).__name__}')
    mission = sc.get('mission')
    if mission not in available_missions():
        allowed = ', '.join(available_missions())
        if mission is None:
            raise ScenarioError(f"scenario {name}: missing key 'mission' (allowed {allowed})")
        raise ScenarioError(f'scenario {name}: mission={_fmt(mission)} is invalid: unknown mission; '
                            f'allowed {allowed}')
    if 'formation' in sc:
        _check_formation(sc, name)
        return
    m = get_mission(mission)
    _check_map(m.schema, sc, '', name)
    m.check_scenario(sc, name)


def _check_formation(sc: dict, name: str) -> None:
    from .scenario import deep_merge

    entries = sc['formation']
    if not isinstance(entries, list) or not entries or not all(isinstance(e, dict) for e in entries):
        raise ScenarioError(f'scenario {name}: formation={_fmt(entries)} is invalid: allowed a '
                            f'non-empty list of mappings, each with a name and its overrides')
    seen = set()
    base = {k: v for k, v in sc.items() if k != 'formation'}
    for i, entry in enumerate(entries):
        member = entry.get('name')
        if not isinstance(member, str) or not NAME_RE.match(member) or member in seen:
            raise ScenarioError(f'scenario {name}: formation[{i}].name={_fmt(member)} is invalid: '
                                f'allowed a unique name of letters, digits and _ (a ROS namespace)')
        seen.add(member)
        if 'mission' in entry and entry['mission'] != sc['mission']:
            raise ScenarioError(f"scenario {name}: formation[{i}].mission={_fmt(entry['mission'])} "
                                f"is invalid: allowed {sc['mission']!r} (one mission per scenario)")
        validate_scenario(deep_merge(base, {k: v for k, v in entry.items() if k != 'name'}),
                          f'{name} (formation member {member})')


# --- the walker --------------------------------------------------------------------
def _fmt(value) -> str:
    text = repr(value)
    return text if len(text) <= 80 else text[:77] + '...'


def _fail(name, key, value, reason, spec) -> ScenarioError:
    return ScenarioError(f'scenario {name}: {key}={_fmt(value)} is invalid: {reason}; '
                         f'allowed {spec.describe()}')


def _check_map(spec: Map, data, prefix: str, name: str) -> None:
    if not isinstance(data, dict):
        raise _fail(name, prefix.rstrip('.') or 'top level', data, 'must be a mapping', spec)
    if spec.values is not None:
        if len(data) < spec.min_entries:
            raise _fail(name, prefix.rstrip('.'), data, f'needs at least {spec.min_entries} entry', spec)
        for key, value in data.items():
            _check(spec.values, value, f'{prefix}{key}', name)
        return
    for key, value in data.items():
        if key not in spec.fields:
            close = difflib.get_close_matches(str(key), list(spec.fields), n=1, cutoff=0.6)
            hint = f"did you mean '{close[0]}'?" if close else 'allowed: ' + ', '.join(spec.fields)
            raise ScenarioError(f"scenario {name}: unknown key '{prefix}{key}' ({hint})")
    for key, sub in spec.fields.items():
        if key not in data:
            if sub.required:
                raise ScenarioError(f"scenario {name}: missing key '{prefix}{key}' "
                                    f'({sub.describe()})')
            continue
        _check(sub, data[key], f'{prefix}{key}', name)


def _check(spec, value, key: str, name: str) -> None:
    if value is None:
        if getattr(spec, 'nullable', False):
            return
        raise _fail(name, key, value, 'must not be empty (null)', spec)
    if isinstance(spec, Map):
        _check_map(spec, value, key + '.', name)
    elif isinstance(spec, Num):
        why = spec.problem(value)
        if why:
            raise _fail(name, key, value, why, spec)
    elif isinstance(spec, Vec):
        _check_vec(spec, value, key, name)
    elif isinstance(spec, Choice):
        if isinstance(value, bool) or value not in spec.choices:
            raise _fail(name, key, value, 'unknown value', spec)
    elif isinstance(spec, Bool):
        if not isinstance(value, bool):
            raise _fail(name, key, value, 'must be true or false', spec)
    elif isinstance(spec, Str):
        if not isinstance(value, str):
            raise _fail(name, key, value, 'must be a string', spec)


def _check_vec(spec: Vec, value, key: str, name: str) -> None:
    if not isinstance(value, (list, tuple)):
        raise _fail(name, key, value, f'needs a list of {spec.length} values', spec)
    if spec.matrix and value and all(isinstance(row, (list, tuple)) for row in value):
        if len(value) != spec.length or any(len(row) != spec.length for row in value):
            raise _fail(name, key, value, f'needs {spec.length}x{spec.length} values', spec)
        items = [x for row in value for x in row]
        off_diag_ok = Num(spec.item.unit)   # off-diagonal entries: any finite number
        for i, x in enumerate(items):
            diag = i % (spec.length + 1) == 0
            why = (spec.item if diag else off_diag_ok).problem(x)
            if why:
                raise _fail(name, key, value, f'entry {x!r}: {why}', spec)
        return
    if len(value) != spec.length:
        raise _fail(name, key, value, f'needs {spec.length} values, got {len(value)}', spec)
    for x in value:
        if x is None and spec.none_items:
            continue
        why = spec.item.problem(x)
        if why:
            raise _fail(name, key, value, f'entry {x!r}: {why}', spec)


# --- checks across keys ------------------------------------------------------------
# What the quadratic MPC reads (control/factory.py); their defaults are in config/leo.yaml only.
MPC_SETTINGS = ('np', 'nc', 'q', 'r', 'feedforward', 'soft_penalty', 'osqp', 'terminal',
                'terminal_region_m', 'soft', 'l1_penalty')


def check_leo(sc: dict, name: str) -> None:
    """Checks across keys of a LEO scenario (one line, the first problem)."""
    ctrl = sc['controller']
    kind = ctrl.get('kind', 'mpc')
    mpc = ctrl.get('mpc') or {}
    if kind in ('mpc', 'lqr', 'lqr_saturated'):
        wanted = MPC_SETTINGS if kind == 'mpc' else ('q', 'r')
        for k in wanted:
            if k not in mpc:
                spec = LEO_SCHEMA.fields['controller'].fields['mpc'].fields[k]
                raise ScenarioError(f"scenario {name}: missing key 'controller.mpc.{k}' "
                                    f'(needed by controller.kind={kind}; {spec.describe()})')
    if kind == 'pd' and 'pd' not in ctrl:
        raise ScenarioError(f"scenario {name}: missing key 'controller.pd' (needed by controller.kind=pd; "
                            f'kp_N_per_m and kd_N_s_per_m, 3 numbers each)')
    if 'np' in mpc and 'nc' in mpc and mpc['nc'] > mpc['np']:
        raise ScenarioError(f"scenario {name}: controller.mpc.nc={mpc['nc']!r} is invalid: "
                            f"allowed <= controller.mpc.np={mpc['np']!r}")
    lo, hi = mpc.get('output_min_m'), mpc.get('output_max_m')
    if lo is not None and hi is not None:
        for i, (a, b) in enumerate(zip(lo, hi)):
            if a is not None and b is not None and a > b:
                raise ScenarioError(f'scenario {name}: controller.mpc.output_min_m[{i}]={a!r} is invalid: '
                                    f'allowed <= controller.mpc.output_max_m[{i}]={b!r}')


def check_geo(sc: dict, name: str) -> None:
    """Checks across keys of a GEO scenario (one line, the first problem)."""
    a_km, d_km = sc['target_orbit']['a_km'], sc['chaser']['delta_a_km']
    if not d_km < a_km:
        raise ScenarioError(f'scenario {name}: chaser.delta_a_km={d_km!r} is invalid: '
                            f'allowed < target_orbit.a_km={a_km!r} km')
    cases = list(sc['initial_attitude'])
    for section in ('graph', 'pso', 'campaign'):
        value = (sc.get(section) or {}).get('attitude_case')
        if value is not None and value not in cases:
            raise ScenarioError(f'scenario {name}: {section}.attitude_case={value!r} is invalid: '
                                f'allowed one of {", ".join(map(str, cases))} (the keys of initial_attitude)')
    for gain, (lo, hi) in ((sc.get('pso') or {}).get('bounds') or {}).items():
        if not lo < hi:
            raise ScenarioError(f'scenario {name}: pso.bounds.{gain}={[lo, hi]!r} is invalid: '
                                f'allowed [min, max] with min < max')
    physical = (sc.get('pso') or {}).get('physical') or {}
    value = physical.get('attitude_case')
    if value is not None and value not in cases:
        raise ScenarioError(f'scenario {name}: pso.physical.attitude_case={value!r} is invalid: '
                            f'allowed one of {", ".join(map(str, cases))} (the keys of initial_attitude)')
    for gain, (lo, hi) in (physical.get('bounds') or {}).items():
        if not lo < hi:
            raise ScenarioError(f'scenario {name}: pso.physical.bounds.{gain}={[lo, hi]!r} is invalid: '
                                f'allowed [min, max] with min < max')
    kind = ((sc.get('pso') or {}).get('objective') or {}).get('kind')
    if kind == 'physical' and sc.get('pso') and not physical:
        raise ScenarioError(f"scenario {name}: missing key 'pso.physical' (needed by pso.objective.kind=physical)")
