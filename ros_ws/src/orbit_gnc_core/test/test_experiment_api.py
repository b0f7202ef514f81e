"""run_experiment(name, show_plots): the Basilisk-style entry point returns what the CLI writes."""
import json
import subprocess
import sys
from pathlib import Path

import matplotlib
import pytest

matplotlib.use('Agg')
import matplotlib.pyplot as plt  # noqa: E402

from orbit_gnc_core.experiments.api import run_experiment  # noqa: E402

SHORT = {'duration_per_m': 300.0, 'duration_per_km': 300.0}


@pytest.fixture(scope='module')
def geo_run(tmp_path_factory):
    return run_experiment('geo', out_dir=tmp_path_factory.mktemp('api'), **SHORT)


def test_returns_the_results_report_and_figures(geo_run):
    assert geo_run.results['runs'] and geo_run.report.read_text().startswith('#')
    assert json.loads((geo_run.out_dir / 'results.json').read_text())['runs'] == geo_run.results['runs']
    assert 'fig14_range_log' in geo_run.figures and all(p.exists() for p in geo_run.figures.values())
    assert set(geo_run.figures) == {p.stem for p in geo_run.out_dir.glob('*.png')}


def test_equals_the_command_line_run(geo_run, tmp_path):
    exe = str(Path(sys.executable).parent / 'orbit-gnc')
    subprocess.run([exe, 'experiment', 'geo', '--out', str(tmp_path), '--quiet',
                    '--duration-per-m', '300', '--duration-per-km', '300'], check=True,
                   capture_output=True)
    cli = json.loads((tmp_path / 'results.json').read_text())
    assert cli['runs'] == geo_run.results['runs'] and cli['claims'] == geo_run.results['claims']


def test_show_plots_opens_every_figure(geo_run):
    plt.close('all')
    geo_run.show()                       # Agg: show() returns at once, the figures stay open
    try:
        assert len(plt.get_fignums()) == len(geo_run.figures)
    finally:
        plt.close('all')


def test_bad_name_or_option_is_one_line():
    with pytest.raises(ValueError, match=r"experiment='lunar' is invalid: allowed \['geo', 'leo'\]"):
        run_experiment('lunar')
    with pytest.raises(ValueError, match=r"option 'durashun' is invalid for experiment 'leo'"):
        run_experiment('leo', durashun=10.0)
