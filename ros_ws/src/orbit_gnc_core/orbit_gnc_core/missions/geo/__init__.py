"""Mission ``geo``: GEO final approach with coupled translation and attitude (paper 001).

Plant: the batch kernel's physics for one run (:class:`orbit_gnc_core.geo.plant.GeoPlant`:
relative motion in the target's LVLH frame, rigid-body attitude, reaction wheels,
the switchable coupling). Laws: the PD force law (eq 26-27) and the PD torque law
(eq 28-29, or its quaternion-error variant). A *case* (``orbit_gnc_core.geo.case``)
picks the gains table, their unit reading, the coupling, the initial attitude and the
attitude law; its keys are node parameters declared first, since they choose the
defaults of the others.
"""
from __future__ import annotations

from .batch import GeoBatchPort
from .laws import GeoAttitudeLaw, GeoPositionLaw
from .params import case_params, node_case, params_of
from .plant import COMMANDS, SIGNALS, GeoPlantPort


class GeoMission:
    """The ``geo`` mission (see the module docstring)."""

    name = 'geo'
    signals = SIGNALS     # what its plant publishes
    commands = COMMANDS   # what its plant takes
    batch = GeoBatchPort()   # PSO and campaigns: many loops at once, equal to the ports

    @property
    def schema(self):
        from ...scenario_schema import GEO_SCHEMA
        return GEO_SCHEMA

    def check_scenario(self, sc: dict, name: str) -> None:
        from ...scenario_schema import check_geo
        check_geo(sc, name)

    def roles(self, sc: dict) -> tuple[str, ...]:
        return ('position', 'attitude')

    def case_params(self, role: str, sc: dict) -> list:
        return case_params(role, sc)

    def params(self, role: str, sc: dict, case: dict) -> list:
        return params_of(role, sc, node_case(sc, case))

    def timing(self, sc: dict, case: dict) -> tuple[float, float]:
        return float(sc['simulation']['dt_s']), node_case(sc, case)['duration_s']

    def run_overrides(self, sc: dict, overrides: dict, duration_s=None, controller=None) -> dict:
        """Scenario overrides for a run of ``duration_s`` [s] (the ``graph`` case's length)."""
        from ...scenario import deep_merge
        from ...validation import ParameterError
        if controller not in (None, 'pd'):
            raise ParameterError(f'--controller={controller} is invalid for {sc["name"]}: allowed pd '
                                 f'(the GEO approach flies the PD force law, eq 26-27)')
        if duration_s is not None:
            overrides = deep_merge(overrides, {'graph': {'duration_s': float(duration_s)}})
        return overrides

    def build_plant(self, sc: dict, values: dict) -> GeoPlantPort:
        return GeoPlantPort(sc, node_case(sc, values), values)

    def build_law(self, role: str, sc: dict, values: dict):
        if role == 'position':
            return GeoPositionLaw(sc, values)
        return GeoAttitudeLaw(sc, values)

    def metrics(self, sc: dict, result: dict) -> dict:
        from ...geo.metrics import trajectory_metrics
        return trajectory_metrics(sc, result['params'], result['t_s'], result['states'],
                                  result['u_lvlh_N'], result['torque_body_N_m'])


MISSION = GeoMission()
