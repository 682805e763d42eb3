"""Running Welch PSD: the spectrum of everything seen so far, updated as samples arrive.

Samples are cut into Hann-windowed segments of nperseg with 50 % overlap as they come; each
complete segment's periodogram (scipy.signal.welch of that one segment: same window, detrending
and density scaling) is added to a running sum. The mean over the segments so far is exactly
scipy.signal.welch of the contiguous record (which also drops an incomplete last segment), at a
cost per update independent of the run's length. Records that are not contiguous (vibrometer
dwells at different times) are pushed with contiguous=False: segments never straddle a gap.
"""
from __future__ import annotations

import numpy as np
from scipy.signal import welch


class RunningWelch:
    def __init__(self, fs_hz: float, nperseg: int, window: str = 'hann'):
        if fs_hz <= 0 or nperseg < 8:
            raise ValueError(f'need fs > 0 and nperseg >= 8, got {fs_hz}, {nperseg}')
        self.fs_hz, self.nperseg, self.window = float(fs_hz), int(nperseg), window
        self.step = self.nperseg // 2
        self._buf = np.zeros(0)
        self._sum = None
        self.n_segments = 0
        self.freqs_hz = None

    def push(self, x, contiguous: bool = True) -> None:
        x = np.asarray(x, dtype=np.float64)
        ok = np.isfinite(x)
        if not ok.all():   # a dropout (NaN) is a gap: segments never straddle it
            edges = np.flatnonzero(np.diff(np.concatenate([[0], ok.astype(np.int8), [0]])))
            for k, (a, b) in enumerate(zip(edges[::2], edges[1::2])):
                self.push(x[a:b], contiguous and k == 0 and a == 0)
            if not ok[-1]:
                self._buf = np.zeros(0)
            return
        self._buf = np.concatenate([self._buf, x]) if contiguous else x.copy()
        while self._buf.size >= self.nperseg:
            f, p = welch(self._buf[:self.nperseg], fs=self.fs_hz, window=self.window, nperseg=self.nperseg,
                         noverlap=0)
            self._sum = p if self._sum is None else self._sum + p
            self.freqs_hz = f
            self.n_segments += 1
            self._buf = self._buf[self.step:]

    def psd(self):
        """(frequencies [Hz], mean PSD [unit^2/Hz]) or None before the first full segment."""
        if self._sum is None:
            return None
        return self.freqs_hz, self._sum / self.n_segments


#: Frequency ticks of the log-frequency spectra [Hz] (1-2-5 per decade) and the plot box they are
#: drawn in (Rerun has no log axis: the spectrum is drawn as a 2-D line in log coordinates).
LOG_TICKS_HZ = (0.1, 0.2, 0.5, 1, 2, 5, 10, 20, 50, 100, 200, 500, 1000)
LOG_BOX = (100.0, 60.0)     # width and height of the drawing [drawing units]


def loglog(f, p, f_min_hz, f_max_hz, decades=8):
    """A PSD on log-log axes for a 2-D view: (line (n, 2), tick positions (k, 2), tick labels).

    x = log10(f) mapped onto [0, LOG_BOX[0]] between f_min_hz and f_max_hz; y = log10(p) mapped
    onto [0, LOG_BOX[1]] over `decades` decades below the maximum, negated (image views draw y
    downwards, so up is more power). Ticks: LOG_TICKS_HZ within the range on the bottom edge
    labelled '1 Hz', '10 Hz', ..., and the decades of p on the left edge labelled '1e-6', ..."""
    f, p = np.asarray(f, float), np.asarray(p, float)
    keep = (f >= f_min_hz) & (f <= f_max_hz) & (p > 0) & np.isfinite(p)
    if keep.sum() < 2 or f_min_hz <= 0 or f_max_hz <= f_min_hz:
        return np.zeros((0, 2)), np.zeros((0, 2)), []
    lx0, lx1 = np.log10(f_min_hz), np.log10(f_max_hz)
    top = np.ceil(np.log10(p[keep].max()))
    bottom = top - decades
    W, H = LOG_BOX

    def xy(lf, lp):
        return np.column_stack([(lf - lx0) / (lx1 - lx0) * W, -(np.clip(lp, bottom, top) - bottom) / decades * H])

    line = xy(np.log10(f[keep]), np.log10(p[keep]))
    ft = [t for t in LOG_TICKS_HZ if f_min_hz <= t <= f_max_hz]
    dec = np.arange(bottom, top + 1)
    ticks = np.vstack([xy(np.log10(ft), np.full(len(ft), bottom)), xy(np.full(dec.size, lx0), dec)])
    labels = [f'{t:g} Hz' for t in ft] + [f'1e{int(d)}' for d in dec]
    return line, ticks, labels
