"""Lockstep steps/s of the LEO graph over DDS against the same scenario in-process,
the real-time step-period jitter at 1x and 10x, and (``--trace``) where one
lockstep step's time goes.

Run:  .venv/bin/python bench/bench_graph.py [--steps N] [--repeat K] [--trace] [--profile]
      .venv/bin/python bench/bench_graph.py --recorder-pairs 3 --steps 5000   (the record's cost alone:
                                   the recorder as a process and composed into the plant's process)
      .venv/bin/python bench/bench_graph.py --only-trace      (the breakdown alone)

Rows:
- ``leo_mpc`` / ``leo_lqr`` as shipped (60 s control step, 60 RK4 substeps of
  1 s): the graph the 2,000 steps/s target is about.
- ``*_fast_plant``: one RK4 substep per control step, to show how much of a
  step is physics and how much is the graph's own cost.
Columns: in-process ``run_closed_loop``; DDS with EventsExecutor (default);
DDS with SingleThreadedExecutor; DDS with the MCAP recorder on every topic, as a
process of its own and composed into the plant's process (``--record-composed``).
Each DDS cell is the median (min-max) of ``--repeat`` runs: on this 2-core VM
identical runs differ by up to 25 %. Steps/s over DDS count only the stepping
(plant's wall time from its first state to its last step: the first round trip
and the MPC's infeasible-start steps included), not process start-up and
discovery. Nothing here is asserted; numbers depend on the machine and its load.
"""
from __future__ import annotations

import argparse
import os
import pstats
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from orbit_gnc.graph.bringup import RunOptions, run_graph


def in_process_steps_per_s(scenario: str, overrides: dict, steps: int) -> float:
    from orbit_gnc_core.control.factory import make_position_controller
    from orbit_gnc_core.leo.simulation import run_closed_loop
    from orbit_gnc_core.scenario import deep_merge, load_scenario

    sc = load_scenario(scenario, overrides)
    dt = sc['simulation']['control_dt_s']
    sc = deep_merge(sc, {'simulation': {'duration_s': dt * steps}})
    ctrl = make_position_controller(sc)
    t0 = time.perf_counter()
    run_closed_loop(sc, ctrl)
    return steps / (time.perf_counter() - t0)


def graph_steps_per_s(scenario: str, overrides: dict, steps: int, executor: str = 'events',
                      bag: bool = False, profile_dir: str | None = None,
                      trace_dir: str | None = None, composed: bool = False) -> float | None:
    from orbit_gnc_core.scenario import load_scenario

    dt = load_scenario(scenario, overrides)['simulation']['control_dt_s']
    os.environ['ORBIT_GNC_EXECUTOR'] = executor
    if profile_dir:
        os.environ['ORBIT_GNC_PROFILE_DIR'] = profile_dir
    if trace_dir:
        os.environ['ORBIT_GNC_TRACE_DIR'] = trace_dir
    try:
        with tempfile.TemporaryDirectory() as tmp:
            res = run_graph(RunOptions(scenario, dt * steps, overrides=overrides, timeout_s=600,
                                       bag=str(Path(tmp) / 'bag') if bag else None,
                                       plant_params={'diagnostics_period_s': 5.0},
                                       record_composed=composed))
            if res.result is None or res.returncode != 0:
                return None
            return res.result['steps'] / res.result['stepping_wall_s']
    finally:
        os.environ.pop('ORBIT_GNC_EXECUTOR', None)
        os.environ.pop('ORBIT_GNC_PROFILE_DIR', None)
        os.environ.pop('ORBIT_GNC_TRACE_DIR', None)


def jitter(rate: float, steps: int) -> dict | None:
    """Step period statistics in real-time mode (LQR, 0.1 s control step, one substep)."""
    ov = {'simulation': {'control_dt_s': 0.1, 'plant_step_s': 0.1}}
    res = run_graph(RunOptions('leo_lqr', 0.1 * steps, rate=rate, overrides=ov, timeout_s=600))
    if res.result is None:
        return None
    p = np.asarray(res.result['step_period_wall_s'])
    nominal = 0.1 / rate
    dev = np.abs(p - nominal)
    return {'rate': rate, 'nominal_ms': nominal * 1e3, 'mean_ms': p.mean() * 1e3,
            'std_ms': p.std() * 1e3, 'p99_dev_ms': np.percentile(dev, 99) * 1e3,
            'max_dev_ms': dev.max() * 1e3, 'coast_steps': res.result['coast_steps']}


def print_profile(path: Path, top: int = 12) -> None:
    if not path.exists():
        print(f'  (no profile {path.name})')
        return
    print(f'\n--- {path.stem}: top {top} by own time ---')
    pstats.Stats(str(path)).sort_stats('tottime').print_stats(top)


def print_trace(steps: int) -> None:
    """Where one lockstep step of leo_mpc goes: plant -> DDS -> MPC -> DDS -> plant."""
    from orbit_gnc.ros.trace import segments

    with tempfile.TemporaryDirectory() as tmp:
        rate = graph_steps_per_s('leo_mpc', {}, steps, 'events', trace_dir=tmp)
        files = [Path(tmp) / f'{n}.json' for n in ('orbit_sim_node', 'orbit_mpc_node')]
        if rate is None or not all(f.exists() for f in files):
            print('trace: run failed')
            return
        print(f'critical path of one leo_mpc lockstep step (medians, {steps} steps, {rate:.0f} steps/s)')
        for name, us in segments(*files).items():
            print(f'  {name:<40}{us:>8.0f} us')
        print()


def _bare_round_trips() -> float | None:
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    from bench_wire import ping_pong

    return ping_pong(raw=True, n=3000)


def print_recorder_pairs(pairs: int, steps: int) -> None:
    """Lockstep steps/s of leo_mpc without the recorder, with it as a process of its own, and
    with it composed into the plant's process, run in interleaved triples (the machine's speed
    drifts: a triple is measured within a minute). Ratio = without / with."""
    print(f'leo_mpc lockstep, {steps} steps per run: without / with the recorder on every topic '
          f'(its own process; composed into the plant process, --record-composed)')
    head = f"{'run':>4}{'without':>10}{'process':>10}{'composed':>10}{'ratio process':>15}{'ratio composed':>16}"
    print(head + '\n' + '-' * len(head))
    ratios: dict = {'process': [], 'composed': []}
    for k in range(pairs):
        a = graph_steps_per_s('leo_mpc', {}, steps, 'events')
        b = graph_steps_per_s('leo_mpc', {}, steps, 'events', bag=True)
        c = graph_steps_per_s('leo_mpc', {}, steps, 'events', bag=True, composed=True)
        if not (a and b and c):
            print(f'{k + 1:>4}  failed ({a}, {b}, {c})')
            continue
        ratios['process'].append(a / b)
        ratios['composed'].append(a / c)
        print(f'{k + 1:>4}{a:>10.0f}{b:>10.0f}{c:>10.0f}{a / b:>15.2f}{a / c:>16.2f}', flush=True)
    for mode, r in ratios.items():
        if r:
            print(f'ratio {mode}: median {np.median(r):.2f} (min {min(r):.2f}, max {max(r):.2f})')


def repeated(run, n: int) -> list[float]:
    """``n`` results of ``run()`` (failed runs left out)."""
    return [r for r in (run() for _ in range(n)) if r]


def fmt_runs(values) -> str:
    if not values:
        return 'n/a'
    return f'{np.median(values):.0f} ({min(values):.0f}-{max(values):.0f})'


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('--steps', type=int, default=2000, help='lockstep steps per run')
    ap.add_argument('--rt-steps', type=int, default=100, help='real-time steps at 1x (10x: 5x more)')
    ap.add_argument('--profile', action='store_true', help='cProfile the plant and controller')
    ap.add_argument('--trace', action='store_true',
                    help='median time of each segment of the lockstep critical path (leo_mpc)')
    ap.add_argument('--only-trace', action='store_true', help='the --trace table alone')
    ap.add_argument('--repeat', type=int, default=3, help='runs per DDS cell (the machine is noisy)')
    ap.add_argument('--no-recorder', action='store_true')
    ap.add_argument('--recorder-pairs', type=int, default=0, metavar='N',
                    help='only the cost of the record: N interleaved triples of leo_mpc runs without '
                         'the recorder / with it as a process / composed into the plant, and the '
                         'ratios (issue 9: within 1.2)')
    args = ap.parse_args(argv)
    if args.only_trace:
        print_trace(args.steps)
        return 0
    if args.recorder_pairs:
        print_recorder_pairs(args.recorder_pairs, args.steps)
        return 0

    floor = repeated(lambda: _bare_round_trips(), args.repeat)
    if floor:
        print(f'bare DDS round trip (bench_wire.py, raw CDR, no computation): {fmt_runs(floor)} /s, '
              f'{1e6 / np.median(floor):.0f} us: the ceiling for lockstep steps/s on this machine now\n')
    fast = {'simulation': {'plant_step_s': 60.0}}
    rows = [('leo_mpc', 'leo_mpc', {}), ('leo_lqr', 'leo_lqr', {}),
            ('leo_mpc_fast_plant', 'leo_mpc', fast), ('leo_lqr_fast_plant', 'leo_lqr', fast)]
    print(f'lockstep, {args.steps} steps per run (steps/s; DDS: stepping only; '
          f'median (min-max) of {args.repeat} runs)')
    head = (f"{'scenario':<20}{'in-process':>12}{'DDS events':>20}{'DDS single':>20}{'DDS+bag':>20}"
            f"{'DDS+bag composed':>20}")
    print(head + '\n' + '-' * len(head))
    for label, name, ov in rows:
        cells = [in_process_steps_per_s(name, ov, args.steps),
                 repeated(lambda: graph_steps_per_s(name, ov, args.steps, 'events'), args.repeat),
                 repeated(lambda: graph_steps_per_s(name, ov, args.steps, 'single'), args.repeat),
                 None if args.no_recorder else repeated(
                     lambda: graph_steps_per_s(name, ov, args.steps, 'events', bag=True), args.repeat),
                 None if args.no_recorder else repeated(
                     lambda: graph_steps_per_s(name, ov, args.steps, 'events', bag=True, composed=True),
                     args.repeat)]
        print(f'{label:<20}{cells[0]:>12.0f}' + ''.join(f'{fmt_runs(c):>20}' for c in cells[1:]), flush=True)

    print('\nreal time, leo_lqr at 0.1 s control step (step period of the plant timer)')
    head = f"{'rate':>6}{'nominal ms':>12}{'mean ms':>10}{'std ms':>9}{'p99 |dev| ms':>14}{'max |dev| ms':>14}{'coast':>7}"
    print(head + '\n' + '-' * len(head))
    for rate, steps in ((1.0, args.rt_steps), (10.0, 5 * args.rt_steps)):
        j = jitter(rate, steps)
        if j is None:
            print(f'{rate:>6g}  failed')
            continue
        print(f"{rate:>6g}{j['nominal_ms']:>12.2f}{j['mean_ms']:>10.3f}{j['std_ms']:>9.3f}"
              f"{j['p99_dev_ms']:>14.3f}{j['max_dev_ms']:>14.3f}{j['coast_steps']:>7d}", flush=True)

    if args.trace:
        print()
        print_trace(args.steps)
    if args.profile:
        with tempfile.TemporaryDirectory() as tmp:
            graph_steps_per_s('leo_lqr', fast, args.steps, 'events', profile_dir=tmp)
            for node in ('orbit_sim_node', 'orbit_mpc_node'):
                print_profile(Path(tmp) / f'{node}.prof')
    return 0


if __name__ == '__main__':
    sys.exit(main())
