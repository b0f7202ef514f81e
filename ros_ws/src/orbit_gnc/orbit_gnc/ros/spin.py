"""Run one node in its own process: the ``main()`` body every node shares.

EventsExecutor (rclpy.experimental) is used by default: measured here, a
ping-pong between two processes costs ~0.33 ms with it against ~1 ms with the
SingleThreadedExecutor, and lockstep throughput is bound by that round trip.
``ORBIT_GNC_EXECUTOR=single`` selects the classic executor (for comparison).
"""
from __future__ import annotations

import gc
import os
import sys

import rclpy
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor

from orbit_gnc.ros.params import StartupParameterError


def make_executor():
    if os.environ.get('ORBIT_GNC_EXECUTOR', 'events') == 'single':
        return SingleThreadedExecutor()
    from rclpy.experimental import EventsExecutor
    return EventsExecutor()


def run(node_factory, args=None, slice_s: float = 0.1, startup_errors: tuple = ()) -> int:
    """Create the node with ``node_factory()`` and spin it until it finishes.

    ``slice_s`` [s] is the spin slice; a node with an ``on_slice()`` method has
    it called after each slice (the recorder's topic discovery). Exceptions in
    ``startup_errors`` are reported like an invalid parameter.
    Returns the process exit code: 0 on completion or Ctrl-C, 2 on an invalid
    parameter (its one-line message on stderr), the node's ``exit_code`` if set.
    """
    rclpy.init(args=args)
    # rclpy.init installs handlers for SIGINT and SIGTERM that shut the
    # context down, which ends spin() below with ExternalShutdownException.
    node = None
    code = 0
    try:
        node = node_factory()
        executor = make_executor()
        executor.add_node(node)
        # Everything built so far (modules, numba dispatchers, the core objects)
        # lives as long as the process: freezing it keeps the collector's full
        # passes short (measured before: 10 ms steps in 0.1% of a lockstep run).
        # No gc.collect() first: it takes ~40 ms, and peers may be waiting already.
        gc.freeze()
        # A node that ends by itself (the plant at scenario end) completes
        # node.done_future; the others spin until Ctrl-C / SIGTERM.
        # spin() and spin_until_future_complete() without a timeout never
        # return and ignore SIGINT with rclpy 7.1.6's EventsExecutor (measured
        # here), so spin in short slices, which both executors handle.
        done = getattr(node, 'done_future', None)
        profile_dir = os.environ.get('ORBIT_GNC_PROFILE_DIR')
        profiler = None
        if profile_dir:  # bench/bench_graph.py --profile: where the time goes, per node
            import cProfile
            profiler = cProfile.Profile()
            profiler.enable()
        on_slice = getattr(node, 'on_slice', None)
        try:
            while rclpy.ok() and not (done is not None and done.done()):
                executor.spin_once(timeout_sec=slice_s)
                if on_slice is not None:
                    on_slice()
        finally:
            if profiler is not None:
                profiler.disable()
                profiler.dump_stats(os.path.join(profile_dir, f'{node.get_name()}.prof'))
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
            node.destroy_node()
        rclpy.try_shutdown()
    return code
