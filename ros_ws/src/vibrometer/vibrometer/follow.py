"""The model vibrometer of the digital twin (docs/twin.md), without ROS: predicted records at the
points and times of the measured ones.

Input: the follower plant's wing state (modal velocities q_dot and the gust it used, per plant
step, WingStateChunk fields) and the measured records (VibrometerRecord: point, direction, sample
rate, first sample index, length). The wing state goes through the instrument's own anti-alias
sampler (antialias.AntiAliasSampler, the filter and the cubic sampling on the instrument clock the
emulated vibrometer and the ingest's LDV records use: instrument.Vibrometer), channel by channel:
the modal velocities and the gust angle; at the plant rate for the emulated vibrometer's records,
through the DAQ-rate chain (antialias.DaqRateSampler, band antialias.daq_bandwidth_hz) when the
records come from a tunnel DAQ (daq_rate_hz given: tunnel/ldv.py makes them that way). For a measured record at point P with beam direction d,
the predicted velocity at its sample j (stream time j / fs, the measured record's own clock: the
ingest stamps the DAQ's sample k at k / fs_daq and the record's sample j at j / fs) is
sum_k filtered(q_dot_k)(j / fs) W_k(P) d_z, exactly what instrument.Vibrometer computes there,
without noise or dropouts; its reference channel is the filtered gust the follower used, at the
same instants. A record goes out as soon as the model's samples reach its last one.

Never silently dropped: a record the model cannot cover (a gap in the model's steps and the
settling after it: model_settle_s, the longer of the filter's instrument.SETTLE_S and 3 time
constants of the slowest mode, 3 / min(zeta_k 2 pi f_k) from ModeShapes' natural frequencies and
damping ratios, because the follower steps through a gap with zero gust and its state then differs
from the tunnel's by the response to the gust it missed), samples before the model's first state or beyond its end,
a point off the mode-shape mesh, another sample rate) goes out with STATUS_INVALIDATED, NaN where
there is no prediction, and the reason.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Dict, List, Optional, Tuple

import numpy as np

from .antialias import AntiAliasSampler, DaqRateSampler, daq_bandwidth_hz
from .instrument import SETTLE_S, InstrumentSettings, Record
from .scan import STATUS_INVALIDATED, STATUS_VALID, ScanPoint
from .shapes import mode_values_at


@dataclass
class MeasuredRecord:
    """What the model needs of a measured record (VibrometerRecord fields)."""
    sequence: int
    point: ScanPoint
    sample_rate_hz: float
    first_sample_index: int
    n_samples: int

    @property
    def end(self) -> int:
        return self.first_sample_index + self.n_samples


def model_settle_s(natural_frequencies_hz, damping_ratios) -> float:
    """After a model gap, samples are no prediction for max(SETTLE_S, 3 / min_k(zeta_k omega_k)) [s]
    (the documented rule, computed from the ModeShapes the follower publishes). The structural
    damping is below the aeroelastic one below the flutter speed (the air adds damping), so this is
    longer than the follower's own settle_s there; near flutter it is not (docs/twin.md)."""
    f = np.asarray(natural_frequencies_hz, float)
    z = np.asarray(damping_ratios, float)
    sigma = z * 2.0 * np.pi * f
    sigma = sigma[np.isfinite(sigma) & (sigma > 0)]
    return max(SETTLE_S, 3.0 / sigma.min()) if sigma.size else SETTLE_S


class RecordPredictor:
    """feed_state() the model's wing state, add() the measured records; both return the predicted
    records that became complete, in the order the measured ones came. end() flushes the rest."""

    def __init__(self, settings: InstrumentSettings, x_m, y_m, triangles, shapes, keep_s: float = 120.0,
                 settle_s: float = SETTLE_S, daq_rate_hz: Optional[float] = None):
        """daq_rate_hz None: the records are the emulated vibrometer's (the filter at the plant rate,
        settings' rate and band). Else they are a tunnel DAQ's (tunnel/ldv.py): the model's channels
        go through the DAQ-rate chain (antialias.DaqRateSampler) with settings.sample_rate_hz as the
        record rate and the band rule daq_bandwidth_hz."""
        self.settings = settings
        self.settle_s = max(float(settle_s), SETTLE_S)
        self.fs = float(settings.sample_rate_hz)
        self.daq_rate_hz = None if daq_rate_hz is None else float(daq_rate_hz)
        self.mesh = (np.asarray(x_m, float), np.asarray(y_m, float), np.asarray(triangles), np.asarray(shapes, float))
        self.n_modes = int(self.mesh[3].size // self.mesh[0].size)
        if self.daq_rate_hz is None:
            self.sampler = AntiAliasSampler(self.n_modes + 1, self.fs, settings.bandwidth_hz, settings.ripple_db,
                                            settings.attenuation_db)
        else:
            self.sampler = DaqRateSampler(self.n_modes + 1, self.daq_rate_hz, self.fs,
                                          daq_bandwidth_hz(settings.bandwidth_hz, self.fs), settings.ripple_db,
                                          settings.attenuation_db)
        self.keep = max(1, int(keep_s * self.fs))
        self.base: Optional[int] = None        # instrument sample index of _vals[0]
        self._vals = np.zeros((0, self.n_modes + 1))
        self._invalid: List[Tuple[int, int, str]] = []   # [lo, hi) sample ranges and why
        self._next_step: Optional[int] = None
        self._pending: List[MeasuredRecord] = []
        self._gain: Dict[Tuple, np.ndarray] = {}
        self.sequence = 0
        self.ended = ''
        self.t_model_end_s = math.nan

    @property
    def covered_until(self) -> int:
        """One past the last instrument sample the model has produced (0 before any)."""
        return 0 if self.base is None else self.base + self._vals.shape[0]

    # --- the model side ------------------------------------------------------------------------
    def feed_state(self, first_step_index: int, t_first_s: float, dt_s: float, q_dot, gust_angle_rad
                   ) -> List[Record]:
        """ValueError (nothing changed) for a malformed chunk."""
        q_dot = np.asarray(q_dot, float).ravel()
        if q_dot.size % self.n_modes:
            raise ValueError(f'q_dot has {q_dot.size} values, not a multiple of {self.n_modes} modes')
        if not (math.isfinite(dt_s) and dt_s > 0 and math.isfinite(t_first_s)):
            raise ValueError(f'dt {dt_s} s, first time {t_first_s} s')
        q_dot = q_dot.reshape(-1, self.n_modes)
        g = np.asarray(gust_angle_rad, float).reshape(-1)
        if g.size != q_dot.shape[0]:
            raise ValueError(f'gust_angle_rad has {g.size} values for {q_dot.shape[0]} steps')
        if self._next_step is not None and first_step_index < self._next_step:
            raise ValueError(f'model input goes back: step {first_step_index} after steps up to '
                             f'{self._next_step - 1}')
        if self._next_step is not None and first_step_index > self._next_step:
            self._gap(first_step_index, t_first_s)
        self._next_step = int(first_step_index) + q_dot.shape[0]
        self.ended = ''
        idx, vals = self.sampler.push(first_step_index, t_first_s, dt_s, np.column_stack([q_dot, g]))
        if idx.size:
            self._store(idx, vals)
        return self._ready()

    def _gap(self, first_step_index, t_first_s):
        """As instrument.Vibrometer._gap: restart the filter from rest at the new data; the samples
        it missed and those within settle_s of the restart are no prediction."""
        reason = (f'model gap: steps {self._next_step}..{first_step_index - 1} missing, '
                  f'{self.settle_s:.3f} s of settling after it')
        resume = max(int(math.ceil(t_first_s * self.fs - 1e-9)), self.sampler.next_sample)
        self._invalid.append((self.covered_until, resume + int(math.ceil(self.settle_s * self.fs)), reason))
        self.sampler.reset(resume)

    def _store(self, idx, vals):
        if self.base is None:
            self.base = int(idx[0])
        pad = int(idx[0]) - self.covered_until
        if pad > 0:
            self._vals = np.concatenate([self._vals, np.full((pad, self._vals.shape[1]), np.nan)])
        self._vals = np.concatenate([self._vals, vals])
        extra = self._vals.shape[0] - self.keep
        if extra > 0:
            self._vals = self._vals[extra:]
            self.base += extra
            self._invalid = [r for r in self._invalid if r[1] > self.base]

    def end(self, reason: str = 'the model stream ended') -> List[Record]:
        """The model will produce no more (its stream ended): every pending record goes out,
        invalidated where it is not covered."""
        self.ended = reason
        out = [self._make(r) for r in self._pending]
        self._pending = []
        return out

    # --- the measured side ---------------------------------------------------------------------
    def add(self, rec: MeasuredRecord) -> List[Record]:
        """ValueError (nothing changed) for a malformed record."""
        if not (rec.n_samples >= 0 and rec.first_sample_index >= 0 and math.isfinite(rec.sample_rate_hz)
                and rec.sample_rate_hz > 0):
            raise ValueError(f'measured record {rec.sequence}: {rec.n_samples} samples from '
                             f'{rec.first_sample_index} at {rec.sample_rate_hz} Hz')
        self._pending.append(rec)
        return self._ready()

    def _ready(self) -> List[Record]:
        out, keep = [], []
        for r in self._pending:
            if r.end <= self.covered_until or self.ended or r.sample_rate_hz != self.fs:
                out.append(self._make(r))
            else:
                keep.append(r)
        self._pending = keep
        return out

    @property
    def pending(self) -> int:
        return len(self._pending)

    def _point_gain(self, p: ScanPoint) -> np.ndarray:
        key = (p.x_m, p.y_m, p.direction)
        if key not in self._gain:
            x, y, tri, S = self.mesh
            self._gain[key] = mode_values_at(x, y, tri, S, [p])[0] * p.normal_gain
        return self._gain[key]

    def _make(self, r: MeasuredRecord) -> Record:
        n, reasons = r.n_samples, []
        data = np.full((n, self.n_modes + 1), np.nan)
        if r.sample_rate_hz != self.fs:
            reasons.append(f'sampled at {r.sample_rate_hz:g} Hz, the model vibrometer at {self.fs:g} Hz')
        elif self.base is not None:
            lo, hi = max(r.first_sample_index, self.base), min(r.end, self.covered_until)
            if hi > lo:
                data[lo - r.first_sample_index:hi - r.first_sample_index] = self._vals[lo - self.base:hi - self.base]
            for a, b, why in self._invalid:
                if a < r.end and b > r.first_sample_index and why not in reasons:
                    reasons.append(why)
                    data[max(a, r.first_sample_index) - r.first_sample_index:
                         min(b, r.end) - r.first_sample_index] = np.nan
            if r.first_sample_index < self.base:
                reasons.append(f'{self.base - r.first_sample_index} samples before the model\'s first '
                               f'(t = {self.base / self.fs:.4f} s)')
        try:
            gain = self._point_gain(r.point)
        except ValueError as exc:
            gain = np.full(self.n_modes, np.nan)
            reasons.append(str(exc))
        v = data[:, :self.n_modes] @ gain
        ref = data[:, self.n_modes].copy()
        missing = ~np.isfinite(v)
        if missing.any():
            if r.end > self.covered_until and self.ended:
                reasons.append(f'{self.ended} at instrument sample {self.covered_until}')
            reasons.append(f'{int(missing.sum())} of {n} samples without a model prediction')
        status = STATUS_INVALIDATED if reasons else STATUS_VALID
        out = Record(self.sequence, r.point, r.first_sample_index, self.fs, v, ref, status, '; '.join(reasons), 0,
                     r.sequence)
        self.sequence += 1
        return out
