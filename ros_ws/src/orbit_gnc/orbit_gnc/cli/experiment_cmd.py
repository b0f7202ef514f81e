"""``orbit-gnc experiment NAME``: run a paper experiment in-process (no rclpy).

Each experiment is a module ``orbit_gnc_core.experiments.<NAME>`` exposing
``add_arguments(parser)`` and ``main(args) -> int``.
"""
from __future__ import annotations

import importlib

EXPERIMENTS = {'leo': 'LEO orbit correction by MPC (paper 000)',
               'geo': 'GEO final approach with attitude coupling (paper 001)'}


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
        ep.set_defaults(func=mod.main)
    p.set_defaults(func=lambda args: (p.print_help() or 2))
