"""The model vibrometer (vibrometer.follow.RecordPredictor) against the real instrument
(vibrometer.instrument.Vibrometer, noise and dropouts off): on the same wing-state stream the
predicted record at a measured record's point and samples is the instrument's record there, through
the same anti-alias filter and sampler, whatever the chunking; gaps invalidate the same records."""
import numpy as np
import pytest

from vibrometer.follow import MeasuredRecord, RecordPredictor
from vibrometer.instrument import InstrumentSettings, Vibrometer
from vibrometer.scan import STATUS_INVALIDATED, STATUS_VALID, ScanSchedule, points_from_xy
from vibrometer.shapes import mode_values_at

C = 0.381
X, Y = np.array([0.0, C, C, 0.5 * C]), np.array([0.0, 0.0, C, 0.1 * C])
TRI = np.array([[0, 1, 3], [1, 2, 3], [0, 3, 2]])
# three mode shapes, linear on each triangle (the interpolation is then exact)
SHAPES = np.array([[0.0, 1.0, 2.0, 0.3], [0.5, -1.0, 1.5, 0.0], [1.0, 0.2, -0.7, 0.4]])
DT = 0.0254 / 20.0     # the plant's step at 20 m/s
N_STEPS = int(10.0 / DT)
SETTINGS = InstrumentSettings()        # 256 Hz, 600 samples, the shipped filter


def wing_state():
    t = (np.arange(N_STEPS) + 1) * DT
    q_dot = 0.2 * np.column_stack([np.sin(2 * np.pi * 7.4 * t), 0.3 * np.sin(2 * np.pi * 29 * t + 1),
                             0.1 * np.sin(2 * np.pi * 61 * t + 2) + 0.05 * np.sin(2 * np.pi * 150 * t)])
    gust = 0.01 * np.sin(2 * np.pi * 7.4 * (t - DT))
    return q_dot, gust


def chunks(rng, skip=None):
    """(first step, n) pieces of random length; skip: a (lo, hi) range of steps never fed (a gap)."""
    k = 0
    while k < N_STEPS:
        n = min(int(rng.integers(1, 200)), N_STEPS - k)
        if skip and k < skip[1] and k + n > skip[0]:
            n = (skip[0] - k) if k < skip[0] else (skip[1] - k)
            if k >= skip[0]:
                k = skip[1]
                continue
        yield k, n
        k += n


def feed_vibrometer(points, skip=None, seed=1):
    q_dot, gust = wing_state()
    sched = ScanSchedule(points, 600, 0, 0, cycles=None)
    vib = Vibrometer(SETTINGS, sched, mode_values_at(X, Y, TRI, SHAPES, points))
    recs = []
    for k, n in chunks(np.random.default_rng(seed), skip):
        recs += vib.feed(k, (k + 1) * DT, DT, q_dot[k:k + n], gust[k:k + n])
    return recs


def measured(rec):
    return MeasuredRecord(rec.sequence, rec.point, rec.sample_rate_hz, rec.first_sample_index, rec.velocity_mps.size)



def _predict_across_gap(skip, **kw):
    """(the instrument's records, the predictor's) at the tip point for a wing-state stream with
    the plant steps skip[0]..skip[1] missing, fed in random chunks."""
    point = points_from_xy([(0.95 * C, 0.9 * C)])
    ref = feed_vibrometer(point, skip)
    q_dot, gust = wing_state()
    pred = RecordPredictor(SETTINGS, X, Y, TRI, SHAPES, **kw)
    for r in ref:
        pred.add(measured(r))
    out = []
    for k, n in chunks(np.random.default_rng(9), skip):
        out += pred.feed_state(k, (k + 1) * DT, DT, q_dot[k:k + n], gust[k:k + n])
    return ref, out + pred.end()

def test_predicted_records_are_the_instruments_records():
    """Same velocity and reference as Vibrometer.feed (1e-12 of the peak), other chunking; a
    measured record given before the model covers it comes out with the chunk that covers it."""
    point = points_from_xy([(0.95 * C, 0.9 * C)])
    ref = feed_vibrometer(point)
    assert len(ref) == 3 and all(r.status == STATUS_VALID for r in ref)
    q_dot, gust = wing_state()
    pred = RecordPredictor(SETTINGS, X, Y, TRI, SHAPES)
    out = []
    for r in ref[:2]:                     # measured first: pending until the model reaches them
        assert pred.add(measured(r)) == []
    assert pred.pending == 2
    for k, n in chunks(np.random.default_rng(7)):
        got = pred.feed_state(k, (k + 1) * DT, DT, q_dot[k:k + n], gust[k:k + n])
        for g in got:   # out as soon as the model's samples reach the record's last one
            assert pred.covered_until >= g.first_sample_index + 600 > pred.covered_until - 1 - int(256 * 200 * DT) - 1
        out += got
    out += pred.add(measured(ref[2]))     # measured after the model covered it: at once
    assert len(out) == 3 and pred.pending == 0
    for r, p in zip(ref, out):
        assert (p.first_sample_index, p.sample_rate_hz, p.point) == (r.first_sample_index, 256.0, r.point)
        assert p.status == STATUS_VALID and p.status_reason == ''
        peak = np.abs(r.velocity_mps).max()
        assert np.abs(p.velocity_mps - r.velocity_mps).max() < 1e-12 * peak
        assert np.abs(p.reference_angle_rad - r.reference_angle_rad).max() < 1e-12 * 0.01


def test_a_model_gap_invalidates_the_records_the_instrument_invalidates():
    """Steps 2000..2299 never fed (0.38 s, in the first record): the records the instrument invalidates (the
    one across the gap; those starting within its filter's settling time) are invalidated with the reason, the
    others equal; nothing is dropped."""
    ref, out = _predict_across_gap((2000, 2300))
    assert len(out) == len(ref) == 3
    assert [p.status for p in out] == [r.status for r in ref] == [STATUS_INVALIDATED, STATUS_VALID, STATUS_VALID]
    assert 'model gap: steps 2000..2299 missing' in out[0].status_reason
    for r, p in zip(ref, out):
        if r.status == STATUS_VALID:
            assert np.abs(p.velocity_mps - r.velocity_mps).max() < 1e-12 * np.abs(r.velocity_mps).max()


def test_records_the_model_cannot_cover_go_out_invalidated():
    """Before the model's first state, off the mesh, at another sample rate, after the model's
    end: each goes out STATUS_INVALIDATED with its reason and NaN where there is no prediction."""
    q_dot, gust = wing_state()
    pred = RecordPredictor(SETTINGS, X, Y, TRI, SHAPES)
    k0 = 1000                                            # the model starts at 1.27 s
    pred.feed_state(k0, (k0 + 1) * DT, DT, q_dot[k0:4000], gust[k0:4000])
    pt = points_from_xy([(0.95 * C, 0.9 * C)])[0]
    early = pred.add(MeasuredRecord(0, pt, 256.0, 0, 600))
    assert len(early) == 1 and early[0].status == STATUS_INVALIDATED
    assert "samples before the model's first" in early[0].status_reason
    assert np.isnan(early[0].velocity_mps[:320]).all() and np.isfinite(early[0].velocity_mps[-100:]).all()
    other = pred.add(MeasuredRecord(1, pt, 512.0, 0, 600))
    assert other[0].status == STATUS_INVALIDATED and 'sampled at 512 Hz' in other[0].status_reason
    late = pred.add(MeasuredRecord(2, pt, 256.0, 1200, 600))
    assert late == [] and pred.pending == 1          # waits for the model
    out = pred.end()
    assert len(out) == 1 and out[0].status == STATUS_INVALIDATED
    assert 'the model stream ended' in out[0].status_reason
    covered = pred.covered_until - 1200
    assert np.isfinite(out[0].velocity_mps[:covered]).all() and np.isnan(out[0].velocity_mps[covered:]).all()
    # a point on the plate but off the published mesh (here a mesh of the rear corner only)
    part = RecordPredictor(SETTINGS, [0.5 * C, C, C], [0.0, 0.0, 0.5 * C], [[0, 1, 2]], SHAPES[:, :3])
    part.feed_state(0, DT, DT, q_dot[:100], gust[:100])
    off = part.add(MeasuredRecord(0, pt, 256.0, 5, 5))
    assert off[0].status == STATUS_INVALIDATED and 'not on the plant' in off[0].status_reason
    inside = part.add(MeasuredRecord(1, points_from_xy([(0.9 * C, 0.1 * C)])[0], 256.0, 5, 5))
    assert inside[0].status == STATUS_VALID                   # the control: a point on that mesh


def test_after_a_model_gap_the_structure_settles_then_records_agree():
    """Rule model_settle_s = max(SETTLE_S, 3 / min(zeta 2 pi f)) (reference: by hand, 3 / (0.04 2 pi
    7.4 Hz) = 1.613 s). Steps 3000..3099 never fed (3.81 s, in the record from 2.34 s): with that
    settling the record after it (from 4.69 s < 3.94 + 1.61 s) is invalidated too, with the reason;
    the instrument (filter settling 0.5 s only) keeps it; the record after is the instrument's."""
    from vibrometer.follow import model_settle_s
    ts = model_settle_s([7.4, 29.0, 61.0], [0.04, 0.04, 0.04])
    assert ts == pytest.approx(3.0 / (0.04 * 2 * np.pi * 7.4))
    assert model_settle_s([7.4], [0.5]) == pytest.approx(0.5)          # never below the filter's
    ref, out = _predict_across_gap((3000, 3100), settle_s=ts)
    assert [r.status for r in ref] == [STATUS_INVALIDATED, STATUS_VALID, STATUS_VALID]
    assert [p.status for p in out] == [STATUS_INVALIDATED, STATUS_INVALIDATED, STATUS_VALID]
    assert '1.613 s of settling' in out[1].status_reason
    assert np.abs(out[2].velocity_mps - ref[2].velocity_mps).max() < 1e-12 * np.abs(ref[2].velocity_mps).max()


def test_malformed_input_is_refused_and_changes_nothing():
    """A wing-state chunk whose q_dot is not n_modes wide, a record at 0 or NaN Hz: ValueError,
    and the predictor goes on as if they never came (control: the same stream without them)."""
    q_dot, gust = wing_state()
    pred = RecordPredictor(SETTINGS, X, Y, TRI, SHAPES)
    pt = points_from_xy([(0.95 * C, 0.9 * C)])[0]
    with pytest.raises(ValueError):
        pred.feed_state(0, DT, DT, q_dot[:10].ravel()[:-1], gust[:10])
    for fs in (0.0, float('nan')):
        with pytest.raises(ValueError):
            pred.add(MeasuredRecord(0, pt, fs, 0, 600))
    assert pred.pending == 0 and pred.covered_until == 0
    pred.add(MeasuredRecord(0, pt, 256.0, 600, 600))
    out = pred.feed_state(0, DT, DT, q_dot[:4000], gust[:4000])
    ctl = RecordPredictor(SETTINGS, X, Y, TRI, SHAPES)
    ctl.add(MeasuredRecord(0, pt, 256.0, 600, 600))
    exp = ctl.feed_state(0, DT, DT, q_dot[:4000], gust[:4000])
    assert len(out) == len(exp) == 1 and np.array_equal(out[0].velocity_mps, exp[0].velocity_mps)


def _ldv_and_model(daq_rate_hz):
    """(the ingest's LDV records of a velocity signal at the DAQ rate, tunnel/ldv.py LdvRecords, and
    the model vibrometer's records predicted from the same signal at the 787 Hz plant rate; daq_rate_hz
    None: the plant-rate path of the emulated vibrometer)."""
    from deltawing_bringup.tunnel import channel_map
    from deltawing_bringup.tunnel.ldv import LdvRecords
    cmap = channel_map.load('channel_map_emulated.yaml')
    fd = cmap.daq['sample_rate_hz']

    def v(t):
        return 0.2 * np.sin(2 * np.pi * 7.4 * t) + 0.06 * np.sin(2 * np.pi * 29 * t + 1) + 0.02 * np.sin(2 * np.pi * 61 * t)

    def g(t):
        return 0.01 * np.sin(2 * np.pi * 7.4 * t + 0.3)
    ldv = LdvRecords(cmap.channel('ldv'), cmap.records)
    tk = np.arange(int(8.0 * fd)) / fd
    recs = []
    for k in range(0, tk.size, 128):                               # the DAQ's 128-sample blocks
        recs += ldv.feed(k, fd, v(tk[k:k + 128]), g(tk[k:k + 128]))
    # one mode, 1 everywhere on a mesh around the plate: the model's beam velocity is q_dot d_z
    x, y = np.array([0.0, 1.0, 1.0, 0.0]), np.array([0.0, 0.0, 1.0, 1.0])
    settings = InstrumentSettings(sample_rate_hz=cmap.records['sample_rate_hz'])
    pred = RecordPredictor(settings, x, y, np.array([[0, 1, 2], [0, 2, 3]]), np.ones((1, 4)), keep_s=20.0,
                           daq_rate_hz=daq_rate_hz)
    tn = np.arange(int(8.1 / DT)) * DT
    d_z = recs[0].point.normal_gain
    out = []
    for k in range(0, tn.size, 97):
        out += pred.feed_state(k, tn[k], DT, v(tn[k:k + 97])[:, None] / d_z, g(tn[k:k + 97]))
    for r in recs:
        out += pred.add(measured(r))
    out += pred.end()
    assert len(out) == len(recs) >= 3 and all(o.status == STATUS_VALID for o in out)
    return recs, out


def _gap(recs, out, field):
    meas = np.concatenate([getattr(r, field) for r in recs])
    model = np.concatenate([getattr(o, field) for o in out])
    return np.sqrt(np.mean((model - meas) ** 2)) / np.sqrt(np.mean(meas ** 2))


def test_daq_rate_chain_predicts_the_ingests_ldv_records():
    """Reference: tunnel/ldv.py LdvRecords (the instrument at the 2560 Hz DAQ rate) on the signal
    sampled at the DAQ instants. The model vibrometer with the DAQ rate, fed the same signal at the
    787 Hz plant rate, agrees sample by sample to 1e-3 of the rms (velocity and reference); the
    plant-rate path (no DAQ rate known) does not (the two filters' delays differ: several %)."""
    recs, out = _ldv_and_model(2560.0)
    assert _gap(recs, out, 'velocity_mps') < 1e-3
    assert _gap(recs, out, 'reference_angle_rad') < 1e-3
    recs, out = _ldv_and_model(None)
    assert _gap(recs, out, 'velocity_mps') > 1e-2


def test_streamed_daq_chain_is_the_whole_stream_spline_whatever_the_chunking():
    """Reference: scipy CubicSpline through all the plant's steps (and the rest node before them) at the
    DAQ instants, then AntiAliasSampler at the DAQ rate in one push (rig calibrate's former LDV model).
    antialias.DaqRateSampler fed random chunks, then flush(): the same samples to 1e-6 of the peak."""
    from scipy.interpolate import CubicSpline
    from vibrometer.antialias import AntiAliasSampler, DaqRateSampler
    q_dot, gust = wing_state()
    x = np.column_stack([q_dot, gust])[:int(4.0 / DT)]
    t = (np.arange(x.shape[0]) + 1) * DT
    fd = 2560.0
    k = np.arange(int(np.ceil(t[0] * fd)), int(np.floor(t[-1] * fd)) + 1)
    daq = CubicSpline(np.r_[0.0, t], np.vstack([np.zeros((1, 4)), x]), axis=0)(k / fd)
    ref_idx, ref = AntiAliasSampler(4).push(int(k[0]), k[0] / fd, 1 / fd, daq)
    s, got, n = DaqRateSampler(4, fd), [], 0
    rng = np.random.default_rng(4)
    while n < x.shape[0]:
        m = int(rng.integers(1, 120))
        got.append(s.push(n, t[n], DT, x[n:n + m]))
        n += m
    got.append(s.flush())
    idx, vals = np.concatenate([g[0] for g in got]), np.concatenate([g[1] for g in got])
    np.testing.assert_array_equal(idx, ref_idx)
    assert np.max(np.abs(vals - ref)) < 1e-6 * np.max(np.abs(ref))
