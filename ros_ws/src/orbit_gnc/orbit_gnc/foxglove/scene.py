"""The 3-D scene of a live view: frames, Earth, reference orbit, chaser trail, thrust, body axes.

Built from the graph's own messages (raw CDR, decoded with ``orbit_gnc.ros.wire``),
one :class:`_Member` per spacecraft (``''`` for a single one, ``sat1`` ... in a
formation, from the topic namespace). Nothing mission-specific: every quantity is
read from the frames the messages name (REP-103 style, ``docs/ros_interfaces.md``).

Frame tree (``foxglove.FrameTransforms`` on ``/foxglove/tf``)::

    eci ── P+hill ── P+chaser ── P+body        P = '' or 'sat1/' ...
       (reference orbit)   (relative position)   (attitude, where published)

``hill`` is the frame the relative state names (``hill`` in LEO, ``lvlh`` in GEO):
origin at the reference, x radial (r/|r|), z orbit normal (r x v / |r x v|),
y = z x x. In a formation each member's frames carry its prefix, and the first
member's relative frame is also published without it, so messages stamped
``hill`` (every member's Odometry) and the layout's Hill view have a frame.

The chaser's position in ``hill``: R^T (r_chaser - r_reference) from the two ECI
states of the same stamp where the graph has ``chaser_eci`` (a plant publishes
it while someone reads it); otherwise the relative state's position. (The first
never depends on a mission's sign convention of the relative state.)
``body``: the attitude's orientation (body in ECI, ROS semantics: v_eci = R(q) v_body)
re-expressed in ``hill``.
"""
from __future__ import annotations

import math

import numpy as np

EARTH_RADIUS_M = 6_378_137.0          # WGS-84 equatorial radius (drawn as a sphere)
MU_EARTH_M3_S2 = 3.986004418e14       # only to draw the reference orbit's ellipse
ORBIT_POINTS = 361
_HISTORY = 64                         # states kept per signal to pair ECI states by stamp


def quat_from_matrix(m: np.ndarray) -> tuple[float, float, float, float]:
    """(x, y, z, w) of a rotation matrix (Shepperd's method; w >= 0)."""
    t = m[0, 0] + m[1, 1] + m[2, 2]
    if t > 0:
        s = 2.0 * math.sqrt(1.0 + t)
        q = ((m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s, 0.25 * s)
    elif m[0, 0] > m[1, 1] and m[0, 0] > m[2, 2]:
        s = 2.0 * math.sqrt(1.0 + m[0, 0] - m[1, 1] - m[2, 2])
        q = (0.25 * s, (m[0, 1] + m[1, 0]) / s, (m[0, 2] + m[2, 0]) / s, (m[2, 1] - m[1, 2]) / s)
    elif m[1, 1] > m[2, 2]:
        s = 2.0 * math.sqrt(1.0 + m[1, 1] - m[0, 0] - m[2, 2])
        q = ((m[0, 1] + m[1, 0]) / s, 0.25 * s, (m[1, 2] + m[2, 1]) / s, (m[0, 2] - m[2, 0]) / s)
    else:
        s = 2.0 * math.sqrt(1.0 + m[2, 2] - m[0, 0] - m[1, 1])
        q = ((m[0, 2] + m[2, 0]) / s, (m[1, 2] + m[2, 1]) / s, 0.25 * s, (m[1, 0] - m[0, 1]) / s)
    if q[3] < 0:
        q = tuple(-c for c in q)
    n = math.sqrt(sum(c * c for c in q))
    return tuple(float(c / n) for c in q)


def matrix_from_quat(q) -> np.ndarray:
    """Rotation matrix R(q) of (x, y, z, w) (Hamilton: v_parent = R v_child)."""
    x, y, z, w = (float(c) for c in q)
    n = math.sqrt(x * x + y * y + z * z + w * w) or 1.0
    x, y, z, w = x / n, y / n, z / n, w / n
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def hill_matrix(r, v) -> np.ndarray:
    """Columns: the Hill axes (x radial, y along-track, z orbit normal) in ECI."""
    r, v = np.asarray(r, float), np.asarray(v, float)
    x = r / np.linalg.norm(r)
    h = np.cross(r, v)
    z = h / np.linalg.norm(h)
    return np.column_stack([x, np.cross(z, x), z])


def x_to(direction) -> tuple[float, float, float, float]:
    """Quaternion (x, y, z, w) turning +x onto ``direction`` (an arrow's orientation)."""
    d = np.asarray(direction, float)
    n = np.linalg.norm(d)
    if n == 0:
        return (0.0, 0.0, 0.0, 1.0)
    d = d / n
    c = float(d[0])
    if c < -1 + 1e-12:
        return (0.0, 0.0, 1.0, 0.0)   # half turn about z
    axis = np.cross([1.0, 0.0, 0.0], d)
    w = 1.0 + c
    q = np.array([axis[0], axis[1], axis[2], w])
    q /= np.linalg.norm(q)
    return tuple(float(v) for v in q)


def orbit_points(r, v, mu: float = MU_EARTH_M3_S2, n: int = ORBIT_POINTS) -> np.ndarray:
    """(n, 3) points of the two-body ellipse through (r, v) [m], one revolution; empty if open."""
    r, v = np.asarray(r, float), np.asarray(v, float)
    h = np.cross(r, v)
    rn = np.linalg.norm(r)
    e_vec = np.cross(v, h) / mu - r / rn
    e = float(np.linalg.norm(e_vec))
    energy = v @ v / 2 - mu / rn
    if energy >= 0 or e >= 1:
        return np.zeros((0, 3))
    p = float(h @ h / mu)
    w = h / np.linalg.norm(h)
    u = e_vec / e if e > 1e-10 else r / rn      # periapsis (or the start, circular)
    q = np.cross(w, u)
    nu = np.linspace(0.0, 2 * np.pi, n)
    radius = p / (1 + e * np.cos(nu))
    return (radius * np.cos(nu))[:, None] * u + (radius * np.sin(nu))[:, None] * q


class _Member:
    """What the scene knows of one spacecraft."""

    def __init__(self, ns: str, trail_points: int):
        self.ns = ns
        self.prefix = f'{ns}/' if ns else ''
        self.frame = 'hill'                 # the relative state's frame name, once seen
        self.refs: dict[int, tuple] = {}    # stamp -> (r, v) ECI
        self.chasers: dict[int, np.ndarray] = {}
        self.has_chaser_eci = False
        self.ref = None                     # (stamp, R_eci_hill, r_ref) of the latest reference
        self.orbit = None                   # (n, 3) the reference orbit, from its first state
        self.rel = None                     # (stamp, position in hill)
        self.trail: list = []
        self._points: list = []             # the trail as foxglove Point3, built once per point
        self._orbit_points = None
        self.trail_stamp = None
        self.trail_points = trail_points
        self.extent = 0.0                   # largest |position| of the trail [m]
        self.thrust = None                  # (stamp, force [N]); peak |F| seen
        self.peak_force = 0.0
        self.attitude = None                # (stamp, q body in ECI)

    # -- inputs --------------------------------------------------------------------
    def on_reference(self, stamp: int, r, v) -> None:
        r, v = np.asarray(r, float), np.asarray(v, float)
        if not (np.all(np.isfinite(r)) and np.all(np.isfinite(v))) or not np.any(r):
            return
        self.refs[stamp] = (r, v)
        _trim(self.refs)
        if self.ref is None or stamp >= self.ref[0]:
            self.ref = (stamp, hill_matrix(r, v), r)
        if self.orbit is None:
            self.orbit = orbit_points(r, v)
        if stamp in self.chasers:
            self._relative(stamp, self.chasers[stamp] - r)

    def on_chaser(self, stamp: int, r) -> None:
        r = np.asarray(r, float)
        if not np.all(np.isfinite(r)):
            return
        self.has_chaser_eci = True
        self.chasers[stamp] = r
        _trim(self.chasers)
        if stamp in self.refs:
            self._relative(stamp, r - self.refs[stamp][0])

    def on_relative(self, stamp: int, frame: str, position) -> None:
        self.frame = frame or self.frame
        if not self.has_chaser_eci:
            self._point(stamp, np.asarray(position, float))

    def _relative(self, stamp: int, d_eci: np.ndarray) -> None:
        _r, v = self.refs[stamp]
        self._point(stamp, hill_matrix(self.refs[stamp][0], v).T @ d_eci)

    def _point(self, stamp: int, p: np.ndarray) -> None:
        if not np.all(np.isfinite(p)):
            return
        if self.rel is not None and stamp < self.rel[0]:
            return                            # an old state resent: already drawn
        if self.rel is None or stamp > self.rel[0]:
            self.trail.append(p)
            if len(self.trail) > self.trail_points:
                self.trail = self.trail[::2]   # keep the whole run, at half the density
                self._points = self._points[::2]
        self.rel = (stamp, p)
        self.extent = max(self.extent, float(np.linalg.norm(p)))

    def trail_points3(self) -> list:
        from foxglove.messages import Point3
        for p in self.trail[len(self._points):]:
            self._points.append(Point3(x=p[0], y=p[1], z=p[2]))
        return self._points

    def orbit_points3(self) -> list:
        from foxglove.messages import Point3
        if self._orbit_points is None and self.orbit is not None:
            self._orbit_points = [Point3(x=p[0], y=p[1], z=p[2]) for p in self.orbit]
        return self._orbit_points or []

    def on_thrust(self, stamp: int, frame: str, force) -> None:
        f = np.asarray(force, float)
        if not np.all(np.isfinite(f)):
            return
        if frame:
            self.frame = frame
        if self.thrust is None or stamp >= self.thrust[0]:
            self.thrust = (stamp, f)
        self.peak_force = max(self.peak_force, float(np.linalg.norm(f)))

    def on_attitude(self, stamp: int, q) -> None:
        if all(math.isfinite(c) for c in q) and any(q):
            if self.attitude is None or stamp >= self.attitude[0]:
                self.attitude = (stamp, tuple(q))


def _trim(d: dict) -> None:
    while len(d) > _HISTORY:
        d.pop(min(d))


class Scene:
    """Frames and scene updates of every spacecraft seen (see module docstring)."""

    def __init__(self, trail_points: int = 20000):
        self.members: dict[str, _Member] = {}
        self.trail_points = trail_points

    def member(self, ns: str) -> _Member:
        m = self.members.get(ns)
        if m is None:
            m = self.members[ns] = _Member(ns, self.trail_points)
        return m

    def feed_for(self, ns: str, signal: str, type_name: str):
        """A callable(raw CDR) for the topic ``<ns>/orbit/<signal>``, or None if not a scene input."""
        from orbit_gnc.ros import wire

        short = type_name.rsplit('/', 1)[-1]
        if short == 'Odometry' and signal in ('reference_eci', 'chaser_eci', 'relative_state',
                                              'attitude'):
            m = self.member(ns)

            def feed(data, _m=m, _s=signal):
                o = wire.decode_odometry(data)
                if _s == 'reference_eci':
                    _m.on_reference(o.stamp_ns, o.position, o.linear)
                elif _s == 'chaser_eci':
                    _m.on_chaser(o.stamp_ns, o.position)
                elif _s == 'relative_state':
                    _m.on_relative(o.stamp_ns, o.frame_id, o.position)
                else:
                    _m.on_attitude(o.stamp_ns, o.orientation_xyzw)
            if signal == 'chaser_eci':
                m.has_chaser_eci = True   # the graph has one: pair ECI states from the start
            return feed
        if short == 'WrenchStamped' and signal == 'thrust_cmd':
            m = self.member(ns)

            def feed(data, _m=m):
                w = wire.decode_wrench(data)
                _m.on_thrust(w.stamp_ns, w.frame_id, w.force)
            return feed
        return None

    # -- outputs -------------------------------------------------------------------
    def _ordered(self) -> list[_Member]:
        return [self.members[k] for k in sorted(self.members)]

    def transforms(self, t_ns: int):
        """foxglove FrameTransforms of every known frame, or None before the first reference."""
        from foxglove.messages import FrameTransform, FrameTransforms, Quaternion, Vector3

        ts = _timestamp(t_ns)
        out = []
        first = True
        for m in self._ordered():
            if m.ref is None:
                continue
            _s, rot, r = m.ref
            q = quat_from_matrix(rot)
            names = [m.prefix + m.frame] + ([m.frame] if m.prefix and first else [])
            first = False
            for name in names:
                out.append(FrameTransform(timestamp=ts, parent_frame_id='eci', child_frame_id=name,
                                          translation=Vector3(x=r[0], y=r[1], z=r[2]),
                                          rotation=Quaternion(x=q[0], y=q[1], z=q[2], w=q[3])))
            if m.rel is not None:
                p = m.rel[1]
                out.append(FrameTransform(timestamp=ts, parent_frame_id=m.prefix + m.frame,
                                          child_frame_id=m.prefix + 'chaser',
                                          translation=Vector3(x=p[0], y=p[1], z=p[2]),
                                          rotation=Quaternion(x=0, y=0, z=0, w=1)))
                if m.attitude is not None:
                    qb = quat_from_matrix(rot.T @ matrix_from_quat(m.attitude[1]))
                    out.append(FrameTransform(timestamp=ts, parent_frame_id=m.prefix + 'chaser',
                                              child_frame_id=m.prefix + 'body',
                                              translation=Vector3(x=0, y=0, z=0),
                                              rotation=Quaternion(x=qb[0], y=qb[1], z=qb[2],
                                                                  w=qb[3])))
        return FrameTransforms(transforms=out) if out else None

    def earth_update(self, t_ns: int):
        """Earth (a sphere in ``eci``) and each reference orbit (a line in ``eci``)."""
        from foxglove.messages import (
            Color, LinePrimitive, Pose, Quaternion, SceneEntity, SceneUpdate,
            SpherePrimitive, TextPrimitive, Vector3,
        )

        ts = _timestamp(t_ns)
        ident = Pose(position=Vector3(x=0, y=0, z=0), orientation=Quaternion(x=0, y=0, z=0, w=1))
        d = 2 * EARTH_RADIUS_M
        entities = [SceneEntity(
            timestamp=ts, frame_id='eci', id='earth', frame_locked=True,
            spheres=[SpherePrimitive(pose=ident, size=Vector3(x=d, y=d, z=d),
                                     color=Color(r=0.16, g=0.38, b=0.75, a=0.85))])]
        for m in self._ordered():
            if m.orbit is not None and len(m.orbit):
                entities.append(SceneEntity(
                    timestamp=ts, frame_id='eci', id=f'{m.prefix}reference_orbit', frame_locked=True,
                    lines=[LinePrimitive(pose=ident, thickness=2.0, scale_invariant=True,
                                         points=m.orbit_points3(),
                                         color=Color(r=0.95, g=0.85, b=0.3, a=1.0))]))
            if m.rel is not None:
                entities.append(SceneEntity(
                    timestamp=ts, frame_id=m.prefix + 'chaser', id=f'{m.prefix}label_eci',
                    frame_locked=True,
                    texts=[TextPrimitive(pose=ident, billboard=True, font_size=14.0,
                                         scale_invariant=True, color=Color(r=1, g=1, b=1, a=1),
                                         text=m.ns or 'chaser')]))
        return SceneUpdate(entities=entities)

    def chaser_update(self, t_ns: int):
        """Per spacecraft: trail (in its Hill frame), marker, thrust arrow, body axes, label."""
        from foxglove.messages import (
            ArrowPrimitive, Color, LinePrimitive, Pose, Quaternion, SceneEntity,
            SceneUpdate, SpherePrimitive, TextPrimitive, Vector3,
        )

        ts = _timestamp(t_ns)
        zero = Vector3(x=0, y=0, z=0)
        ident = Pose(position=zero, orientation=Quaternion(x=0, y=0, z=0, w=1))
        entities = []
        palette = ((0.3, 0.85, 1.0), (1.0, 0.55, 0.3), (0.55, 1.0, 0.45), (0.95, 0.45, 0.95))
        for i, m in enumerate(self._ordered()):
            if m.rel is None:
                continue
            cr, cg, cb = palette[i % len(palette)]
            scale = max(m.extent, 1.0)
            hill, chaser = m.prefix + m.frame, m.prefix + 'chaser'
            entities.append(SceneEntity(
                timestamp=ts, frame_id=hill, id=f'{m.prefix}trail', frame_locked=True,
                lines=[LinePrimitive(pose=ident, thickness=2.0, scale_invariant=True,
                                     points=m.trail_points3(),
                                     color=Color(r=cr, g=cg, b=cb, a=1.0))]))
            size = 0.03 * scale
            rho = float(np.linalg.norm(m.rel[1]))
            text = f'{m.ns + " " if m.ns else ""}|rho| = {rho:.3g} m'
            arrows = []
            if m.thrust is not None:
                f = m.thrust[1]
                fn = float(np.linalg.norm(f))
                text += f', |F| = {fn:.3g} N'
                if fn > 0 and m.peak_force > 0:
                    length = 0.3 * scale * fn / m.peak_force
                    q = x_to(f)
                    arrows.append(ArrowPrimitive(
                        pose=Pose(position=zero, orientation=Quaternion(x=q[0], y=q[1], z=q[2],
                                                                       w=q[3])),
                        shaft_length=0.8 * length, shaft_diameter=0.2 * size,
                        head_length=0.2 * length, head_diameter=0.5 * size,
                        color=Color(r=1.0, g=0.25, b=0.2, a=1.0)))
            entities.append(SceneEntity(
                timestamp=ts, frame_id=chaser, id=f'{m.prefix}chaser', frame_locked=True,
                spheres=[SpherePrimitive(pose=ident, size=Vector3(x=size, y=size, z=size),
                                         color=Color(r=cr, g=cg, b=cb, a=1.0))],
                arrows=arrows,
                texts=[TextPrimitive(pose=Pose(position=Vector3(x=0, y=0, z=1.5 * size),
                                               orientation=Quaternion(x=0, y=0, z=0, w=1)),
                                     billboard=True, font_size=14.0, scale_invariant=True,
                                     color=Color(r=1, g=1, b=1, a=1), text=text)]))
            if m.attitude is not None:
                length = 0.15 * scale
                axes = []
                for q, col in (((0, 0, 0, 1), (1, 0.2, 0.2)),
                               ((0, 0, math.sqrt(0.5), math.sqrt(0.5)), (0.2, 1, 0.2)),
                               ((0, -math.sqrt(0.5), 0, math.sqrt(0.5)), (0.3, 0.4, 1))):
                    axes.append(ArrowPrimitive(
                        pose=Pose(position=zero, orientation=Quaternion(x=q[0], y=q[1], z=q[2],
                                                                       w=q[3])),
                        shaft_length=0.85 * length, shaft_diameter=0.1 * size,
                        head_length=0.15 * length, head_diameter=0.25 * size,
                        color=Color(r=col[0], g=col[1], b=col[2], a=1.0)))
                entities.append(SceneEntity(timestamp=ts, frame_id=m.prefix + 'body',
                                            id=f'{m.prefix}body_axes', frame_locked=True,
                                            arrows=axes))
        return SceneUpdate(entities=entities) if entities else None


def _timestamp(t_ns: int):
    from foxglove.messages import Timestamp
    sec, nsec = divmod(max(int(t_ns), 0), 1_000_000_000)
    return Timestamp(sec=sec, nsec=nsec)
