"""Anti-alias low-pass at the plant rate, then sampling on the instrument's own clock.

Why: the plant runs at dt = dx / U (787 Hz at 20 m/s, 1732 Hz at 44 m/s; physics brief s.3),
the vibrometer samples at 256 Hz (rig brief). Like the instrument's acquisition front end, the
signal is low-pass filtered before it is sampled, so plate motion above the 128 Hz Nyquist
frequency does not fold into the band.

Filter: a Cauer (elliptic) IIR low-pass designed with scipy.signal.ellipord/ellip as second-order
sections at the plant rate: pass band 0 .. bandwidth (default 100 Hz = 256 Hz / 2.56, the usual
ratio of vibrometer and FFT-analyser software) with at most `ripple_db` ripple, stop band from the
instrument's Nyquist frequency (128 Hz) with at least `attenuation_db`. The state is carried from
chunk to chunk (scipy.signal.sosfilt with zi) and starts at rest: the input is taken as zero before
the first plant step, which is true for a plant started at rest.

Sampling: sample n of the instrument is at exactly n / sample_rate_hz. Its value is the 4-point
Lagrange (cubic) interpolation of the filtered plant-rate signal at the two plant steps either
side (the plant rate need not be a multiple of 256 Hz). For a tone at f the interpolation error is
at most (2 pi f dt)^4 * 0.5625 / 24 (Lagrange remainder): 1e-6 at 10 Hz, 1.5e-5 at 20 Hz, 1% at
100 Hz for the 787 Hz plant (20 m/s); (1732 / 787)^4 = 23 times less at 44 m/s.
Node times are computed from integer step indices per constant-dt segment, so the result does not
depend on how the input is split into chunks.
"""
from __future__ import annotations

import math
from typing import Optional, Tuple

import numpy as np
from scipy import signal


def design_lowpass(plant_rate_hz: float, bandwidth_hz: float, stopband_hz: float,
                   ripple_db: float, attenuation_db: float,
                   order: Optional[int] = None) -> np.ndarray:
    """Elliptic low-pass as SOS at plant_rate_hz; order from ellipord unless given."""
    nyq = 0.5 * plant_rate_hz
    if not 0 < bandwidth_hz < stopband_hz:
        raise ValueError(f"bandwidth {bandwidth_hz} Hz must be > 0 and below the stop-band edge "
                         f"{stopband_hz} Hz (the instrument's Nyquist frequency)")
    if stopband_hz >= nyq:
        raise ValueError(f"plant rate {plant_rate_hz:.4g} Hz is too low for the anti-alias filter: "
                         f"its Nyquist frequency {nyq:.4g} Hz must exceed the stop-band edge "
                         f"{stopband_hz} Hz")
    if order is None:
        order = filter_order(plant_rate_hz, bandwidth_hz, stopband_hz, ripple_db, attenuation_db)
    return signal.ellip(order, ripple_db, attenuation_db, bandwidth_hz, btype='low',
                        output='sos', fs=plant_rate_hz)


def filter_order(plant_rate_hz: float, bandwidth_hz: float, stopband_hz: float,
                 ripple_db: float, attenuation_db: float) -> int:
    """Lowest elliptic order meeting the specification (scipy.signal.ellipord)."""
    order, _ = signal.ellipord(bandwidth_hz, stopband_hz, ripple_db, attenuation_db,
                               fs=plant_rate_hz)
    return int(order)


def response_db(sos: np.ndarray, plant_rate_hz: float, freqs_hz) -> np.ndarray:
    """Gain of the filter [dB] at the given frequencies (negative = attenuation)."""
    _, h = signal.sosfreqz(sos, worN=np.atleast_1d(np.asarray(freqs_hz, float)), fs=plant_rate_hz)
    return 20.0 * np.log10(np.maximum(np.abs(h), 1e-300))


def _lagrange4(t_nodes: np.ndarray, y_nodes: np.ndarray, tau: np.ndarray) -> np.ndarray:
    """Cubic Lagrange interpolation: t_nodes (m, 4), y_nodes (m, 4, ch), tau (m,) -> (m, ch)."""
    out = np.zeros((tau.size, y_nodes.shape[2]))
    for i in range(4):
        w = np.ones(tau.size)
        for j in range(4):
            if j != i:
                w *= (tau - t_nodes[:, j]) / (t_nodes[:, i] - t_nodes[:, j])
        out += w[:, None] * y_nodes[:, i, :]
    return out



def _checked_steps(x, n_channels: int, dt_s: float, first_step_index: int, next_step) -> np.ndarray:
    """x as (n_steps, n_channels) floats; ValueError for a wrong shape, a bad dt or a gap before it."""
    x = np.asarray(x, dtype=float)
    if x.ndim != 2 or x.shape[1] != n_channels:
        raise ValueError(f"expected input of shape (n_steps, {n_channels}), got {x.shape}")
    if not (dt_s > 0 and math.isfinite(dt_s)):
        raise ValueError(f"plant dt must be positive and finite, got {dt_s}")
    if next_step is not None and first_step_index != next_step:
        raise ValueError(f"plant input is not contiguous: expected step {next_step}, "
                         f"got {first_step_index} (use reset() after a gap)")
    return x

class AntiAliasSampler:
    """Stream of plant-rate channels in, instrument-clock samples out (filtered, interpolated)."""

    def __init__(self, n_channels: int, sample_rate_hz: float = 256.0, bandwidth_hz: float = 100.0,
                 ripple_db: float = 0.001, attenuation_db: float = 80.0):
        if n_channels < 1:
            raise ValueError(f"need at least one channel, got {n_channels}")
        if sample_rate_hz <= 0:
            raise ValueError(f"sample rate must be positive, got {sample_rate_hz}")
        self.n_channels = int(n_channels)
        self.sample_rate_hz = float(sample_rate_hz)
        self.bandwidth_hz = float(bandwidth_hz)
        self.stopband_hz = 0.5 * self.sample_rate_hz
        self.ripple_db = float(ripple_db)
        self.attenuation_db = float(attenuation_db)
        self.sos: Optional[np.ndarray] = None
        self.order: Optional[int] = None
        self.plant_rate_hz: Optional[float] = None
        self._zi: Optional[np.ndarray] = None
        self._seg: Optional[Tuple[int, float, float]] = None   # (step n0, time t0, dt)
        self._next_step: Optional[int] = None
        self._tail_t = np.zeros(0)
        self._tail_y = np.zeros((0, self.n_channels))
        self.next_sample = 0   # next instrument sample index to emit

    def _set_rate(self, dt_s: float) -> None:
        """(Re)design the filter for a plant step dt_s; the order is fixed by the first design
        so the filter state carries over a change of airspeed (a small transient, documented)."""
        rate = 1.0 / dt_s
        sos = design_lowpass(rate, self.bandwidth_hz, self.stopband_hz, self.ripple_db,
                             self.attenuation_db, self.order)
        if self._zi is None:
            self.order = filter_order(rate, self.bandwidth_hz, self.stopband_hz, self.ripple_db,
                                      self.attenuation_db)
            self._zi = np.zeros((sos.shape[0], 2, self.n_channels))
        self.sos, self.plant_rate_hz = sos, rate

    def push(self, first_step_index: int, t_first_s: float, dt_s: float,
             x: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
        """Feed plant steps first_step_index .. + len(x) - 1 (x: (n_steps, n_channels)); returns
        (instrument sample indices (m,), values (m, n_channels)) that became computable."""
        x = _checked_steps(x, self.n_channels, dt_s, first_step_index, self._next_step)
        first = self._seg is None
        if first or abs(dt_s - self._seg[2]) > 1e-12 * self._seg[2]:
            if first:
                self._set_rate(dt_s)
                # plant at rest before its first step: one zero node one step earlier
                self._tail_t = np.array([t_first_s - dt_s])
                self._tail_y = np.zeros((1, self.n_channels))
                self.next_sample = max(self.next_sample,
                                       math.ceil(t_first_s * self.sample_rate_hz - 1e-9))
            else:
                self._set_rate(dt_s)
            self._seg = (int(first_step_index), float(t_first_s), float(dt_s))
        self._next_step = int(first_step_index) + x.shape[0]
        if x.shape[0] == 0:
            return np.zeros(0, dtype=np.int64), np.zeros((0, self.n_channels))
        y, self._zi = signal.sosfilt(self.sos, x, axis=0, zi=self._zi)
        n0, t0, dt = self._seg
        t_new = t0 + (np.arange(first_step_index, self._next_step) - n0) * dt
        t_all = np.concatenate([self._tail_t, t_new])
        y_all = np.concatenate([self._tail_y, y])
        fs = self.sample_rate_hz
        # instrument samples whose stencil (j-1 .. j+2) is inside t_all
        last = math.floor(t_all[-2] * fs) if t_all.size >= 2 else -1
        while last >= 0 and last / fs >= t_all[-2]:
            last -= 1
        idx = np.arange(self.next_sample, last + 1, dtype=np.int64)
        if idx.size:
            tau = idx / fs
            j = np.searchsorted(t_all, tau, side='right') - 1
            ok = j >= 1
            idx, tau, j = idx[ok], tau[ok], j[ok]
        if idx.size:
            stencil = j[:, None] + np.arange(-1, 3)[None, :]
            vals = _lagrange4(t_all[stencil], y_all[stencil], tau)
            self.next_sample = int(idx[-1]) + 1
        else:
            vals = np.zeros((0, self.n_channels))
        keep = min(3, t_all.size)
        self._tail_t, self._tail_y = t_all[-keep:], y_all[-keep:]
        return idx, vals

    def reset(self, next_sample: int = 0) -> None:
        """Forget the filter state and the stream position (after a gap in the plant input)."""
        if self._zi is not None:
            self._zi = np.zeros_like(self._zi)
        self._seg, self._next_step = None, None
        self._tail_t, self._tail_y = np.zeros(0), np.zeros((0, self.n_channels))
        self.next_sample = int(next_sample)


# --- the DAQ-rate chain: a laser vibrometer recorded by a tunnel DAQ (docs/twin.md) ---------------

def daq_bandwidth_hz(bandwidth_hz: float, record_rate_hz: float) -> float:
    """Pass-band edge of the DAQ-rate anti-alias filter that makes LDV records at record_rate_hz:
    vibrometer.yaml's bandwidth, capped at 0.45 x the record rate (its stop band starts at the
    record Nyquist frequency, 0.5 x). The one rule of the ingest (tunnel/ldv.py), the model
    vibrometer of the twin (follow.RecordPredictor with a DAQ rate) and rig calibrate."""
    return min(float(bandwidth_hz), 0.45 * float(record_rate_hz))


class DaqRateSampler:
    """The plant's steps made into records as the tunnel's DAQ and ingest make them: the channels
    interpolated at the DAQ instants k / daq_rate_hz by a cubic spline through the plant's steps
    (scipy CubicSpline, not-a-knot, the DAQ stream emulator's interpolation, tunnel/emulator.py;
    the plant at rest one step before its first, as AntiAliasSampler assumes), then the
    AntiAliasSampler at the DAQ rate (the filter and the record clock tunnel/ldv.py runs on the DAQ
    samples). Same push / reset / next_sample interface as AntiAliasSampler.

    Streamed: a DAQ instant is computed once LOOKAHEAD plant steps follow it, on a spline through
    LOOKAHEAD steps either side; a spline's dependence on a node n steps away falls as
    (2 - sqrt 3)^n = 0.27^n, so this is the spline through the whole stream to 2e-6 of the signal
    (0.27^10), whatever the chunking. flush() computes the rest at the stream's end. Interpolation
    error of a tone at f: ~ (2 pi f dt)^4 / 384 (3e-5 at 40 Hz from the 787 Hz plant)."""

    LOOKAHEAD = 10

    def __init__(self, n_channels: int, daq_rate_hz: float, sample_rate_hz: float = 256.0,
                 bandwidth_hz: float = 100.0, ripple_db: float = 0.001, attenuation_db: float = 80.0):
        if not (math.isfinite(daq_rate_hz) and daq_rate_hz > 0):
            raise ValueError(f"DAQ rate must be positive, got {daq_rate_hz}")
        self.daq_rate_hz = float(daq_rate_hz)
        self.inner = AntiAliasSampler(n_channels, sample_rate_hz, bandwidth_hz, ripple_db, attenuation_db)
        self.n_channels = self.inner.n_channels
        self.sample_rate_hz = self.inner.sample_rate_hz
        self.reset()

    @property
    def next_sample(self) -> int:
        return self.inner.next_sample

    def reset(self, next_sample: int = 0) -> None:
        """Forget the stream (after a gap): the filter restarts from rest at the next data."""
        self.inner.reset(next_sample)
        self._seg: Optional[Tuple[int, float, float]] = None
        self._next_step: Optional[int] = None
        self._t, self._y = np.zeros(0), np.zeros((0, self.n_channels))
        self._next_daq: Optional[int] = None

    def push(self, first_step_index: int, t_first_s: float, dt_s: float,
             x: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
        """Plant steps first_step_index .. (x: (n_steps, n_channels), step n at t_first_s +
        (n - first_step_index) dt_s) in; the record samples (indices, values) that became computable."""
        x = _checked_steps(x, self.n_channels, dt_s, first_step_index, self._next_step)
        if self._seg is None:
            self._t = np.array([t_first_s - dt_s])          # at rest before the first step
            self._y = np.zeros((1, self.n_channels))
            self._next_daq = math.ceil(t_first_s * self.daq_rate_hz - 1e-9)
        if self._seg is None or abs(dt_s - self._seg[2]) > 1e-12 * self._seg[2]:
            self._seg = (int(first_step_index), float(t_first_s), float(dt_s))
        self._next_step = int(first_step_index) + x.shape[0]
        if x.shape[0]:
            n0, t0, dt = self._seg
            self._t = np.concatenate([self._t, t0 + (np.arange(first_step_index, self._next_step) - n0) * dt])
            self._y = np.concatenate([self._y, x])
        return self._emit(self.LOOKAHEAD)

    def flush(self) -> Tuple[np.ndarray, np.ndarray]:
        """The stream ended: the DAQ instants up to its last step (the spline's not-a-knot end)."""
        return self._emit(0) if self._seg is not None else self._empty()

    def _empty(self):
        return np.zeros(0, dtype=np.int64), np.zeros((0, self.n_channels))

    def _emit(self, lookahead):
        from scipy.interpolate import CubicSpline
        fd, L, t = self.daq_rate_hz, self.LOOKAHEAD, self._t
        if t.size < 4 or t.size - 1 - lookahead < 0:
            return self._empty()
        t_hi = t[t.size - 1 - lookahead]
        k = np.arange(self._next_daq, math.floor(t_hi * fd + 1e-9) + 1, dtype=np.int64)
        k = k[k / fd <= t_hi]
        if not k.size:
            return self._empty()
        lo = max(0, int(np.searchsorted(t, k[0] / fd, side='right')) - 1 - L)
        daq = CubicSpline(t[lo:], self._y[lo:], axis=0)(k / fd)
        self._next_daq = int(k[-1]) + 1
        keep = max(0, int(np.searchsorted(t, self._next_daq / fd, side='right')) - 1 - L)
        self._t, self._y = t[keep:], self._y[keep:]
        return self.inner.push(int(k[0]), k[0] / fd, 1.0 / fd, daq)
