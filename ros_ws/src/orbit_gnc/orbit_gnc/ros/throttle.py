"""A throttled log line for paths that run every step.

Why not rclpy's ``throttle_duration_sec``: it inspects the caller's frame on
every call, about 1 ms each (py-spy, in a controller that had fallen behind),
so on a per-step path the throttle itself slows the node that is already late.
This one reads the monotonic clock once per call and keeps one timer per
instance: give each distinct warning its own :class:`ThrottledLog`.

Counting never depends on it: the counters on /diagnostics are kept by the
callers, and a suppressed line is only counted here (``suppressed``).
"""
from __future__ import annotations

import math
import time


class ThrottledLog:
    """Pass a warning to ``logger`` at most once every ``period_s`` [s] of wall time.

    Examples
    --------
    >>> class Print:
    ...     def warn(self, text): print(text)
    >>> t = iter([0.0, 1.0, 6.0])
    >>> log = ThrottledLog(Print(), 5.0, clock=lambda: next(t))
    >>> log.warn('a'); log.warn('b'); log.warn('c')
    a
    c
    >>> log.suppressed
    1
    """

    def __init__(self, logger, period_s: float, clock=time.monotonic):
        if not (isinstance(period_s, (int, float)) and 0.0 < period_s < math.inf):
            raise ValueError(f'period_s = {period_s!r}: must be a finite number > 0 [s]')
        self.logger, self.period_s, self._clock = logger, float(period_s), clock
        self._last_s = -math.inf   # clock() when a line was last passed on
        self.suppressed = 0

    def ready(self) -> bool:
        """True (and the timer restarts) when a line may be passed on now."""
        now = self._clock()
        if now - self._last_s < self.period_s:
            self.suppressed += 1
            return False
        self._last_s = now
        return True

    def warn(self, text: str) -> None:
        """Log ``text`` as a warning unless one went out less than ``period_s`` ago."""
        if self.ready():
            self.logger.warn(text)
