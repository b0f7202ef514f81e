"""The GEO plant behind the :class:`~orbit_gnc_core.ports.Plant` port."""
from __future__ import annotations

import copy
from dataclasses import replace

import numpy as np

from ...geo.plant import GeoPlant
from ...ports import ATTITUDE, POSITION, Signal

SIGNALS = (
    Signal('relative_state', 'pv', 'lvlh', 'chaser',
           'chaser relative to the target, in the target LVLH frame', True),
    Signal('reference_eci', 'pv', 'eci', 'reference', "the target's orbit, ECI", True),
    Signal('attitude', 'attitude', 'eci', 'body', 'chaser attitude: q body from ECI, body rate', True),
    Signal('chaser_eci', 'pv', 'eci', 'chaser', "the chaser's orbit, ECI (its orbital frame)", True),
    Signal('disturbance_accel', 'accel', 'lvlh', '', 'modelled disturbance (none: two-body)', False),
)
COMMANDS = (replace(POSITION, frame='lvlh'), ATTITUDE)
NAN3 = (float('nan'),) * 3


class GeoPlantPort:
    """:class:`GeoPlant` of one case with named signals; force LVLH [N], torque body [N m]."""

    signals = SIGNALS
    commands = COMMANDS

    def __init__(self, sc: dict, case: dict, values: dict):
        self.plant = GeoPlant.from_scenario(sc, case)
        self.plant.max_force_N = np.array(values['max_force_N'])
        self.plant.max_torque_N_m = np.array(values['max_torque_N_m'])
        self._x = self.plant.relative_state_lvlh()

    @classmethod
    def from_rows(cls, y0, params, mu_m3_s2: float) -> 'GeoPlantPort':
        """The plant of one batch-kernel case (state row, parameter row with its limits)."""
        from ...geo import layout as L
        port = cls.__new__(cls)
        p = np.asarray(params, float)
        port.plant = GeoPlant(y0, p, mu_m3_s2, float(p[L.P_THRUST_MAX]), float(p[L.P_TORQUE_MAX]))
        port._x = port.plant.relative_state_lvlh()
        return port

    @property
    def t_s(self) -> float:
        return self.plant.t_s

    def read(self, name: str):
        p = self.plant
        if name == 'relative_state':
            return self._x
        if name == 'attitude':
            return p.quaternion_xyzw(), p.omega_body_rad_s()
        if name == 'disturbance_accel':
            return p.disturbance_lvlh()
        r, v = p.target_eci() if name == 'reference_eci' else p.chaser_eci()
        return np.concatenate((r, v))

    def warm_up(self, dt_s: float) -> None:
        copy.deepcopy(self.plant).step(np.zeros(3), np.zeros(3), dt_s)

    def prepare_step(self, dt_s: float) -> None:
        pass

    def step(self, commands: dict, dt_s: float) -> dict:
        f, tq = commands.get('position'), commands.get('attitude')
        f, tq = self.plant.step(np.zeros(3) if f is None else f,
                                np.zeros(3) if tq is None else tq, dt_s)
        self._x = self.plant.relative_state_lvlh()
        return {'position': f, 'attitude': tq}

    def failure(self) -> str | None:
        return self.plant.failure()

    def set_param(self, name: str, value) -> None:
        if name in ('max_force_N', 'max_torque_N_m'):
            setattr(self.plant, name, np.array(value))

    def applied_summary(self) -> np.ndarray:
        return self.plant.last_applied_N

    def log_blocks(self) -> list[tuple[str, int]]:
        return [('x_lvlh', 6), ('u_lvlh_N', 3), ('torque_body_N_m', 3),
                ('states', self.plant.state().size)]

    def log_row(self, applied: dict | None) -> tuple:
        if applied is None:
            f, tq = NAN3, NAN3
        else:
            f, tq = applied['position'].tolist(), applied['attitude'].tolist()
        return (self._x.tolist(), f, tq, self.plant.state().tolist())

    def per_step_blocks(self) -> list[str]:
        return ['u_lvlh_N', 'torque_body_N_m']

    def result_extras(self) -> dict:
        return {'params': self.plant.p.tolist()}   # the kernel parameter row, for the metrics
