"""The twin's part of `rig report` (no ROS): summary numbers and twin.png from a bag's records.

read_twin(bag) takes /vibrometer/records (measured), /model/vibrometer/records (predicted) and
/twin/residuals (the live verdicts, if recorded) out of a bag (bag/contents.py, the reader
run_analysis uses). twin_summary(measured, model, residuals) pairs and compares the records again
with the node's own code (residuals.TwinMonitor: same pairing, metrics and warning streak, no
timeout: a measured record without its prediction in the bag is lost) and returns
summary['twin']; twin_png draws the representative pair (the compared pair of median
disagreement). twin_report(bag, out_dir) does all three: what `rig report` calls.
Records may be messages (rclpy or rosbags-decoded) or dicts with the VibrometerRecord field names.
"""
from __future__ import annotations

import os

import numpy as np

from deltawing_contract import parameters, topics

from .residuals import TwinMonitor, as_record

MEASURED, MODEL, RESIDUALS = topics.VIBROMETER_RECORDS.name, topics.MODEL_RECORDS.name, topics.TWIN_RESIDUALS.name


def read_twin(bag_path) -> dict:
    """{'measured': [...], 'model': [...], 'residuals': [...], 'problems': [...]}: the decoded messages."""
    from ..bag.contents import load
    c = load(bag_path, [MEASURED, MODEL, RESIDUALS], require_messages=False)
    return {'measured': [m for _, m in c.decoded(MEASURED)], 'model': [m for _, m in c.decoded(MODEL)],
            'residuals': [m for _, m in c.decoded(RESIDUALS)], 'problems': list(c.problems)}


def _defaults():
    t = parameters.table('twin_residuals')
    return t['bound'].default, t['nperseg'].default, t['warn_after'].default


def _field(m, name):
    return m.get(name) if isinstance(m, dict) else getattr(m, name)


def compare_all(records_measured, records_model, bound=None, nperseg=None, warn_after=None):
    """(TwinMonitor, [Residual]) of every pair, in the measured records' sequence order."""
    b, n, w = _defaults()
    mon = TwinMonitor(b if bound is None else bound, n if nperseg is None else nperseg, warn_after=w if
                      warn_after is None else warn_after)
    for m in records_model:
        mon.add_model(as_record(m))
    out = []
    for rec in sorted((as_record(m) for m in records_measured), key=lambda r: (r.sequence, r.first_sample_index)):
        out += mon.add_measured(rec)
    mon.finish()
    return mon, out


def live_nperseg(residual_msgs, records_measured):
    """The segment length the live node used, from its frequency grid as compare made it:
    df = fs / L (L = min(nperseg, record length), odd or even), fs the measured records'. None
    without a grid."""
    for r in residual_msgs:
        f = np.asarray(_field(r, 'frequency_hz'), float)
        if f.size > 1 and f[1] > f[0]:
            fs = next((float(_field(m, 'sample_rate_hz')) for m in records_measured), None)
            if fs is None:
                fs = 2.0 * f[-1]
            return int(round(fs / (f[1] - f[0])))
    return None


def twin_summary(records_measured, records_model, residual_msgs=None, *, bound=None, nperseg=None,
                 warn_after=None) -> dict | None:
    s = _summary(records_measured, records_model, residual_msgs, bound, nperseg, warn_after)
    return None if s is None else s[0]


def _summary(records_measured, records_model, residual_msgs, bound, nperseg, warn_after):
    """summary['twin'] (residuals.RunSummary.summary(): measured_over_model_rms overall and per point,
    coherence_mean, pairs, warnings, lost, bound, ...); None when there is no model record.

    bound and nperseg: given, else those of the recorded residuals (the live run's), else the
    twin_residuals defaults (deltawing_contract/parameters.py). With residual_msgs, 'live' holds
    what the node published: residuals, how many were above the bound, the largest disagreement."""
    if not records_model:
        return None
    residual_msgs = list(residual_msgs or [])
    if residual_msgs:
        first = residual_msgs[0]
        bound = float(_field(first, 'bound')) if bound is None else bound
        if nperseg is None:
            nperseg = live_nperseg(residual_msgs, records_measured)
    mon, res = compare_all(records_measured, records_model, bound, nperseg, warn_after)
    s = mon.summary()
    s['nperseg'] = mon.nperseg
    if residual_msgs:
        d = [float(_field(r, 'disagreement')) for r in residual_msgs]
        d = [x for x in d if np.isfinite(x)]
        s['live'] = {'residuals': len(residual_msgs),
                     'above_bound': sum(bool(_field(r, 'warning')) for r in residual_msgs),
                     'disagreement_max': max(d) if d else float('nan')}
    return s, res


def representative(residuals):
    """The compared pair of median disagreement (the first of two in the middle), or None."""
    done = [r for r in residuals if r.compared and r.frequency_hz.size]
    if not done:
        return None
    order = sorted(range(len(done)), key=lambda i: (done[i].disagreement, i))
    return done[order[(len(done) - 1) // 2]]


def twin_png(records_measured, records_model, out_dir, *, bound=None, nperseg=None, residuals=None) -> str | None:
    """twin.png: the representative pair, measured and model on the same axes: velocity, PSD, H1
    magnitude and phase, coherence. The file name, or None without a compared pair. residuals:
    compare_all's, if already computed (else computed here)."""
    res = residuals if residuals is not None else compare_all(records_measured, records_model, bound, nperseg)[1]
    r = representative(res)
    if r is None:
        return None
    from ..compare.figures import _pyplot, _save
    plt = _pyplot()
    m, p = r.measured, r.model
    t = (m.first_sample_index + np.arange(m.velocity_mps.size)) / m.sample_rate_hz
    f = r.frequency_hz
    fig, ax = plt.subplots(5, 1, figsize=(9, 15))
    name = m.scan_point_id or str(m.scan_point_index)
    ax[0].plot(t, m.velocity_mps, '-', label='measured')
    ax[0].plot(t, p.velocity_mps, '--', label='model')
    ax[0].set(title=f'point {name}, record {m.sequence}: rms measured/model {r.rms_ratio:.3f}, disagreement '
                    f'{r.disagreement:.3g} (bound {r.bound:g})', xlabel='time [s]', ylabel='velocity [m/s]')
    ax[1].semilogy(f[1:], r.measured_psd[1:], '-', label='measured')
    ax[1].semilogy(f[1:], r.model_psd[1:], '--', label='model')
    ax[1].set(title='velocity PSD (Welch, Hann)', ylabel='(m/s)$^2$/Hz')
    ax[2].semilogy(f[1:], np.abs(r.h1_measured[1:]), '-', label='measured')
    ax[2].semilogy(f[1:], np.abs(r.h1_model[1:]), '--', label='model')
    ax[2].set(title='|H1| gust angle -> velocity', ylabel='(m/s)/rad')
    ax[3].plot(f, np.angle(r.h1_measured), '-', label='measured')
    ax[3].plot(f, np.angle(r.h1_model), '--', label='model')
    ax[3].set(title='phase of H1', ylabel='rad')
    ax[4].plot(f, r.coherence_measured, '-', label='gust -> measured')
    ax[4].plot(f, r.coherence_model, '--', label='gust -> model')
    ax[4].plot(f, r.coherence_measured_model, ':', label='model -> measured')
    ax[4].set(title='coherence', ylabel='[1]', ylim=(0, 1.05))
    band = f[r.band]
    for a in ax[1:]:
        if band.size:
            a.axvspan(band.min(), band.max(), color='0.9', zorder=0)
        a.set(xlabel='frequency [Hz]', xlim=(0, m.sample_rate_hz / 2))
    for a in ax:
        a.legend(loc='best')
    _save(plt, fig, out_dir, 'twin.png')
    return 'twin.png'


def twin_report(bag_path, out_dir) -> dict | None:
    """summary['twin'] of a bag and twin.png in out_dir (summary['twin']['figure']); None without model records."""
    t = read_twin(bag_path)
    got = _summary(t['measured'], t['model'], t['residuals'], None, None, None)
    if got is None:
        return None
    s, res = got
    os.makedirs(out_dir, exist_ok=True)
    s['figure'] = twin_png(t['measured'], t['model'], out_dir, residuals=res)   # compared once
    return s
