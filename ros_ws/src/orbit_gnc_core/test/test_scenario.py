import pytest

from orbit_gnc_core.scenario import available_scenarios, load_scenario, set_dotted


def test_shipped_scenarios_load_and_inherit():
    assert {'leo', 'leo_mpc', 'leo_lqr'} <= set(available_scenarios())
    lqr = load_scenario('leo_lqr')
    assert lqr['controller']['kind'] == 'lqr' and lqr['spacecraft']['mass_kg'] == 100.0
    assert lqr['name'] == 'leo_lqr'


def test_unknown_scenario_names_the_choices():
    with pytest.raises(FileNotFoundError, match="allowed names"):
        load_scenario('leo_nope')


def test_set_dotted_does_not_modify_input():
    sc = load_scenario('leo_mpc')
    out = set_dotted(sc, 'controller.mpc.np', 40)
    assert out['controller']['mpc']['np'] == 40 and sc['controller']['mpc']['np'] == 10
