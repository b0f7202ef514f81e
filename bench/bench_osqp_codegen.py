"""How close to OSQP's own time can a Python MPC step get? OSQP's public API against its code
generation (issue 11: "our step within 1.3 times the solver's own time at every horizon").

For each horizon, the closed loop of config/leo.yaml runs once with the shipped quadratic MPC, and
the (q, l, u, warm start) of every solve of its hard QP are recorded. They are then replayed:

- **public API**: ``OsqpProblem.update`` + ``warm_start`` + ``solve_raw`` (what the controller
  calls; osqp's own ``info.run_time`` against the wall time of the three calls);
- **code generation**: the same problem through ``osqp.OSQP.codegen`` (embedded mode 1, vectors as
  parameters), compiled here into a Python extension, called with its two functions
  ``update_data_vec`` + ``solve``. The solver's own time is taken in C around ``osqp_update_data_vec``
  and ``osqp_solve`` (a clock read added to the generated ``bindings.cpp``: the embedded build has
  no profiling timer). The embedded solver warm starts from its own last solution.

Both columns are the floor of a controller step: no state handling, no bounds, no output object,
just the solver calls. Needs a C/C++ compiler and the pybind11 headers (``import pybind11``, or
``--pybind11-include DIR``; pybind11 is not a dependency of the package: e.g.
``pip install --target /tmp/pb pybind11`` and ``PYTHONPATH=/tmp/pb``). The code generator's own
build (CMake) fetches pybind11 from the network, so the extension is compiled with g++ directly.

Run:  .venv/bin/python bench/bench_osqp_codegen.py [--horizons 10 20 40 80 160] [--steps 300]
Nothing is asserted; numbers depend on the machine and its load.
"""
from __future__ import annotations

import argparse
import importlib
import re
import subprocess
import sys
import sysconfig
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_leo import closed_loop, horizon_scenario, machine_header  # noqa: E402

from orbit_gnc_core.control import osqp_problem as op  # noqa: E402

# Added to the generated bindings: the solver's own time, read in C around its two calls.
_CLOCK = ('#include <time.h>\nstatic double now_s(){struct timespec t; clock_gettime(CLOCK_MONOTONIC, &t);'
          ' return t.tv_sec + 1e-9 * t.tv_nsec;}\nstatic double update_s = 0;\n')


class Recorder:
    """Wraps OsqpProblem so that every solve's inputs are kept, per problem."""

    def __init__(self):
        self.calls: dict = {}     # id(problem) -> (problem, [(q, l, u, warm start), ...])
        self._pending: dict = {}
        self._orig = (op.OsqpProblem.update, op.OsqpProblem.warm_start, op.OsqpProblem.solve_raw)

    def __enter__(self):
        upd, ws, solve = self._orig
        rec = self

        def update(self, q, l, u, clipped=False):
            rec._pending[id(self)] = [np.array(q), np.array(l), np.array(u), None]
            return upd(self, q, l, u, clipped)

        def warm_start(self, x):
            rec._pending[id(self)][3] = np.array(x)
            return ws(self, x)

        def solve_raw(self):
            rec.calls.setdefault(id(self), (self, []))[1].append(tuple(rec._pending[id(self)]))
            return solve(self)

        op.OsqpProblem.update, op.OsqpProblem.warm_start, op.OsqpProblem.solve_raw = \
            update, warm_start, solve_raw
        return self

    def __exit__(self, *exc):
        op.OsqpProblem.update, op.OsqpProblem.warm_start, op.OsqpProblem.solve_raw = self._orig

    def busiest(self):
        """(problem, calls) of the problem solved most often (the hard QP the loop uses)."""
        return max(self.calls.values(), key=lambda v: len(v[1]))


def replay_public(prob, calls):
    """(wall [s], own run_time [s], iterations) of update + warm_start + solve_raw per call."""
    upd, ws, solve = op.OsqpProblem.update, op.OsqpProblem.warm_start, op.OsqpProblem.solve_raw
    out = []
    for q, l, u, x0 in calls:
        t0 = time.perf_counter()
        upd(prob, q, l, u)
        if x0 is not None:
            ws(prob, x0)
        status, x, y, it, run_time = solve(prob)
        out.append((time.perf_counter() - t0, run_time, it, x, status))
    return out


def build_extension(prob, folder: Path, name: str, pybind11_include: str) -> object:
    """Generate, patch (own-time clock) and compile the extension ``name``; import it."""
    prob._prob.codegen(str(folder), parameters='vectors', extension_name=name, force_rewrite=True,
                       compile=False)   # the generator's own CMake build needs the network
    b = folder / 'bindings.cpp'
    text = b.read_text()
    text = text.replace('#include <iostream>', '#include <iostream>\n' + _CLOCK, 1)
    text = text.replace('    OSQPInt status = osqp_solve(', '    double t0 = now_s();\n'
                        '    OSQPInt status = osqp_solve(', 1)
    text = text.replace('    py::gil_scoped_acquire acquire;', '    double solve_s = now_s() - t0;\n'
                        '    py::gil_scoped_acquire acquire;', 1)
    text = re.sub(r'\(&\w*solver\)->info->run_time', 'solve_s + update_s', text, count=1)
    text = text.replace('    return osqp_update_data_vec(', '    double t0 = now_s();\n'
                        '    OSQPInt r = osqp_update_data_vec(', 1)
    text = text.replace('_u);\n}', '_u);\n    update_s = now_s() - t0;\n    return r;\n}', 1)
    b.write_text(text)
    inc = ['-Iinc/public', '-Iinc/private', '-I.']
    objs = []
    for c in sorted(folder.glob('src/*.c')) + [folder / 'workspace.c']:
        o = folder / (c.stem + '.o')
        subprocess.run(['gcc', '-O3', '-fPIC', '-DOSQP_EMBEDDED_MODE=1', *inc, '-c', str(c), '-o', str(o)],
                       cwd=folder, check=True)
        objs.append(str(o))
    ext = folder / (name + sysconfig.get_config_var('EXT_SUFFIX'))
    subprocess.run(['g++', '-O3', '-fPIC', '-shared', '-DOSQP_EMBEDDED_MODE=1', *inc,
                    f'-I{pybind11_include}', f"-I{sysconfig.get_paths()['include']}", 'bindings.cpp',
                    *objs, '-o', str(ext)], cwd=folder, check=True)
    sys.path.insert(0, str(folder))
    return importlib.import_module(name)


def replay_codegen(mod, prob, calls):
    """(wall [s], own time in C [s], iterations, x) of update_data_vec + solve per call."""
    inf = prob.inf
    out = []
    for q, l, u, _ in calls:
        l, u = np.maximum(l, -inf), np.minimum(u, inf)   # OSQP.update clips too
        t0 = time.perf_counter()
        mod.update_data_vec(q, l, u)
        x, y, status, it, own = mod.solve()
        out.append((time.perf_counter() - t0, own, it, x))
    return out


def summarise(rows):
    wall = np.array([r[0] for r in rows])
    own = np.array([r[1] for r in rows])
    it = np.array([r[2] for r in rows])
    return np.median(wall) * 1e6, np.median(own) * 1e6, float(np.median(wall / np.maximum(own, 1e-12))), \
        int(np.median(it))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('--horizons', type=int, nargs='*', default=[10, 20, 40, 80, 160])
    ap.add_argument('--steps', type=int, default=300, help='closed-loop steps per horizon')
    ap.add_argument('--pybind11-include', metavar='DIR', help='pybind11 headers (default: import pybind11)')
    a = ap.parse_args(argv)
    inc = a.pybind11_include
    if inc is None:
        try:
            import pybind11
            inc = pybind11.get_include()
        except ImportError:
            print('bench_osqp_codegen: pybind11 headers not found (pip install --target DIR pybind11, '
                  'then PYTHONPATH=DIR, or --pybind11-include DIR)', file=sys.stderr)
            return 2
    machine_header('OSQP public API against code generation: the solver calls of a quadratic MPC step')
    print('Per solve of the hard QP of the closed loop, replayed; medians. own = the solver\'s own time '
          '(public: info.run_time; codegen: clock in C around update + solve); ratio = median of wall / own.')
    head = (f"{'Np':>4}{'vars':>6}{'solves':>8}{'public wall us':>16}{'own us':>9}{'ratio':>7}{'iters':>7}"
            f"{'codegen wall us':>17}{'own us':>9}{'ratio':>7}{'iters':>7}{'max |dx| solved':>17}")
    print(head + '\n' + '-' * len(head))
    with tempfile.TemporaryDirectory() as tmp:
        for n_pred in a.horizons:
            n_ctrl = 4 if n_pred == 10 else max(1, n_pred // 4)
            with Recorder() as rec:
                closed_loop(horizon_scenario(n_pred, n_ctrl), a.steps)
            prob, calls = rec.busiest()
            pub = replay_public(prob, calls)
            mod = build_extension(prob, Path(tmp) / f'np{n_pred}', f'emosqp_np{n_pred}', inc)
            gen = replay_codegen(mod, prob, calls)
            # x only where the library solved it (infeasible steps return a certificate, not a plan)
            dx = max((float(np.max(np.abs(p[3] - g[3]))) for p, g in zip(pub, gen)
                      if p[4] == 'solved'), default=float('nan'))
            p, g = summarise(pub), summarise(gen)
            print(f'{n_pred:>4}{len(pub[0][3]):>6}{len(calls):>8}{p[0]:>16.1f}{p[1]:>9.1f}{p[2]:>7.2f}{p[3]:>7}'
                  f'{g[0]:>17.1f}{g[1]:>9.1f}{g[2]:>7.2f}{g[3]:>7}{dx:>17.1e}', flush=True)
    return 0


if __name__ == '__main__':
    sys.exit(main())
