"""Fidelity: one day of the 500 km LEO orbit at 1 s RK4 steps against Basilisk (|dr| <= 1 m).

Same constants, single-band exponential atmosphere on both sides, same cD, A, m; drag on the
inertial velocity (Basilisk without wind) and on the co-rotating-air velocity (Basilisk with
zeroWindModel).  The propagation code lives in bench/leo_fidelity.py.
"""
import importlib.util
from pathlib import Path

import numpy as np
import pytest

BENCH = Path(__file__).resolve().parents[4] / 'bench' / 'leo_fidelity.py'


def _fidelity():
    spec = importlib.util.spec_from_file_location('leo_fidelity', BENCH)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@pytest.mark.slow
@pytest.mark.parametrize('case', ['gravity', 'j2', 'j2_drag', 'j2_drag_corotating'])
def test_one_day_matches_basilisk_within_1_m(case):
    pytest.importorskip('Basilisk')
    fid = _fidelity()
    c = fid.compare(case)
    print(f'{case}: |dr| = {c["dr_m"]:.3e} m, |dv| = {c["dv_m_s"]:.3e} m/s after one day')
    assert c['steps'] == 86400
    assert c['drift_m'] > 1e6                      # it really moved: a day of orbit
    assert c['dr_m'] <= 1.0


@pytest.mark.slow
def test_drag_and_corotation_are_really_on():
    """The drag cases differ from J2 alone by kilometres, and co-rotation by ~100 m: a 1 m match means something."""
    pytest.importorskip('Basilisk')
    fid = _fidelity()
    sc = fid.base_scenario()
    r0, v0 = fid.initial_chaser_state(sc)
    r_j2 = fid.propagate_ours(sc, 'j2', r0, v0)[0]
    r_in = fid.propagate_ours(sc, 'j2_drag', r0, v0)[0]
    r_co = fid.propagate_ours(sc, 'j2_drag_corotating', r0, v0)[0]
    assert np.linalg.norm(r_in - r_j2) > 1e3
    assert np.linalg.norm(r_co - r_in) > 10.0
