"""Bags recorded before scenarios named their mission still give their scenario."""
import pytest
import yaml


@pytest.mark.parametrize('name, mission', [('leo_mpc', 'leo'), ('geo_approach', 'geo')])
def test_stored_scenario_without_mission_finds_its_one_mission(tmp_path, name, mission):
    from orbit_gnc_core.scenario import load_scenario

    from orbit_gnc.bag.io.bag_scenario import _legacy

    sc = load_scenario(name)
    old = {k: v for k, v in sc.items() if k not in ('mission', 'name')}
    path = tmp_path / f'{name}.yaml'
    path.write_text(yaml.safe_dump(old))
    got = _legacy(path, path.read_text())
    assert got['mission'] == mission
    assert {k: v for k, v in got.items() if k != 'name'} == {k: v for k, v in sc.items() if k != 'name'}


def test_stored_scenario_fitting_no_mission_is_refused(tmp_path):
    from orbit_gnc.bag.io.bag_scenario import _legacy
    from orbit_gnc.bag.io.errors import BagError

    path = tmp_path / 'odd.yaml'
    path.write_text('description: nothing a mission takes\n')
    with pytest.raises(BagError, match='names no mission and fits 0'):
        _legacy(path, path.read_text())
