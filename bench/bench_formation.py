"""Lockstep steps/s of a LEO formation over DDS as spacecraft are added (1, 2, 4, 8).

Each member is the paper's MPC case (its own orbit_mpc_node under /satN); the plant
steps all of them in lockstep on one /clock. The in-process loop of the same
scenario (``orbit_gnc_core.loop.run_loop``) is the floor of the per-step cost.
Steps/s over DDS count only the stepping (the plant's wall time from its first state
to its last step), not process start-up and discovery. Nothing is asserted.

Run:  .venv/bin/python bench/bench_formation.py [--sizes 1 2 4 8] [--steps 300] [--repeat 1]
"""
from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import yaml

from orbit_gnc.graph.bringup import RunOptions, run_graph


def formation_file(folder: Path, n: int) -> Path:
    path = folder / f'bench_formation_{n}.yaml'
    entries = [{'name': f'sat{i + 1}', 'controller': {'kind': 'mpc'}} for i in range(n)]
    path.write_text(yaml.safe_dump({'extends': 'leo', 'mission': 'leo', 'formation': entries}))
    return path


def in_process_steps_per_s(path: Path, steps: int) -> float:
    from orbit_gnc_core.loop import run_loop
    from orbit_gnc_core.scenario import load_scenario

    sc = load_scenario(str(path))
    run_loop(sc, duration_s=60.0 * 5)   # warm-up: numba's cache load and OSQP's first solves
    t0 = time.perf_counter()
    run_loop(sc, duration_s=60.0 * steps)
    return steps / (time.perf_counter() - t0)


def graph_steps_per_s(path: Path, steps: int) -> float | None:
    res = run_graph(RunOptions(str(path), 60.0 * steps, timeout_s=900,
                               plant_params={'diagnostics_period_s': 5.0}))
    if res.result is None or res.returncode != 0:
        return None
    return res.result['steps'] / res.result['stepping_wall_s']


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('--sizes', type=int, nargs='+', default=[1, 2, 4, 8], help='spacecraft per run')
    ap.add_argument('--steps', type=int, default=300, help='lockstep steps per run (60 s each)')
    ap.add_argument('--repeat', type=int, default=1, help='DDS runs per size (median shown)')
    args = ap.parse_args(argv)
    print(f'load average before the run: {os.getloadavg()[0]:.2f} (2 cores); steps/s are formation '
          f'steps (every spacecraft once)')
    with tempfile.TemporaryDirectory() as tmp:
        print(f'{"spacecraft":>10}{"in-process steps/s":>20}{"DDS steps/s":>14}'
              f'{"DDS spacecraft-steps/s":>24}{"vs 1":>7}')
        first = None
        for n in args.sizes:
            path = formation_file(Path(tmp), n)
            inproc = in_process_steps_per_s(path, args.steps)
            runs = [r for r in (graph_steps_per_s(path, args.steps) for _ in range(args.repeat)) if r]
            dds = float(np.median(runs)) if runs else float('nan')
            first = first or dds
            print(f'{n:>10}{inproc:>20.0f}{dds:>14.0f}{n * dds:>24.0f}{dds / first:>7.2f}', flush=True)
    return 0


if __name__ == '__main__':
    sys.exit(main())
