"""Measured versus predicted vibrometer records: pairing, residuals, the warning, the run summary (no ROS).

The tunnel's records (/vibrometer/records) and the model vibrometer's predictions
(/model/vibrometer/records) describe the same samples: same scan point, sample rate, first sample
index and length. `TwinMonitor` pairs them by (scan_point_index, first_sample_index), compares
each pair (`compare`), keeps the run of records above the bound for the warning and adds every
result to a `RunSummary`. The node (twin_residuals_node.py) and the report (twin/report.py) both
use it, so the live verdict and the one from a bag are the same code.

Pairing: a record waits for its partner up to `pair_timeout_s` (the caller's clock: wall time in
the node, none offline); a measured record whose prediction never came is *lost* (counted,
reported), a prediction without its measurement is *unmatched_model*. A pair whose predicted
record is INVALIDATED (the model had a gap) is reported with its reason and not compared.

Missing samples (NaN: dropouts, stream gaps) are handled without inventing any sample:
- rms, ratio and the residual use only the samples finite in both velocities (n_samples);
- the spectra use Welch segments (Hann, `nperseg`, 50 % overlap, scipy's segment grid) that lie
  wholly in finite samples of every channel they need (both velocities for the PSDs; both
  velocities and both reference angles for H1 and coherence); each segment is one
  scipy.signal.csd / welch call and the segments are averaged as Welch's 'mean' does, so for a
  record without NaN the result is exactly scipy.signal.welch / csd / coherence of the record
  (tests/unit/test_twin_residuals.py). A segment longer than the record is cut to the record.
  Too few finite samples for one segment: empty spectra, the rms still compared.

Coherences: of each record from its reference angle to its velocity (coherence_measured,
coherence_model, as scipy.signal.coherence), and between the model's and the measured velocity
(coherence_measured_model: how much of the measurement the model explains linearly).

Disagreement D [1] (docs/twin.md), the number the warning is judged on:
    D = max(|ln(rms_m / rms_p)|, E_H),
    E_H = sum_k w_k |ln(|H1_m,k| / |H1_p,k|)| / sum_k w_k   over the band B,
    B = lines f_k > 0 where (PSD_m,k + PSD_p,k) / 2 >= ENERGY_FRACTION x its maximum,
    w_k = coherence_m,k x (PSD_m,k + PSD_p,k).
Both terms are log ratios, symmetric in measured and model, so D = 0.1 is about a 10 % error in
the rms or in the response magnitude where the response has its energy (the resonance, where a
damping error shows); weighting by the measured coherence discounts lines the gust does not
drive. Without a reference (NaN-filled) E_H is NaN and D = |ln ratio|. A model at rest: D = 0 if
the measurement is at rest too, else inf.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy import signal

ENERGY_FRACTION = 0.1     # band of the H1 term: where the mean PSD is at least this x its maximum
MIN_SEGMENT = 16          # fewer finite samples than this in a row: no spectra
INVALIDATED = 2           # VibrometerRecord.STATUS_INVALIDATED (deltawing_contract.status.RecordStatus)


@dataclass
class Record:
    """One vibrometer record, ROS-free (as_record makes it from a message, a bag message or a dict)."""
    scan_point_index: int
    first_sample_index: int
    sample_rate_hz: float
    velocity_mps: np.ndarray
    reference_angle_rad: np.ndarray
    sequence: int = 0
    scan_point_id: str = ''
    position: tuple = (0.0, 0.0, 0.0)
    status: int = 0
    status_reason: str = ''
    stamp_s: float = float('nan')

    @property
    def key(self):
        return int(self.scan_point_index), int(self.first_sample_index)

    @property
    def t_end_s(self):
        """Stream time just after the record's last sample [s]."""
        return (self.first_sample_index + self.velocity_mps.size) / self.sample_rate_hz


def _get(m, name, default=None):
    if isinstance(m, dict):
        return m.get(name, default)
    return getattr(m, name, default)


def as_record(m) -> Record:
    """A Record from a VibrometerRecord (rclpy or rosbags-decoded) or a dict with its field names.
    ValueError (one line) for a malformed one: a reference channel of another length than the
    velocity, a sample rate not finite and > 0, a negative first sample index."""
    v = np.asarray(_get(m, 'velocity_mps'), float).ravel()
    ref = _get(m, 'reference_angle_rad')
    ref = np.full(v.size, np.nan) if ref is None or len(ref) == 0 else np.asarray(ref, float).ravel()
    if ref.size != v.size:
        raise ValueError(f'record {_get(m, "sequence", "?")}: reference channel of {ref.size} samples, '
                         f'velocity of {v.size}')
    fs_raw = _get(m, 'sample_rate_hz')
    if fs_raw is None or not (math.isfinite(float(fs_raw)) and float(fs_raw) > 0):
        raise ValueError(f'record {_get(m, "sequence", "?")}: sample rate {fs_raw} Hz')
    if int(_get(m, 'first_sample_index')) < 0:
        raise ValueError(f'record {_get(m, "sequence", "?")}: first sample index {_get(m, "first_sample_index")}')
    pos = _get(m, 'position', (0.0, 0.0, 0.0))
    if not isinstance(pos, (tuple, list)):
        pos = tuple(float(_get(pos, c, 0.0)) for c in 'xyz')
    fs, k0 = float(_get(m, 'sample_rate_hz')), int(_get(m, 'first_sample_index'))
    header = _get(m, 'header')
    st = _get(header, 'stamp') if header is not None else None
    t = (_get(st, 'sec') + 1e-9 * _get(st, 'nanosec')) if st is not None else k0 / fs
    return Record(int(_get(m, 'scan_point_index')), k0, fs, v, ref, int(_get(m, 'sequence', 0) or 0),
                  str(_get(m, 'scan_point_id', '') or ''), tuple(float(c) for c in pos),
                  int(_get(m, 'status', 0) or 0), str(_get(m, 'status_reason', '') or ''), float(t))


@dataclass
class Residual:
    """Measured versus predicted for one pair (the fields of TwinResidual.msg, H1 complex)."""
    measured: Record
    model: Record
    compared: bool
    reason: str = ''                   # why not compared ('' when compared)
    n_samples: int = 0
    measured_rms_mps: float = float('nan')
    model_rms_mps: float = float('nan')
    rms_ratio: float = float('nan')
    residual_rms_mps: float = float('nan')
    frequency_hz: np.ndarray = field(default_factory=lambda: np.zeros(0))
    measured_psd: np.ndarray = field(default_factory=lambda: np.zeros(0))
    model_psd: np.ndarray = field(default_factory=lambda: np.zeros(0))
    h1_measured: np.ndarray = field(default_factory=lambda: np.zeros(0, complex))
    h1_model: np.ndarray = field(default_factory=lambda: np.zeros(0, complex))
    coherence_measured: np.ndarray = field(default_factory=lambda: np.zeros(0))
    coherence_model: np.ndarray = field(default_factory=lambda: np.zeros(0))
    coherence_measured_model: np.ndarray = field(default_factory=lambda: np.zeros(0))   # model -> measured velocity
    band: np.ndarray = field(default_factory=lambda: np.zeros(0, bool))
    rms_term: float = float('nan')     # |ln(rms ratio)|
    h1_term: float = float('nan')      # E_H
    disagreement: float = float('nan')
    bound: float = float('nan')
    warning: bool = False              # disagreement > bound

    def band_mean(self, name):
        """Mean of one coherence array (e.g. 'coherence_measured_model') over the energy band (NaN without one)."""
        c = getattr(self, name)
        c = c[self.band] if self.band.size and c.size else np.zeros(0)
        c = c[np.isfinite(c)]
        return float(c.mean()) if c.size else float('nan')


def segment_starts(finite: np.ndarray, nperseg: int) -> list:
    """Starts of the Welch segments (scipy's grid: step nperseg - nperseg // 2) wholly finite."""
    step = nperseg - nperseg // 2
    return [s for s in range(0, finite.size - nperseg + 1, step) if finite[s:s + nperseg].all()]


def _stack(x, starts, L):
    return np.stack([x[s:s + L] for s in starts])


def cross_spectra(x, y, starts, L, fs):
    """(f, Sxx, Syy, Sxy) averaged over the segments at `starts` (one-sided, density, Hann)."""
    kw = dict(fs=fs, window='hann', nperseg=L, noverlap=0, axis=-1)
    X, Y = _stack(x, starts, L), _stack(y, starts, L)
    f, sxy = signal.csd(X, Y, **kw)
    _, sxx = signal.welch(X, **kw)
    _, syy = signal.welch(Y, **kw)
    return f, sxx.mean(0), syy.mean(0), sxy.mean(0)


def _h1(sgg, sgv):
    with np.errstate(divide='ignore', invalid='ignore'):
        return np.where(sgg > 0, sgv / np.where(sgg > 0, sgg, 1.0), np.nan + 0j)


def _coherence(sxx, syy, sxy):
    with np.errstate(divide='ignore', invalid='ignore'):
        d = sxx * syy
        return np.where(d > 0, np.abs(sxy) ** 2 / np.where(d > 0, d, 1.0), np.nan)


def _rms(x):
    return float(np.sqrt(np.mean(np.square(x)))) if x.size else float('nan')


def compare(measured: Record, model: Record, nperseg: int = 256, bound: float = 0.05) -> Residual:
    """The residual of one pair (module docstring: NaN handling, the disagreement)."""
    r = Residual(measured, model, compared=False, bound=float(bound))
    if model.status == INVALIDATED:
        r.reason = f'model record invalidated: {model.status_reason or "no reason given"}'
        return r
    vm, vp = measured.velocity_mps, model.velocity_mps
    if vm.size != vp.size or measured.sample_rate_hz != model.sample_rate_hz:
        r.reason = (f'records differ: {vm.size} vs {vp.size} samples at {measured.sample_rate_hz:g} vs '
                    f'{model.sample_rate_hz:g} Hz')
        return r
    for rec, what in ((measured, 'measured'), (model, 'model')):
        if np.size(rec.reference_angle_rad) != rec.velocity_mps.size:
            r.reason = (f'{what} record malformed: reference of {np.size(rec.reference_angle_rad)} samples, '
                        f'velocity of {rec.velocity_mps.size}')
            return r
    both = np.isfinite(vm) & np.isfinite(vp)
    r.n_samples = int(both.sum())
    if not r.n_samples:
        r.reason = 'no sample finite in both records'
        return r
    r.compared = True
    r.measured_rms_mps, r.model_rms_mps = _rms(vm[both]), _rms(vp[both])
    r.residual_rms_mps = _rms(vm[both] - vp[both])
    r.rms_ratio = r.measured_rms_mps / r.model_rms_mps if r.model_rms_mps > 0 else float('nan')
    if r.model_rms_mps > 0 and r.measured_rms_mps > 0:
        r.rms_term = abs(math.log(r.rms_ratio))
    else:
        r.rms_term = 0.0 if r.measured_rms_mps == r.model_rms_mps else math.inf
    fs, L = measured.sample_rate_hz, min(int(nperseg), vm.size)
    starts = segment_starts(both, L) if L >= MIN_SEGMENT else []
    if starts:
        gm, gp = measured.reference_angle_rad, model.reference_angle_rad
        r.frequency_hz, r.model_psd, r.measured_psd, spm = cross_spectra(vp, vm, starts, L, fs)
        r.coherence_measured_model = _coherence(r.model_psd, r.measured_psd, spm)
        nf = r.frequency_hz.size
        r.h1_measured = r.h1_model = np.full(nf, np.nan + 0j)
        r.coherence_measured = r.coherence_model = np.full(nf, np.nan)
        h_starts = segment_starts(both & np.isfinite(gm) & np.isfinite(gp), L)
        if h_starts:
            _, sgg, svv, sgv = cross_spectra(gm, vm, h_starts, L, fs)
            r.h1_measured, r.coherence_measured = _h1(sgg, sgv), _coherence(sgg, svv, sgv)
            _, sgg, svv, sgv = cross_spectra(gp, vp, h_starts, L, fs)
            r.h1_model, r.coherence_model = _h1(sgg, sgv), _coherence(sgg, svv, sgv)
        energy = 0.5 * (r.measured_psd + r.model_psd)
        top = energy[1:].max() if nf > 1 else 0.0
        r.band = (np.arange(nf) > 0) & (energy >= ENERGY_FRACTION * top) & (top > 0)
        r.h1_term = h1_error(r.h1_measured, r.h1_model, r.coherence_measured, energy, r.band)
    r.disagreement = r.rms_term if not np.isfinite(r.h1_term) else max(r.rms_term, r.h1_term)
    r.warning = bool(r.disagreement > bound)
    return r


def h1_error(h_m, h_p, coh_m, energy, band) -> float:
    """E_H: the coherence- and energy-weighted mean |ln(|H1_m| / |H1_p|)| over the band (NaN if none)."""
    with np.errstate(divide='ignore', invalid='ignore'):
        e = np.abs(np.log(np.abs(h_m) / np.abs(h_p)))
    w = np.nan_to_num(coh_m) * energy
    ok = band & np.isfinite(e) & (w > 0)
    if not ok.any():
        return float('nan')
    return float(np.sum(w[ok] * e[ok]) / np.sum(w[ok]))


class RunSummary:
    """The run's numbers from every residual and every lost record (summary() -> dict).

    measured_over_model_rms is pooled, not averaged: sqrt(sum of the squares of every compared
    measured sample / sum of the squares of the model samples), i.e. sqrt(sum_i n_i ms_m,i /
    sum_i n_i ms_p,i) over the pairs i (ms = mean square over the n_i compared samples), overall
    and per scan point (by scan_point_id). coherence_mean: the mean over the compared pairs of
    the coherence between the model's and the measured velocity averaged over the pair's energy
    band (1 when the model explains the measurement linearly, whatever the estimator's bias);
    coherence_gust_measured_mean / coherence_gust_model_mean: the same of the gust -> velocity
    coherences (below 1 also for a noise-free record: the leakage bias of short Hann segments on
    a lightly damped mode)."""

    def __init__(self, bound, warn_after):
        self.bound, self.warn_after = float(bound), int(warn_after)
        self.sq = {}            # scan_point_id -> [sum measured^2, sum model^2]
        self.coh, self.coh_gust, self.coh_model, self.dis = [], [], [], []
        self.pairs = self.not_compared = self.lost = self.unmatched_model = 0
        self.above_bound = self.warnings = self.duplicates = 0
        self.reasons = {}       # not-compared reason -> count

    def add(self, r: Residual):
        self.pairs += 1
        if not r.compared:
            self.not_compared += 1
            self.reasons[r.reason] = self.reasons.get(r.reason, 0) + 1
            return
        s = self.sq.setdefault(r.measured.scan_point_id or str(r.measured.scan_point_index), [0.0, 0.0])
        s[0] += r.n_samples * r.measured_rms_mps ** 2
        s[1] += r.n_samples * r.model_rms_mps ** 2
        self.coh.append(r.band_mean('coherence_measured_model'))
        self.coh_gust.append(r.band_mean('coherence_measured'))
        self.coh_model.append(r.band_mean('coherence_model'))
        self.dis.append(r.disagreement)
        self.above_bound += bool(r.warning)

    @staticmethod
    def _ratio(m2, p2):
        return math.sqrt(m2 / p2) if p2 > 0 else float('nan')

    @staticmethod
    def _mean(x):
        x = [v for v in x if np.isfinite(v)]
        return float(np.mean(x)) if x else float('nan')

    def summary(self) -> dict:
        m2, p2 = sum(s[0] for s in self.sq.values()), sum(s[1] for s in self.sq.values())
        dis = [d for d in self.dis if not math.isnan(d)]
        return {
            'measured_over_model_rms': {'overall': self._ratio(m2, p2),
                                        'per_point': {k: self._ratio(*v) for k, v in sorted(self.sq.items())},
                                        'definition': 'sqrt(sum measured^2 / sum model^2) over every sample '
                                                      'finite in both records (pooled, not a mean of ratios)'},
            'coherence_mean': self._mean(self.coh), 'coherence_gust_measured_mean': self._mean(self.coh_gust),
            'coherence_gust_model_mean': self._mean(self.coh_model),
            'disagreement_median': float(np.median(dis)) if dis else float('nan'),
            'disagreement_max': float(np.max(dis)) if dis else float('nan'),
            'pairs': self.pairs, 'compared': self.pairs - self.not_compared, 'not_compared': self.not_compared,
            'not_compared_reasons': dict(self.reasons), 'above_bound': self.above_bound,
            'warnings': self.warnings, 'lost': self.lost, 'unmatched_model': self.unmatched_model,
            'duplicates': self.duplicates, 'bound': self.bound, 'warn_after': self.warn_after}


class TwinMonitor:
    """Pairs measured and predicted records, compares each pair, raises the warning.

    add_measured / add_model return the residuals their record completed; expire(now) returns the
    measured records lost (no prediction within pair_timeout_s of their arrival); finish() ends
    a run (everything still waiting is lost / unmatched). `now` is any monotonic clock [s].
    The warning: `warn_after` compared pairs in a row above the bound raise it (counted once per
    raise in summary 'warnings'); a compared pair within the bound clears it; a pair not
    compared leaves it as it is."""

    def __init__(self, bound=0.05, nperseg=256, pair_timeout_s=10.0, warn_after=3):   # = NODES['twin_residuals']
        self.bound, self.nperseg = float(bound), int(nperseg)
        self.pair_timeout_s, self.warn_after = float(pair_timeout_s), int(warn_after)
        self.waiting_measured, self.waiting_model = {}, {}   # key -> (record, arrival)
        self.done = set()                                   # keys already paired (duplicates)
        self.streak = 0
        self.warning = False
        self.warning_reason = ''
        self.last = None            # the last residual
        self.t_resolved_s = 0.0     # stream time of the end of the latest measured record paired or lost
        self.run = RunSummary(bound, warn_after)

    def add_measured(self, rec: Record, now=0.0) -> list:
        return self._add(rec, now, self.waiting_measured, self.waiting_model, measured=True)

    def add_model(self, rec: Record, now=0.0) -> list:
        return self._add(rec, now, self.waiting_model, self.waiting_measured, measured=False)

    def _add(self, rec, now, mine, other, measured):
        if rec.key in self.done or rec.key in mine:
            self.run.duplicates += 1
            return []
        if rec.key not in other:
            mine[rec.key] = (rec, now)
            return []
        partner, _ = other.pop(rec.key)
        self.done.add(rec.key)
        m, p = (rec, partner) if measured else (partner, rec)
        return [self._judge(compare(m, p, self.nperseg, self.bound))]

    def _judge(self, r: Residual) -> Residual:
        self.run.add(r)
        self.last = r
        self.t_resolved_s = max(self.t_resolved_s, r.measured.t_end_s)
        if r.compared:
            if r.warning:
                self.streak += 1
                if self.streak == self.warn_after:
                    self.run.warnings += 1
                if self.streak >= self.warn_after:
                    self.warning = True
                    self.warning_reason = (
                        f'point {r.measured.scan_point_id or r.measured.scan_point_index}: disagreement '
                        f'{r.disagreement:.3g} > bound {self.bound:g} for {self.streak} records in a row '
                        f'(measured/model rms {r.rms_ratio:.3f}, H1 error {r.h1_term:.3g})')
            else:
                self.streak, self.warning = 0, False
        return r

    def expire(self, now) -> list:
        """Measured records that waited more than pair_timeout_s (lost); old predictions dropped."""
        lost = [k for k, (_, t) in self.waiting_measured.items() if now - t > self.pair_timeout_s]
        out = [self._lose(k) for k in lost]
        for k in [k for k, (_, t) in self.waiting_model.items() if now - t > self.pair_timeout_s]:
            del self.waiting_model[k]
            self.run.unmatched_model += 1
        return out

    def _lose(self, key):
        rec, _ = self.waiting_measured.pop(key)
        self.run.lost += 1
        self.t_resolved_s = max(self.t_resolved_s, rec.t_end_s)
        return rec

    def finish(self) -> list:
        """End of the run: every measured record still waiting is lost, every prediction unmatched."""
        out = [self._lose(k) for k in list(self.waiting_measured)]
        self.run.unmatched_model += len(self.waiting_model)
        self.waiting_model.clear()
        return out

    @property
    def pending(self):
        return len(self.waiting_measured)

    def summary(self) -> dict:
        return self.run.summary()
