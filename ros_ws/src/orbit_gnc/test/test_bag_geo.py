"""``bag metrics``, ``bag plot`` and ``report`` on a GEO bag, and the LEO figures' new content.

A short lockstep ``orbit-gnc launch geo_approach --bag`` (real processes over DDS: the
plant, the PD force law, the attitude law and the recorder) is recorded once; then

* its :class:`~orbit_gnc.analysis.series.GeoSeries` holds the in-process run's samples
  (float64 survives CDR unchanged);
* ``bag metrics`` equals the in-process run of the same scenario
  (:func:`orbit_gnc_core.geo.closed_loop.run_closed_loop_geo`) and the launch summary:
  bit for bit, but for the metrics read off rho, which the bag holds in LVLH axes
  (rebuilt in ECI by the core's ``from_lvlh``: round-off of one rotation);
* ``bag metrics --json``, ``bag compare``, ``bag export`` (``geo_samples.csv``) and ``bag plot``
  work on it, the figures with GEO axis names; ``orbit-gnc report`` shows the GEO metric table.

The LEO figures are checked on a bag written from the in-process run (no DDS).
"""
from __future__ import annotations

import json
import subprocess

import numpy as np
import pytest

from orbit_gnc.bag.io.bag_reader import open_bag

from test_bag_support import cli_cmd

DURATION_S = 120.0   # 120 steps of 1 s: both laws active, far from the approach radius
# read off rho (ECI rebuilt from the recorded LVLH form): equal to round-off, not bit for bit
RHO_METRICS = ('final_range_m', 'max_out_of_plane_m')


@pytest.fixture(scope='module')
def geo_bag(tmp_path_factory):
    """(bag folder, launch summary) of a short lockstep GEO graph run."""
    pytest.importorskip('orbit_gnc.graph.bringup')
    from orbit_gnc.graph.testing import private_domain
    bag = tmp_path_factory.mktemp('geo') / 'geo'
    with private_domain() as d:
        res = subprocess.run(cli_cmd('launch', 'geo_approach', '--duration', str(DURATION_S),
                                     '--bag', str(bag), '--domain-id', str(d), '--json', '--quiet'),
                             capture_output=True, text=True, timeout=240)
    assert res.returncode == 0, res.stdout[-2000:] + res.stderr[-2000:]
    return bag, json.loads(res.stdout)


@pytest.fixture(scope='module')
def in_process():
    from orbit_gnc_core.geo.closed_loop import run_closed_loop_geo
    from orbit_gnc_core.scenario import load_scenario
    sc = load_scenario('geo_approach')
    return sc, run_closed_loop_geo(sc, duration_s=DURATION_S)


def _bag_cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run(cli_cmd('bag', *args), capture_output=True, text=True, timeout=120)


def _bag_main(capsys, *args: str) -> str:
    """``orbit-gnc bag ARGS`` in this process (the imports are paid once); returns stdout."""
    from orbit_gnc.cli.main import main
    capsys.readouterr()
    assert main(['bag', *args]) == 0
    return capsys.readouterr().out


@pytest.mark.ros
def test_geo_series_holds_the_in_process_samples(geo_bag, in_process):
    from orbit_gnc.analysis.series import GeoSeries, bag_missions, extract_series
    from orbit_gnc_core.geo import layout as L
    bag = open_bag(geo_bag[0])
    assert bag_missions(bag) == {'': 'geo'}   # from the topics, without the scenario
    s = extract_series(bag)['']
    assert isinstance(s, GeoSeries) and s.mission == 'geo'
    _, ref = in_process
    n = len(ref.t_s)
    assert s.t_s.shape == (n,) and np.array_equal(s.t_s, ref.t_s)
    for field, width in (('rho_m', 3), ('rho_dot_m_s', 3), ('r_target_eci_m', 3),
                         ('v_target_eci_m_s', 3), ('q_xyzw', 4), ('omega_body_rad_s', 3),
                         ('force_N', 3), ('torque_Nm', 3)):
        assert getattr(s, field).shape == (n, width), field
    assert np.array_equal(s.rho_m, ref.x_lvlh[:, :3])
    assert np.array_equal(s.rho_dot_m_s, ref.x_lvlh[:, 3:])
    assert np.array_equal(s.r_target_eci_m, ref.states[:, L.S_R_T])
    assert np.array_equal(s.q_xyzw, ref.states[:, L.S_Q])
    assert np.array_equal(s.omega_body_rad_s, ref.states[:, L.S_OMEGA])
    # unlimited plant: the commands are what was applied; the final state is answered too
    assert np.array_equal(s.force_N[:-1], ref.force_lvlh_N)
    assert np.array_equal(s.torque_Nm[:-1], ref.torque_body_N_m)
    assert np.isfinite(s.force_N[-1]).all()


@pytest.mark.ros
def test_geo_bag_metrics_equal_in_process(geo_bag, in_process):
    from orbit_gnc.analysis.bag_metrics import bag_metrics
    from orbit_gnc_core.geo.layout import METRIC_NAMES
    bag, summary = geo_bag
    _, ref = in_process
    got = bag_metrics(open_bag(bag))
    assert set(METRIC_NAMES) <= set(got)
    assert got['scenario'] == 'geo_approach' and got['samples'] == DURATION_S
    for key in METRIC_NAMES:
        want = ref.metrics[key]
        assert summary[key] == want, key       # the graph run equals the in-process run
        if key in RHO_METRICS:
            assert got[key] == pytest.approx(want, rel=1e-12), key
        else:
            assert got[key] == want, key       # bit for bit
    assert not got['diverged'] and got['peak_torque_Nm'] > 0 and got['delta_v_m_s'] > 0


@pytest.mark.ros
def test_geo_bag_metrics_json_and_compare(geo_bag, capsys):
    from orbit_gnc_core.geo.layout import METRIC_NAMES
    bag = str(geo_bag[0])
    res = _bag_cli('metrics', bag, '--json')    # the installed command line, once
    assert res.returncode == 0, res.stderr
    m = json.loads(res.stdout)
    assert set(METRIC_NAMES) <= set(m) and m['scenario'] == 'geo_approach'
    assert 'approach_time_s' in _bag_main(capsys, 'metrics', bag)
    out = _bag_main(capsys, 'compare', bag, bag)
    assert 'approach time [s]' in out and 'peak torque [N m]' in out
    rows = [line.split('  ')[0] for line in out.splitlines()]
    assert 'settle time [s]' not in rows and 'min radial [m]' not in rows   # no LEO row


@pytest.mark.ros
def test_geo_bag_export_writes_geo_samples(geo_bag, in_process, tmp_path, capsys):
    _bag_main(capsys, 'export', str(geo_bag[0]), '--csv', str(tmp_path / 'csv'))
    assert not (tmp_path / 'csv' / 'leo_samples.csv').exists()
    path = tmp_path / 'csv' / 'geo_samples.csv'
    header = path.read_text().splitlines()[0].split(',')
    rows = np.loadtxt(path, delimiter=',', skiprows=1)
    _, ref = in_process
    assert rows.shape == (len(ref.t_s), 26) and header[:4] == ['t_s', 'rho_x_m', 'rho_y_m', 'rho_z_m']
    assert np.array_equal(rows[:, 1:7], ref.x_lvlh)      # %.17g: float64 round-trips
    assert header[-3:] == ['torque_x_Nm', 'torque_y_Nm', 'torque_z_Nm']


@pytest.mark.ros
def test_geo_bag_plot_writes_geo_figures(geo_bag, tmp_path, capsys):
    from orbit_gnc.analysis.bag_plot import GEO_FIGURES
    out = tmp_path / 'fig'
    printed = _bag_main(capsys, 'plot', str(geo_bag[0]), '--out', str(out)).split()
    assert sorted(printed) == sorted(str(out / f'{n}.{e}') for n in GEO_FIGURES for e in ('png', 'pdf'))
    for name in GEO_FIGURES:
        for ext in ('png', 'pdf'):
            assert (out / f'{name}.{ext}').stat().st_size > 1000, (name, ext)
    assert not (out / 'position_error.png').exists()       # no LEO figure


@pytest.mark.ros
def test_geo_figures_name_geo_axes_and_limits(geo_bag):
    from orbit_gnc.analysis.bag_metrics import scenario_members
    from orbit_gnc.analysis.bag_plot import _pyplot, figure_info, geo_attitude_error_rad, geo_figures
    from orbit_gnc.analysis.bag_metrics import bag_metrics
    from orbit_gnc.analysis.series import extract_series
    from orbit_gnc_core.figstyle import BODY_AXES
    plt = _pyplot()
    bag = open_bag(geo_bag[0])
    sc = scenario_members(bag)['']
    s = extract_series(bag)['']
    info = figure_info(sc, 'geo')
    assert info['approach_radius_m'] == 100.0 and info['torque_max_N_m'] == np.inf
    figs = geo_figures(plt, s, info)
    try:
        assert set(figs) == {'range', 'relative_position', 'attitude', 'torque', 'thrust', 'delta_v'}
        titles = {n: [ax.get_title(loc='left') for ax in f.axes] for n, f in figs.items()}
        ylabels = {n: [ax.get_ylabel() for ax in f.axes] for n, f in figs.items()}
        assert all('LVLH' in t for t in titles['relative_position'])
        assert all('ECI' in t for t in titles['thrust'])   # where the PD force law saturates
        assert titles['torque'] == list(BODY_AXES)
        assert [t.get_text() for t in figs['attitude'].axes[1].get_legend().get_texts()] \
            == list(BODY_AXES)
        assert all('rho' in y for y in ylabels['relative_position'])
        assert not any(f'Delta {a}' in y for ys in ylabels.values() for y in ys for a in 'xyz')
        assert figs['range'].axes[0].get_yscale() == 'log'
        assert 'no limit in the scenario' in figs['torque'].get_suptitle()
        # the attitude error drawn is the one the metrics read, and the delta-v ends at theirs
        m = bag_metrics(bag)
        alpha = geo_attitude_error_rad(s, info['params'])
        assert np.degrees(alpha[-1]) == pytest.approx(m['final_attitude_error_deg'], rel=1e-14)
        dv = figs['delta_v'].axes[0].lines[0].get_ydata()
        assert dv[-1] == pytest.approx(m['delta_v_m_s'], rel=1e-12)
    finally:
        for f in figs.values():
            plt.close(f)
    # a scenario with limits: drawn as lines, and the metrics see the clipped commands
    from orbit_gnc.analysis.bag_metrics import geo_applied
    limited = {**sc, 'limits': {'thrust_max_N': 5.0e4, 'torque_max_Nm': 0.1}}
    figs = geo_figures(plt, s, figure_info(limited, 'geo'))
    try:
        for name, lim in (('torque', 0.1), ('thrust', 5.0e4)):
            for ax in figs[name].axes:
                assert {lim, -lim} <= {ln.get_ydata()[0] for ln in ax.lines[1:]}, name
            assert 'no limit' not in figs[name].get_suptitle()
    finally:
        for f in figs.values():
            plt.close(f)
    force, torque = geo_applied(s, limited)
    from orbit_gnc_core.geo.orbit import lvlh_vector_to_eci
    f_eci = np.array([lvlh_vector_to_eci(f, r, v) for f, r, v in
                      zip(force, s.r_target_eci_m[:-1], s.v_target_eci_m_s[:-1])])
    assert np.abs(f_eci).max() == pytest.approx(5.0e4, rel=1e-12) and np.abs(torque).max() == 0.1
    clipped = np.any(np.abs(np.array([lvlh_vector_to_eci(f, r, v) for f, r, v in zip(
        s.force_N[:-1], s.r_target_eci_m[:-1], s.v_target_eci_m_s[:-1])])) > 5.0e4, axis=1)
    assert clipped.any() and np.array_equal(force[~clipped], s.force_N[:-1][~clipped])


@pytest.mark.ros
def test_report_of_a_geo_bag_has_the_geo_metrics(geo_bag, tmp_path, capsys):
    from orbit_gnc.cli.main import main
    out = tmp_path / 'geo.html'
    assert main(['report', str(geo_bag[0]), '--out', str(out)]) == 0
    capsys.readouterr()
    html = out.read_text(encoding='utf-8')
    assert 'class="data metrics"' in html and 'No bag metrics' not in html
    assert 'approach time' in html and 'peak torque' in html


def test_leo_figures_band_bounds_limits_and_delta_v(tmp_path):
    from test_bag_offline import _trajectory_bag
    from orbit_gnc.analysis.bag_metrics import bag_metrics
    from orbit_gnc.analysis.bag_metrics import scenario_members
    from orbit_gnc.analysis.bag_plot import LEO_FIGURES, _pyplot, figure_info, leo_figures, plot_bag
    from orbit_gnc.analysis.series import extract_series
    from orbit_gnc_core.figstyle import HILL_AXES
    _trajectory_bag(tmp_path / 'mpc', 'leo_mpc', 'mpc', 1800.0)
    bag = open_bag(tmp_path / 'mpc')
    paths = plot_bag(bag, tmp_path / 'fig')
    assert sorted(p.name for p in paths) == sorted(f'{n}.{e}' for n in LEO_FIGURES for e in ('png', 'pdf'))
    plt = _pyplot()
    info = figure_info(scenario_members(bag)[''], 'leo')
    assert info['output_min_m'] == [0.0, 0.0, 0.0] and info['thrust_max_N'] == [0.2, 0.2, 0.2]
    figs = leo_figures(plt, extract_series(bag)[''], info)
    try:
        pos = figs['position_error'].axes
        assert [ax.get_title(loc='left') for ax in pos] == list(HILL_AXES)
        assert all(ax.patches for ax in pos)                        # the +-10 m band
        assert all(any(list(ln.get_ydata()) == [0.0, 0.0] for ln in ax.lines) for ax in pos)  # bound
        thrust = figs['thrust'].axes
        assert all({0.2, -0.2} <= {ln.get_ydata()[0] for ln in ax.lines[1:]} for ax in thrust)
        dv = figs['delta_v'].axes[0].lines[0].get_ydata()
        assert dv[-1] == pytest.approx(bag_metrics(bag)['delta_v_m_s'], rel=1e-12)
    finally:
        for f in figs.values():
            plt.close(f)
