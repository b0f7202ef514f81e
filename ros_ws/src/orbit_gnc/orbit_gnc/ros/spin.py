"""Run one node in its own process: the ``main()`` body every node shares.

EventsExecutor (rclpy.experimental) is used by default: measured here, a
ping-pong between two processes costs ~0.33 ms with it against ~1 ms with the
SingleThreadedExecutor, and lockstep throughput is bound by that round trip.
``ORBIT_GNC_EXECUTOR=single`` selects the classic executor (for comparison).
"""
from __future__ import annotations

import gc
import os
import signal
import sys

import rclpy
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.task import Future
from rclpy.signals import SignalHandlerOptions

from orbit_gnc.ros.params import StartupParameterError


def make_executor():
    if os.environ.get('ORBIT_GNC_EXECUTOR', 'events') == 'single':
        return SingleThreadedExecutor()
    from rclpy.experimental import EventsExecutor
    return EventsExecutor()


class StopRequest:
    """SIGINT / SIGTERM set a flag the spin loop reads between slices.

    rclpy's own handlers shut the context down at once, from inside whatever
    callback is running, so a node publishing at that moment died with
    ``RCLError: publisher's context is invalid``. Here the context stays valid
    until the loop has ended and the node has finished (the recorder drains
    and closes its bag, the plant writes its result), then it is shut down.
    """

    def __init__(self):
        self.signum = None
        for sig in (signal.SIGINT, signal.SIGTERM):
            signal.signal(sig, self._on_signal)

    def _on_signal(self, signum, frame):
        self.signum = signum

    def __bool__(self) -> bool:
        return self.signum is not None


def run(node_factory, args=None, slice_s: float = 0.1, startup_errors: tuple = (),
        companions=None) -> int:
    """Create the node with ``node_factory()`` and spin it until it finishes.

    ``slice_s`` [s] is the spin slice; a node with an ``on_slice()`` method has
    it called after each slice (the recorder's topic discovery); one with
    ``drain(executor)`` has it called after a stop request, before ``finish()``.
    ``companions(node)`` returns nodes hosted in the same process and executor
    (ROS 2 composition, :mod:`orbit_gnc.ros.composition`): each gets the same
    ``on_slice``, is drained and finished after the node, and one whose own
    ``done_future`` completes (a recorder's write failure) is retired alone.
    Exceptions in ``startup_errors`` are reported like an invalid parameter.
    Returns the process exit code: 0 on completion or a stop by signal, 2 on an
    invalid parameter (its one-line message on stderr), the node's ``exit_code`` if set.
    """
    stop = StopRequest()
    try:
        rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    except RuntimeError as exc:  # rcl refused the command line (e.g. a bad -p rule)
        print(f'invalid ROS arguments: {str(exc).splitlines()[0]}', file=sys.stderr)
        return 2
    node = None
    code = 0
    executor = None
    hosted: list = []
    try:
        node = node_factory()
        executor = make_executor()
        executor.add_node(node)
        hosted = list(companions(node)) if companions is not None else []
        for c in hosted:
            executor.add_node(c)
        # Everything built so far (modules, numba dispatchers, the core objects)
        # lives as long as the process: freezing it keeps the collector's full
        # passes short (measured before: 10 ms steps in 0.1% of a lockstep run).
        # No gc.collect() first: it takes ~40 ms, and peers may be waiting already.
        gc.freeze()
        _spin(node, executor, slice_s, stop, hosted)
        if stop and hasattr(node, 'drain'):
            node.drain(executor)
        code = int(getattr(node, 'exit_code', 0))
    except (StartupParameterError, *startup_errors) as exc:
        print(str(exc).replace('\n', ' '), file=sys.stderr)
        code = 2
    except (KeyboardInterrupt, ExternalShutdownException):
        code = 0
    finally:
        if node is not None:
            finish = getattr(node, 'finish', None)
            if finish is not None:
                finish()
            if executor is not None:   # no callback of a finished node while the others drain
                executor.remove_node(node)
        for c in hosted:   # after the node: a recorder keeps the node's last samples
            _retire(c, executor)
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    return code


def _retire(node, executor) -> None:
    """Drain (if it can), finish and destroy a hosted node; idempotent."""
    if getattr(node, 'retired', False):
        return
    node.retired = True
    if executor is not None and hasattr(node, 'drain'):
        node.drain(executor)
    if hasattr(node, 'finish'):
        node.finish()
    if executor is not None:
        executor.remove_node(node)
    node.destroy_node()


def _spin(node, executor, slice_s: float, stop: StopRequest, hosted=()) -> None:
    """Spin in slices until the node is done (``done_future``) or a stop is requested.

    spin() and spin_until_future_complete() without a timeout never return and
    ignore signals with rclpy 7.1.6's EventsExecutor (measured here), so spin in
    short slices, which both executors handle.
    """
    done = getattr(node, 'done_future', None)
    on_slice = getattr(node, 'on_slice', None)
    profile_dir = os.environ.get('ORBIT_GNC_PROFILE_DIR')
    profiler = None
    if profile_dir:  # bench/bench_graph.py --profile: where the time goes, per node
        import cProfile
        profiler = cProfile.Profile()
        profiler.enable()
    try:
        future = done if done is not None else Future()
        while not stop and not future.done():
            executor.spin_until_future_complete(future, timeout_sec=slice_s)
            if on_slice is not None:
                on_slice()
            _tend(hosted, executor)
    finally:
        if profiler is not None:
            profiler.disable()
            profiler.dump_stats(os.path.join(profile_dir, f'{node.get_name()}.prof'))


def _tend(hosted, executor) -> None:
    """Between slices: each hosted node's ``on_slice``; retire one that has ended on its own."""
    for c in hosted:
        if getattr(c, 'retired', False):
            continue
        done = getattr(c, 'done_future', None)
        if done is not None and done.done():
            _retire(c, executor)
            continue
        if hasattr(c, 'on_slice'):
            c.on_slice()
