"""Residuals of the digital twin (deltawing_bringup/twin/residuals.py), against independent references:
scipy.signal's own welch / csd / coherence on the whole record, the analytic frequency response of
the filter that made the signal (scipy.signal.freqz of the lfilter coefficients), numpy rms of the
finite samples, and exact algebra (a record scaled by 1.5: ratio and |H1| ratio 1.5)."""
import math

import numpy as np
import pytest
from scipy import signal

from deltawing_bringup.twin.residuals import INVALIDATED, Record, TwinMonitor, compare

FS = 256.0
N = 600   # the vibrometer's record (dwell) length


def sdof(zeta, fn=10.0):
    """Mobility s / (s^2 + 2 zeta w s + w^2) of a 2nd-order system, discretised (bilinear)."""
    w = 2 * np.pi * fn
    return signal.bilinear([1.0, 0.0], [1.0, 2 * zeta * w, w * w], fs=FS)


def records(v, g, point=0, n=N, first=0):
    """Cut one long stream into consecutive records (as the instrument does)."""
    return [Record(point, first + k, FS, v[k:k + n], g[k:k + n], sequence=i, scan_point_id=f'P{point}')
            for i, k in enumerate(range(0, v.size - n + 1, n))]


@pytest.fixture(scope='module')
def gust():
    return 0.01 * np.random.default_rng(1).standard_normal(N * 8)


def test_identical_records_give_ratio_one_and_coherence_one(gust):
    """Pure gain v = 0.3 g: the gust -> velocity coherence is exactly 1, as is measured vs model."""
    v = 0.3 * gust[:N]
    r = compare(Record(0, 0, FS, v, gust[:N]), Record(0, 0, FS, v.copy(), gust[:N].copy()))
    assert r.compared and r.n_samples == N
    assert r.rms_ratio == 1.0 and r.residual_rms_mps == 0.0 and r.disagreement == 0.0 and not r.warning
    np.testing.assert_allclose(r.coherence_measured[1:], 1.0, rtol=0, atol=1e-12)
    np.testing.assert_allclose(r.coherence_measured_model[1:], 1.0, rtol=0, atol=1e-12)
    np.testing.assert_allclose(np.abs(r.h1_measured[1:]), 0.3, rtol=1e-12)


def test_spectra_are_scipys_on_a_record_without_nan(gust):
    """Per-segment averaging = scipy.signal.welch / csd / coherence of the whole record."""
    b, a = sdof(0.05)
    v = signal.lfilter(b, a, gust)
    r = compare(Record(0, 0, FS, v, gust), Record(0, 0, FS, 0.9 * v, gust), nperseg=256)
    kw = dict(fs=FS, window='hann', nperseg=256)
    f, pvv = signal.welch(v, **kw)
    _, pgv = signal.csd(gust, v, **kw)
    _, pgg = signal.welch(gust, **kw)
    _, coh = signal.coherence(gust, v, **kw)
    np.testing.assert_array_equal(r.frequency_hz, f)
    np.testing.assert_allclose(r.measured_psd, pvv, rtol=1e-12)
    np.testing.assert_allclose(r.model_psd, 0.81 * pvv, rtol=1e-12)
    np.testing.assert_allclose(r.h1_measured, pgv / pgg, rtol=1e-12)
    np.testing.assert_allclose(r.coherence_measured, coh, rtol=1e-9)   # Nyquist line: roundoff
    np.testing.assert_allclose(r.coherence_model, coh, rtol=1e-9)


def test_a_record_scaled_by_one_and_a_half(gust):
    """measured = 1.5 model: rms ratio 1.5, |H1_m| / |H1_p| = 1.5 at every line, same phase; D = ln 1.5."""
    b, a = sdof(0.04)
    v = signal.lfilter(b, a, gust[:N])
    r = compare(Record(0, 0, FS, 1.5 * v, gust[:N]), Record(0, 0, FS, v, gust[:N]))
    assert r.rms_ratio == pytest.approx(1.5, rel=1e-12)
    assert r.residual_rms_mps == pytest.approx(0.5 * r.model_rms_mps, rel=1e-12)
    np.testing.assert_allclose(np.abs(r.h1_measured) / np.abs(r.h1_model), 1.5, rtol=1e-9)
    np.testing.assert_allclose(np.angle(r.h1_measured), np.angle(r.h1_model), rtol=0, atol=1e-12)
    assert r.disagreement == pytest.approx(math.log(1.5), rel=1e-12) and r.warning


def test_h1_of_a_known_filter_is_its_frequency_response():
    """White noise through a 2nd-order Butterworth (lfilter): H1 = freqz(b, a) within 2 % in
    magnitude and 0.02 rad in phase where |H| >= 0.1 max (8192 samples, 63 Hann segments of 256:
    the estimator's leakage bias, measured 0.55 % and 0.008 rad)."""
    x = np.random.default_rng(3).standard_normal(8192)
    b, a = signal.butter(2, 30.0, fs=FS)
    y = signal.lfilter(b, a, x)
    r = compare(Record(0, 0, FS, y, x), Record(0, 0, FS, y, x))
    _, h = signal.freqz(b, a, worN=r.frequency_hz, fs=FS)
    ok = np.abs(h) >= 0.1 * np.abs(h).max()
    q = r.h1_measured[ok] / h[ok]
    assert ok.sum() > 50
    assert np.abs(np.abs(q) - 1).max() < 0.02 and np.abs(np.angle(q)).max() < 0.02


def _run(measured, model, **kw):
    mon = TwinMonitor(**kw)
    out = []
    for m, p in zip(measured, model):
        assert mon.add_measured(m, 0.0) == []
        out += mon.add_model(p, 0.0)
    return mon, out


def test_a_damping_change_trips_the_warning_and_small_noise_does_not(gust):
    """Model zeta 0.04, tunnel zeta 0.06 (same gust): rms ratio about sqrt(0.04 / 0.06) = 0.82,
    D > 0.1 on every record, WARNING at the third in a row (defaults bound 0.05, warn_after 3).
    Tunnel = model + noise of 1 % of its rms: D < 0.01, no warning."""
    b4, a4 = sdof(0.04)
    b6, a6 = sdof(0.06)
    v4, v6 = signal.lfilter(b4, a4, gust), signal.lfilter(b6, a6, gust)
    model = records(v4, gust)
    mon = TwinMonitor()
    seen = []
    for m, p in zip(records(v6, gust), model):
        mon.add_measured(m, 0.0)
        r, = mon.add_model(p, 0.0)
        seen.append(mon.warning)
        assert r.disagreement > 0.1 and 0.75 < r.rms_ratio < 0.95
    assert seen[:3] == [False, False, True] and all(seen[2:])
    s = mon.summary()
    assert s['warnings'] == 1 and s['above_bound'] == s['pairs'] == len(model) and s['lost'] == 0
    assert 'point P0: disagreement' in mon.warning_reason and '> bound 0.05 for' in mon.warning_reason
    noisy = v4 + 0.01 * np.std(v4) * np.random.default_rng(5).standard_normal(v4.size)
    mon, out = _run(records(noisy, gust), model)
    assert not mon.warning and mon.summary()['above_bound'] == 0
    assert max(r.disagreement for r in out) < 0.01
    assert mon.summary()['measured_over_model_rms']['overall'] == pytest.approx(1.0, abs=1e-3)
    assert mon.summary()['coherence_mean'] > 0.999


def test_dropouts_compare_only_samples_finite_in_both(gust):
    """A dropout (NaN) at sample 900 of the measured record: rms over the samples finite in both
    (numpy), spectra = scipy.signal.welch of the samples before the first segment holding it."""
    b, a = sdof(0.05)
    v = signal.lfilter(b, a, gust[:1024])
    vm, vp = v.copy(), 0.8 * v
    vm[900] = np.nan
    r = compare(Record(0, 0, FS, vm, gust[:1024]), Record(0, 0, FS, vp, gust[:1024]))
    both = np.isfinite(vm) & np.isfinite(vp)
    assert r.n_samples == 1023
    assert r.measured_rms_mps == pytest.approx(np.sqrt(np.mean(vm[both] ** 2)), rel=1e-12)
    assert r.residual_rms_mps == pytest.approx(np.sqrt(np.mean((vm - vp)[both] ** 2)), rel=1e-12)
    # segments start every 128: the one at 768 holds sample 900, those at 0..640 end at 896
    _, ref = signal.welch(v[:896], fs=FS, window='hann', nperseg=256)
    np.testing.assert_allclose(r.measured_psd, ref, rtol=1e-12)
    assert np.all(np.isfinite(r.h1_measured[1:]))


def test_pairing_out_of_order_lost_invalidated_and_duplicates(gust):
    """Predictions first or later pair by (point, first index); a measured record without a
    prediction for pair_timeout_s is lost; an INVALIDATED prediction is reported, not compared."""
    v = 0.2 * gust
    meas, pred = records(v, gust), records(v, gust)
    mon = TwinMonitor(pair_timeout_s=5.0)
    assert mon.add_model(pred[1], 0.0) == []            # the prediction before its measurement
    assert mon.add_measured(meas[0], 0.0) == []
    r, = mon.add_measured(meas[1], 1.0)
    assert r.measured is meas[1] and r.model is pred[1] and r.compared
    assert mon.add_measured(meas[1], 1.5) == []          # a duplicate
    pred[2].status, pred[2].status_reason = INVALIDATED, 'gap in the gust'
    mon.add_measured(meas[2], 2.0)
    r, = mon.add_model(pred[2], 2.0)
    assert not r.compared and r.reason == 'model record invalidated: gap in the gust' and not r.warning
    assert mon.expire(4.9) == [] and mon.expire(5.1) == [meas[0]]
    assert mon.t_resolved_s == pytest.approx(meas[2].t_end_s)
    s = mon.summary()
    assert (s['pairs'], s['compared'], s['not_compared'], s['lost'], s['duplicates']) == (2, 1, 1, 1, 1)


def test_summary_ratio_is_pooled_over_samples(gust):
    """overall = sqrt(sum of measured squares / sum of model squares), per point likewise."""
    v = 0.2 * gust
    m0, p0 = records(1.1 * v[:N], gust[:N], 0), records(v[:N], gust[:N], 0)
    m1, p1 = records(0.7 * v[N:3 * N], gust[N:3 * N], 1), records(v[N:3 * N], gust[N:3 * N], 1)
    mon, _ = _run(m0 + m1, p0 + p1)
    s = mon.summary()['measured_over_model_rms']
    num = np.sum((1.1 * v[:N]) ** 2) + np.sum((0.7 * v[N:3 * N]) ** 2)
    assert s['overall'] == pytest.approx(np.sqrt(num / np.sum(v[:3 * N] ** 2)), rel=1e-12)
    assert s['per_point'] == pytest.approx({'P0': 1.1, 'P1': 0.7}, rel=1e-12)


def test_malformed_records_are_refused_in_one_line_never_raised(gust):
    """as_record: a reference channel of 300 samples against a 600-sample velocity, a sample rate
    of 0 or NaN, are a ValueError naming the fault (the node logs it and counts it); compare of a
    pair whose reference length differs is 'not compared' with the reason, not numpy's broadcast
    error; the well-formed control compares."""
    from deltawing_bringup.twin.residuals import as_record
    good = {'scan_point_index': 0, 'first_sample_index': 0, 'sample_rate_hz': FS, 'sequence': 3,
            'velocity_mps': gust[:N], 'reference_angle_rad': gust[:N]}
    assert as_record(good).velocity_mps.size == N
    for bad, word in (({'reference_angle_rad': gust[:300]}, 'reference channel of 300 samples'),
                      ({'sample_rate_hz': 0.0}, 'sample rate 0.0'), ({'sample_rate_hz': math.nan}, 'sample rate nan')):
        with pytest.raises(ValueError, match=word):
            as_record({**good, **bad})
    m = Record(0, 0, FS, gust[:N], gust[:N])
    p = Record(0, 0, FS, gust[:N], gust[:300])
    r = compare(m, p)
    assert not r.compared and 'reference of 300 samples' in r.reason
    assert compare(m, Record(0, 0, FS, gust[:N], gust[:N])).compared
