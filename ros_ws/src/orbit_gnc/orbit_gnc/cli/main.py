"""``orbit-gnc``: one umbrella command for experiments, bringup, inspection and bags.

Each subcommand module exposes ``register(subparsers)``, which adds its parser
and sets ``func`` (called with the parsed namespace, returns an exit code).
Modules are imported lazily by name so that ``orbit-gnc experiment`` never
loads rclpy, and a broken optional module cannot break the others.
"""
from __future__ import annotations

import argparse
import importlib
import os
import sys

# Exit status after the reader of stdout went away (``orbit-gnc ... | head``):
# 128 + SIGPIPE, what a shell reports for a command killed by SIGPIPE.
EXIT_BROKEN_PIPE = 141

# (subcommand, module under orbit_gnc.cli, one-line help)
SUBCOMMANDS = [
    ('experiment', 'experiment_cmd', 'run a paper experiment in-process (leo, geo)'),
    ('launch', 'launch_cmd', 'start a scenario as a ROS 2 node graph'),
    ('topic', 'topic_cmd', 'inspect topics: list, echo, hz, info'),
    ('node', 'node_cmd', 'inspect nodes: list'),
    ('param', 'param_cmd', 'inspect and set node parameters: list, get, set'),
    ('bag', 'bag_cmd', 'record-side tools: info, metrics, plot, export, compare, play, recover, '
                       'verify'),
    ('tune', 'tune_cmd', 'tune controller gains by particle swarm optimisation'),
    ('campaign', 'campaign_cmd', 'Monte Carlo campaign over dispersed cases'),
    ('report', 'report_cmd', 'one self-contained HTML report of a bag or an experiment'),
]


def build_parser(argv: list[str]) -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog='orbit-gnc',
        description='orbit_gnc: satellite guidance, navigation and control on ROS 2.')
    sub = parser.add_subparsers(dest='command', metavar='COMMAND')
    wanted = argv[0] if argv and not argv[0].startswith('-') else None
    for name, module, help_text in SUBCOMMANDS:
        if wanted is not None and name != wanted:
            sub.add_parser(name, help=help_text)
            continue
        try:
            mod = importlib.import_module(f'orbit_gnc.cli.{module}')
        except ModuleNotFoundError as exc:
            if exc.name != f'orbit_gnc.cli.{module}':
                raise
            sub.add_parser(name, help=help_text + ' (not available in this build)')
            continue
        mod.register(sub)
    return parser


def _run(argv: list[str]) -> int:
    parser = build_parser(argv)
    args = parser.parse_args(argv)
    if not getattr(args, 'func', None):
        parser.print_help()
        return 0 if not args.command else 2
    try:
        return int(args.func(args) or 0)
    except KeyboardInterrupt:
        return 130


def _quiet_stdout() -> None:
    """Point stdout at /dev/null so the interpreter's final flush cannot fail again."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError, AttributeError):
        pass


def main(argv: list[str] | None = None) -> int:
    """Run one subcommand; a closed stdout pipe (``| head``) ends it quietly.

    As the Python docs recommend for SIGPIPE: catch :class:`BrokenPipeError`
    (also when flushing what is still buffered), redirect stdout to devnull
    and exit with :data:`EXIT_BROKEN_PIPE`, with no traceback and no message.
    """
    argv = sys.argv[1:] if argv is None else argv
    try:
        code = _run(argv)
        sys.stdout.flush()
        return code
    except BrokenPipeError:
        _quiet_stdout()
        return EXIT_BROKEN_PIPE


if __name__ == '__main__':
    sys.exit(main())
