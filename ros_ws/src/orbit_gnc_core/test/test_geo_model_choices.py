"""GEO model choices (issue 11): the omega_RI reading, the control hold, and the lane kernel.

* ``model.orbital_rate_thrust_term`` is one switch: the batch kernel, the plant, the torque
  law and the mission's node parameters all read it, so the in-process loop (and the node
  graph, which runs the same objects) equals the batch kernel under either reading.
* Zero-order hold against continuous evaluation, with the numbers measured for
  docs/geo_model_choices.md.
* The lane kernel (``geo.lanes``) returns the scalar reference's numbers bit for bit.
"""
import math
import warnings

import numpy as np
import pytest

from orbit_gnc_core.attitude.pd_euler import AttitudePdController
from orbit_gnc_core.geo import layout as L
from orbit_gnc_core.geo import lanes
from orbit_gnc_core.geo.case import case_spec, resolve_case
from orbit_gnc_core.geo.closed_loop import run_closed_loop_geo
from orbit_gnc_core.geo.plant import GeoPlant
from orbit_gnc_core.geo.scenario import load_geo_scenario
from orbit_gnc_core.geo.simulation import (initial_state, param_row, simulate_arrays, simulate_runs,
                                           spec_from_scenario)
from orbit_gnc_core.missions.geo.params import case_params


@pytest.fixture(scope='module')
def sc():
    return load_geo_scenario()


def _run(sc, duration_s=3000.0, dt_s=1.0, continuous=False, **kw):
    spec = spec_from_scenario(sc, 'x', gains=kw.pop('gains', 'coupled'), gain_unit='per_m', **kw)
    with warnings.catch_warnings():
        warnings.simplefilter('ignore')
        return simulate_runs(sc, [spec], duration_s=duration_s, dt_s=dt_s, continuous=continuous).metric_dict(0)


# ----------------------------------------------------------------------------- omega_RI
def test_switch_is_one_concept_from_the_scenario_to_every_object(sc):
    printed = load_geo_scenario(overrides={'model': {'orbital_rate_thrust_term': False}})
    assert resolve_case(sc)['orbital_rate_thrust_term'] is True           # the packaged reading
    case = resolve_case(printed)
    assert case['orbital_rate_thrust_term'] is False                       # model. sets the case default
    assert GeoPlant.from_scenario(printed).p[L.P_WRI_THRUST] == 0.0      # the plant's coupling
    assert AttitudePdController.from_scenario(printed).p[L.P_WRI_THRUST] == 0.0   # the torque law
    assert param_row(printed, case_spec(printed, case))[L.P_WRI_THRUST] == 0.0   # the batch kernel
    # the plant node declares the case key too, so the graph's plant and law read one value
    assert 'orbital_rate_thrust_term' in [p.name for p in case_params('plant', printed)]
    assert 'orbital_rate_thrust_term' in [p.name for p in case_params('attitude', printed)]


@pytest.mark.parametrize('thrust', [True, False])
def test_lockstep_loop_equals_batch_kernel_under_both_readings(sc, thrust):
    case = resolve_case(sc, dict(coupling='paper', attitude_case='calm', attitude_control='euler321',
                                 orbital_rate_thrust_term=thrust, duration_s=700.0))
    cl = run_closed_loop_geo(sc, case)
    batch = simulate_runs(sc, [case_spec(sc, case)], duration_s=700.0)
    y, yc = batch.y_final[0], cl.states[-1]
    assert np.linalg.norm(yc[:6] - y[:6]) <= 1e-11 * np.linalg.norm(y[:6])
    assert np.linalg.norm(yc[12:19] - y[12:19]) <= 1e-11 * np.linalg.norm(y[12:19])
    assert cl.metrics['approach_time_s'] == batch.metric_dict(0)['approach_time_s']


def test_switch_changes_the_paper_coupling_runs_as_measured(sc):
    """Measured (docs/geo_model_choices.md): the printed omega_RI does not rescue the tumbling
    paper-coupling run in this kernel (it diverges under both readings, with or without the
    attitude loop), it moves the calm one (586 s -> 660 s), and the lever-arm model is
    indifferent to it."""
    on = dict(coupling='paper', attitude_control='euler321', orbital_rate_thrust_term=True)
    off = dict(on, orbital_rate_thrust_term=False)
    tum_on, tum_off = _run(sc, attitude_case='tumbling', **on), _run(sc, attitude_case='tumbling', **off)
    assert tum_on['diverged'] and tum_off['diverged']
    assert tum_on['approach_time_s'] is None and tum_off['approach_time_s'] is None
    calm_on, calm_off = _run(sc, attitude_case='calm', **on), _run(sc, attitude_case='calm', **off)
    assert calm_on['approach_time_s'] == 586.0 and calm_off['approach_time_s'] == 660.0
    assert calm_on['max_out_of_plane_m'] == pytest.approx(490.6, abs=0.1)
    assert calm_off['max_out_of_plane_m'] == pytest.approx(489.5, abs=0.1)
    for start in ('calm', 'tumbling'):
        lev = [_run(sc, attitude_case=start, coupling='lever_arm', attitude_control='euler321',
                    orbital_rate_thrust_term=t) for t in (True, False)]
        assert lev[0]['approach_time_s'] == lev[1]['approach_time_s'] == 663.0


# ----------------------------------------------------------------------------- the hold
def test_zero_order_hold_against_continuous_control(sc):
    """Table 6 (per_m, lever arm, calm): held over 1 s the approach takes 663 s, evaluated
    continuously 591 s (12.2 % longer held); at a 0.1 s step the held loop is within 1 %."""
    case = dict(coupling='lever_arm', attitude_case='calm', attitude_control='euler321')
    zoh = _run(sc, **case)
    cont = _run(sc, continuous=True, **case)
    assert zoh['approach_time_s'] == 663.0 and cont['approach_time_s'] == 591.0
    assert zoh['delta_v_m_s'] == pytest.approx(6202.4, abs=0.1)
    assert cont['delta_v_m_s'] == pytest.approx(5922.9, abs=0.1)
    fine = _run(sc, dt_s=0.1, **case)
    assert abs(fine['approach_time_s'] / cont['approach_time_s'] - 1.0) < 0.01
    assert abs(fine['delta_v_m_s'] / cont['delta_v_m_s'] - 1.0) < 0.01
    # continuous control converges with the step: the 0.5 s run is the 1 s one to 1 s
    half = _run(sc, dt_s=0.5, continuous=True, **case)
    assert abs(half['approach_time_s'] - cont['approach_time_s']) <= 1.0


# ----------------------------------------------------------------------------- lane kernel
def _mixed_batch(sc, per_model=6):
    """Every coupling x attitude law x omega_RI reading, ``per_model`` runs each (so the lane
    path runs, not the scalar fallback), gains dispersed; some tumbling paper runs diverge."""
    rng = np.random.default_rng(7)
    y0, params = [], []
    for coupling in ('none', 'paper', 'lever_arm'):
        for law in ('off', 'euler321', 'quaternion'):
            for thrust in (True, False):
                for k in range(per_model):
                    s = spec_from_scenario(sc, 'x', gains='coupled', gain_unit='per_m', coupling=coupling,
                                           attitude_case=('calm', 'tumbling')[k % 2], attitude_control=law,
                                           orbital_rate_thrust_term=thrust)
                    p = param_row(sc, s)
                    p[L.P_GAINS] *= 1.0 + 0.3 * rng.standard_normal(L.N_GAINS) ** 2
                    y0.append(initial_state(sc, s))
                    params.append(p)
    order = rng.permutation(len(y0))                   # models interleaved in the batch
    return np.asarray(y0)[order], np.asarray(params)[order]


@pytest.mark.parametrize('with_attitude', [True, False])
def test_lane_kernel_equals_scalar_reference_bit_for_bit(sc, with_attitude):
    y0, params = _mixed_batch(sc)
    assert len(y0) > 3 * lanes.LANES
    kw = dict(mu=3.986012e14, dt_s=1.0, duration_s=900.0, record_every=7, approach_radius_m=100.0,
              settle_angle_deg=1.0, diverge_radius_m=1e8, with_attitude=with_attitude)
    ref = simulate_arrays(y0, params, kernel='scalar', **kw)
    new = simulate_arrays(y0, params, **kw)
    for a, b in zip(ref, new):
        assert np.array_equal(a, b, equal_nan=True)
    if with_attitude:
        assert 0 < ref[1][:, L.M_DIVERGED].sum() < len(y0)     # both masks exercised
    # a sub-batch alone (other blocks, other padding) gives the same rows
    part = simulate_arrays(y0[5:17], params[5:17], **kw)
    for a, b in zip(part, new):
        assert np.array_equal(a, b[5:17], equal_nan=True)


def _settle_angle_just_below(alpha_rad):
    """A settle angle [deg] whose math.radians lies just below ``alpha_rad`` (within 1e-15 rad)."""
    deg = math.degrees(alpha_rad)
    while math.radians(deg) >= alpha_rad:
        deg = np.nextafter(deg, 0.0)
    return float(deg)


def test_lane_settle_test_near_the_threshold_equals_the_scalar_acos(sc):
    """The lanes decide alpha > settle angle on cos(alpha/2) and call acos only within
    lanes.SETTLE_BAND of the threshold.  A settle angle just below a run's alpha at the
    step after which its alpha stays lower puts that lane in the band at its last
    unsettled step: the settle times still equal the scalar kernel's bit for bit."""
    y0, params = _mixed_batch(sc, per_model=6)
    kw = dict(mu=3.986012e14, dt_s=1.0, duration_s=400.0, record_every=1, approach_radius_m=100.0,
              diverge_radius_m=1e8)
    ref = simulate_arrays(y0, params, kernel='scalar', settle_angle_deg=1.0, **kw)
    alpha = ref[2][:, :, L.R_ATT_ERR]                       # rad, (run, step)
    cases = 0
    for run in np.flatnonzero(np.isfinite(alpha[:, -1]) & (alpha[:, 0] > 0.05)):
        tail_max = np.maximum.accumulate(alpha[run, ::-1])[::-1]   # max over steps >= k
        k = next((k for k in range(100, 300) if alpha[run, k] > tail_max[k + 1]), None)
        if k is None:
            continue
        settle_deg = _settle_angle_just_below(alpha[run, k])
        assert math.radians(settle_deg) > tail_max[k + 1]
        a = simulate_arrays(y0, params, kernel='scalar', settle_angle_deg=settle_deg, **kw)
        b = simulate_arrays(y0, params, settle_angle_deg=settle_deg, **kw)
        assert a[1][run, L.M_ATT_SETTLE_TIME] == k + 1.0    # the band step decided it
        for u, v in zip(a, b):
            assert np.array_equal(u, v, equal_nan=True)
        cases += 1
        if cases == 3:
            break
    assert cases == 3


def test_variation_metrics_count_command_swings(sc):
    """force_variation_N = sum |F_k - F_k-1|: a loop chattering between +-F_max scores 2 F_max a step."""
    spec = spec_from_scenario(sc, 'x', gains='coupled', gain_unit='per_m', coupling='none',
                              attitude_case='calm', attitude_control='euler321')
    p = param_row(sc, spec)
    p[L.P_THRUST_MAX] = 10.0
    p[L.P_KD_FORCE] = 1.0e5                      # kd dt/m ~ 90: the held loop chatters at the limit
    y0 = initial_state(sc, spec)
    _, m, _ = simulate_arrays(y0[None], p[None], mu=3.986012e14, dt_s=1.0, duration_s=200.0,
                              record_every=10**9)
    assert m[0, L.M_FORCE_VARIATION] > 0.5 * 2 * 10.0 * 199
    calm = param_row(sc, spec)
    calm[L.P_THRUST_MAX] = 10.0                  # table 6 gains: saturated, then a smooth approach
    _, m2, _ = simulate_arrays(y0[None], calm[None], mu=3.986012e14, dt_s=1.0, duration_s=200.0,
                               record_every=10**9)
    assert m2[0, L.M_FORCE_VARIATION] < m[0, L.M_FORCE_VARIATION] / 10   # held at the limit: ~0
