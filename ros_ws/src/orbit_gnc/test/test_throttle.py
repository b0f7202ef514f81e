"""ThrottledLog: at most one line per period, every suppressed line counted; callers' counters exact."""
import pathlib

import pytest

from orbit_gnc.nodes.skips import StateSkips
from orbit_gnc.ros.throttle import ThrottledLog


class Lines:
    def __init__(self):
        self.lines = []

    def warn(self, text):
        self.lines.append(text)


class Clock:
    def __init__(self):
        self.now_s = 100.0

    def __call__(self):
        return self.now_s


def test_one_line_per_period_and_the_rest_counted():
    out, clock = Lines(), Clock()
    log = ThrottledLog(out, 5.0, clock=clock)
    for i in range(12):          # one call per second of wall time
        log.warn(f'line {i}')
        clock.now_s += 1.0
    assert out.lines == ['line 0', 'line 5', 'line 10']
    assert log.suppressed == 9


def test_the_first_line_always_goes_out():
    out = Lines()
    ThrottledLog(out, 3600.0).warn('first')
    assert out.lines == ['first']


@pytest.mark.parametrize('period_s', [0.0, -1.0, float('inf'), float('nan'), '5'])
def test_a_bad_period_is_refused_naming_the_value(period_s):
    with pytest.raises(ValueError, match='period_s'):
        ThrottledLog(Lines(), period_s)


def test_skips_count_every_state_while_the_warning_is_throttled():
    out = Lines()
    skips = StateSkips(out, 1.0)
    for k in range(50):          # 50 stale states within the same wall-clock second
        skips.old(k * 10**9, 10**12)
    assert skips.count == 50
    assert len(out.lines) == 1 and out.lines[0].endswith('states_skipped=1')


def test_no_node_uses_rclpys_frame_inspecting_throttle():
    # why: its throttle costs ~1 ms a call on paths that run every step (orbit_gnc/ros/throttle.py)
    pkg = pathlib.Path(__file__).resolve().parents[1] / 'orbit_gnc'
    users = [str(p.relative_to(pkg)) for p in pkg.rglob('*.py')
             if 'throttle_duration_sec=' in p.read_text()]
    assert users == []
