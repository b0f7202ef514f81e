"""Validation of incoming actuator commands (a plant never trusts a command).

A command is rejected, and counted under its reason, when its bytes do not
parse (malformed), it comes while a writer of another node is matched on the topic
(unauthorized, decided by ``orbit_gnc.ros.authority``), it holds NaN or Inf, names the wrong frame, or is stale
(stamped before the step it would act on). Saturation is not done here: the core plant clips what it applies.
"""
from __future__ import annotations

import math
from collections import Counter

import numpy as np

REASONS = ('malformed', 'nan', 'inf', 'wrong_frame', 'stale', 'future', 'unauthorized')


class CommandChecker:
    """Checks WrenchStamped commands (``orbit_gnc.ros.wire.WrenchSample``) and counts rejections.

    Parameters
    ----------
    frame_id : the frame the command must be expressed in ('hill', 'body')
    field : 'force' or 'torque', the part of the wrench that carries the command
    """

    def __init__(self, frame_id: str, field: str):
        self.frame_id = frame_id
        self.field = field
        self.rejected = Counter({r: 0 for r in REASONS})
        self.accepted = 0

    def check(self, sample) -> tuple[int, np.ndarray | None, str | None]:
        """Return (stamp_ns, vector or None, reason or None); stale is decided by the caller."""
        vals = getattr(sample, self.field)
        stamp_ns = sample.stamp_ns
        reason = None
        x, y, z = vals
        if not (math.isfinite(x) and math.isfinite(y) and math.isfinite(z)):
            reason = 'nan' if (math.isnan(x) or math.isnan(y) or math.isnan(z)) else 'inf'
        elif sample.frame_id != self.frame_id:
            reason = 'wrong_frame'
        if reason is not None:
            self.rejected[reason] += 1
            return stamp_ns, None, reason
        return stamp_ns, np.array(vals), None

    def reject(self, reason: str) -> None:
        self.rejected[reason] += 1

    def counts(self) -> dict:
        return {'accepted': self.accepted, **{f'rejected_{k}': v for k, v in self.rejected.items()}}
