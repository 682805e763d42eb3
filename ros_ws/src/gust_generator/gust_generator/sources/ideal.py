"""Ideal gusts of the paper and its stated extensions: off, harmonic, linear sweeps, 1-cosine.

Physics brief section 5: g(t) = g0 sin(2 pi f t) for a harmonic gust; a linear sweep from f1 to
f2 over T has the phase 2 pi (f1 t + (f2 - f1) t^2 / (2 T)) (the paper's printed equation drops
the t after f1) and the instantaneous frequency f1 + (f2 - f1) t / T; the 1-cosine discrete gust
is the standard (1 - cos) / 2 pulse. All are closed-form functions of t = k / fs, which is what
makes them chunk-invariant.
"""
from __future__ import annotations

import numpy as np

from gust_generator import validation
from gust_generator.sources.base import ContinuousTimeSource


class OffSource(ContinuousTimeSource):
    """No gust: g = 0 (the reference case for free vibration and the natural LCO)."""

    def angles_at(self, t_s):
        return np.zeros(np.shape(t_s))

    def describe(self):
        return {'mode': 'off'}


class HarmonicSource(ContinuousTimeSource):
    """Single harmonic gust g(t) = g0 sin(2 pi f t + phase) (physics brief section 5)."""

    def __init__(self, amplitude_rad: float, frequency_hz: float, phase_rad: float = 0.0):
        self.amplitude_rad = validation.small_angle('amplitude', amplitude_rad)
        self.frequency_hz = validation.frequency('frequency_hz', frequency_hz)
        self.phase_rad = validation.finite('phase_rad', phase_rad)

    def angles_at(self, t_s):
        t = np.asarray(t_s, dtype=np.float64)
        return self.amplitude_rad * np.sin(2.0 * np.pi * self.frequency_hz * t + self.phase_rad)

    def instantaneous_frequency_hz(self, t_s):
        return np.full(np.shape(t_s), self.frequency_hz)

    def max_frequency_hz(self):
        return self.frequency_hz

    def describe(self):
        return {'mode': 'harmonic', 'amplitude_rad': self.amplitude_rad,
                'frequency_hz': self.frequency_hz, 'phase_rad': self.phase_rad}


class LinearSweepSource(ContinuousTimeSource):
    """Linear frequency sweep f1 -> f2 over duration T, optionally repeated with gaps.

    Within sweep period k (period = duration + gap), with tau = t - k * period in [0, T):
    g = g0 sin(2 pi (f1 tau + (f2 - f1) tau^2 / (2 T)) + phase) (physics brief section 5, the
    corrected phase). During the gap and after the last repeat g = 0. Each repeat restarts the
    phase, as a function generator restarting its sweep does.
    """

    def __init__(self, amplitude_rad: float, f_start_hz: float, f_end_hz: float,
                 duration_s: float, repeats: int = 1, gap_s: float = 0.0,
                 phase_rad: float = 0.0):
        self.amplitude_rad = validation.small_angle('amplitude', amplitude_rad)
        self.f_start_hz = validation.frequency('f_start_hz', f_start_hz)
        self.f_end_hz = validation.frequency('f_end_hz', f_end_hz)
        self.duration_s = validation.positive('duration_s', duration_s)
        self.repeats = validation.count('repeats', repeats, minimum=1)
        self.gap_s = validation.non_negative('gap_s', gap_s)
        self.phase_rad = validation.finite('phase_rad', phase_rad)

    @property
    def period_s(self) -> float:
        """Time from the start of one sweep to the start of the next (s)."""
        return self.duration_s + self.gap_s

    def _local_time(self, t):
        """(tau, active): time since the start of the current sweep, and whether it sweeps."""
        t = np.asarray(t, dtype=np.float64)
        k = np.floor(t / self.period_s)
        tau = t - k * self.period_s
        active = (t >= 0.0) & (k < self.repeats) & (tau < self.duration_s)
        return tau, active

    def angles_at(self, t_s):
        tau, active = self._local_time(t_s)
        rate = (self.f_end_hz - self.f_start_hz) / (2.0 * self.duration_s)
        phase = 2.0 * np.pi * (self.f_start_hz * tau + rate * tau * tau) + self.phase_rad
        return np.where(active, self.amplitude_rad * np.sin(phase), 0.0)

    def instantaneous_frequency_hz(self, t_s):
        tau, active = self._local_time(t_s)
        f = self.f_start_hz + (self.f_end_hz - self.f_start_hz) * tau / self.duration_s
        return np.where(active, f, np.nan)

    def max_frequency_hz(self):
        return max(self.f_start_hz, self.f_end_hz)

    def describe(self):
        return {'mode': 'sweep', 'amplitude_rad': self.amplitude_rad,
                'f_start_hz': self.f_start_hz, 'f_end_hz': self.f_end_hz,
                'duration_s': self.duration_s, 'repeats': self.repeats, 'gap_s': self.gap_s,
                'period_s': self.period_s, 'phase_rad': self.phase_rad}


class OneCosineSource(ContinuousTimeSource):
    """1-cosine discrete gust: g = g0 (1 - cos(2 pi (t - t0) / T)) / 2 for t0 <= t <= t0 + T.

    The standard discrete gust of the airworthiness rules (e.g. CS-25.341) with gust gradient
    H = U T / 2; here the peak angle g0 and the duration T are the parameters.
    """

    def __init__(self, amplitude_rad: float, duration_s: float, start_s: float = 0.0):
        self.amplitude_rad = validation.small_angle('amplitude', amplitude_rad)
        self.duration_s = validation.positive('duration_s', duration_s)
        self.start_s = validation.non_negative('start_s', start_s)

    def angles_at(self, t_s):
        s = np.asarray(t_s, dtype=np.float64) - self.start_s
        inside = (s >= 0.0) & (s <= self.duration_s)
        pulse = 0.5 * self.amplitude_rad * (1.0 - np.cos(2.0 * np.pi * s / self.duration_s))
        return np.where(inside, pulse, 0.0)

    def describe(self):
        return {'mode': 'one-cosine', 'amplitude_rad': self.amplitude_rad,
                'duration_s': self.duration_s, 'start_s': self.start_s,
                'peak_time_s': self.start_s + 0.5 * self.duration_s,
                'dominant_frequency_hz': 1.0 / self.duration_s}

