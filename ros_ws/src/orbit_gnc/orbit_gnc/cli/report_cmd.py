"""``orbit-gnc report BAG_OR_RESULTS --out report.html``: one self-contained HTML report.

Bad input (a missing path, a folder that is neither a bag nor an experiment's results, an
unreadable bag, an --out that cannot be written): one line naming the value, exit 2.
"""
from __future__ import annotations

import argparse
import sys

DESCRIPTION = '''\
Write one self-contained HTML file (Plotly's JavaScript inline: it opens offline) with
interactive plots: zoom, hover values, a legend entry per axis, run or limit to hide or show.

  a bag (rosbag2 folder or .mcap file): every topic (per spacecraft of a formation), the
    run's metrics, position/velocity/|dr|/thrust with its limits/cumulative delta-v per
    spacecraft, the attitude w.r.t. the orbital frame and the torque where recorded (GEO),
    the diagnostics and logs, the stored scenario;
  an experiment (the folder of `orbit-gnc experiment leo|geo --out DIR`, or its
    results.json): every run compared metric by metric, the metrics table, the claim
    verdicts where results.json has them, the parameters, the figures, report.md.'''

EPILOG = '''\
examples:
  orbit-gnc launch leo_mpc --bag bags/mpc && orbit-gnc report bags/mpc --out mpc.html
  orbit-gnc launch leo_formation --bag bags/formation && orbit-gnc report bags/formation --out formation.html
  orbit-gnc experiment leo --out results/leo && orbit-gnc report results/leo --out leo.html

exit status: 0 written, 2 bad input.'''


def register(subparsers) -> None:
    p = subparsers.add_parser('report', help='one self-contained HTML report of a bag or an experiment',
                              description=DESCRIPTION, epilog=EPILOG,
                              formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument('source', metavar='BAG_OR_RESULTS',
                   help='a bag (rosbag2 folder or .mcap file), or an experiment folder (holding '
                        'results.json) or its results.json')
    p.add_argument('--out', default='report.html', metavar='FILE',
                   help='the HTML file to write (default: report.html; its folder is created)')
    p.add_argument('--scenario', default=None, metavar='NAME',
                   help="a bag's scenario (name or YAML path) when the bag stores none or another is "
                        "wanted (default: the bag's own)")
    p.add_argument('--max-points', type=int, default=4000, metavar='N',
                   help='most samples drawn per trace; longer series are drawn as the min and max '
                        'of each of N/2 buckets, so spikes stay visible (default 4000, >= 100)')
    p.add_argument('--title', default=None, help='the page title (default: from the run)')
    p.set_defaults(func=run)


def run(args) -> int:
    from orbit_gnc.bag.io.errors import BagError
    from orbit_gnc.graph.preflight import InputError, check_int, check_output_file
    from orbit_gnc.report import build_report
    from orbit_gnc.report.source import ARG, detect_source

    try:
        check_int('--max-points', args.max_points, 100)
        detect_source(args.source)
        out = check_output_file('--out', args.out)
        if args.scenario is not None and not str(args.scenario).strip():
            raise InputError("--scenario='' is invalid: empty name")
        summary = build_report(args.source, out, scenario=args.scenario, max_points=args.max_points,
                               title=args.title)
    except InputError as exc:
        print(f'orbit-gnc report: {exc}', file=sys.stderr)
        return 2
    except BagError as exc:
        print(f'orbit-gnc report: {ARG}={args.source} is invalid: {exc}', file=sys.stderr)
        return 2
    size = summary['bytes']
    print(f"wrote {summary['path']} ({size / 1e6:.1f} MB, {summary['kind']}): {summary['plots']} plots, "
          f"{summary['tables']} tables")
    return 0
