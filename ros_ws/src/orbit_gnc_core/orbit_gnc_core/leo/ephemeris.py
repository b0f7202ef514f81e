"""The reference orbit as the controller knows it on board: its own propagation.

A controller that needs the reference ephemeris (eq 18 feed-forward) can
propagate it from the scenario's elements with the plant's own compiled RK4,
in the same control-step chunks. The reference row of the pair integrator
never depends on the chaser, so this gives the plant's reference bit for bit,
and the graph needs one message per step instead of two.
"""
from __future__ import annotations

import numpy as np

from ..validation import require_positive
from .fast_propagator import (PAIR_REFERENCE_ROWS, REF_RX, REF_VX, pack_force_model,
                              rk4_reference_stages)

REF_R = slice(REF_RX, REF_RX + 3)   # the reference's position [m] in the pair state
REF_V = slice(REF_VX, REF_VX + 3)   # and its velocity [m/s]
from .force_model import LeoForceModel
from .plant import reference_state_from_scenario


class ReferenceEphemeris:
    """Reference ECI state at the control instants t_k = k dt.

    Parameters
    ----------
    sc : scenario dict (orbit elements, force model, simulation.control_dt_s and plant_step_s)
    """

    def __init__(self, sc: dict):
        fm = LeoForceModel.from_scenario(sc)
        self._packed = pack_force_model(fm)
        r, v = reference_state_from_scenario(sc, fm.earth.mu_m3_s2, fm.earth.r_eq_m)
        self._y0 = np.concatenate((r, v, r, v))
        self.dt_s = require_positive('simulation.control_dt_s', sc['simulation']['control_dt_s'])
        self.plant_step_s = require_positive('simulation.plant_step_s', sc['simulation'].get('plant_step_s', 1.0))
        self._reset()

    def _reset(self):
        self._y = self._y0.copy()
        self._k = 0
        self._prev = None   # (k, y) one step behind: what a prefetch has moved past

    def _advance(self) -> None:
        self._prev = (self._k, self._y)
        y = self._y.copy()
        _, y[PAIR_REFERENCE_ROWS] = rk4_reference_stages(self._y, self.dt_s, self.plant_step_s, *self._packed)
        self._y = y
        self._k += 1

    def state_at(self, t_s: float) -> tuple[np.ndarray, np.ndarray]:
        """Reference (r [m], v [m/s]) at ``t_s``, a multiple of the control step [s]."""
        k = int(round(t_s / self.dt_s))
        if abs(k * self.dt_s - t_s) > 1e-6 * self.dt_s or k < 0:
            raise ValueError(f't_s={t_s!r} is invalid: must be a non-negative multiple of control_dt_s={self.dt_s}')
        if self._prev is not None and k == self._prev[0]:
            y = self._prev[1]
            return y[REF_R].copy(), y[REF_V].copy()
        if k < self._k:
            self._reset()   # a restarted plant: propagate again from the epoch
        while self._k < k:
            self._advance()
        return self._y[REF_R].copy(), self._y[REF_V].copy()

    def prefetch_next(self) -> None:
        """Propagate one control step ahead now, so the next ``state_at`` is a lookup.

        A controller calls it after publishing its command, while the plant
        integrates; the state it last asked for stays available.
        """
        self._advance()
