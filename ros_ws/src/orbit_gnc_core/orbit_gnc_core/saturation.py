"""The thruster saturation rule of the LEO plant, shared by the plant and the bag analysis.

A plant never trusts a command: a non-finite command (any NaN or inf axis)
becomes zero thrust, and each axis is clipped to its limit. ``LeoPlant``
applies it at every step; ``orbit_gnc.analysis.bag_metrics`` applies it to
the recorded commands (``/orbit/thrust_cmd`` holds what the controller asked,
not what was applied), so both compute their metrics on the same force.
"""
from __future__ import annotations

import numpy as np


def saturate_thrust(u_hill_N, max_force_N) -> np.ndarray:
    """The force a plant applies for command(s) ``u_hill_N`` [N].

    Parameters
    ----------
    u_hill_N : (3,) or (N, 3) array_like
        Commanded force(s), Hill axes [N].
    max_force_N : float or (3,) array_like
        Per-axis thrust limit [N] (>= 0).

    Returns
    -------
    ndarray, the shape of ``u_hill_N``
        Each row clipped per axis to [-max_force_N, max_force_N]; a row with
        any non-finite value is zero.
    """
    u = np.asarray(u_hill_N, dtype=float)
    limit = np.asarray(max_force_N, dtype=float)
    finite = np.isfinite(u).all(axis=-1)
    # min(max()) is np.clip without its ~5 us of Python dispatch (same values).
    out = np.minimum(np.maximum(u, -limit), limit)
    if u.ndim == 1:
        return out if finite else np.zeros(u.shape)
    out[~finite] = 0.0
    return out
