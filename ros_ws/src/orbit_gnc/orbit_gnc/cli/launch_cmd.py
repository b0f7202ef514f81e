"""``orbit-gnc launch SCENARIO``: run a scenario as a ROS 2 node graph, one process per node."""
from __future__ import annotations

import argparse
import sys


def register(subparsers) -> None:
    p = subparsers.add_parser(
        'launch', help='start a scenario as a ROS 2 node graph',
        description='Start every node of SCENARIO (leo_mpc, leo_lqr, geo_approach, or a YAML path) as its own '
                    'process, run to the scenario end (lockstep, or real time with --rate), '
                    'stop everything and print the metrics. Uses a free ROS_DOMAIN_ID and '
                    'localhost-only discovery unless ROS_DOMAIN_ID / '
                    'ROS_AUTOMATIC_DISCOVERY_RANGE are set. A node that dies is reported and the run '
                    'goes on (the plant coasts). Exit codes: 0 completed nominal, 3 completed '
                    'degraded (a node lost, steps coasted, messages dropped, bag incomplete), '
                    '2 bad input, 1 failed (a node crashed at start, the plant did not finish, or '
                    "the plant's state failed: non-finite or below the Earth's surface, where the "
                    'run stops and the summary names the step).')
    p.add_argument('scenario', help='scenario name or YAML path')
    p.add_argument('--duration', type=float, metavar='SECONDS', help='simulated duration [s]')
    p.add_argument('--rate', type=float, metavar='FACTOR',
                   help='real-time mode at FACTOR x wall clock (lockstep when absent)')
    p.add_argument('--bag', metavar='PATH', help='record every topic to this rosbag2 (MCAP) folder')
    p.add_argument('--record-composed', action='store_true',
                   help="with --bag: run the recorder inside the plant's process (ROS 2 composition, "
                        'intra-process DDS delivery): about 1.1x the run without a recorder instead '
                        'of about 1.6x in lockstep (docs/ros_interfaces.md), the same bag; the recorder '
                        "then shares the plant's fate and cannot be killed or paused alone")
    p.add_argument('--domain-id', type=int, metavar='N', help='ROS_DOMAIN_ID (default: a free one)')
    p.add_argument('--controller', metavar='KIND',
                   help="override the scenario's position law (LEO: mpc, lqr, lqr_saturated, pd, ...; "
                        "checked against the scenario's mission)")
    p.add_argument('--params-file', metavar='FILE',
                   help='ROS 2 parameter YAML for the controllers (e.g. the gains of orbit-gnc tune geo)')
    p.add_argument('--run-dir', metavar='DIR',
                   help='where logs and the trajectory go, kept (default: a temp dir, removed after a '
                        'completed run unless --keep-run-dir)')
    p.add_argument('--keep-run-dir', action='store_true', help='keep the temp run dir (logs, trajectory)')
    p.add_argument('--respawn', action='store_true',
                   help='restart a controller that dies (at most 3 times each); control resumes')
    p.add_argument('--json', action='store_true',
                   help='print the summary as JSON on stdout (events go to stderr)')
    p.add_argument('--foxglove', nargs='?', const='8765', metavar='PORT',
                   help='serve the run to the Foxglove app over WebSocket on PORT (default 8765; 0: '
                        'a free one): every topic, a 3-D scene, a layout file (docs/foxglove.md)')
    p.add_argument('--quiet', action='store_true',
                   help='no progress bar (it is shown on simulated time only when stderr is a terminal)')
    p.set_defaults(func=run)


def _check(args) -> str | None:
    import math

    if args.duration is not None and not (math.isfinite(args.duration) and args.duration > 0):
        return f'--duration={args.duration} is invalid: allowed a finite number > 0'
    if args.rate is not None and not (math.isfinite(args.rate) and args.rate > 0):
        return f'--rate={args.rate} is invalid: allowed a finite number > 0'
    if getattr(args, 'record_composed', False) and not args.bag:
        return '--record-composed needs --bag PATH (it says where the composed recorder writes)'
    if args.domain_id is not None and not 0 <= args.domain_id <= 232:
        return f'--domain-id={args.domain_id} is invalid: allowed [0, 232]'
    if getattr(args, 'foxglove', None) is not None:
        from orbit_gnc.foxglove.server import PortError, parse_port
        try:
            args.foxglove = parse_port(args.foxglove, pick_free=True)
        except PortError as exc:
            return str(exc)
    return None


def run(args: argparse.Namespace) -> int:
    import json

    from orbit_gnc.graph.bringup import RunOptions, run_graph

    error = _check(args)
    if error:
        print(f'orbit-gnc launch: {error}', file=sys.stderr)
        return 2
    opts = RunOptions(args.scenario, args.duration, args.rate, args.bag, args.domain_id,
                      args.controller, run_dir=args.run_dir, params_file=args.params_file,
                      keep_run_dir=args.keep_run_dir, respawn=args.respawn)
    opts.foxglove_port = args.foxglove
    opts.record_composed = args.record_composed
    from orbit_gnc.graph.preflight import InputError, preflight
    try:
        preflight(opts)  # every input checked before any process starts
    except InputError as exc:
        print(f'orbit-gnc launch: {exc}', file=sys.stderr)
        return 2
    from orbit_gnc.graph import stop

    stop.install()   # SIGTERM stops the run as Ctrl-C does: ordered, nodes first

    def say(line):
        print(line, file=sys.stderr, flush=True)

    if opts.foxglove_port is not None:
        from orbit_gnc.foxglove.layout import kind_for, path_of
        from orbit_gnc.graph.bringup import prepare_scenario
        say(f'foxglove: open connection ws://localhost:{opts.foxglove_port} in the Foxglove app, '
            f'layout {path_of(kind_for(prepare_scenario(opts)))}')
    bar = _progress_bar(args)
    try:
        res = run_graph(opts, on_event=say, on_started=lambda g: say(
            f"launched {', '.join(n.name for n in g.nodes)} on ROS_DOMAIN_ID={g.env['ROS_DOMAIN_ID']}"),
            on_progress=bar.update if bar is not None else None)
    except (FileNotFoundError, ValueError) as exc:
        say(f'orbit-gnc launch: {exc}')
        return 2
    except KeyboardInterrupt:
        say('interrupted: all nodes stopped')
        return 130
    finally:
        if bar is not None:
            bar.close()
    if res.returncode == 2:
        return 2
    state_failed = res.result is not None and bool(res.result.get('failure'))
    if res.result is None or (res.returncode == 1 and not state_failed):
        say(f'run failed (rc {res.returncode}); logs in {res.run_dir / "logs"}')
        return res.returncode or 1
    summary = _summary(res, args.bag)
    if args.json:
        print(json.dumps(summary, indent=2))
    else:
        _print_summary(summary)
    if state_failed:
        say('run FAILED: ' + '; '.join(res.degraded))
    elif res.degraded:
        say('run DEGRADED: ' + '; '.join(res.degraded))
    return res.returncode


class _Progress:
    """A tqdm bar on the plant's steps (simulated time), fed by the supervisor's polls."""

    def __init__(self):
        self.bar = None

    def update(self, k: int, n: int, dt_s: float) -> None:
        from tqdm import tqdm

        if self.bar is None:
            self.bar = tqdm(total=n * dt_s, unit='sim s', desc='simulated', file=sys.stderr,
                            dynamic_ncols=True, leave=False)
        self.bar.update(min(k, n) * dt_s - self.bar.n)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


def _progress_bar(args):
    """The progress bar, or None with --quiet, --json or when stderr is not a terminal."""
    if args.quiet or not sys.stderr.isatty():
        return None
    return _Progress()


def _fmt(v) -> str:
    return f'{v:.6g}' if isinstance(v, float) else 'n/a' if v is None else str(v)


def _print_summary(summary: dict) -> None:
    """Name-value lines; a formation's metrics as one table row per spacecraft."""
    flat = {k: v for k, v in summary.items() if k != 'members'}
    width = max(len(k) for k in flat)
    for k, v in flat.items():
        print(f'  {k:<{width}}  {_fmt(v)}')
    members = summary.get('members')
    if members:
        cols = list(next(iter(members.values())))
        print('  ' + 'spacecraft'.ljust(12) + ''.join(f'{c:>{max(12, len(c) + 2)}}' for c in cols))
        for name, row in members.items():
            print('  ' + name.ljust(12) + ''.join(f'{_fmt(row[c]):>{max(12, len(c) + 2)}}' for c in cols))


def _final_error_m(result: dict) -> float:
    x = result.get('x_hill', result.get('x_lvlh'))
    return float(sum(v * v for v in x[-1][:3]) ** 0.5)


def _summary(res, bag: str | None) -> dict:
    """The launch summary: the metrics and everything that went wrong, counted."""
    from orbit_gnc.graph.bringup import members_metrics

    r = res.result
    per_member = members_metrics(r, res.scenario)
    if list(per_member) == ['']:
        m, members, final = per_member[''], None, _final_error_m(r)
    else:
        members = {name: {'final_position_error_m': _final_error_m(r['members'][name]), **mm}
                   for name, mm in per_member.items()}
        m, final = {}, max(row['final_position_error_m'] for row in members.values())
    dropped = r.get('dropped_messages', 0) + sum(
        int(c.get('rejected_unauthorized', 0)) for c in r.get('commands', {}).values())
    summary = {'scenario': res.scenario['name'], 'mode': r['mode'], 'steps': r['steps'],
               'status': ('failed' if r.get('failure') else 'degraded' if res.degraded
                          else 'nominal'),
               'final_position_error_m': final,
               'coast_steps': r['coast_steps'], 'controller_timeouts': r['timeouts'],
               'lost_nodes': ', '.join(res.lost_nodes) or 'none',
               'respawns': sum(res.restarts.values()),
               'dropped_messages': dropped, 'publish_waits': r.get('publish_waits', 0),
               'intruders': r.get('intruders', 'none'),
               **m, 'domain_id': res.domain_id}
    if r.get('failure'):
        f = r['failure']
        summary.update({'state_failed_at_step': f['step'], 'state_failed_at_s': f['t_s'],
                        'state_failure': f['reason']})
    if members:
        summary['members'] = members
    if res.run_dir.exists():
        summary['trajectory'] = str(res.run_dir / 'result.json')
    if bag:
        summary['bag'] = bag
        summary['bag_complete'] = bool(res.verify is not None and res.verify.complete)
    return summary
