"""A Basilisk-style entry point to the paper experiments: ``run_experiment(name, show_plots)``.

The same run as ``orbit-gnc experiment NAME`` (the module's ``add_arguments``/``main``),
from Python: it writes ``results.json``, ``report.md`` and the figures into ``out_dir``
and returns them, so a notebook or a script can read the numbers and look at the plots.

>>> from orbit_gnc_core.experiments.api import EXPERIMENTS
>>> sorted(EXPERIMENTS)
['geo', 'leo']
"""
from __future__ import annotations

import argparse
import importlib
import json
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

EXPERIMENTS = {'leo': 'LEO orbit correction by MPC (paper 000)',
               'geo': 'GEO final approach with attitude coupling (paper 001)'}


@dataclass
class ExperimentRun:
    """What :func:`run_experiment` returns."""

    name: str
    out_dir: Path
    results: dict                      # results.json, as written
    report: Path                       # report.md
    figures: dict[str, Path] = field(default_factory=dict)   # figure name (file stem) -> PNG

    def show(self) -> None:
        """Open every figure in a matplotlib window (needs an interactive backend)."""
        import matplotlib.image as mpimg
        import matplotlib.pyplot as plt

        for name, path in self.figures.items():
            fig, ax = plt.subplots(figsize=(10, 7))
            ax.imshow(mpimg.imread(path))
            ax.set_axis_off()
            fig.canvas.manager.set_window_title(f'{self.name}: {name}')
        plt.show()


def _argv(options: dict) -> list[str]:
    """Keyword options as the experiment's command-line flags (``no_sweep=True`` -> ``--no-sweep``)."""
    argv = []
    for key, value in options.items():
        flag = '--' + key.replace('_', '-')
        if value is True:
            argv.append(flag)
        elif value is not False and value is not None:
            argv += [flag, str(value)]
    return argv


def run_experiment(name: str, show_plots: bool = False, out_dir: str | Path | None = None,
                   **options) -> ExperimentRun:
    """Run paper experiment ``name`` ('leo' | 'geo') in-process and return its results and figures.

    Parameters
    ----------
    name : 'leo' (paper 000) or 'geo' (paper 001)
    show_plots : open the figures in matplotlib windows once the run is done
    out_dir : folder for results.json, report.md and the PNGs (default: a new temporary folder)
    **options : the experiment's command-line options by name, e.g. ``no_sweep=True``,
        ``duration=9600.0`` (leo) or ``duration_per_m=300.0``, ``thrust_max=22.0`` (geo);
        ``orbit-gnc experiment NAME --help`` lists them. ``quiet`` defaults to True.

    Raises
    ------
    ValueError
        An unknown experiment or option (one line naming it and what is allowed).
    """
    if name not in EXPERIMENTS:
        raise ValueError(f'experiment={name!r} is invalid: allowed {sorted(EXPERIMENTS)}')
    module = importlib.import_module(f'orbit_gnc_core.experiments.{name}')
    out = Path(out_dir) if out_dir is not None else Path(tempfile.mkdtemp(prefix=f'orbit_gnc_{name}_'))
    parser = argparse.ArgumentParser(prog=f'run_experiment({name!r})', exit_on_error=False)
    module.add_arguments(parser)
    known = set(vars(parser.parse_args(['--out', str(out)])))   # every option's name
    unknown = sorted(set(options) - known)
    if unknown:
        raise ValueError(f'option {unknown[0]!r} is invalid for experiment {name!r}: allowed '
                         f'{sorted(known - {"out"})}')
    options.setdefault('quiet', True)
    try:
        args = parser.parse_args(['--out', str(out), *_argv(options)])
    except argparse.ArgumentError as exc:
        raise ValueError(f'experiment {name!r}: {exc}') from None
    code = module.main(args)
    if code:
        raise RuntimeError(f'experiment {name!r} failed (exit code {code}); see {out}')
    run = ExperimentRun(name, out, json.loads((out / 'results.json').read_text()),
                        out / 'report.md', {p.stem: p for p in sorted(out.glob('*.png'))})
    if show_plots:
        run.show()
    return run
