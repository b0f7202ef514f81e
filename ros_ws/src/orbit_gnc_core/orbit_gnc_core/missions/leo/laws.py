"""The LEO laws behind the :class:`~orbit_gnc_core.ports.Law` port."""
from __future__ import annotations

import numpy as np

from ...control.factory import make_position_controller
from ...ports import LawOutput
from ...scenario import set_dotted
from .params import SCENARIO_KEYS


def scenario_with(sc: dict, values: dict) -> dict:
    """The scenario as the position node's parameters set it."""
    for name, key in SCENARIO_KEYS.items():
        if name in values:
            sc = set_dotted(sc, key, values[name])
    return sc


class LeoPositionLaw:
    """A position controller of the core with its disturbance feed-forward.

    Inputs: ``relative_state`` (Hill, 6-vector) and, for feed-forward with
    ``ephemeris: topic``, ``reference_eci``. With ``ephemeris: own`` (default) the
    reference is propagated on board, bit for bit the plant's
    (:class:`orbit_gnc_core.leo.ephemeris.ReferenceEphemeris`), and :meth:`idle`
    propagates the next step while the plant integrates.
    """

    def __init__(self, sc: dict, values: dict):
        self.sc = sc
        self.values = dict(values)
        self.controller = self._controller()
        self.dist = None
        self.ephemeris = None
        if getattr(self.controller, 'feedforward', False):
            from ...leo.disturbance import DisturbanceModel
            self.dist = DisturbanceModel.from_scenario(sc)
            if self.values.get('ephemeris', 'own') == 'own':
                from ...leo.ephemeris import ReferenceEphemeris
                self.ephemeris = ReferenceEphemeris(sc)
        topic_ref = self.dist is not None and self.ephemeris is None
        self.inputs = ('relative_state',) + (('reference_eci',) if topic_ref else ())

    def _controller(self):
        return make_position_controller(scenario_with(self.sc, self.values),
                                        self.values.get('controller'))

    def disturbance(self, t_s: float, x: np.ndarray, values: dict):
        """The feed-forward disturbance estimate [m/s^2] (None without feed-forward)."""
        if self.dist is None:
            return None
        if self.ephemeris is not None:
            r_ref, v_ref = self.ephemeris.state_at(t_s)
        else:
            ref = values['reference_eci']
            r_ref, v_ref = ref[:3], ref[3:]
        return self.dist.hill_accel(r_ref, v_ref, x)

    def command(self, t_s: float, values: dict) -> LawOutput:
        x = values['relative_state']
        out = self.controller.command(t_s, x, self.disturbance(t_s, x, values))
        return LawOutput(out.u_hill_N, out.status, out.info)

    def idle(self) -> None:
        if self.ephemeris is not None:
            self.ephemeris.prefetch_next()

    def update(self, values: dict) -> None:
        """Weights and limits changed: a new controller (the ephemeris is kept)."""
        new = dict(self.values, **values)
        controller = make_position_controller(scenario_with(self.sc, new), new.get('controller'))
        self.values, self.controller = new, controller

    def warm_up(self) -> None:
        """One command on a twin: numba's cache load and OSQP's first solve happen now,
        not on step 0 of the run (the law's own warm start is untouched)."""
        twin = LeoPositionLaw(self.sc, self.values)
        init = self.sc['initial_state_hill']
        x = np.concatenate((init['position_m'], init['velocity_m_s'])).astype(float)
        a = None
        if twin.dist is not None:
            from ...leo.ephemeris import ReferenceEphemeris
            eph = ReferenceEphemeris(self.sc)
            a = twin.dist.hill_accel(*eph.state_at(0.0), x)
            eph.prefetch_next()
        twin.controller.command(0.0, x, a)


class LeoAttitudeLaw:
    """Quaternion-error PD attitude hold (:mod:`orbit_gnc_core.attitude.quaternion_pd`)."""

    inputs = ('attitude',)

    def __init__(self, values: dict):
        from ...attitude.quaternion_pd import QuaternionPdController
        self.values = dict(values)
        self.law = QuaternionPdController(values['kp_N_m'], values['kd_N_m_s'],
                                          values['torque_max_N_m'], values['q_cmd'])

    def command(self, t_s: float, values: dict) -> LawOutput:
        q, omega = values['attitude']
        return LawOutput(self.law.command(q, omega))

    def idle(self) -> None:
        pass

    def update(self, values: dict) -> None:
        self.__init__(dict(self.values, **values))

    def warm_up(self) -> None:
        pass


class ControllerLaw:
    """A given controller object as a position law, fed the plant's reference for its
    feed-forward: what :func:`orbit_gnc_core.leo.simulation.run_closed_loop` (experiments,
    sweeps) steps through the ports."""

    inputs = ('relative_state', 'reference_eci')

    def __init__(self, sc: dict, controller):
        from ...leo.disturbance import DisturbanceModel
        self.controller = controller
        self.dist = DisturbanceModel.from_scenario(sc)

    def command(self, t_s: float, values: dict) -> LawOutput:
        x, ref = values['relative_state'], values['reference_eci']
        out = self.controller.command(t_s, x, self.dist.hill_accel(ref[:3], ref[3:], x))
        return LawOutput(out.u_hill_N, out.status, out.info)

    def idle(self) -> None:
        pass

    def update(self, values: dict) -> None:
        raise ValueError('a given controller object has no parameters to update')

    def warm_up(self) -> None:
        pass
