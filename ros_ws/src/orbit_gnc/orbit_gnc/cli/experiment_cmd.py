"""``orbit-gnc experiment NAME``: run a paper experiment in-process (no rclpy).

Each experiment is a module ``orbit_gnc_core.experiments.<NAME>`` exposing
``add_arguments(parser)`` and ``main(args) -> int``.
"""
from __future__ import annotations

import importlib

from orbit_gnc_core.experiments.api import EXPERIMENTS


def register(subparsers) -> None:
    p = subparsers.add_parser('experiment', help='run a paper experiment in-process (leo, geo)',
                              description='Run a paper experiment in-process and write results.json, '
                                          'figures and report.md.')
    sub = p.add_subparsers(dest='experiment', metavar='NAME')
    for name, text in EXPERIMENTS.items():
        try:
            mod = importlib.import_module(f'orbit_gnc_core.experiments.{name}')
        except ModuleNotFoundError as exc:
            if exc.name != f'orbit_gnc_core.experiments.{name}':
                raise
            sub.add_parser(name, help=text + ' (not available in this build)')
            continue
        ep = sub.add_parser(name, help=text, description=text)
        mod.add_arguments(ep)
        ep.set_defaults(func=_checked(name, mod.main))
    p.set_defaults(func=lambda args: (p.print_help() or 2))


# Options that must be finite and > 0 when given (the LEO --altitude and --dt ranges are
# checked by the experiment itself, with the messages of orbit_gnc_core.experiments.leo).
POSITIVE = {'leo': ('duration',),
            'geo': ('dt', 'duration_per_m', 'duration_per_km', 'thrust_max', 'torque_max')}


def check_inputs(name: str, args) -> None:
    """Every argument, the scenario and the --out folder (created), before any work.

    Raises ``orbit_gnc.graph.preflight.InputError`` (one line).
    """
    from orbit_gnc.graph.preflight import InputError, check_output_dir, check_positive

    for attr in POSITIVE.get(name, ()):
        check_positive('--' + attr.replace('_', '-'), getattr(args, attr, None))
    try:
        if name == 'geo':
            from orbit_gnc_core.geo.scenario import load_geo_scenario

            limits = {k: v for k, v in (('thrust_max_N', args.thrust_max), ('torque_max_Nm', args.torque_max))
                      if v is not None}
            load_geo_scenario(args.scenario, {'limits': limits} if limits else None)
        else:
            from orbit_gnc_core.experiments.leo import load_leo_scenario

            load_leo_scenario(args.scenario)
    except (ValueError, FileNotFoundError) as exc:   # the scenario schema's one line
        raise InputError(str(exc)) from None
    check_output_dir('--out', args.out, keep=True)


def _checked(name: str, main):
    """``main`` of experiment ``name``, after :func:`check_inputs`; bad input: one line, exit 2."""

    def run(args) -> int:
        import sys

        from orbit_gnc.graph.preflight import InputError

        try:
            check_inputs(name, args)
        except InputError as exc:
            print(f'orbit-gnc experiment {name}: {exc}', file=sys.stderr)
            return 2
        try:
            return main(args)
        except SystemExit as exc:   # the experiment's own one-line refusals (e.g. --altitude)
            if isinstance(exc.code, str):
                print(exc.code, file=sys.stderr)
                return 2
            raise

    return run
