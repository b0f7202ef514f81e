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
                    'ROS_AUTOMATIC_DISCOVERY_RANGE are set.')
    p.add_argument('scenario', help='scenario name or YAML path')
    p.add_argument('--duration', type=float, metavar='SECONDS', help='simulated duration [s]')
    p.add_argument('--rate', type=float, metavar='FACTOR',
                   help='real-time mode at FACTOR x wall clock (lockstep when absent)')
    p.add_argument('--bag', metavar='PATH', help='record every topic to this rosbag2 (MCAP) folder')
    p.add_argument('--domain-id', type=int, metavar='N', help='ROS_DOMAIN_ID (default: a free one)')
    p.add_argument('--controller', choices=('mpc', 'lqr', 'lqr_saturated', 'pd'),
                   help="override the scenario's position controller")
    p.add_argument('--params-file', metavar='FILE',
                   help='ROS 2 parameter YAML for the controllers (e.g. the gains of orbit-gnc tune geo)')
    p.add_argument('--run-dir', metavar='DIR', help='where logs and the trajectory go (default: a temp dir)')
    p.add_argument('--json', action='store_true', help='print the metrics as JSON')
    p.set_defaults(func=run)


def _check(args) -> str | None:
    import math

    if args.duration is not None and not (math.isfinite(args.duration) and args.duration > 0):
        return f'--duration={args.duration} is invalid: allowed a finite number > 0'
    if args.rate is not None and not (math.isfinite(args.rate) and args.rate > 0):
        return f'--rate={args.rate} is invalid: allowed a finite number > 0'
    if args.domain_id is not None and not 0 <= args.domain_id <= 232:
        return f'--domain-id={args.domain_id} is invalid: allowed [0, 232]'
    return None


def run(args: argparse.Namespace) -> int:
    import json

    from orbit_gnc.graph.bringup import RunOptions, metrics_of, run_graph

    error = _check(args)
    if error:
        print(f'orbit-gnc launch: {error}', file=sys.stderr)
        return 2
    opts = RunOptions(args.scenario, args.duration, args.rate, args.bag, args.domain_id,
                      args.controller, run_dir=args.run_dir, params_file=args.params_file)
    from orbit_gnc.graph.preflight import InputError, preflight
    try:
        preflight(opts)  # every input checked before any process starts
    except InputError as exc:
        print(f'orbit-gnc launch: {exc}', file=sys.stderr)
        return 2
    try:
        res = run_graph(opts, on_started=lambda g: print(
            f"launched {', '.join(n.name for n in g.nodes)} on ROS_DOMAIN_ID={g.env['ROS_DOMAIN_ID']} "
            f"(logs: {g.log_dir})", flush=True))
    except (FileNotFoundError, ValueError) as exc:
        print(f'orbit-gnc launch: {exc}', file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print('interrupted: all nodes stopped', file=sys.stderr)
        return 130
    if res.result is None:
        print(f'run failed (rc {res.returncode}); logs in {res.run_dir / "logs"}', file=sys.stderr)
        return res.returncode or 1
    m = metrics_of(res.result, res.scenario)
    r = res.result
    summary = {'scenario': res.scenario['name'], 'mode': r['mode'], 'steps': r['steps'],
               'final_position_error_m': float(sum(v * v for v in r.get('x_hill', r.get('x_lvlh'))[-1][:3])
                                               ** 0.5),
               'coast_steps': r['coast_steps'], 'controller_timeouts': r['timeouts'],
               **m, 'domain_id': res.domain_id, 'trajectory': str(res.run_dir / 'result.json')}
    if args.bag:
        summary['bag'] = args.bag
    if args.json:
        print(json.dumps(summary, indent=2))
    else:
        width = max(len(k) for k in summary)
        for k, v in summary.items():
            text = f'{v:.6g}' if isinstance(v, float) else str(v)
            print(f'  {k:<{width}}  {text}')
    return res.returncode
