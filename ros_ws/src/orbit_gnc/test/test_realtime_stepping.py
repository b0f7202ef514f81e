"""Real-time stepping: a stale controller is named when it goes stale and again while it stays
stale (throttled), so a run that coasts to its end says how far behind its commands ran."""
from orbit_gnc.ros.stepping import RealtimeStepping


class _Logger:
    def __init__(self):
        self.lines = []

    def warn(self, msg, **kw):
        self.lines.append((msg, kw))


def _stepping(wall):
    """``wall[0]`` is the wall clock [s] the stepping's throttle reads."""
    log = _Logger()
    p = {'command_timeout_s': 1.0, 'lost_wait_s': 1.0, 'resend_period_s': 0.5, 'stale_timeout_s': 120.0}
    return RealtimeStepping(['position'], p, log, clock=lambda: wall[0]), log


def test_a_stale_controller_is_named_once_then_throttled_while_it_lags():
    wall = [1000.0]
    st, log = _stepping(wall)
    dt = 60.0
    assert st.offer('position', 0, [0.0, 0.0, 0.0], 0.0) == 'accepted'
    assert st.commands(0.0)['position'] is not None
    assert st.commands(dt)['position'] is not None          # 60 s behind: within 120 s
    assert st.commands(3 * dt)['position'] is None          # 180 s behind: stale, coasting
    assert st.gate.timeouts == 1 and 'position' in st.gate.lost
    first, kw = log.lines[0]
    assert 'stale: its latest answers t = 0 s, 180 s behind t = 180 s' in first and kw == {}
    st.offer('position', int(2 * dt * 1e9), [0.0, 0.0, 0.0], 4 * dt)    # answers t = 120 s: still late
    assert st.commands(5 * dt)['position'] is None
    msg, kw = log.lines[1]
    assert msg.startswith('position command still stale: its latest answers t = 120 s, 180 s behind t = 300 s')
    assert st.commands(6 * dt)['position'] is None          # within 5 s of wall time: not repeated
    assert len(log.lines) == 2
    wall[0] += 5.0                                          # 5 s of wall time later
    assert st.commands(7 * dt)['position'] is None
    assert log.lines[2][0].startswith('position command still stale: its latest answers t = 120 s, 300 s behind')
    assert st.gate.timeouts == 1                            # one loss, however long it lasts
    st.offer('position', int(7 * dt * 1e9), [0.0, 0.0, 0.0], 7 * dt)
    assert st.commands(8 * dt)['position'] is not None and st.gate.recoveries == 1
    assert len(log.lines) == 3
