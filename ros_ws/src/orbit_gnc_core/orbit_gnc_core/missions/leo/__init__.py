"""Mission ``leo``: LEO orbit correction (paper 000) behind the mission ports.

Plant: two-body + J2 + drag chaser and reference (:class:`orbit_gnc_core.leo.plant.LeoPlant`),
relative state in the Hill frame. Laws: the position controllers of
:mod:`orbit_gnc_core.control` (MPC, LQR, PD) with disturbance feed-forward, and a
quaternion-error attitude hold for an external attitude source (the LEO plant has
no attitude model, so it publishes no attitude).
"""
from __future__ import annotations

from .laws import LeoAttitudeLaw, LeoPositionLaw
from .params import attitude_params, plant_params, position_params
from ...ports import ATTITUDE, Signal
from .plant import COMMANDS, SIGNALS, LeoPlantPort

# The attitude law holds an attitude measured elsewhere (an external source, e.g. a star
# tracker topic): the LEO plant has no attitude model and publishes none.
EXTERNAL_ATTITUDE = Signal('attitude', 'attitude', 'eci', 'body',
                           'attitude from an external source: q body from ECI, body rate', True)


class LeoMission:
    """The ``leo`` mission (see the module docstring)."""

    name = 'leo'
    signals = SIGNALS + (EXTERNAL_ATTITUDE,)   # what its laws may read
    commands = COMMANDS + (ATTITUDE,)           # what its laws may send (the plant takes thrust)
    batch = None   # sweeps and experiments loop the per-step ports (loop.control_step)

    @property
    def schema(self):
        from ...scenario_schema import LEO_SCHEMA
        return LEO_SCHEMA

    def check_scenario(self, sc: dict, name: str) -> None:
        from ...scenario_schema import check_leo
        check_leo(sc, name)

    def roles(self, sc: dict) -> tuple[str, ...]:
        return ('position',)

    def case_params(self, role: str, sc: dict) -> list:
        return []

    def params(self, role: str, sc: dict, case: dict) -> list:
        return {'plant': plant_params, 'position': position_params,
                'attitude': attitude_params}[role](sc)

    def timing(self, sc: dict, case: dict) -> tuple[float, float]:
        sim = sc['simulation']
        return float(sim['control_dt_s']), float(sim['duration_s'])

    def run_overrides(self, sc: dict, overrides: dict, duration_s=None, controller=None) -> dict:
        """Scenario overrides for a run of ``duration_s`` [s] with position law ``controller``."""
        from ...scenario import deep_merge
        if duration_s is not None:
            overrides = deep_merge(overrides, {'simulation': {'duration_s': float(duration_s)}})
        if controller is not None:
            overrides = deep_merge(overrides, {'controller': {'kind': controller}})
        return overrides

    def build_plant(self, sc: dict, values: dict) -> LeoPlantPort:
        return LeoPlantPort(sc, values)

    def build_law(self, role: str, sc: dict, values: dict):
        if role == 'position':
            return LeoPositionLaw(sc, values)
        return LeoAttitudeLaw(values)

    def metrics(self, sc: dict, result: dict) -> dict:
        from .metrics import run_metrics
        return run_metrics(sc, result)


MISSION = LeoMission()
