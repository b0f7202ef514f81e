"""The LEO plant behind the :class:`~orbit_gnc_core.ports.Plant` port."""
from __future__ import annotations

import copy
from dataclasses import replace

import numpy as np

from ...leo.plant import LeoPlant
from ...ports import POSITION, Signal

SIGNALS = (
    Signal('relative_state', 'pv', 'hill', 'chaser',
           'chaser relative to the reference, Hill axes (x radial, y along-track, z normal)', True),
    Signal('reference_eci', 'pv', 'eci', 'reference', 'reference orbit, ECI (feed-forward input)', True),
    Signal('chaser_eci', 'pv', 'eci', 'chaser', 'chaser orbit, ECI', False),
    Signal('disturbance_accel', 'accel', 'hill', '',
           'modelled differential perturbation (J2, drag), Hill axes [m/s^2]', False),
)
COMMANDS = (replace(POSITION, frame='hill'),)


class LeoPlantPort:
    """:class:`LeoPlant` with named signals; thrust in Hill axes [N]."""

    signals = SIGNALS
    commands = COMMANDS

    def __init__(self, sc: dict, values: dict):
        self.plant = LeoPlant.from_scenario(sc)
        self.plant.max_force_N = np.array(values['max_force_N'])
        self._x = self.plant.relative_state_hill()   # cached: read and logged once per step

    @property
    def t_s(self) -> float:
        return self.plant.t_s

    def read(self, name: str):
        p = self.plant
        if name == 'relative_state':
            return self._x
        if name == 'disturbance_accel':
            return p.disturbance_hill()
        r, v = p.reference_eci() if name == 'reference_eci' else p.chaser_eci()
        return np.concatenate((r, v))

    def warm_up(self, dt_s: float) -> None:
        """One step on a copy: the propagator compiles (numba) before the first real step."""
        copy.deepcopy(self.plant).step(np.zeros(3), dt_s)

    def prepare_step(self, dt_s: float) -> None:
        self.plant.prepare_step(dt_s)   # the reference half, while the controllers compute

    def step(self, commands: dict, dt_s: float) -> dict:
        u = commands.get('position')
        applied = self.plant.step(np.zeros(3) if u is None else u, dt_s)
        self._x = self.plant.relative_state_hill()
        return {'position': applied}

    def saturate(self, role: str, value) -> np.ndarray:
        return self.plant.saturate(value)

    def failure(self) -> str | None:
        return self.plant.failure()

    def set_param(self, name: str, value) -> None:
        if name == 'max_force_N':
            self.plant.max_force_N = np.array(value)

    def applied_summary(self) -> np.ndarray:
        return self.plant.last_applied_N

    def log_blocks(self) -> list[tuple[str, int]]:
        return [('x_hill', 6), ('u_hill_N', 3)]

    def log_row(self, applied: dict | None) -> tuple:
        u = (float('nan'),) * 3 if applied is None else applied['position'].tolist()
        return (self._x.tolist(), u)

    def per_step_blocks(self) -> list[str]:
        return ['u_hill_N']

    def result_extras(self) -> dict:
        return {}
