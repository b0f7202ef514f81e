"""The scenario schema: shipped scenarios load unchanged; bad input is refused in one line."""
import copy
import math

import pytest
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st

from orbit_gnc_core.geo.scenario import load_geo_scenario
from orbit_gnc_core.scenario import (CONFIG_DIR, ScenarioError, ScenarioLoader, available_scenarios,
                                     load_scenario)
from orbit_gnc_core.scenario_schema import (GEO_SCHEMA, LEO_SCHEMA, Map, schema_kind,
                                            validate_scenario)


def _raw(name: str) -> dict:
    """The file as plain PyYAML reads it, with its extends chain merged (no schema)."""
    data = yaml.safe_load((CONFIG_DIR / f'{name}.yaml').read_text())
    parent = data.pop('extends', None)
    if parent:
        base = _raw(parent)
        base.pop('name', None)
        data = _merge(base, data)
    return data


def _merge(a, b):
    out = copy.deepcopy(a)
    for k, v in b.items():
        out[k] = _merge(out[k], v) if isinstance(v, dict) and isinstance(out.get(k), dict) else v
    return out


def _same(raw, loaded, path=''):
    if isinstance(raw, dict):
        assert set(raw) <= set(loaded), path
        for k in raw:
            _same(raw[k], loaded[k], f'{path}.{k}')
    elif isinstance(raw, str) and isinstance(loaded, float):
        # PyYAML (YAML 1.1) reads 1.0e8 as a string; the scenario loader reads YAML 1.2 floats
        assert float(raw) == loaded, path
    else:
        assert raw == loaded and type(raw) is type(loaded), path


@pytest.mark.parametrize('name', available_scenarios())
def test_every_shipped_scenario_loads_with_identical_values(name):
    assert {'leo', 'leo_mpc', 'leo_lqr', 'geo_approach'} <= set(available_scenarios())
    sc = load_scenario(name)
    _same(_raw(name), sc)
    assert sc['name'] == name


def test_paper_numbers_unchanged():
    sc = load_scenario('leo_mpc')
    mpc = sc['controller']['mpc']
    assert (mpc['np'], mpc['nc'], sc['simulation']['control_dt_s'], sc['spacecraft']['mass_kg']) == (10, 4, 60.0, 100.0)
    assert sc['thrusters']['max_force_N'] == [0.2, 0.2, 0.2]
    geo = load_geo_scenario()
    assert geo['chaser']['mass_kg'] == 1082.578 and geo['simulation']['diverge_radius_m'] == 1.0e8
    assert schema_kind(sc) == 'leo' and schema_kind(geo) == 'geo'


def test_yaml12_floats_are_numbers():
    assert yaml.load('a: 1.0e8\nb: 1e-3\nc: 10\nd: e8', Loader=ScenarioLoader) == \
        {'a': 1.0e8, 'b': 1.0e-3, 'c': 10, 'd': 'e8'}
    assert yaml.safe_load('a: 1e8') == {'a': '1e8'}   # the global SafeLoader is untouched


def _write(tmp_path, text, name='bad.yaml'):
    p = tmp_path / name
    p.write_text(text)
    return p


BAD = [
    ('controller:\n  kindd: mpc\n', r"unknown key 'controller\.kindd' \(did you mean 'kind'\?\)"),
    ('thrusters:\n  max_forc_N: [0.2, 0.2, 0.2]\n',
     r"unknown key 'thrusters\.max_forc_N' \(did you mean 'max_force_N'\?\)"),
    ('simulaton:\n  duration_s: 10\n', r"unknown key 'simulaton' \(did you mean 'simulation'\?\)"),
    ('spacecraft: {mass_kg: .nan}\n', r'spacecraft\.mass_kg=nan is invalid: must be finite; allowed a number in kg, > 0'),
    ('spacecraft: {mass_kg: 0}\n', r'spacecraft\.mass_kg=0 is invalid: out of range; allowed a number in kg, > 0'),
    ('spacecraft: {mass_kg: -5.0}\n', r'spacecraft\.mass_kg=-5\.0 is invalid'),
    ('simulation: {control_dt_s: -60}\n',
     r'simulation\.control_dt_s=-60 is invalid: out of range; allowed a number in s, >= 0\.001 and <= 3600'),
    ('simulation: {duration_s: .inf}\n', r'simulation\.duration_s=inf is invalid: must be finite'),
    ('orbit: {altitude_m: 500 km}\n',
     r"orbit\.altitude_m='500 km' is invalid: must be a number; allowed a number in m, > 0"),
    ('thrusters: {max_force_N: [0.2, 0.2]}\n',
     r'thrusters\.max_force_N=\[0\.2, 0\.2\] is invalid: needs 3 values, got 2; allowed 3 numbers in N'),
    ('thrusters: {max_force_N: 0.2}\n', r'thrusters\.max_force_N=0\.2 is invalid: needs a list of 3 values'),
    ('controller: {kind: mcp}\n', r"controller\.kind='mcp' is invalid: unknown value; allowed one of mpc, lqr"),
    ('controller: {mpc: {np: 2.5}}\n', r'controller\.mpc\.np=2\.5 is invalid: must be an integer'),
    ('controller: {mpc: {np: 3, nc: 5}}\n', r'controller\.mpc\.nc=5 is invalid: allowed <= controller\.mpc\.np=3'),
    ('atmosphere: {corotating: yes please}\n', r"atmosphere\.corotating='yes please' is invalid: must be true or false"),
    ('orbit: {eccentricity: 1.0}\n', r'orbit\.eccentricity=1\.0 is invalid: out of range; allowed a number in -, >= 0 and < 1'),
    ('controller: {kind: mpc, mpc: null}\n', r'controller\.mpc=None is invalid: must not be empty'),
]


@pytest.mark.parametrize('body,message', BAD)
def test_bad_leo_input_refused_in_one_line(tmp_path, body, message):
    p = _write(tmp_path, 'extends: leo_mpc\n' + body)
    with pytest.raises(ScenarioError, match=message) as info:
        load_scenario(p)
    text = str(info.value)
    assert '\n' not in text and text.startswith(f'scenario {p}: ')


BAD_GEO = [
    ('chaser: {mass_kg: -1}\n', r'chaser\.mass_kg=-1 is invalid: out of range; allowed a number in kg, > 0'),
    ('chaser: {inertia_kg_m2: [1, 2]}\n', r'chaser\.inertia_kg_m2=\[1, 2\] is invalid: needs 3 values'),
    ('gains: {unit: per_mm}\n', r"gains\.unit='per_mm' is invalid: unknown value; allowed one of per_m, per_km"),
    ('graph: {attitude_case: spinning}\n', r"graph\.attitude_case='spinning' is invalid: allowed one of calm, tumbling"),
    ('pso: {particles: 0}\n', r'pso\.particles=0 is invalid: out of range; allowed an integer in particles, >= 2'),
    ('pso: {bounds: {kp_force: [5.0, 1.0]}}\n', r'pso\.bounds\.kp_force=\[5\.0, 1\.0\] is invalid'),
    ('campaign: {cases: 0}\n', r'campaign\.cases=0 is invalid'),
    ('simulation: {dt_s: .nan}\n', r'simulation\.dt_s=nan is invalid: must be finite'),
    ('limits: {thrust_max_N: 0}\n', r'limits\.thrust_max_N=0 is invalid: out of range; allowed a number in N, > 0 or null'),
    ('modle: {coupling: paper}\n', r"unknown key 'modle' \(did you mean 'model'\?\)"),
]


@pytest.mark.parametrize('body,message', BAD_GEO)
def test_bad_geo_input_refused_in_one_line(tmp_path, body, message):
    p = _write(tmp_path, 'extends: geo_approach\n' + body)
    for loader in (load_scenario, load_geo_scenario):
        with pytest.raises(ValueError, match=message) as info:
            loader(p)
        assert '\n' not in str(info.value)


def test_geo_extends_and_override_are_validated(tmp_path):
    p = _write(tmp_path, 'extends: geo_approach\nlimits: {thrust_max_N: 10.0}\n', 'geo_lim.yaml')
    sc = load_geo_scenario(p)
    assert sc['limits']['thrust_max_N'] == 10.0 and sc['chaser']['mass_kg'] == 1082.578
    with pytest.raises(ValueError, match=r'limits\.torque_max_Nm=-1\.0 is invalid'):
        load_geo_scenario('geo_approach', {'limits': {'torque_max_Nm': -1.0}})
    with pytest.raises(ValueError, match='not a GEO approach scenario'):
        load_geo_scenario('leo_mpc')


def test_overrides_are_validated_after_merge():
    with pytest.raises(ScenarioError, match=r'simulation\.duration_s=nan is invalid'):
        load_scenario('leo_mpc', {'simulation': {'duration_s': math.nan}})
    with pytest.raises(ScenarioError, match=r"unknown key 'simulation\.duraton_s' \(did you mean 'duration_s'\?\)"):
        load_scenario('leo_mpc', {'simulation': {'duraton_s': 10.0}})
    assert load_scenario('leo_mpc', {'simulation': {'duration_s': 600.0}})['simulation']['duration_s'] == 600.0


def test_invalid_yaml_is_one_line(tmp_path):
    p = _write(tmp_path, 'extends: leo_mpc\ncontroller: {kind: [mpc\n')
    with pytest.raises(ScenarioError, match=r'scenario file .*bad\.yaml: invalid YAML at line \d+, column \d+') as info:
        load_scenario(p)
    assert '\n' not in str(info.value)
    p = _write(tmp_path, '- a\n- b\n', 'list.yaml')
    with pytest.raises(ScenarioError, match='top level must be a mapping, got list'):
        load_scenario(p)


def test_extends_cycles_are_refused(tmp_path):
    p = _write(tmp_path, 'extends: self_ref\n', 'self_ref.yaml')
    with pytest.raises(ScenarioError, match=r'extends cycle self_ref -> self_ref'):
        load_scenario(p)
    _write(tmp_path, 'extends: cyc_b\n', 'cyc_a.yaml')
    _write(tmp_path, 'extends: cyc_a\n', 'cyc_b.yaml')
    with pytest.raises(ScenarioError, match=r'extends cycle cyc_a -> cyc_b -> cyc_a'):
        load_scenario(tmp_path / 'cyc_a.yaml')
    p = _write(tmp_path, 'extends: [leo]\n', 'ext_list.yaml')
    with pytest.raises(ScenarioError, match=r"extends=\['leo'\] is invalid"):
        load_scenario(p)


def test_unknown_scenario_is_a_value_error_too(tmp_path):
    with pytest.raises(ValueError, match='allowed names'):
        load_scenario('leo_nope')
    with pytest.raises(FileNotFoundError):
        load_scenario('leo_nope')
    p = _write(tmp_path, 'extends: leo_nope\n', 'orphan.yaml')
    with pytest.raises(ValueError, match="scenario='leo_nope' not found"):
        load_scenario(p)


def test_missing_required_key_named(tmp_path):
    p = _write(tmp_path, 'mission: leo\ndescription: nothing else\norbit: {altitude_m: 5.0e5}\n',
               'partial.yaml')
    with pytest.raises(ScenarioError, match=r"missing key 'orbit\.inclination_deg' \(a number in deg"):
        load_scenario(p)


def test_mission_is_required_and_named(tmp_path):
    p = _write(tmp_path, 'description: nothing else\n', 'nomission.yaml')
    with pytest.raises(ScenarioError, match=r"missing key 'mission' \(allowed geo, leo\)"):
        load_scenario(p)
    p = _write(tmp_path, 'mission: lunar\n', 'badmission.yaml')
    with pytest.raises(ScenarioError, match=r"mission='lunar' is invalid: unknown mission; allowed geo, leo"):
        load_scenario(p)


def test_formation_members_checked_each(tmp_path):
    p = _write(tmp_path, 'extends: leo\nformation:\n  - {name: a}\n  - {name: b, controller: {kind: mpcc}}\n',
               'form.yaml')
    with pytest.raises(ScenarioError, match=r"formation member b.*controller.kind='mpcc'"):
        load_scenario(p)
    p = _write(tmp_path, 'extends: leo\nformation:\n  - {name: a}\n  - {name: a}\n', 'dup.yaml')
    with pytest.raises(ScenarioError, match=r"formation\[1\]\.name='a' is invalid"):
        load_scenario(p)


def _walk(spec, prefix=''):
    if isinstance(spec, Map):
        for k, sub in spec.fields.items():
            yield from _walk(sub, f'{prefix}{k}.')
        if spec.values is not None:
            yield from _walk(spec.values, f'{prefix}*.')
    else:
        yield prefix.rstrip('.'), spec


def test_every_schema_entry_describes_type_and_range():
    for schema in (LEO_SCHEMA, GEO_SCHEMA):
        for key, spec in _walk(schema):
            text = spec.describe()
            assert text and '\n' not in text, key


@settings(max_examples=60, deadline=None)
@given(st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.integers(-10, 10), st.text(max_size=5),
                 st.booleans(), st.none()))
def test_mass_accepted_iff_finite_positive_number(value):
    sc = load_scenario('leo_mpc')
    sc['spacecraft']['mass_kg'] = value
    ok = (not isinstance(value, bool) and isinstance(value, (int, float)) and math.isfinite(value)
          and value > 0)
    if ok:
        validate_scenario(sc, 'h')
    else:
        with pytest.raises(ScenarioError, match=r'^scenario h: spacecraft\.mass_kg=.* is invalid: '):
            validate_scenario(sc, 'h')
