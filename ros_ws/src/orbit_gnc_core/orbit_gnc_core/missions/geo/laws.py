"""The GEO laws behind the :class:`~orbit_gnc_core.ports.Law` port (paper 001, eq 26-29)."""
from __future__ import annotations

from ...ports import LawOutput


class GeoPositionLaw:
    """PD force law (eq 26-27) per ECI axis, commanded in LVLH [N].

    Inputs: ``relative_state`` (LVLH), ``reference_eci`` (the target: the law acts per
    ECI axis) and, with the lever-arm coupling, ``attitude``.
    """

    def __init__(self, sc: dict, values: dict, law=None):
        from ...geo.control import PdForceController
        self.sc, self.values = sc, dict(values)
        self.law = law or PdForceController(values['pd_kp_force_N_per_m'],
                                            values['pd_kd_force_N_s_per_m'], values['thrust_max_N'],
                                            values['coupling'], sc['chaser']['lever_arm_body_m'])
        self.inputs = ('relative_state', 'reference_eci') + (
            ('attitude',) if self.law.needs_attitude else ())

    def command(self, t_s: float, values: dict) -> LawOutput:
        x, ref = values['relative_state'], values['reference_eci']
        q, w = values.get('attitude', (None, None))
        return LawOutput(self.law.command(x[:3], x[3:], ref[:3], ref[3:], q, w).force_lvlh_N)

    def idle(self) -> None:
        pass

    def update(self, values: dict) -> None:
        self.__init__(self.sc, dict(self.values, **values))

    def warm_up(self) -> None:
        pass


class GeoAttitudeLaw:
    """PD torque law (eq 28-29 on 3-2-1 angles to the orbital frame, or quaternion error) [N m].

    Inputs: ``attitude``, ``chaser_eci`` (the orbital frame is the chaser's) and, when
    the orbital-frame rate includes the held thrust (eq 12), the ``thrust_cmd`` command
    (LVLH) with ``reference_eci`` to rotate it. Status ``euler_singular`` near
    theta = +-90 deg (the eq 29 law's singularity; ``law: quaternion`` has none).
    """

    def __init__(self, sc: dict, values: dict, law=None):
        from ...attitude.pd_euler import AttitudePdController
        self.sc, self.values = sc, dict(values)
        self.law = law or AttitudePdController(
            values['kp_torque_Nm_per_rad'], values['kd_torque_Nms_per_rad'], values['torque_max_N_m'],
            values['law'], sc['chaser']['mass_kg'], bool(values['orbital_rate_thrust_term']),
            float(sc['simulation']['euler_warn_deg']))
        thrust = self.law.orbital_rate_thrust_term
        self.inputs = ('attitude', 'chaser_eci') + (('reference_eci', 'thrust_cmd') if thrust else ())

    def command(self, t_s: float, values: dict) -> LawOutput:
        q, w = values['attitude']
        ch, ref = values['chaser_eci'], values.get('reference_eci')
        out = self.law.command(q, w, ch[:3], ch[3:], values.get('thrust_cmd'),
                               None if ref is None else ref[:3], None if ref is None else ref[3:])
        return LawOutput(out.torque_body_N_m, 'euler_singular' if out.euler_singular else 'ok')

    def idle(self) -> None:
        pass

    def update(self, values: dict) -> None:
        self.__init__(self.sc, dict(self.values, **values))

    def warm_up(self) -> None:
        pass
