"""Count the states a controller never answers (``states_skipped`` on /diagnostics).

The state subscriptions are reliable and keep-all, so nothing should be lost
between a player or plant and a controller; this counter makes any loss that
still happens visible instead of silent. A state is skipped when

* its stamp is older than the last answered one (dropped: the plant moved on, or
  a replay restarted), or
* the stamp of an answered state is more than one step after the previous
  answer: each whole step in between was never received or never completed
  (a state whose pairing half never came, superseded by a later stamp).

Each skip also logs a throttled warning. Counting never changes what the
controller computes.
"""
from __future__ import annotations

from orbit_gnc.ros.throttle import ThrottledLog


class StateSkips:
    """``count`` of skipped states; ``step_s`` [s] is the lockstep step (stamp spacing)."""

    def __init__(self, logger, step_s: float):
        self.log = ThrottledLog(logger, 5.0)   # a late real-time controller skips every step
        self.step_ns = int(round(float(step_s) * 1e9))
        self.count = 0

    def old(self, stamp_ns: int, last_ns: int) -> None:
        """A state older than the last answered one arrived: it will not be answered."""
        self._add(1, f'state stamped {stamp_ns * 1e-9:.9g} s is older than the last answered '
                     f'({last_ns * 1e-9:.9g} s): not answered')

    def answered(self, stamp_ns: int, last_ns: int | None) -> None:
        """Stamp ``stamp_ns`` is being answered; ``last_ns`` was the previous answer."""
        if last_ns is None or self.step_ns <= 0:
            return
        gap = stamp_ns - last_ns
        if 2 * gap > 3 * self.step_ns:   # more than 1.5 steps: whole steps were missed
            missed = max(1, round(gap / self.step_ns) - 1)
            self._add(missed, f'{missed} state(s) between {last_ns * 1e-9:.9g} s and '
                              f'{stamp_ns * 1e-9:.9g} s never answered (not received or incomplete)')

    def _add(self, n: int, text: str) -> None:
        self.count += n
        self.log.warn(f'{text}; states_skipped={self.count}')
