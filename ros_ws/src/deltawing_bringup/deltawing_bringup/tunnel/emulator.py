"""The DAQ stream emulator's signals and datagrams (no ROS): what a tunnel DAQ would have sent.

signals_from_bag: a rig bag's gust angle and the plate velocity at the measurement point (the
plant's WingStateChunk w_dot, what the LDV's decoder outputs there), each at its own sample times
(gust sample n at n dt, plant row j after step j: (j + 1) dt), interpolated to the DAQ clock with a
cubic spline (relative error ~ (2 pi f dt)^4 / 384: 3e-5 at 40 Hz from 787 Hz), plus the airspeed
and the cylinder rate (f_gust / 2, rig brief) where the map has those channels. Then the inverse
calibration (channel_map.Channel.to_volts) gives each channel's volts. Faults of a real stream on
demand, seeded: dropped, duplicated and reordered datagrams, DAQ clock drift, noise in volts.
"""
from __future__ import annotations

import numpy as np
from scipy.interpolate import CubicSpline

from . import frame


def signals_from_bag(bag, cmap):
    """(duration_s, {role: callable t -> SI values}) of a rig bag."""
    from ..bag.reader import BagError
    from ..run_analysis import read_run
    try:
        run = read_run(bag)
    except BagError as exc:   # a node refuses a bad parameter with a ValueError (one line)
        raise ValueError(str(exc)) from None
    if 'gust_rad' not in run:
        raise ValueError(f'{bag}: no /gust in the bag: the emulator plays a rig bag\'s gust and response')
    fs = run['fs']
    t_gust = (run['gust_first_index'] + np.arange(run['gust_rad'].size)) / fs
    out = {'gust_angle': _spline(t_gust, run['gust_rad'])}
    duration = t_gust[-1]
    if 'w_dot' in run:
        t_w = (run['wing_first_index'] + 1 + np.arange(run['w_dot'].size)) * run['dt']
        out['ldv_velocity'] = _spline(t_w, run['w_dot'])
        duration = min(duration, t_w[-1])
    elif cmap.by_role('ldv_velocity'):
        raise ValueError(f'{bag}: no /wing_state in the bag: nothing to play on the LDV channel')
    from ..bag.contents import load
    first = load(bag, ['/gust']).decoded('/gust')[0][1]
    U = float(first.airspeed_mps)
    out['airspeed'] = lambda t: np.full(np.size(t), U)
    if np.isfinite(run['gust_freq_hz']).any():
        out['cylinder_rate'] = _spline(t_gust, 0.5 * run['gust_freq_hz'])   # rig brief: f_gust = 2 f_s
    return float(duration), out


def synthetic_signals(spec: str, cmap=None):
    """'ROLE=sine:F_HZ:AMPLITUDE ...' (SI amplitude) -> {role: callable}; ValueError naming the item
    if malformed. With the channel map: each ROLE must be a role of one of its channels, F_HZ in
    (0, Nyquist of daq.sample_rate_hz), AMPLITUDE finite (a sine nobody would see is refused)."""
    import math
    out = {}
    roles = sorted({c.role for c in cmap.channels}) if cmap is not None else None
    for item in spec.split():
        role, _, wave = item.partition('=')
        parts = wave.split(':')
        if not role or len(parts) != 3 or parts[0] != 'sine':
            raise ValueError(f"{item!r}: expected ROLE=sine:F_HZ:AMPLITUDE")
        try:
            f, a = float(parts[1]), float(parts[2])
        except ValueError:
            raise ValueError(f'{item!r}: F_HZ and AMPLITUDE must be numbers (ROLE=sine:F_HZ:AMPLITUDE)') from None
        if roles is not None and role not in roles:
            raise ValueError(f'{item!r}: {role!r} is not a role of a channel of {cmap.path} (its roles: '
                             f'{", ".join(roles)})')
        nyquist = cmap.daq['sample_rate_hz'] / 2 if cmap is not None else math.inf
        if not (math.isfinite(f) and 0 < f < nyquist):
            raise ValueError(f'{item!r}: F_HZ must be > 0 Hz and below the Nyquist frequency of the DAQ '
                             f'({nyquist:g} Hz), got {parts[1]} Hz')
        if not math.isfinite(a):
            raise ValueError(f'{item!r}: AMPLITUDE must be a finite number (SI), got {parts[2]}')
        if role in out:
            raise ValueError(f'{item!r}: role {role} given twice')
        out[role] = lambda t, f=f, a=a: a * np.sin(2 * np.pi * f * np.asarray(t, float))
    if not out:
        raise ValueError("no signal given: expected ROLE=sine:F_HZ:AMPLITUDE ...")
    return out


def _spline(t, y):
    good = np.isfinite(y)
    if good.sum() < 4:
        raise ValueError('fewer than 4 valid samples to play')
    s = CubicSpline(t[good], y[good])
    lo, hi = t[good][0], t[good][-1]   # never extrapolated: outside the record, its first / last value
    return lambda tq: s(np.clip(np.asarray(tq, float), lo, hi))


def volts(cmap, signals, first_index, n):
    """(n, C) volts of DAQ samples first_index.. (channels without a signal read 0 V)."""
    fs = cmap.daq['sample_rate_hz']
    t = (first_index + np.arange(n)) / fs
    out = np.zeros((n, cmap.daq['n_channels']))
    for c in cmap.channels:
        sig = signals.get(c.role)
        if sig is not None:
            out[:, c.index] = c.to_volts(sig(t), cmap.air_density_kg_m3)
    return out


class Datagrams:
    """Blocks -> datagrams, with the faults of a real network on demand (seeded)."""

    def __init__(self, sample_rate_hz, drop=0.0, duplicate=0.0, reorder=0.0, noise_v=0.0, seed=0, float64=False):
        self.fs, self.drop, self.duplicate, self.reorder = sample_rate_hz, drop, duplicate, reorder
        self.noise_v, self.float64 = noise_v, float64
        self.rng = np.random.default_rng(seed)
        self.sequence = 0
        self.held = None          # a datagram held back to go out after the next (reordering)
        self.sent = self.dropped = self.duplicated = self.reordered = 0

    def datagrams(self, first_index, block):
        """The datagrams to send now for this block (0, 1, 2 or 3 of them)."""
        if self.noise_v:
            block = block + self.noise_v * self.rng.standard_normal(block.shape)
        data = frame.encode(self.sequence, first_index, self.fs, block, self.float64)
        self.sequence += 1
        out = []
        u = self.rng.random(3)
        if u[0] < self.drop:
            self.dropped += 1
        elif u[1] < self.reorder and self.held is None:
            self.held = data   # goes out after the next datagram that is sent
            return out
        else:
            out.append(data)
            if u[2] < self.duplicate:
                out.append(data)
                self.duplicated += 1
        if self.held is not None and out:   # it arrives after a later one: reordered
            out.append(self.held)
            self.held = None
            self.reordered += 1
        self.sent += len(out)
        return out

    def flush(self):
        out, self.held = ([self.held] if self.held is not None else []), None
        self.sent += len(out)
        return out
