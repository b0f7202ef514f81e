import math

import pytest

from orbit_gnc_core.experiments.geo import pd_damping_ratios
from orbit_gnc_core.geo.scenario import load_geo_scenario


def test_damping_ratio_of_the_table_gains_under_both_readings():
    zeta = pd_damping_ratios(load_geo_scenario())
    # Table 5 X axis: K_P = 1, K_D = 27.7729 on m = 1082.578 kg.
    assert zeta['decoupled_per_m'][0] == pytest.approx(27.7729 / (2 * math.sqrt(1082.578)), rel=1e-12)
    # per km scales K_P and K_D by 1e-3 alike: zeta falls by sqrt(1000).
    for table in ('decoupled', 'coupled'):
        for a, b in zip(zeta[f'{table}_per_m'], zeta[f'{table}_per_km']):
            assert a / b == pytest.approx(math.sqrt(1000.0), rel=1e-12)
