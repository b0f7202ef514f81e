"""``orbit-gnc bag``: info, play, recover, verify, metrics, plot, export, compare.

Every subcommand turns bad input (missing, empty, truncated, non-MCAP,
wrong profile, a CRC mismatch anywhere in a file) into one line on stderr
and exit code 1, never a traceback. An unusable metadata.yaml is bypassed
(the MCAP files are read directly) with one warning line on stderr.
"""
from __future__ import annotations

import argparse
import json
import sys


def _open(path: str, allow_partial: bool = False):
    from orbit_gnc.bag.io.bag_reader import open_bag
    bag = open_bag(path, allow_partial=allow_partial)
    for line in bag.warnings:
        print(f'warning: {line}', file=sys.stderr)
    return bag


def _info(args) -> int:
    from orbit_gnc.analysis.bag_info import format_info
    print(format_info(_open(args.bag, allow_partial=True), with_sizes=not args.no_sizes))
    return 0


def _play(args) -> int:
    """Exit 0: all delivered (and answered); 3: a message undelivered or a step unanswered;
    4: ``--tolerance`` exceeded by a replayed answer; 2: an invalid or busy ``--foxglove`` port."""
    from orbit_gnc.bag.player import PlayOptions, play
    port = None
    if args.foxglove is not None:
        from orbit_gnc.foxglove.server import PortError, parse_port
        try:
            port = parse_port(args.foxglove)
        except PortError as exc:
            print(f'orbit-gnc bag play: {exc}', file=sys.stderr)
            return 2
    opts = PlayOptions(rate=args.rate, topics=args.topics or None, loop=args.loop,
                       clock=args.clock is not None,
                       clock_hz=args.clock if args.clock is not None else 100.0,
                       wait_s=args.wait, lockstep=args.lockstep, step_timeout_s=args.step_timeout,
                       compare=args.compare or args.tolerance is not None,
                       answer_topics=args.answer_topics or None, foxglove_port=port,
                       progress=sys.stderr.isatty() and not args.quiet)
    rep = play(_open(args.bag), opts)
    if args.json:
        print(json.dumps(rep.to_dict(), indent=2, sort_keys=True))
    else:
        print('\n'.join(rep.lines()))
    print(f'published {rep.published} messages', file=sys.stderr)
    if not rep.complete:
        return 3
    if args.tolerance is not None and any(c['max_abs_diff'] > args.tolerance
                                          for c in rep.compare.values()):
        return 4
    return 0


def _recover(args) -> int:
    from orbit_gnc.bag.io.recovery import recover_bag
    rep = recover_bag(args.bag)
    for line in rep.notes:
        print(f'warning: {line}', file=sys.stderr)
    print(f'recovered {args.bag}: {rep.message_count} messages; rebuilt '
          f'{rep.rebuilt or "none"}, intact {rep.intact or "none"}')
    for line in rep.dropped:
        print(f'dropped {line}')
    return 0


def _verify(args) -> int:
    from pathlib import Path

    from orbit_gnc.bag.io.verify import verify_bag
    if not Path(args.bag).exists():
        print(f'orbit-gnc bag verify: error: {args.bag}: no such file or folder', file=sys.stderr)
        return 2
    rep = verify_bag(args.bag)
    print(rep.format())
    return rep.exit_code


def _metrics(args) -> int:
    """One spacecraft: ``key  value`` lines (JSON: the metric dict); several: a table
    row per spacecraft (JSON: spacecraft name -> metric dict)."""
    from orbit_gnc.analysis.bag_compare import spacecraft_table
    from orbit_gnc.analysis.bag_metrics import as_result, bag_metrics_by_spacecraft
    per = bag_metrics_by_spacecraft(_open(args.bag), args.scenario)
    m = as_result(per)
    if args.json:
        print(json.dumps(m, indent=2, sort_keys=True))
    elif len(per) > 1:
        print(spacecraft_table(per))
    else:
        width = max(len(k) for k in m)
        for k in sorted(m):
            print(f'{k:<{width}}  {m[k]}')
    return 0


def _plot(args) -> int:
    """Figures by mission (LEO or GEO, from the bag's scenario or ``--scenario``); limits,
    radii and mass from the scenario where it has them."""
    from orbit_gnc.analysis.bag_plot import plot_bag
    for path in plot_bag(_open(args.bag), args.out, scenario=args.scenario):
        print(path)
    return 0


def _export(args) -> int:
    from orbit_gnc.analysis.bag_export import export_csv
    for path in export_csv(_open(args.bag), args.csv):
        print(path)
    return 0


def _compare(args) -> int:
    from orbit_gnc.analysis.bag_compare import compare_by_spacecraft
    from orbit_gnc.analysis.bag_metrics import as_result, bag_metrics_by_spacecraft
    a = bag_metrics_by_spacecraft(_open(args.a), args.scenario_a)
    b = bag_metrics_by_spacecraft(_open(args.b), args.scenario_b)
    if args.json:
        print(json.dumps({'A': as_result(a), 'B': as_result(b)}, indent=2, sort_keys=True))
    else:
        print(compare_by_spacecraft(f'A: {args.a}', a, f'B: {args.b}', b))
    return 0


def _guarded(func):
    """Run ``func(args)``; print one-line errors instead of tracebacks."""
    def run(args) -> int:
        from orbit_gnc.bag.io.errors import BagError
        try:
            return func(args)
        except BagError as exc:
            print(f'orbit-gnc bag {args.bag_command}: error: {exc}', file=sys.stderr)
            return 1
        except BrokenPipeError:
            raise   # cli.main: a closed pipe (``| head``) is a quiet exit, not an error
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
        'bag', help='record-side tools: info, metrics, plot, export, compare, play, recover, '
                    'verify',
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

    sp = add('play', _play, 'replay with the recorded QoS and timing, or in lockstep with live '
             'controllers')
    sp.epilog = ('Reliable topics are published keep-all: a sample waits for every reliable '
                 'reader\'s acknowledgement, nothing is overwritten. The summary counts published, '
                 'undelivered (a publish that failed for --step-timeout s) and unmatched (no '
                 'subscriber) messages, and with --lockstep/--compare the steps answered. '
                 'Exit code: 0 all delivered (and answered), 3 something undelivered or '
                 'unanswered, 4 --tolerance exceeded, 2 an invalid or busy --foxglove port, '
                 '1 other bad input.')
    sp.add_argument('bag')
    sp.add_argument('--rate', type=float, default=1.0,
                    help='speed factor, timed mode only (default 1)')
    sp.add_argument('--topics', nargs='+',
                    help='only these topics (default: all; with --lockstep/--compare all but the '
                         'answer topics)')
    sp.add_argument('--loop', action='store_true', help='repeat until Ctrl-C (timed mode only)')
    sp.add_argument('--quiet', action='store_true',
                    help='no progress bar (shown on stderr only when it is a terminal)')
    sp.add_argument('--clock', type=float, nargs='?', const=100.0, default=None, metavar='HZ',
                    help='publish /clock in simulated time (the headers\' time base): timed mode, '
                         'the latest header stamp played, at each new stamp and at HZ (default '
                         '100 Hz); --lockstep, once per step carrying the step\'s header stamp '
                         '(HZ unused). The recorded /clock is then not replayed')
    sp.add_argument('--wait', type=float, default=10.0, metavar='S',
                    help='longest wait for subscribers (and answer publishers) before the first '
                         'message; with --lockstep/--compare also how long step 0 is resent '
                         'until answered [s] (default 10)')
    sp.add_argument('--lockstep', action='store_true',
                    help='one step at a time: publish all per-step topics of one header stamp '
                         '(Odometry, *Stamped, /clock), then wait for the answer topics stamped '
                         'the same before the next step')
    sp.add_argument('--step-timeout', type=float, default=5.0, metavar='S',
                    help='--lockstep: wall-clock wait for one step\'s answers before it counts as '
                         'unanswered [s]; timed mode: how long a failed publish is retried and '
                         'the final wait for acknowledgements/answers [s] (default 5)')
    sp.add_argument('--answer-topics', nargs='+', metavar='TOPIC',
                    help='topics that answer a step (default: /orbit/thrust_cmd and '
                         '/orbit/torque_cmd if the bag has them and a live node publishes them)')
    sp.add_argument('--compare', action='store_true',
                    help='collect the answers (also in timed mode) and compare each with the '
                         'recorded message of the same topic and stamp: prints the largest '
                         'absolute difference [N for thrust, N m for torque]')
    sp.add_argument('--tolerance', type=float, default=None, metavar='X',
                    help='with --compare: exit 4 if an answer differs from the recorded one by '
                         'more than X [N or N m] (0 = bit for bit)')
    sp.add_argument('--json', action='store_true', help='print the summary as JSON on stdout')
    sp.add_argument('--foxglove', nargs='?', const='8765', metavar='PORT',
                    help='also serve the replay to the Foxglove app over WebSocket on PORT (default '
                         '8765; 0: a free one): every topic, the 3-D scene (docs/foxglove.md); '
                         'playback starts once a Foxglove client subscribes (or --wait passes)')

    sp = add('recover', _recover, 'rebuild summary and metadata.yaml of a killed recording')
    sp.add_argument('bag')

    sp = add('verify', _verify,
             'check every CRC and every per-step topic against the plant step count; '
             'exit 0 complete, 3 gaps, 1 corrupt, 2 bad argument')
    sp.add_argument('bag', help='bag folder or .mcap file')

    sp = add('metrics', _metrics, 'the mission\'s metrics from the recorded topics, per '
             'spacecraft (/orbit/... or /NS/orbit/...): LEO as experiment leo, GEO as the '
             'launch geo_approach summary')
    sp.add_argument('bag')
    sp.add_argument('--json', action='store_true')
    sp.add_argument('--scenario', help='scenario name/path if the bag does not store one')

    sp = add('plot', _plot, 'figures in the shared style, by mission: LEO position error '
             'with the 10 m band, |dr|, thrust with limits, cumulative delta-v; GEO range with the '
             'approach radius, relative position, attitude error and body rate, torque and force '
             'with limits, cumulative delta-v (PNG and PDF)')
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
