"""Bad input to the real `orbit-gnc` console script: one line on stderr, exit code 2, no work done.

Runs as root, so "unwritable" paths lie under a regular file (``file.txt/sub``) or in /proc.
"""
import subprocess
import sys
from pathlib import Path

import pytest

EXE = str(Path(sys.executable).parent / 'orbit-gnc')


def _cli(*args, cwd=None):
    return subprocess.run([EXE, *map(str, args)], capture_output=True, text=True, timeout=120, cwd=cwd)


def _one_line(proc, prefix: str, text: str) -> str:
    assert proc.returncode == 2, (proc.returncode, proc.stdout, proc.stderr)
    assert proc.stdout == '', proc.stdout
    lines = proc.stderr.splitlines()
    assert len(lines) == 1, proc.stderr
    assert lines[0].startswith(prefix), lines[0]
    assert text in lines[0], lines[0]
    assert 'Traceback' not in proc.stderr
    return lines[0]


@pytest.fixture
def regular_file(tmp_path):
    f = tmp_path / 'file.txt'
    f.write_text('not a folder')
    return f


SCENARIOS = {
    'typo_key': ('extends: leo_mpc\ncontroller:\n  kindd: mpc\n',
                 "unknown key 'controller.kindd' (did you mean 'kind'?)"),
    'typo_force': ('extends: leo_mpc\nthrusters:\n  max_forc_N: [0.2, 0.2, 0.2]\n',
                   "unknown key 'thrusters.max_forc_N' (did you mean 'max_force_N'?)"),
    'typo_top': ('extends: leo_mpc\nsimulaton:\n  duration_s: 600.0\n',
                 "unknown key 'simulaton' (did you mean 'simulation'?)"),
    'nan_mass': ('extends: leo_mpc\nspacecraft: {mass_kg: .nan}\n',
                 'spacecraft.mass_kg=nan is invalid: must be finite; allowed a number in kg, > 0'),
    'negative_dt': ('extends: leo_mpc\nsimulation: {control_dt_s: -60.0}\n',
                    'simulation.control_dt_s=-60.0 is invalid: out of range; allowed a number in s, >= 0.001'),
    'km_string': ('extends: leo_mpc\norbit: {altitude_m: 500 km}\n',
                  "orbit.altitude_m='500 km' is invalid: must be a number; allowed a number in m, > 0"),
    'short_vector': ('extends: leo_mpc\nthrusters: {max_force_N: [0.2, 0.2]}\n',
                     'thrusters.max_force_N=[0.2, 0.2] is invalid: needs 3 values, got 2'),
    'invalid_yaml': ('extends: leo_mpc\ncontroller: {kind: [mpc\n', 'invalid YAML at line 3'),
    'self_extends': ('extends: self_extends\n', 'extends cycle self_extends -> self_extends'),
}


@pytest.mark.parametrize('case', sorted(SCENARIOS))
def test_launch_refuses_a_bad_scenario_before_any_node(tmp_path, case):
    body, text = SCENARIOS[case]
    sc = tmp_path / f'{case}.yaml'
    sc.write_text(body)
    run_dir = tmp_path / 'run'
    proc = _cli('launch', sc, '--run-dir', run_dir, '--duration', '600')
    line = _one_line(proc, 'orbit-gnc launch: ', text)
    assert 'launched' not in line and 'run failed' not in line
    assert not run_dir.exists()   # no run folder, no node logs: nothing started


PARAMS = {
    'unknown_param': ('orbit_mpc_node:\n  ros__parameters:\n    max_forc_N: [0.1, 0.1, 0.1]\n',
                      "orbit_mpc_node.ros__parameters.max_forc_N is not a parameter of orbit_mpc_node "
                      "(did you mean 'max_force_N'?)"),
    'unknown_node': ('orbit_mpc_nod:\n  ros__parameters:\n    np: 12\n',
                     "unknown node 'orbit_mpc_nod' (did you mean 'orbit_mpc_node'?)"),
    'no_ros_parameters': ('orbit_mpc_node:\n  np: 12\n', "node 'orbit_mpc_node' is invalid: allowed the ROS 2 shape"),
    'bad_value': ('orbit_mpc_node:\n  ros__parameters:\n    max_force_N: [0.1, -0.1, 0.1]\n',
                  'orbit_mpc_node.ros__parameters.max_force_N=[0.1, -0.1, 0.1] is invalid'),
    'wrong_type': ('orbit_mpc_node:\n  ros__parameters:\n    np: ten\n',
                   "orbit_mpc_node.ros__parameters.np='ten' is invalid"),
    'mixed_list': ('orbit_mpc_node:\n  ros__parameters:\n    max_force_N: [1, 0.1, 0.1]\n',
                   'the value mixes value types in one list'),
    'not_yaml': ('orbit_mpc_node: {ros__parameters: {np: [1\n', 'is invalid: not YAML at line'),
    'not_a_mapping': ('- orbit_mpc_node\n', 'top level must be a mapping of node names'),
}


@pytest.mark.parametrize('case', sorted(PARAMS))
def test_launch_refuses_a_bad_params_file(tmp_path, case):
    body, text = PARAMS[case]
    params = tmp_path / 'params.yaml'
    params.write_text(body)
    run_dir = tmp_path / 'run'
    _one_line(_cli('launch', 'leo_mpc', '--params-file', params, '--run-dir', run_dir),
              f'orbit-gnc launch: --params-file={params}', text)
    assert not run_dir.exists()


def test_launch_refuses_a_missing_params_file(tmp_path):
    missing = tmp_path / 'nope.yaml'
    _one_line(_cli('launch', 'leo_mpc', '--params-file', missing, '--run-dir', tmp_path / 'run'),
              'orbit-gnc launch: ', f'--params-file={missing} is invalid: no such file')
    assert not (tmp_path / 'run').exists()


def test_launch_geo_params_file_checked_against_the_geo_nodes(tmp_path):
    params = tmp_path / 'gains.yaml'
    params.write_text('attitude_pd_node:\n  ros__parameters:\n    law: euler123\n')
    _one_line(_cli('launch', 'geo_approach', '--params-file', params, '--run-dir', tmp_path / 'run'),
              'orbit-gnc launch: ', "attitude_pd_node.ros__parameters.law='euler123' is invalid")


@pytest.mark.parametrize('value', ['inf', 'nan', '-5', '0'])
def test_launch_refuses_a_bad_duration(tmp_path, value):
    _one_line(_cli('launch', 'leo_mpc', '--duration', value, '--run-dir', tmp_path / 'run'),
              'orbit-gnc launch: ', f'--duration={float(value)} is invalid: allowed a finite number > 0')
    assert not (tmp_path / 'run').exists()


def test_launch_refuses_unwritable_or_used_bag_and_run_dir(tmp_path, regular_file):
    run_dir = tmp_path / 'run'
    for bag, text in ((regular_file / 'sub', 'cannot create the folder (Not a directory)'),
                      ('/proc/orbit_gnc_bag', 'cannot create the folder'),
                      (regular_file, 'exists and is not a folder')):
        _one_line(_cli('launch', 'leo_mpc', '--bag', bag, '--run-dir', run_dir),
                  'orbit-gnc launch: ', f'--bag={bag} is invalid: {text}')
    used = tmp_path / 'used_bag'
    used.mkdir()
    (used / 'metadata.yaml').write_text('x: 1\n')
    _one_line(_cli('launch', 'leo_mpc', '--bag', used, '--run-dir', run_dir),
              'orbit-gnc launch: ', f'--bag={used} is invalid: the folder exists and is not empty')
    assert not run_dir.exists()
    _one_line(_cli('launch', 'leo_mpc', '--run-dir', regular_file / 'run'),
              'orbit-gnc launch: ', f'--run-dir={regular_file / "run"} is invalid: cannot create the folder')
    fresh = tmp_path / 'fresh_bag'
    _one_line(_cli('launch', 'leo_mpc', '--bag', fresh, '--duration', 'inf'), 'orbit-gnc launch: ', '--duration=inf')
    assert not fresh.exists()


def test_experiment_tune_campaign_refuse_an_unwritable_out(tmp_path, regular_file):
    bad_dir = regular_file / 'sub'
    for args, prefix in ((['experiment', 'leo'], 'orbit-gnc experiment leo: '),
                         (['experiment', 'geo'], 'orbit-gnc experiment geo: '),
                         (['campaign'], 'orbit-gnc campaign: ')):
        _one_line(_cli(*args, '--out', bad_dir), prefix, f'--out={bad_dir} is invalid: cannot create the folder')
    _one_line(_cli('experiment', 'leo', '--out', '/proc/orbit_gnc_out'), 'orbit-gnc experiment leo: ',
              '--out=/proc/orbit_gnc_out is invalid')
    _one_line(_cli('tune', 'geo', '--out', bad_dir / 'gains.yaml'), 'orbit-gnc tune: ',
              f'--out={bad_dir / "gains.yaml"} is invalid: cannot create the folder')
    _one_line(_cli('tune', 'geo', '--out', tmp_path), 'orbit-gnc tune: ',
              f'--out={tmp_path} is invalid: is a folder, allowed a file path')


@pytest.mark.parametrize('args, prefix, text', [
    (['campaign', '--cases', '0'], 'orbit-gnc campaign: ', '--cases=0 is invalid: allowed >= 1'),
    (['campaign', '--cases', '-3'], 'orbit-gnc campaign: ', '--cases=-3 is invalid: allowed >= 1'),
    (['campaign', '--duration', 'nan'], 'orbit-gnc campaign: ', '--duration=nan is invalid: allowed a finite number > 0'),
    (['campaign', '--workers', '0'], 'orbit-gnc campaign: ', '--workers=0 is invalid: allowed >= 1'),
    (['campaign', '--seed', '-1'], 'orbit-gnc campaign: ', '--seed=-1 is invalid: allowed >= 0'),
    (['tune', 'geo', '--particles', '0'], 'orbit-gnc tune: ', '--particles=0 is invalid: allowed >= 2'),
    (['tune', 'geo', '--iterations', '0'], 'orbit-gnc tune: ', '--iterations=0 is invalid: allowed >= 1'),
    (['tune', 'geo', '--duration', 'inf'], 'orbit-gnc tune: ', '--duration=inf is invalid: allowed a finite number > 0'),
    (['tune', 'geo', '--dt', '-1'], 'orbit-gnc tune: ', '--dt=-1.0 is invalid: allowed a finite number > 0'),
    (['experiment', 'leo', '--duration', 'inf'], 'orbit-gnc experiment leo: ',
     '--duration=inf is invalid: allowed a finite number > 0'),
    (['experiment', 'geo', '--dt', '0'], 'orbit-gnc experiment geo: ', '--dt=0.0 is invalid: allowed a finite number > 0'),
    (['experiment', 'geo', '--thrust-max', 'nan'], 'orbit-gnc experiment geo: ', '--thrust-max=nan is invalid'),
])
def test_counts_and_numbers_refused_before_any_work(tmp_path, args, prefix, text):
    out = tmp_path / 'out'
    if args[0] == 'tune':
        args = args + ['--out', out / 'gains.yaml']
    else:
        args = args + ['--out', out]
    _one_line(_cli(*args), prefix, text)
    assert not out.exists()   # numbers are checked before the --out folder is made


@pytest.mark.parametrize('args, prefix', [
    (['experiment', 'leo'], 'orbit-gnc experiment leo: '),
    (['tune', 'geo'], 'orbit-gnc tune: '),
    (['campaign'], 'orbit-gnc campaign: '),
])
def test_in_process_commands_refuse_a_bad_scenario_in_one_line(tmp_path, args, prefix):
    base = 'leo_mpc' if args[0] == 'experiment' else 'geo_approach'
    key = 'spacecraft' if base == 'leo_mpc' else 'chaser'
    sc = tmp_path / 'bad.yaml'
    sc.write_text(f'extends: {base}\n{key}: {{mass_kg: .nan}}\n')
    out = tmp_path / ('gains.yaml' if args[0] == 'tune' else 'out')
    _one_line(_cli(*args, '--scenario', sc, '--out', out), prefix,
              f'scenario {sc}: {key}.mass_kg=nan is invalid: must be finite')
    sc.write_text(f'extends: {base}\nsimulaton: {{}}\n')
    _one_line(_cli(*args, '--scenario', sc, '--out', out), prefix,
              "unknown key 'simulaton' (did you mean 'simulation'?)")


@pytest.mark.parametrize('args, prefix, text', [
    (['experiment', 'leo', '--scenario', 'geo_approach'], 'orbit-gnc experiment leo: ',
     "scenario='geo_approach' is invalid: not a LEO scenario (mission 'geo'"),
    (['experiment', 'geo', '--scenario', 'leo_mpc'], 'orbit-gnc experiment geo: ',
     "scenario='leo_mpc' is invalid: not a GEO approach scenario"),
])
def test_an_experiment_refuses_the_other_missions_scenario(tmp_path, args, prefix, text):
    # experiment leo on a GEO scenario stopped with a KeyError traceback (exit 1)
    _one_line(_cli(*args, '--out', tmp_path / 'out'), prefix, text)
