"""What a scenario runs as a graph: its nodes, their command lines, and the run itself.

One place that turns (scenario, options) into processes, used by
``orbit-gnc launch``, the tests and bench/bench_graph.py.
"""
from __future__ import annotations

import shutil
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

import yaml

from orbit_gnc.graph.domain import domain_port_free, graph_environment, nodes_on_domain
from orbit_gnc.graph.processes import ProcessGroup, executable
from orbit_gnc.ros.trajectory_log import load_result

PLANT = 'orbit_sim_node'
POSITION = 'orbit_mpc_node'
ATTITUDE = 'attitude_pd_node'
RECORDER = 'mcap_recorder_node'


@dataclass
class RunOptions:
    """Options of one graph run (see ``orbit-gnc launch --help``)."""

    scenario: str
    duration_s: float | None = None
    rate: float | None = None          # None: lockstep
    bag: str | None = None
    domain_id: int | None = None
    controller: str | None = None      # override of the scenario's controller.kind
    plant_params: dict = field(default_factory=dict)
    controller_params: dict = field(default_factory=dict)
    attitude_params: dict = field(default_factory=dict)
    params_file: str | None = None     # ROS 2 parameter YAML for the controllers (orbit-gnc tune)
    run_dir: str | None = None         # kept after the run; default: a temp dir removed at the end
    keep_run_dir: bool = False         # keep the temp run dir (logs, trajectory) after the run
    respawn: bool = False              # restart a controller that dies (as ROS launch's respawn)
    max_respawns: int = 3              # per node
    timeout_s: float = 3600.0
    overrides: dict = field(default_factory=dict)  # scenario keys (deep-merged), e.g. for bench/


class DomainBusyError(ValueError):
    """The chosen ROS_DOMAIN_ID already holds ROS nodes (another graph would mix with this one)."""


@dataclass
class RunResult:
    """What a graph run gave: the plant's result, and what the supervisor saw.

    ``returncode``: 0 completed nominal, 3 completed degraded (``degraded`` says
    why), 2 bad input (a node refused its parameters), 1 failed (no result).
    """

    returncode: int
    domain_id: int
    run_dir: Path
    result: dict | None
    exit_codes: dict
    scenario: dict
    events: list = field(default_factory=list)      # one line per supervision event
    lost_nodes: list = field(default_factory=list)  # names of nodes that died mid-run
    restarts: dict = field(default_factory=dict)    # name -> respawn count
    degraded: list = field(default_factory=list)    # why the run is not nominal
    verify: object = None                           # orbit_gnc.bag.verify.VerifyReport


def prepare_scenario(opts: RunOptions) -> dict:
    """The scenario as the nodes and the in-process core will both see it."""
    from orbit_gnc_core.scenario import deep_merge, load_scenario

    from orbit_gnc.ros.startup import LEO_KEYS, is_geo

    if is_geo(load_scenario(opts.scenario)):
        return _prepare_geo(opts)
    overrides = dict(opts.overrides)
    if opts.duration_s is not None:
        overrides = deep_merge(overrides, {'simulation': {'duration_s': float(opts.duration_s)}})
    if opts.controller is not None:
        overrides = deep_merge(overrides, {'controller': {'kind': opts.controller}})
    sc = load_scenario(opts.scenario, overrides)
    missing = [k for k in LEO_KEYS if k not in sc]
    if missing:
        raise ValueError(f'scenario {opts.scenario!r} is not a LEO scenario (lacks {missing}): '
                         f'the node graph runs LEO scenarios (leo_mpc, leo_lqr) and geo_approach')
    return sc


def _prepare_geo(opts: RunOptions) -> dict:
    """GEO: the scenario's ``graph`` case runs (``--duration`` sets its length)."""
    from orbit_gnc_core.geo.case import resolve_case
    from orbit_gnc_core.geo.scenario import load_geo_scenario
    from orbit_gnc_core.scenario import deep_merge

    if opts.controller not in (None, 'pd'):
        raise ValueError(f'--controller={opts.controller} is invalid for {opts.scenario}: allowed pd '
                         f'(the GEO approach flies the PD force law, eq 26-27)')
    overrides = dict(opts.overrides)
    if opts.duration_s is not None:
        overrides = deep_merge(overrides, {'graph': {'duration_s': float(opts.duration_s)}})
    sc = load_geo_scenario(opts.scenario, overrides)
    resolve_case(sc)  # refuse a bad case before any process starts
    return sc


def _ros_args(params: dict) -> list[str]:
    args = ['--ros-args']
    for k, v in params.items():
        if isinstance(v, bool):
            v = 'true' if v else 'false'
        elif isinstance(v, str) and v == '':
            v = "''"
        elif isinstance(v, (list, tuple)):
            v = '[' + ','.join(repr(float(x)) if not isinstance(x, str) else x for x in v) + ']'
        args += ['-p', f'{k}:={v}']
    return args


def is_geo(sc: dict) -> bool:
    from orbit_gnc.ros.startup import is_geo as _is_geo

    return _is_geo(sc)


def node_commands(sc_path: Path, sc: dict, opts: RunOptions, result_path: Path) -> list:
    """[(name, argv)] in start order: recorder, controllers, plant last."""
    common = {'scenario': str(sc_path)}
    cmds = []
    if opts.bag:
        cmds.append((RECORDER, [executable(RECORDER)] + _ros_args({'output': opts.bag, 'scenario_yaml': str(sc_path)})))
    ctrl = {**common, 'use_sim_time': True, **opts.controller_params}
    params_file = ['--params-file', opts.params_file] if opts.params_file else []
    cmds.append((POSITION, [executable(POSITION)] + _ros_args(ctrl) + params_file))
    if 'attitude' in sc or is_geo(sc):
        att = {**common, 'use_sim_time': True, **opts.attitude_params}
        cmds.append((ATTITUDE, [executable(ATTITUDE)] + _ros_args(att) + params_file))
    plant = {**common, 'mode': 'lockstep' if opts.rate is None else 'realtime',
             'result_path': str(result_path), 'record_node': RECORDER if opts.bag else ''}
    if opts.rate is not None:
        plant['rate_factor'] = float(opts.rate)
    plant.update(opts.plant_params)
    cmds.append((PLANT, [executable(PLANT)] + _ros_args(plant)))
    return cmds


def run_graph(opts: RunOptions, on_started=None, on_event=None) -> RunResult:
    """Start the graph, supervise it until the plant finishes (or Ctrl-C), stop everything.

    ``on_started(group)`` is called once all processes are up (tests use it to
    kill a node); ``on_event(line)`` gets each supervision event as it happens
    (a node died, was restarted, the bag was verified). Always leaves no
    process behind; the temp run dir is removed unless kept or the run failed.
    """
    from orbit_gnc.graph.supervisor import Supervisor, finish_record, judge

    sc = prepare_scenario(opts)
    temp = opts.run_dir is None
    run_dir = Path(opts.run_dir or tempfile.mkdtemp(prefix='orbit_gnc_run_'))
    run_dir.mkdir(parents=True, exist_ok=True)
    sc_path = run_dir / f"{sc['name']}.yaml"
    with open(sc_path, 'w', encoding='utf-8') as fh:
        yaml.safe_dump({k: v for k, v in sc.items() if k not in ('extends', 'name')}, fh)
    result_path = run_dir / 'result.json'
    env, lease = graph_environment(opts.domain_id)
    env.setdefault('PYTHONUNBUFFERED', '1')
    if lease is None:  # a domain we did not reserve: it must not hold a graph already
        busy = nodes_on_domain(env)
        if not busy and not domain_port_free(int(env['ROS_DOMAIN_ID'])):
            busy = ['DDS participants not yet named']  # its first RTPS port is bound
        if busy:
            if temp:
                shutil.rmtree(run_dir, ignore_errors=True)
            raise DomainBusyError(
                f"ROS_DOMAIN_ID={env['ROS_DOMAIN_ID']} is in use by {', '.join(busy[:6])}"
                f"{' ...' if len(busy) > 6 else ''}: choose another --domain-id or leave it out "
                f'(a free one is picked)')
    group = ProcessGroup(env, run_dir / 'logs')
    sup = Supervisor(group, PLANT, respawnable={POSITION, ATTITUDE} if opts.respawn else set(),
                     max_respawns=opts.max_respawns, on_event=on_event)
    try:
        for name, argv in node_commands(sc_path, sc, opts, result_path):
            group.start(name, argv)
        if on_started is not None:
            on_started(group)
        sup.watch(timeout_s=opts.timeout_s)
    finally:
        # The plant first (if still running), the controllers, the recorder last so it keeps
        # the final samples.
        codes = group.stop(order=[PLANT, POSITION, ATTITUDE, RECORDER])
        if lease is not None:
            lease.release()
    result = load_result(result_path) if result_path.exists() else None
    res = RunResult(1, int(env['ROS_DOMAIN_ID']), run_dir, result, codes, sc, sup.events,
                    sorted(sup.lost), dict(sup.restarts))
    if opts.bag:
        res.verify = finish_record(opts.bag, RECORDER in sup.lost, sup.event)
    res.returncode, res.degraded = judge(res, sup, recorded=bool(opts.bag))
    if temp and not opts.keep_run_dir and res.returncode in (0, 3):
        shutil.rmtree(run_dir, ignore_errors=True)
    return res


def metrics_of(result: dict, sc: dict) -> dict:
    """The core's metrics of a graph run's trajectory (LEO, or GEO with the kernel's definitions)."""
    import numpy as np

    if is_geo(sc):
        from orbit_gnc_core.geo.metrics import trajectory_metrics

        return trajectory_metrics(sc, result['params'], result['t_s'], result['states'],
                                  result['u_lvlh_N'], result['torque_body_N_m'])
    from orbit_gnc_core.constants import earth_constants
    from orbit_gnc_core.metrics import leo_metrics

    e = earth_constants(sc.get('constants'))
    a = e.r_eq_m + float(sc['orbit']['altitude_m'])
    period = 2.0 * np.pi * np.sqrt(a ** 3 / e.mu_m3_s2)
    x = np.asarray(result['x_hill'])[:-1]  # samples at t_k, as run_closed_loop records
    return leo_metrics(np.asarray(result['t_s'])[:-1], x, np.asarray(result['u_hill_N']),
                       sc['spacecraft']['mass_kg'], sc['thrusters']['max_force_N'], period)
