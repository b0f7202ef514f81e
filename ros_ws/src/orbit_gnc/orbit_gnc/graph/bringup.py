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

from orbit_gnc.graph import stop
from orbit_gnc.graph.domain import domain_port_free, graph_environment, nodes_on_domain
from orbit_gnc.graph.processes import ProcessGroup, executable
from orbit_gnc.ros.trajectory_log import load_result

PLANT = 'orbit_sim_node'
POSITION = 'orbit_mpc_node'
ATTITUDE = 'attitude_pd_node'
RECORDER = 'mcap_recorder_node'
FOXGLOVE = 'foxglove_bridge_node'   # --foxglove: a viewer, never waited for
# --respawn in lockstep: how long the plant holds simulated time for a dead controller to come
# back [wall s] (a restart takes a few seconds: imports, JIT, discovery; more on a loaded machine).
RESPAWN_WAIT_S = 60.0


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
    foxglove_port: int | None = None   # serve the run to Foxglove on this port (foxglove_bridge_node)
    record_composed: bool = False      # the recorder inside the plant's process (orbit_gnc.ros.composition)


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
    verify: object = None                           # orbit_gnc.bag.io.verify.VerifyReport


def prepare_scenario(opts: RunOptions) -> dict:
    """The scenario as the nodes and the in-process core will both see it."""
    from orbit_gnc_core.missions import mission_of
    from orbit_gnc_core.scenario import load_scenario

    base = load_scenario(opts.scenario)
    overrides = mission_of(base).run_overrides(base, dict(opts.overrides), opts.duration_s,
                                               opts.controller)
    return load_scenario(opts.scenario, overrides)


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


def node_commands(sc_path: Path, sc: dict, opts: RunOptions, result_path: Path) -> list:
    """[(name, argv)] in start order: recorder, controllers (one set per spacecraft), plant last.

    A formation member's controllers run under its namespace (``-r __ns:=/sat1``), so their
    relative topic names resolve to ``/sat1/orbit/...``; the plant (root namespace) publishes
    each member's signals under ``sat1/orbit/...``.
    """
    from orbit_gnc_core.formation import members
    from orbit_gnc_core.missions import mission_of

    common = {'scenario': str(sc_path)}
    cmds = []
    if opts.bag and not opts.record_composed:
        cmds.append((RECORDER, [executable(RECORDER)] + _ros_args({'output': opts.bag, 'scenario_yaml': str(sc_path)})))
    if opts.foxglove_port is not None:
        cmds.append((FOXGLOVE, [executable(FOXGLOVE)] + _ros_args({'port': opts.foxglove_port})))
    params_file = ['--params-file', opts.params_file] if opts.params_file else []
    for member, msc in members(sc):
        ns = ['-r', f'__ns:=/{member}'] if member else []
        roles = mission_of(msc).roles(msc)
        if 'attitude' in msc and 'attitude' not in roles:
            roles = (*roles, 'attitude')   # an attitude loop of its own (external attitude source)
        for role, name, extra in (('position', POSITION, opts.controller_params),
                                  ('attitude', ATTITUDE, opts.attitude_params)):
            if role in roles:
                # real time: a controller that falls behind answers the newest state (law_node)
                queue = {} if opts.rate is None else {'state_queue': 'latest'}
                args = _ros_args({**common, 'use_sim_time': True, **queue, **extra}) + ns + params_file
                cmds.append((_qualified(name, member), [executable(name)] + args))
    plant = {**common, 'mode': 'lockstep' if opts.rate is None else 'realtime',
             'result_path': str(result_path), 'record_node': RECORDER if opts.bag else ''}
    if opts.bag and opts.record_composed:
        plant['record_bag'] = opts.bag
    if opts.rate is not None:
        plant['rate_factor'] = float(opts.rate)
    elif opts.respawn:
        plant['respawn_wait_s'] = RESPAWN_WAIT_S
    plant.update(opts.plant_params)
    cmds.append((PLANT, [executable(PLANT)] + _ros_args(plant)))
    return cmds


def _qualified(name: str, member: str) -> str:
    """The supervisor's name of a node: ``orbit_mpc_node`` or ``sat1/orbit_mpc_node``."""
    return f'{member}/{name}' if member else name


def run_graph(opts: RunOptions, on_started=None, on_event=None, on_progress=None) -> RunResult:
    """Start the graph, supervise it until the plant finishes (or Ctrl-C), stop everything.

    ``on_started(group)`` is called once all processes are up (tests use it to
    kill a node); ``on_event(line)`` gets each supervision event as it happens
    (a node died, was restarted, the bag was verified); ``on_progress(k, n, dt_s)`` the
    plant's step count about once a second (read from ``<result>.progress``). Always leaves no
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
    commands = node_commands(sc_path, sc, opts, result_path)
    controllers = [name for name, _ in commands if name not in (PLANT, RECORDER, FOXGLOVE)]
    sup = Supervisor(group, PLANT, respawnable=set(controllers) if opts.respawn else set(),
                     max_respawns=opts.max_respawns, on_event=on_event,
                     progress=(result_path.with_suffix('.progress'), on_progress) if on_progress else None)
    try:
        for name, argv in commands:
            stop.check()   # a signal during start-up (its own raise may be lost in a fork hook)
            group.start(name, argv)
        stop.check()
        if on_started is not None:
            on_started(group)
        sup.watch(timeout_s=opts.timeout_s)
    finally:
        # The plant first (if still running), the controllers, the recorder last so it keeps
        # the final samples.
        codes = group.stop(order=[PLANT, *controllers, RECORDER])
        if lease is not None:
            lease.release()
    result = load_result(result_path) if result_path.exists() else None
    res = RunResult(1, int(env['ROS_DOMAIN_ID']), run_dir, result, codes, sc, sup.events,
                    sorted(sup.lost), dict(sup.restarts))
    if opts.bag:
        # A composed recorder dies with the plant: a plant that did not end cleanly left a torn bag.
        died = codes.get(PLANT) not in (0, 3) if opts.record_composed else RECORDER in sup.lost
        res.verify = finish_record(opts.bag, died, sup.event)
    res.returncode, res.degraded = judge(res, sup, recorded=bool(opts.bag))
    if temp and not opts.keep_run_dir and res.returncode in (0, 3):
        shutil.rmtree(run_dir, ignore_errors=True)
    return res


def metrics_of(result: dict, sc: dict) -> dict:
    """The mission's metrics of a graph run's trajectory (one spacecraft; see members_metrics)."""
    from orbit_gnc_core.missions import mission_of

    return mission_of(sc).metrics(sc, result)


def members_metrics(result: dict, sc: dict) -> dict:
    """{member: metrics} of every spacecraft of a run ('' for a single one)."""
    from orbit_gnc_core.formation import members
    from orbit_gnc_core.missions import mission_of

    if 'members' not in result:
        return {'': metrics_of(result, sc)}
    return {m: mission_of(msc).metrics(msc, result['members'][m]) for m, msc in members(sc)}
