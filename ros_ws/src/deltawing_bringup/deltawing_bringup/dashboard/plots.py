"""x-y plots drawn as 2-D primitives, for what Rerun's plot views cannot show (their x axis is
time; they have no log axis): spectra on log-log axes, damping versus airspeed, margin versus
dynamic pressure.

An Axes maps data (x, y) onto a box of LOG_BOX drawing units (the box spectra.loglog draws in), y
negated (a 2-D view draws y downwards, so up is more: the frame's top is at -H), each axis linear or log10, values clipped
to the range. It gives the frame and the labelled ticks (matplotlib's MaxNLocator for linear axes,
1-2-5 per decade for log frequency, decades for log values): a plot is <path>/<line> strips plus
<path>/ticks and <path>/frame (Plot.log).
"""
from __future__ import annotations

import numpy as np

from .spectra import LOG_BOX, LOG_TICKS_HZ

WIDE_BOX = (100.0, 40.0)   # the twin's spectra: short, wide views
TICK_OFFSET = 0.07         # tick labels this far outside the frame [fraction of the box]


def span(values, log=False, include=(), pad=0.05, decades=None):
    """A (lo, hi) range that holds the finite values (positive ones if log) and `include`, padded
    by pad of the span (linear) or to whole decades (log; at most `decades` below the top)."""
    v = np.concatenate([np.ravel(np.asarray(x, dtype=np.float64)) for x in (values, include)])
    v = v[np.isfinite(v) & ((v > 0) if log else True)]
    if v.size == 0:
        return (0.1, 1.0) if log else (0.0, 1.0)
    if log:
        top = np.ceil(np.log10(v.max()))
        bottom = np.floor(np.log10(v.min()))
        if decades is not None:
            bottom = max(bottom, top - decades)
        return 10.0 ** bottom, 10.0 ** max(top, bottom + 1)
    lo, hi = float(v.min()), float(v.max())
    d = hi - lo if hi > lo else max(abs(hi), 1.0)
    return lo - pad * d, hi + pad * d


class Axes:
    def __init__(self, x_range, y_range, x_log=False, y_log=False, box=LOG_BOX):
        (x0, x1), (y0, y1) = (map(float, x_range)), (map(float, y_range))
        if not (x1 > x0 and y1 > y0) or (x_log and x0 <= 0) or (y_log and y0 <= 0):
            raise ValueError(f'bad plot range x {x_range} (log {x_log}), y {y_range} (log {y_log})')
        self.x_range, self.y_range, self.x_log, self.y_log = (x0, x1), (y0, y1), x_log, y_log
        self.box = box

    @staticmethod
    def _unit(v, rng, log):
        v = np.asarray(v, dtype=np.float64)
        lo, hi = rng
        if log:
            with np.errstate(divide='ignore', invalid='ignore'):
                v, lo, hi = np.log10(v), np.log10(lo), np.log10(hi)
        return np.clip((v - lo) / (hi - lo), 0.0, 1.0)

    def keep(self, x, y):
        """Points that can be drawn: finite, and positive on a log axis."""
        x, y = np.asarray(x, dtype=np.float64), np.asarray(y, dtype=np.float64)
        ok = np.isfinite(x) & np.isfinite(y)
        if self.x_log:
            ok &= x > 0
        if self.y_log:
            ok &= y > 0
        return ok

    def xy(self, x, y):
        """(n, 2) drawing coordinates of data points (clipped to the box)."""
        W, H = self.box
        return np.column_stack([self._unit(x, self.x_range, self.x_log) * W,
                                -self._unit(y, self.y_range, self.y_log) * H]).astype(np.float32)

    def frame(self):
        W, H = self.box
        return np.array([[0, 0], [W, 0], [W, -H], [0, -H], [0, 0]], dtype=np.float32)

    @staticmethod
    def _tick_values(rng, log, hz):
        lo, hi = rng
        if log and hz:
            t = np.array([t for t in LOG_TICKS_HZ if lo <= t <= hi])
        elif log:
            t = 10.0 ** np.arange(np.ceil(np.log10(lo) - 1e-9), np.floor(np.log10(hi) + 1e-9) + 1)
        else:
            from matplotlib.ticker import MaxNLocator
            t = MaxNLocator(nbins=5).tick_values(lo, hi)
            t = t[(t >= lo - 1e-12 * (hi - lo)) & (t <= hi + 1e-12 * (hi - lo))]
        return t

    def ticks(self, x_unit='', y_unit='', x_hz=False):
        """(positions (k, 2), labels): x ticks on the bottom edge, y ticks on the left edge."""
        xt = self._tick_values(self.x_range, self.x_log, x_hz)
        yt = self._tick_values(self.y_range, self.y_log, False)
        W, H = self.box   # labels sit just outside the frame (a label is drawn centred on its point)
        xs = self.xy(xt, np.full(xt.size, self.y_range[0])) if xt.size else np.zeros((0, 2), np.float32)
        ys = self.xy(np.full(yt.size, self.x_range[0]), yt) if yt.size else np.zeros((0, 2), np.float32)
        xs[:, 1] += TICK_OFFSET * H   # below (y grows downwards on screen)
        ys[:, 0] -= TICK_OFFSET * W
        x_labels = [f'{v:g} Hz' if x_hz else f'{v:g}{x_unit}' for v in xt]
        y_labels = [(f'1e{int(round(np.log10(v)))}' if self.y_log else f'{v:g}') + y_unit for v in yt]
        return np.vstack([xs, ys]), x_labels + y_labels


def log_plot(rec, path, axes: Axes, lines=(), x_unit='', y_unit='', x_hz=False, points=(), segments=(), legend=()):
    """Draw a plot at the recording's current time. lines: [(name, x, y, rgb)] one strip each
    (points that cannot be drawn dropped); points: [(name, x, y, rgb, labels or None)] markers;
    segments: [(name, x0, y0, x1, y1, rgb)] one segment per element (error bars, intervals).
    legend: [(name, rgb)]. Then the frame and the labelled ticks."""
    import rerun as rr

    from .colors import AXES
    for name, x, y, rgb in lines:
        ok = axes.keep(x, y)
        strip = axes.xy(np.asarray(x, float)[ok], np.asarray(y, float)[ok])
        rec.log(f'{path}/{name}', rr.LineStrips2D([strip] if len(strip) >= 2 else [], colors=[rgb]))
    if legend:   # names in their colours, inside the top right corner
        W, H = axes.box
        k = np.arange(len(legend))
        rec.log(f'{path}/legend', rr.Points2D(np.column_stack([np.full(k.size, 0.88 * W), -(0.92 - 0.1 * k) * H]),
                                               colors=[rgb for _, rgb in legend], radii=0.8,
                                               labels=[name for name, _ in legend], show_labels=True))
    for name, x, y, rgb, labels in points:
        ok = axes.keep(x, y)
        xy = axes.xy(np.asarray(x, float)[ok], np.asarray(y, float)[ok])
        rec.log(f'{path}/{name}', rr.Points2D(xy, colors=[rgb], radii=0.8, show_labels=bool(labels),
                                              labels=[lab for lab, k in zip(labels, ok) if k] if labels else None))
    for name, x0, y0, x1, y1, rgb in segments:
        x0, y0, x1, y1 = (np.atleast_1d(np.asarray(v, dtype=np.float64)) for v in (x0, y0, x1, y1))
        ok = axes.keep(x0, y0) & axes.keep(x1, y1)
        a, b = axes.xy(x0[ok], y0[ok]), axes.xy(x1[ok], y1[ok])
        rec.log(f'{path}/{name}', rr.LineStrips2D(np.stack([a, b], axis=1) if ok.any() else [], colors=[rgb]))
    pos, labels = axes.ticks(x_unit, y_unit, x_hz)
    rec.log(f'{path}/ticks', rr.Points2D(pos, labels=labels, radii=0.4, colors=[AXES], show_labels=True))
    rec.log(f'{path}/frame', rr.LineStrips2D([axes.frame()], colors=[AXES]))
