"""Pair the messages of one lockstep step by stamp (DDS orders samples per topic only).

A controller that needs several topics of step k (state, ephemeris, attitude, thrust)
keeps each half under its stamp until every required key is in, then computes once.
"""
from __future__ import annotations


class StampPairer:
    """Collects ``{key: value}`` per stamp; returns the full entry once all ``keys`` are in.

    Parameters
    ----------
    keys : the keys a step needs
    max_pending : stamps kept at most (a lost half never completes; the oldest is dropped)
    """

    def __init__(self, keys, max_pending: int = 64):
        self.keys = frozenset(keys)
        self.max_pending = max_pending
        self.pending: dict[int, dict] = {}
        self.last_done_ns: int | None = None

    def offer(self, stamp_ns: int, key: str, value) -> dict | None:
        """Add one half; returns the complete entry of ``stamp_ns`` (once) or None."""
        if self.last_done_ns is not None and stamp_ns <= self.last_done_ns:
            return None  # answered already, or an old step
        entry = self.pending.setdefault(stamp_ns, {})
        entry[key] = value
        if self.keys <= entry.keys():
            for old in [k for k in self.pending if k <= stamp_ns]:
                del self.pending[old]
            self.last_done_ns = stamp_ns
            return entry
        if len(self.pending) > self.max_pending:
            del self.pending[min(self.pending)]
        return None
