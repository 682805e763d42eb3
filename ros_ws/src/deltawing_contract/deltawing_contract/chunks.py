"""Chunked streams (GustChunk, WingStateChunk) back into arrays, in one place (no ROS).

A chunk says where it sits in its stream (first_sample_index / first_step_index), so it is placed
there: a lost chunk leaves NaN at its own indices (never shifted, never interpolated), a duplicate
lands on itself. Works on any message objects (rclpy's or rosbags' decoded ones).
"""
from __future__ import annotations

import numpy as np


def place(msgs, first, *fields):
    """(first index, [array per field]) of the chunks at their own indices; NaN where none.

    first(m) -> the chunk's first index; each field(m) -> a 1-D array of the chunk's samples."""
    msgs = list(msgs)
    if not msgs:
        return 0, [np.zeros(0) for _ in fields]
    k0 = min(int(first(m)) for m in msgs)
    n = max(int(first(m)) - k0 + len(fields[0](m)) for m in msgs)
    arrays = [np.full(n, np.nan) for _ in fields]
    for m in msgs:
        k = int(first(m)) - k0
        for a, get in zip(arrays, fields):
            v = np.asarray(get(m), float)
            a[k:k + v.size] = v
    return k0, arrays


def rate_change(msgs, rate, rel_tol=1e-9):
    """Index of the first chunk whose rate differs from the first chunk's, or None."""
    msgs = list(msgs)
    if not msgs:
        return None
    r0 = rate(msgs[0])
    return next((i for i, m in enumerate(msgs) if not abs(rate(m) - r0) <= rel_tol * r0), None)


def gust_arrays(chunks):
    """(first index, angle [rad], instantaneous frequency [Hz]) of GustChunk messages."""
    k0, (angle, freq) = place(chunks, lambda m: m.first_sample_index, lambda m: m.angle_rad,
                              lambda m: m.instantaneous_frequency_hz)
    return k0, angle, freq
