"""The tunnel's rotating-slotted-cylinder (RSC) gust generator: DC motor, schedule, gust shape.

Rig brief, "Facts of the real gust generator": the gust frequency is twice the cylinder rate,
f_gust = 2 f_s; at U = 20 m/s and f_s = 5 Hz the gust is 0.75 deg at 10 Hz with a 0.1 deg second
harmonic at 20 Hz; in sweep mode the cylinder ramps 0 -> 20 Hz, 10 sweep periods take 34 s and
each period starts with about 0.7 s of DC-motor restart delay; the gust strength varies with
frequency (average about 0.75 deg).

Model (the choices are ours, marked 'assumption' in config/rsc*.yaml):
- The motor controller commands a piecewise-linear rate c(t): per sweep period, zero during the
  restart delay, then a linear ramp 0 -> f_max over the rest of the period; zero after the last
  period. The cylinder rate follows the first-order DC-motor lag tau f_s' + f_s = c (rotor
  inertia over viscous and back-EMF damping), which on piecewise-linear c has a closed form.
- The cylinder angle is the integral of f_s (closed form too): the gust phase is
  theta = 2 pi * 2 * revolutions(t), integrated from the rate, not f * t.
- g(t) = A(2 f_s(t)) * (sin theta + sum_h r_h sin(h theta + psi_h)), with A the fundamental
  amplitude from an amplitude-versus-gust-frequency table (linear interpolation, held beyond
  its ends) and r_h the harmonic amplitude ratios.
Everything is a closed-form function of t, hence exact and chunk-invariant.
"""
from __future__ import annotations

import math

import numpy as np

from gust_generator import validation
from gust_generator.sources.base import ContinuousTimeSource


def _segment(s, a, b, rate0, tau):
    """Rate (Hz) and revolutions after time s in a segment with command a + b s, first-order lag.

    tau f' + f = a + b s, f(0) = rate0:  f = a + b (s - tau) + (rate0 - a + b tau) exp(-s / tau);
    revolutions = integral of f = a s + b (s^2 / 2 - tau s) + (rate0 - a + b tau) tau (1 - e).
    tau = 0 is an ideal motor (f = command).
    """
    if tau == 0.0:
        return a + b * s, a * s + 0.5 * b * s * s
    c = rate0 - a + b * tau
    decay = np.exp(-s / tau)
    rate = a + b * (s - tau) + c * decay
    revs = a * s + b * (0.5 * s * s - tau * s) - c * tau * np.expm1(-s / tau)
    return rate, revs


class CylinderMotor:
    """Cylinder rotation rate f_s(t) (Hz) and angle (revolutions) for a command schedule.

    `starts_s`, `command_hz`, `command_slope_hz_s`: command c = a + b (t - start) on segment i
    from starts_s[i] to starts_s[i + 1] (the last one lasts for ever); the cylinder is at rest at
    t = 0. Build the tunnel's schedules with ``constant`` and ``tunnel_sweep``.
    """

    def __init__(self, starts_s, command_hz, command_slope_hz_s, time_constant_s: float,
                 schedule: dict | None = None):
        self.schedule = dict(schedule or {'schedule': 'custom'})
        self.starts_s = np.asarray(starts_s, dtype=np.float64)
        self.command_hz = np.asarray(command_hz, dtype=np.float64)
        self.command_slope_hz_s = np.asarray(command_slope_hz_s, dtype=np.float64)
        self.time_constant_s = validation.non_negative('motor_time_constant_s', time_constant_s)
        if not (self.starts_s.ndim == 1 and self.starts_s.size >= 1
                and self.starts_s.shape == self.command_hz.shape == self.command_slope_hz_s.shape):
            raise ValueError('motor schedule arrays must be 1-D, non-empty and of equal length')
        if self.starts_s[0] != 0.0 or np.any(np.diff(self.starts_s) <= 0.0):
            raise ValueError('motor schedule must start at 0 s with strictly increasing starts')
        # Rate and fractional revolutions at every segment start, carried through the schedule.
        n = self.starts_s.size
        self._rate0 = np.zeros(n)
        self._revs0 = np.zeros(n)
        for i in range(n - 1):
            rate, revs = _segment(self.starts_s[i + 1] - self.starts_s[i], self.command_hz[i],
                                  self.command_slope_hz_s[i], self._rate0[i],
                                  self.time_constant_s)
            self._rate0[i + 1] = rate
            self._revs0[i + 1] = math.fmod(self._revs0[i] + revs, 1.0)

    @classmethod
    def constant(cls, rate_hz: float, time_constant_s: float) -> 'CylinderMotor':
        """Spin up from rest at t = 0 to a constant commanded rate."""
        rate = validation.frequency('cylinder_rate_hz', rate_hz)
        return cls([0.0], [rate], [0.0], time_constant_s,
                   {'schedule': 'constant', 'cylinder_rate_hz': rate})

    @classmethod
    def tunnel_sweep(cls, max_rate_hz: float, period_s: float, restart_delay_s: float,
                     periods: int, time_constant_s: float) -> 'CylinderMotor':
        """The tunnel's sweep: per period, restart delay at zero command, then ramp 0 -> max."""
        f_max = validation.frequency('max_cylinder_rate_hz', max_rate_hz)
        period = validation.positive('period_s', period_s)
        delay = validation.non_negative('restart_delay_s', restart_delay_s)
        n = validation.count('periods', periods, minimum=1)
        if n > 100_000:                          # 94 h of sweeps; the set-up loop takes about 2 s
            raise ValueError(f'periods must be <= 100000, got {n}')
        if delay >= period:
            raise ValueError(f'restart_delay_s ({delay} s) must be shorter than period_s '
                             f'({period} s)')
        k = np.arange(n) * period
        slope = f_max / (period - delay)
        if delay > 0.0:
            starts = np.stack([k, k + delay], axis=1).ravel()
            slopes = np.tile([0.0, slope], n)
        else:
            starts, slopes = k, np.full(n, slope)
        starts = np.append(starts, n * period)                 # stop after the last period
        slopes = np.append(slopes, 0.0)
        return cls(starts, np.zeros_like(starts), slopes, time_constant_s,
                   {'schedule': 'tunnel-sweep', 'max_cylinder_rate_hz': f_max, 'period_s': period,
                    'restart_delay_s': delay, 'periods': n})

    def _locate(self, t):
        t = np.asarray(t, dtype=np.float64)
        i = np.clip(np.searchsorted(self.starts_s, t, side='right') - 1, 0, None)
        s = np.maximum(t - self.starts_s[i], 0.0)
        return i, s

    def rate_hz(self, t_s) -> np.ndarray:
        """Cylinder rotation rate f_s (Hz) at times t_s (0 before t = 0)."""
        i, s = self._locate(t_s)
        rate, _ = _segment(s, self.command_hz[i], self.command_slope_hz_s[i], self._rate0[i],
                           self.time_constant_s)
        return rate

    def revolutions(self, t_s) -> np.ndarray:
        """Cylinder angle (revolutions) since t = 0, modulo whole turns before the segment."""
        i, s = self._locate(t_s)
        _, revs = _segment(s, self.command_hz[i], self.command_slope_hz_s[i], self._rate0[i],
                           self.time_constant_s)
        return self._revs0[i] + revs

    def max_rate_hz(self) -> float:
        """Largest commanded rate: a first-order lag never overshoots it."""
        ends = self.command_hz[:-1] + self.command_slope_hz_s[:-1] * np.diff(self.starts_s)
        peak = max(float(np.max(self.command_hz)), float(np.max(ends, initial=0.0)))
        if self.command_slope_hz_s[-1] > 0.0:
            return math.inf
        return peak


class RscSource(ContinuousTimeSource):
    """Gust angle of the RSC generator: g = A(2 f_s) (sin theta + sum r_h sin(h theta + psi_h))."""

    def __init__(self, motor: CylinderMotor, table_frequency_hz, table_amplitude_rad,
                 harmonic_ratios=(0.1 / 0.75,), harmonic_phases_rad=None):
        self.motor = motor
        f = np.atleast_1d(np.asarray(table_frequency_hz, dtype=np.float64))
        amp = np.atleast_1d(np.asarray(table_amplitude_rad, dtype=np.float64))
        if f.ndim != 1 or f.shape != amp.shape or f.size == 0:
            raise ValueError('amplitude table: frequency_hz and amplitude lists must be non-empty '
                             f'and of equal length, got {f.size} and {amp.size}')
        for k, (fk, ak) in enumerate(zip(f, amp)):
            validation.frequency(f'amplitude table frequency_hz[{k}]', fk)
            validation.small_angle(f'amplitude table amplitude[{k}]', ak)
        if np.any(np.diff(f) <= 0.0):
            raise ValueError('amplitude table frequency_hz must be strictly increasing')
        self.table_frequency_hz, self.table_amplitude_rad = f, amp
        ratios = np.asarray(harmonic_ratios, dtype=np.float64).ravel()
        for k, r in enumerate(ratios):
            validation.non_negative(f'harmonic_ratios[{k}] (harmonic {k + 2})', r)
        phases = (np.zeros_like(ratios) if harmonic_phases_rad is None
                  else np.asarray(harmonic_phases_rad, dtype=np.float64).ravel())
        if phases.shape != ratios.shape:
            raise ValueError(f'harmonic_phases has {phases.size} entries, harmonic_ratios '
                             f'{ratios.size}: one phase per harmonic ratio')
        for k, p in enumerate(phases):
            validation.finite(f'harmonic_phases[{k}]', p)
        peak = float(np.max(amp)) * (1.0 + float(np.sum(ratios)))
        validation.small_angle('peak gust angle (max table amplitude x (1 + sum of ratios))',
                               peak)
        self.harmonic_ratios, self.harmonic_phases_rad = ratios, phases

    def amplitude_rad(self, gust_frequency_hz) -> np.ndarray:
        """Fundamental gust amplitude (rad) at a gust frequency, from the table."""
        return np.interp(gust_frequency_hz, self.table_frequency_hz, self.table_amplitude_rad)

    def angles_at(self, t_s):
        t = np.asarray(t_s, dtype=np.float64)
        theta = 2.0 * np.pi * (2.0 * self.motor.revolutions(t))     # two gust cycles per rev
        shape = np.sin(theta)
        for h, (r, psi) in enumerate(zip(self.harmonic_ratios, self.harmonic_phases_rad), start=2):
            shape += r * np.sin(h * theta + psi)
        return self.amplitude_rad(self.instantaneous_frequency_hz(t)) * shape

    def instantaneous_frequency_hz(self, t_s):
        return 2.0 * self.motor.rate_hz(t_s)

    def cylinder_rate_hz(self, t_s) -> np.ndarray:
        """Cylinder rotation rate f_s (Hz)."""
        return self.motor.rate_hz(t_s)

    def max_frequency_hz(self):
        return 2.0 * self.motor.max_rate_hz() * (1 + self.harmonic_ratios.size)

    def describe(self):
        sweep = self.motor.schedule['schedule'] == 'tunnel-sweep'
        mode = 'rsc-sweep' if sweep else 'rsc-constant'
        return {'mode': mode, **self.motor.schedule,
                'motor_time_constant_s': self.motor.time_constant_s,
                'table_frequency_hz': self.table_frequency_hz.tolist(),
                'table_amplitude_rad': self.table_amplitude_rad.tolist(),
                'harmonic_ratios': self.harmonic_ratios.tolist(),
                'harmonic_phases_rad': self.harmonic_phases_rad.tolist()}
