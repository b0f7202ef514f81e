"""``orbit-gnc bag``: info, play, recover, metrics, plot, export, compare.

Every subcommand turns bad input (missing, empty, truncated, non-MCAP,
wrong profile) into one line on stderr and exit code 1, never a traceback.
"""
from __future__ import annotations

import argparse
import json
import sys


def _open(path: str, allow_partial: bool = False):
    from orbit_gnc.bag.bag_reader import open_bag
    return open_bag(path, allow_partial=allow_partial)


def _info(args) -> int:
    from orbit_gnc.bag.bag_info import format_info
    print(format_info(_open(args.bag, allow_partial=True), with_sizes=not args.no_sizes))
    return 0


def _play(args) -> int:
    from orbit_gnc.bag.player import PlayOptions, play
    opts = PlayOptions(rate=args.rate, topics=args.topics or None, loop=args.loop,
                       clock=args.clock is not None,
                       clock_hz=args.clock if args.clock is not None else 100.0,
                       wait_s=args.wait)
    sent = play(_open(args.bag), opts)
    print(f'published {sent} messages', file=sys.stderr)
    return 0


def _recover(args) -> int:
    from orbit_gnc.bag.recovery import recover_bag
    rep = recover_bag(args.bag)
    print(f'recovered {args.bag}: {rep.message_count} messages; rebuilt '
          f'{rep.rebuilt or "none"}, intact {rep.intact or "none"}')
    return 0


def _metrics(args) -> int:
    from orbit_gnc.bag.bag_metrics import bag_metrics
    m = bag_metrics(_open(args.bag), args.scenario)
    if args.json:
        print(json.dumps(m, indent=2, sort_keys=True))
    else:
        width = max(len(k) for k in m)
        for k in sorted(m):
            print(f'{k:<{width}}  {m[k]}')
    return 0


def _plot(args) -> int:
    from orbit_gnc.bag.bag_plot import plot_bag
    from orbit_gnc.bag.bag_scenario import scenario_of
    from orbit_gnc.bag.errors import BagError
    bag = _open(args.bag)
    try:
        limit = scenario_of(bag, args.scenario)['thrusters']['max_force_N']
    except (BagError, KeyError):
        limit = None
    for path in plot_bag(bag, args.out, limit):
        print(path)
    return 0


def _export(args) -> int:
    from orbit_gnc.bag.bag_export import export_csv
    for path in export_csv(_open(args.bag), args.csv):
        print(path)
    return 0


def _compare(args) -> int:
    from orbit_gnc.bag.bag_compare import compare_table
    from orbit_gnc.bag.bag_metrics import bag_metrics
    a = bag_metrics(_open(args.a), args.scenario_a)
    b = bag_metrics(_open(args.b), args.scenario_b)
    if args.json:
        print(json.dumps({'A': a, 'B': b}, indent=2, sort_keys=True))
    else:
        print(compare_table(f'A: {args.a}', a, f'B: {args.b}', b))
    return 0


def _guarded(func):
    """Run ``func(args)``; print one-line errors instead of tracebacks."""
    def run(args) -> int:
        from orbit_gnc.bag.errors import BagError
        try:
            return func(args)
        except BagError as exc:
            print(f'orbit-gnc bag {args.bag_command}: error: {exc}', file=sys.stderr)
            return 1
        except KeyboardInterrupt:
            return 130
        except Exception as exc:  # noqa: BLE001 - last resort: still one line
            text = str(exc).splitlines()[0] if str(exc) else ''
            print(f'orbit-gnc bag {args.bag_command}: error: {type(exc).__name__}: {text}',
                  file=sys.stderr)
            return 1
    return run


def register(subparsers) -> None:
    """Add ``bag`` and its subcommands to the umbrella parser."""
    p = subparsers.add_parser(
        'bag', help='record-side tools: info, metrics, plot, export, compare, play, recover',
        description='Inspect, replay, repair and analyse rosbag2 MCAP bags '
                    '(recorded by mcap_recorder_node).')
    sub = p.add_subparsers(dest='bag_command', metavar='SUBCOMMAND')

    def add(name, func, help_text):
        sp = sub.add_parser(name, help=help_text, description=help_text)
        sp.set_defaults(func=_guarded(func))
        return sp

    sp = add('info', _info, 'summary like ros2 bag info: duration, counts, types, sizes, QoS')
    sp.add_argument('bag', help='bag folder or .mcap file')
    sp.add_argument('--no-sizes', action='store_true', help='skip per-topic sizes (faster)')

    sp = add('play', _play, 'replay with the recorded QoS and timing')
    sp.add_argument('bag')
    sp.add_argument('--rate', type=float, default=1.0, help='speed factor (default 1)')
    sp.add_argument('--topics', nargs='+', help='only these topics')
    sp.add_argument('--loop', action='store_true', help='repeat until Ctrl-C')
    sp.add_argument('--clock', type=float, nargs='?', const=100.0, default=None, metavar='HZ',
                    help='publish /clock with the bag time (default 100 Hz)')
    sp.add_argument('--wait', type=float, default=10.0, metavar='S',
                    help='longest wait for subscribers before the first message [s]')

    sp = add('recover', _recover, 'rebuild summary and metadata.yaml of a killed recording')
    sp.add_argument('bag')

    sp = add('metrics', _metrics, 'LEO metrics (as experiment leo) from the recorded topics')
    sp.add_argument('bag')
    sp.add_argument('--json', action='store_true')
    sp.add_argument('--scenario', help='scenario name/path if the bag does not store one')

    sp = add('plot', _plot, 'paper-style figures: position error, thrust')
    sp.add_argument('bag')
    sp.add_argument('--out', required=True, help='output folder')
    sp.add_argument('--scenario')

    sp = add('export', _export, 'CSV per topic (+ leo_samples.csv)')
    sp.add_argument('bag')
    sp.add_argument('--csv', required=True, metavar='DIR', help='output folder')

    sp = add('compare', _compare, 'side-by-side metrics of two bags (e.g. MPC vs LQR)')
    sp.add_argument('a')
    sp.add_argument('b')
    sp.add_argument('--json', action='store_true')
    sp.add_argument('--scenario-a')
    sp.add_argument('--scenario-b')

    def _help(_args) -> int:
        p.print_help()
        return 0
    p.set_defaults(func=_help)


if __name__ == '__main__':  # pragma: no cover
    parser = argparse.ArgumentParser(prog='orbit-gnc')
    register(parser.add_subparsers(dest='command'))
    ns = parser.parse_args(sys.argv[1:])
    sys.exit(ns.func(ns))
