"""What one run measured, from its bag: the library behind `rig report` and `rig compare` (no ROS).

read_run(bag) takes the rig topics out of a bag (bag/contents.py: tolerant of a torn last chunk,
types from the bag's own schemas): the gust record (/gust), the plant's response at the
measurement point (/wing_state), the vibrometer records (/vibrometer/records), and what is
missing or has sequence gaps. analyse_run(run) computes, as the rig brief asks of a sweep record:
the gust PSD and the response PSD averaged over the sweep periods (periods found from the gust
record, gust_generator.analysis.sweep_periods), rms w/h versus the gust's instantaneous frequency
(its maximum is the resonance), and from the vibrometer records their rms, the record-averaged
velocity PSD and the vibration shape (rms per scan point). Either part is skipped, and named in
`skipped`, when its topics are absent (an imported bag may hold only vibrometer records).

Chunks are placed by their first_sample_index / first_step_index (one clock for gust and plant),
never by position: a lost chunk is NaN at its own indices, and the gust and response are
compared index for index. PSDs average only the segments without a missing sample; sweep
periods, the frequency track and the coherence arrays see missing samples as 0 (counted in
`missing_samples`). A run whose sample rate changes (an airspeed change at run time: the chunks
then carry another sample_rate_hz / dt_s) is analysed up to the first change only, and the
change (t of the first chunk at the new rate, from its header.stamp) is named in `problems` and
`rate_change`: the simplest honest result, as spectra across two sample rates mean nothing.
"""
from __future__ import annotations

import numpy as np
from scipy import signal
from deltawing_contract.chunks import gust_arrays, place, rate_change
from deltawing_contract.stamps import seconds

from gust_generator.analysis import frequency_track_hz, psd, sweep_periods

from .bag.contents import load, sequence_gaps

RIG_TOPICS = ('/gust', '/wing_state', '/mode_shapes', '/vibrometer/records')
SEQUENCED = ('/gust', '/wing_state', '/vibrometer/records')


def read_run(bag) -> dict:
    """Arrays of the rig topics of a bag, plus missing topics, sequence gaps and damage reports."""
    c = load(bag, require_messages=True)
    out = {'bag': str(bag), 'problems': list(c.problems), 'topics': sorted(c.topics),
           'missing_topics': [t for t in RIG_TOPICS if t not in c.topics], 'custom_data': c.custom_data,
           'holds': {t: {'type': i.type, 'messages': i.count} for t, i in sorted(c.topics.items())}}
    gust = {m.first_sample_index: m for _, m in c.decoded('/gust')}
    wing = {m.first_step_index: m for _, m in c.decoded('/wing_state')}
    records = [m for _, m in c.decoded('/vibrometer/records')]
    gaps = {}
    for topic, msgs in (('/gust', gust.values()), ('/wing_state', wing.values()), ('/vibrometer/records', records)):
        if topic in c.topics:
            g, dup = sequence_gaps(m.sequence for m in msgs)
            gaps[topic] = {'gaps': g, 'duplicates': dup}
    out['sequence_gaps'] = gaps
    out['rate_change'] = {}
    if gust:
        msgs = _one_rate(out, '/gust', [gust[k] for k in sorted(gust)], lambda m: float(m.sample_rate_hz))
        out['fs'] = float(msgs[0].sample_rate_hz)
        out['gust_first_index'], out['gust_rad'], out['gust_freq_hz'] = gust_arrays(msgs)
    if wing:
        msgs = _one_rate(out, '/wing_state', [wing[k] for k in sorted(wing)], lambda m: 1.0 / float(m.dt_s))
        out['dt'] = float(msgs[0].dt_s)
        out['wing_first_index'], (out['w_over_h'], out['w_dot']) = place(
            msgs, lambda m: m.first_step_index, lambda m: np.asarray(m.w_m, float) / m.thickness_m,
            lambda m: m.w_dot_mps)
    out['records'] = sorted(records, key=lambda r: r.sequence)
    return out


def _one_rate(out, topic, msgs, rate):
    """The chunks before the first whose rate differs from the first chunk's (named in problems)."""
    i = rate_change(msgs, rate)
    if i is None:
        return msgs
    r0, r, t = rate(msgs[0]), rate(msgs[i]), seconds(msgs[i].header.stamp)
    out['rate_change'][topic] = {'t_s': t, 'from_hz': r0, 'to_hz': r}
    out['problems'].append(f'{topic}: the run changes airspeed at t = {t:.3f} s (sample rate {r0:.6g} -> '
                           f'{r:.6g} Hz); analysed up to that change only')
    return msgs[:i]


def _filled(x):
    return np.where(np.isfinite(x), x, 0.0)


def _psd(x, fs, period_n=None):
    """gust_generator.analysis.psd, averaging only the segments without a NaN (a lost chunk)."""
    x = np.asarray(x, float)
    if np.isfinite(x).all():
        return psd(x, fs, period_n)
    if period_n is not None and 2 <= period_n <= x.size:
        kw = {'window': 'boxcar', 'nperseg': int(period_n), 'noverlap': 0}
    else:
        kw = {'window': 'hann', 'nperseg': int(min(x.size, 2 ** round(np.log2(max(fs / 0.25, 16)))))}
        kw['noverlap'] = kw['nperseg'] // 2
    f, _, p = signal.spectrogram(x, fs, detrend='constant', scaling='density', mode='psd', **kw)
    ok = np.isfinite(p).all(axis=0)
    if not ok.any():
        return f, np.full(f.size, np.nan)
    return f, p[:, ok].mean(axis=1)


def rms_vs_frequency(freq_hz, x, bin_hz=1.0):
    """rms of x over the samples whose instantaneous gust frequency falls in each bin."""
    ok = np.isfinite(freq_hz) & np.isfinite(x)
    if not ok.any():
        return np.array([]), np.array([])
    edges = np.arange(0.0, np.nanmax(freq_hz[ok]) + bin_hz, bin_hz)
    idx = np.digitize(freq_hz[ok], edges) - 1
    xs = x[ok]
    centres, rms = [], []
    for b in range(len(edges) - 1):
        sel = idx == b
        if np.count_nonzero(sel) > 20:
            centres.append(0.5 * (edges[b] + edges[b + 1]))
            rms.append(float(np.sqrt(np.mean(xs[sel] ** 2))))
    return np.array(centres), np.array(rms)


def _peak(f, p, f_min_hz=0.5):
    band = f >= f_min_hz
    return float(f[band][np.argmax(p[band])]) if np.any(band) and p.size else None


def _plant_part(run, a):
    fs = run['fs']
    g0, w0 = run.get('gust_first_index', 0), run.get('wing_first_index', 0)
    k0 = max(g0, w0)                        # the indices both streams cover
    n = max(0, min(g0 + run['gust_rad'].size, w0 + run['w_over_h'].size) - k0)
    gs, ws = slice(k0 - g0, k0 - g0 + n), slice(k0 - w0, k0 - w0 + n)
    g, f_inst, wh, wd = run['gust_rad'][gs], run['gust_freq_hz'][gs], run['w_over_h'][ws], run['w_dot'][ws]
    lost = ~(np.isfinite(g) & np.isfinite(wd))
    wh, wd = np.where(lost, np.nan, wh), np.where(lost, np.nan, wd)
    if not np.isfinite(f_inst).any():       # a measured gust carries no frequency: track it
        f_inst = frequency_track_hz(_filled(g), fs)
    f_inst = np.where(lost, np.nan, f_inst)
    period_n = a['period_samples']
    fr, pr = _psd(wd, fs, period_n)
    fc, rms_wh = rms_vs_frequency(f_inst, wh)
    k = int(np.argmax(rms_wh)) if rms_wh.size else None
    a['arrays'].update({'response_psd_f': fr, 'response_psd': pr, 'rms_f': fc, 'rms_w_over_h': rms_wh,
                        'gust_aligned': _filled(g), 'w_dot_aligned': _filled(wd),
                        'gust_nan': np.where(lost, np.nan, g), 'w_dot_nan': wd})
    a['missing_samples']['aligned'] = int(np.count_nonzero(lost))
    a.update({
        'duration_s': n / fs,
        'response_rms_w_over_h': float(np.sqrt(np.nanmean(wh ** 2))),
        'response_rms_mps': float(np.sqrt(np.nanmean(wd ** 2))),
        'response_peak_w_over_h': float(np.nanmax(np.abs(wh))),
        'resonance_frequency_hz': None if k is None else float(fc[k]),
        'resonance_rms_w_over_h': None if k is None else float(rms_wh[k]),
        'rms_bin_hz': 1.0,
        'response_psd_peak_hz': _peak(fr, pr),
        'response_psd_resolution_hz': float(fr[1] - fr[0]),
    })


def _vibrometer_part(run, a):
    recs = run['records']
    valid = [r for r in recs if int(r.status) == 0]
    a['vibrometer_records'] = len(recs)
    a['vibrometer_valid_records'] = len(valid)
    a['vibrometer_record_rms_mps'] = [float(np.sqrt(np.nanmean(np.asarray(r.velocity_mps) ** 2))) for r in recs]
    if not valid:
        return
    points = {}
    for r in valid:
        v = np.asarray(r.velocity_mps, float)
        p = points.setdefault(int(r.scan_point_index), {'id': r.scan_point_id, 'x_m': float(r.position.x),
                                                        'y_m': float(r.position.y), 'sq': 0.0, 'n': 0,
                                                        'records': 0})
        ok = np.isfinite(v)
        p['sq'] += float(np.sum(v[ok] ** 2))
        p['n'] += int(ok.sum())
        p['records'] += 1
    shape = [{'index': i, 'id': p['id'], 'x_m': p['x_m'], 'y_m': p['y_m'], 'records': p['records'],
              'rms_velocity_mps': float(np.sqrt(p['sq'] / p['n'])) if p['n'] else float('nan')}
             for i, p in sorted(points.items())]
    a['vibration_shape'] = shape
    a['vibration_shape_kind'] = _shape_kind(a, valid)
    a['vibrometer_rms_mps'] = float(np.sqrt(sum(p['sq'] for p in points.values()) /
                                            max(1, sum(p['n'] for p in points.values()))))
    # record-averaged velocity PSD (each record one Hann periodogram: the instrument's own
    # spectrum, 256 Hz / 600 samples = 0.43 Hz lines); records of the most-scanned length only
    n = max({len(r.velocity_mps) for r in valid}, key=lambda L: sum(len(r.velocity_mps) == L for r in valid))
    fsv = float(valid[0].sample_rate_hz)
    segs = [np.nan_to_num(np.asarray(r.velocity_mps, float)) for r in valid if len(r.velocity_mps) == n
            and float(r.sample_rate_hz) == fsv]
    f, p = signal.periodogram(np.vstack(segs), fsv, window='hann', detrend='constant', axis=-1)
    pm = p.mean(axis=0)
    a['arrays'].update({'vib_psd_f': f, 'vib_psd': pm})
    a.update({'vibrometer_psd_peak_hz': _peak(f, pm), 'vibrometer_psd_resolution_hz': float(f[1] - f[0]),
              'vibrometer_sample_rate_hz': fsv, 'vibrometer_record_samples': int(n)})


SWEEP_SPAN_HZ = 2.0   # a gust whose frequency spans more than this over the run is a sweep


def _record_frequency(r):
    """Dominant frequency of a record's reference channel [Hz] (None without a reference): the peak
    of its Hann spectrum zero-padded 64 times, so a tone between the record's 0.43 Hz lines is found
    within a few mHz (5.00 Hz, not the 5.12 Hz line)."""
    x = np.asarray(r.reference_angle_rad, float)
    if x.size < 16 or not np.isfinite(x).all():
        return None
    nfft = max(x.size, min(64 * x.size, 1 << 20))   # 2^20 points at most (a long imported record)
    f, p = signal.periodogram(x, float(r.sample_rate_hz), window='hann', detrend='constant', nfft=nfft)
    return _peak(f, p)


def _shape_kind(a, valid) -> dict:
    """Whether the rms-per-point shape is an operating shape: only when the gust had one frequency
    (a harmonic gust: the same dominant reference frequency in every record, or a /gust stream of
    one frequency). Over a sweep the records of different points saw different gust frequencies,
    so the rms shape mixes them: kind 'sweep', use the FRF operating deflection shapes (rig
    compare / rig report: H1 per point at chosen frequencies) instead."""
    span = a.get('gust_frequency_span_hz')
    freqs = [f for f in (_record_frequency(r) for r in valid) if f is not None]
    line = 1.0 / (len(valid[0].velocity_mps) / float(valid[0].sample_rate_hz))
    ref_span = (max(freqs) - min(freqs)) if freqs else None
    if (span is not None and span > SWEEP_SPAN_HZ) or (ref_span is not None and ref_span > 2 * line):
        return {'kind': 'sweep', 'operating': False,
                'note': 'rms per point over a gust of many frequencies (a sweep or broadband): the points were '
                        'not measured at one gust frequency, so this is not an operating deflection shape '
                        '(the operating shapes are the FRF ones, per frequency)',
                'gust_frequency_span_hz': span, 'reference_frequency_span_hz': ref_span}
    if span is None and ref_span is None:
        return {'kind': 'unknown', 'operating': None,
                'note': 'rms per point; the gust frequency is unknown (no reference, no /gust)'}
    f0 = float(np.median(freqs)) if freqs else a.get('gust_psd_peak_hz')
    return {'kind': 'operating', 'operating': True, 'frequency_hz': f0,
            'note': f'rms per point at one gust frequency ({f0:.2f} Hz): an operating shape (magnitude only)'}


def analyse_run(run) -> dict:
    """Scalars (JSON-ready) and, under 'arrays', the spectra and curves for plots and comparison."""
    a = {'bag': run['bag'], 'custom_data': dict(run.get('custom_data', {})), 'missing_topics': run['missing_topics'], 'sequence_gaps': run['sequence_gaps'],
         'problems': run['problems'], 'skipped': [], 'arrays': {}, 'rate_change': run.get('rate_change', {}),
         'missing_samples': {}, 'holds': run.get('holds', {})}
    if 'gust_rad' in run:
        fs, g = run['fs'], run['gust_rad']
        a['missing_samples']['gust'] = int(np.count_nonzero(~np.isfinite(g)))
        sp = sweep_periods(_filled(g), fs)
        # a period-averaged PSD only for a real sweep (at least two periods of at least a second)
        ok = np.isfinite(sp['period_s']) and sp['period_s'] >= 1.0 and sp['periods_found'] >= 2
        period_n = int(round(sp['period_s'] * fs)) if ok else None
        fg, pg = _psd(np.rad2deg(g), fs, period_n)
        a['arrays'].update({'gust_psd_f': fg, 'gust_psd': pg, 'gust': _filled(g)})
        a.update({'sample_rate_hz': fs, 'sweep': sp, 'period_samples': period_n,
                  'gust_duration_s': g.size / fs,
                  'gust_rms_deg': float(np.rad2deg(np.sqrt(np.nanmean(g ** 2)))),
                  'gust_psd_peak_hz': _peak(fg, pg)})
        fi = run.get('gust_freq_hz')
        if fi is None or not np.isfinite(fi).any():
            fi = frequency_track_hz(_filled(g), fs)
        fi = np.asarray(fi, float)[np.isfinite(fi)]
        if fi.size:
            a['gust_frequency_span_hz'] = float(np.percentile(fi, 95) - np.percentile(fi, 5))
    else:
        a['skipped'].append('gust PSD, sweep periods (no /gust)')
    if 'gust_rad' in run and 'w_over_h' in run:
        _plant_part(run, a)
    else:
        a['skipped'].append('response PSD, rms vs frequency, resonance (need /gust and /wing_state)')
    if run['records']:
        _vibrometer_part(run, a)
    else:
        a['skipped'].append('vibrometer rms, PSD, vibration shape (no /vibrometer/records)')
    return a


def scalars(a) -> dict:
    """The JSON-ready part of analyse_run's result."""
    return {k: v for k, v in a.items() if k not in ('arrays', 'period_samples')}
