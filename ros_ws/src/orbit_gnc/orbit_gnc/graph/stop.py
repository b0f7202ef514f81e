"""A stop request that a signal cannot lose.

``orbit-gnc launch`` stops its graph on SIGINT or SIGTERM. A handler that only
raises KeyboardInterrupt can lose the signal: when it fires inside a fork hook of
``subprocess`` (starting a node), Python prints "Exception ignored" and goes on
(seen once in a fresh-clone run: a SIGTERM during start-up was dropped and the run
continued). So the handler also records the request, and the launcher's loops
(:meth:`Supervisor.watch`, the node start-up) check it and stop themselves.
"""
from __future__ import annotations

import signal

_requested: list[int] = []


def install() -> None:
    """SIGINT and SIGTERM: record the request, then raise KeyboardInterrupt."""
    def on_signal(signum, frame):
        _requested.append(signum)
        raise KeyboardInterrupt

    signal.signal(signal.SIGTERM, on_signal)
    # A launcher started with SIGINT ignored (a background job of a non-interactive shell,
    # nohup) would otherwise never stop its graph on SIGINT: the launcher always honours it.
    signal.signal(signal.SIGINT, on_signal)


def check() -> None:
    """Raise KeyboardInterrupt if a stop was requested (its own raise may have been lost)."""
    if _requested:
        raise KeyboardInterrupt
