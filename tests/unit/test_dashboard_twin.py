"""Dashboard views of the digital twin and the flutter-margin monitor (library level: messages built
with the real delta_wing_msgs classes, fed to Dashboard, the .rrd read back with rerun's dataframe
API). The x-y plots are read back through their own tick labels: two labelled ticks per axis give
the drawing -> data map, so a plot that draws the numbers fed at the wrong place fails."""
import numpy as np
import pytest
import rerun as rr
from delta_wing_msgs.msg import FlutterMargin, TwinResidual, VibrometerRecord, WingStateChunk

from deltawing_bringup.dashboard import Dashboard, E, blueprint
from deltawing_bringup.dashboard.paths import T
from rigtest.rrd import Rrd

FS = 256.0
N = 256


def _stamp(msg, t):
    msg.header.stamp.sec, msg.header.stamp.nanosec = int(t), int(round((t - int(t)) * 1e9))
    msg.header.frame_id = 'tunnel'
    return msg


def _record(seq, t, v):
    m = _stamp(VibrometerRecord(), t)
    m.sequence, m.scan_point_index, m.scan_point_id = seq, 3, 'P3'
    m.sample_rate_hz, m.first_sample_index = FS, int(round(t * FS))
    m.velocity_mps = v.tolist()
    m.reference_angle_rad = np.zeros(v.size).tolist()
    return m


def _residual(seq, t, f, psd, disagreement, bound=0.2):
    m = _stamp(TwinResidual(), t)
    m.sequence = m.measured_sequence = m.model_sequence = seq
    m.scan_point_index, m.scan_point_id = 3, 'P3'
    m.sample_rate_hz, m.n_samples = FS, N
    m.measured_rms_mps, m.model_rms_mps = 0.01 * (1 + seq), 0.01
    m.rms_ratio = m.measured_rms_mps / m.model_rms_mps
    m.residual_rms_mps = 0.001
    m.frequency_hz = f.tolist()
    m.measured_psd, m.model_psd = psd.tolist(), (10.0 * psd).tolist()   # model a decade above
    m.h1_measured_mag, m.h1_model_mag = (np.sqrt(psd) * 1e3).tolist(), (np.sqrt(psd) * 2e3).tolist()
    m.h1_measured_phase_rad = np.linspace(-3.0, 3.0, f.size).tolist()
    m.h1_model_phase_rad = np.linspace(-2.0, 2.0, f.size).tolist()
    m.coherence_measured = np.linspace(0.1, 0.95, f.size).tolist()
    m.coherence_model = np.full(f.size, 0.99).tolist()
    m.disagreement, m.bound, m.warning = disagreement, bound, disagreement > bound
    return m


def _axis(pos, labels):
    """From a plot's tick points and labels: (a_x, b_x, a_y, b_y) with value = a + b * coordinate
    (value: log10 for '1e-6' / 'Hz' ticks on log axes, the number itself on linear axes)."""
    xs, ys = [], []
    for (x, y), lab in zip(pos, labels):
        if lab.endswith(' Hz'):
            xs.append((x, np.log10(float(lab[:-3]))))
        elif lab.endswith(' m/s') or lab.endswith(' Pa'):
            xs.append((x, float(lab.split()[0])))
        elif lab.startswith('1e'):
            ys.append((y, float(lab[2:])))
        else:
            ys.append((y, float(lab)))

    def fit(pairs):
        (c0, v0), (c1, v1) = pairs[0], pairs[-1]
        b = (v1 - v0) / (c1 - c0)
        return v0 - b * c0, b
    return (*fit(xs), *fit(ys))


def _plot(r, path, line):
    """The last drawing of a plot's line as data (x, y) through the plot's own ticks."""
    _, ticks = r.column(f'{path}/ticks', 'Points2D:positions')
    _, labels = r.column(f'{path}/ticks', 'Points2D:labels')
    ax, bx, ay, by = _axis(np.asarray(ticks[-1]), labels[-1])
    _, strips = r.column(f'{path}/{line}', 'LineStrips2D:strips')
    return [(ax + bx * np.asarray(s)[:, 0], ay + by * np.asarray(s)[:, 1]) for s in strips[-1]]


@pytest.fixture(scope='module')
def twin_rrd(tmp_path_factory):
    path = tmp_path_factory.mktemp('twin') / 'twin.rrd'
    rec = rr.RecordingStream('test', recording_id='twin')
    rec.save(path, default_blueprint=blueprint(30.0))   # as outputs.open_recording
    dash = Dashboard(rec, spectra_fmax_hz=60.0)
    rng = np.random.default_rng(7)
    f = np.arange(129) * FS / 256          # 1 Hz bins to 128 Hz
    psd = 1e-6 / (1.0 + (f / 10.0) ** 4)
    fed = {'meas': [], 'model': [], 'res': []}
    disagreements = [0.05, 0.1, 0.3, 0.4, 0.1, 0.05]       # warns on records 2 and 3
    for seq, d in enumerate(disagreements):
        t = 1.0 + seq * N / FS
        v = rng.standard_normal(N) * 0.01
        vm = 0.9 * v
        dash.vibrometer_record(_record(seq, t, v))
        dash.model_vibrometer_record(_record(seq, t, vm))
        dash.model_vibrometer_record(_record(seq, t, vm))     # a re-sent record logs nothing new
        res = _residual(seq, t, f, psd, d)
        dash.twin_residual(res)
        fed['meas'].append(v), fed['model'].append(vm), fed['res'].append(res)
    w = _stamp(WingStateChunk(), 1.0)
    w.first_step_index, w.dt_s, w.n_modes, w.airspeed_mps, w.thickness_m = 0, 1e-3, 1, 20.0, 0.002
    w.w_m, w.w_dot_mps = (np.arange(100) * 1e-5).tolist(), np.zeros(100).tolist()
    w.q = w.q_dot = np.zeros(100).tolist()
    dash.model_wing_state(w)
    dash.finish()
    rec.disconnect()
    return Rrd(path), dash, fed, f, psd


def test_model_and_measured_velocity_and_the_agreement_series(twin_rrd):
    """Reference: the records and residuals fed. Measured and model samples, sample for sample at
    their times (re-sent model record not doubled); rms ratio, disagreement and bound per record;
    warning markers exactly on the two warning records; the warning logged once raised, once cleared."""
    r, dash, fed, _, _ = twin_rrd
    t, v = r.series(E['vib'])
    assert np.array_equal(v, np.concatenate(fed['meas']))
    tm, vm = r.series(T['model_vib'])
    assert np.array_equal(vm, np.concatenate(fed['model'])) and np.array_equal(tm, t)
    assert np.allclose(np.diff(tm[:N]) * 1e-9, 1 / FS, atol=2e-9)
    res = fed['res']
    t_res = np.array([m.header.stamp.sec * 10**9 + m.header.stamp.nanosec for m in res])
    for path, field in ((T['rms_ratio'], 'rms_ratio'), (f"{T['agreement']}/disagreement", 'disagreement'),
                        (f"{T['agreement']}/bound", 'bound'), (f"{T['rms']}/measured", 'measured_rms_mps')):
        tt, vv = r.series(path)
        assert np.array_equal(vv, [getattr(m, field) for m in res]) and np.array_equal(tt, t_res), path
    tw, vw = r.series(f"{T['agreement']}/warning")
    assert np.array_equal(vw, [0.3, 0.4]) and np.array_equal(tw, t_res[[2, 3]])
    assert dash.counts['twin_residual'] == 6 and dash.counts['twin_warnings'] == 2
    tl, text = r.column(T['log'], 'TextLog:text')
    text = [x[0] for x in text if x]
    assert len(text) == 2 and text[0].startswith('WARNING') and 'agrees again' in text[1], text
    assert np.array_equal(tl, t_res[[2, 4]])
    _, docs = r.column(T['verdict'], 'TextDocument:text')
    assert ['WARNING' in d[0] for d in docs] == [m.warning for m in res]
    _, wh = r.series(T['model_w_over_h'])
    assert np.allclose(wh, np.arange(100) * 1e-5 / 0.002)


def test_spectra_overlays_read_back_through_their_ticks(twin_rrd):
    """Reference: the last residual's arrays. Read through the plot's own tick labels, the PSD
    lines give back the frequencies within [0.5 Hz (the first bin above it), 60 Hz] and the PSDs
    measured and model (a decade apart) to 0.1 %; the phase and the coherence the same way."""
    r, _, fed, f, psd = twin_rrd
    last = fed['res'][-1]
    band = (f >= 1.0) & (f <= 60.0)
    for line, ref in (('measured', psd), ('model', 10 * psd)):
        [(lf, lp)] = _plot(r, T['psd'], line)
        assert np.allclose(10 ** lf, f[band], rtol=1e-4), line
        assert np.allclose(10 ** lp, ref[band], rtol=1e-3), line
    [(lf, lh)] = _plot(r, T['h1_mag'], 'model')
    assert np.allclose(10 ** lh, np.asarray(last.h1_model_mag)[band], rtol=1e-3)
    [(lf, ph)] = _plot(r, T['h1_phase'], 'measured')
    assert np.allclose(ph, np.asarray(last.h1_measured_phase_rad)[band], atol=1e-4)
    [(lf, coh)] = _plot(r, T['coherence'], 'measured')
    assert np.allclose(coh, np.asarray(last.coherence_measured)[band], atol=1e-4)


def _margin(t, U, zeta, zstd, fr, F_norm, u_f=np.nan, lo=np.nan, hi=np.nan, used=()):
    m = _stamp(FlutterMargin(), t)
    m.airspeed_mps, m.dynamic_pressure_pa = U, 0.5 * 1.2 * U * U
    m.window_s, m.n_records = 10.0, 8
    m.frequency_hz, m.damping_ratio = list(fr), list(zeta)
    m.frequency_std_hz, m.damping_ratio_std = [0.01 * x for x in fr], list(zstd)
    m.margin, m.margin_std, m.margin_normalised = 100.0 * F_norm, 5.0, F_norm
    m.predicted_flutter_speed_mps, m.predicted_flutter_speed_low_mps, m.predicted_flutter_speed_high_mps = u_f, lo, hi
    m.speeds_used_mps = [u for u, _ in used]
    m.margins_used = [100.0 * F for _, F in used]
    m.valid, m.reason = True, 'ok'
    return m


def test_flutter_margin_plots_and_predicted_speed(tmp_path):
    """Reference: the estimates fed (two per airspeed: the later one must stand). Damping versus
    airspeed read back through the ticks gives the later estimate at each airspeed, its error bars
    +- the std fed; the predicted flutter speed and interval as series equal to what was fed; the
    margin plot's points are F/F0 at q; the blueprint gains the "flutter margin" tab, and a run
    without twin messages keeps the single rig layout."""
    path = tmp_path / 'fm.rrd'
    rec = rr.RecordingStream('test', recording_id='fm')
    rec.save(path, default_blueprint=blueprint(30.0))   # as outputs.open_recording
    dash = Dashboard(rec)
    speeds = [20.0, 25.0, 30.0, 35.0]
    zeta1 = [0.05, 0.04, 0.03, 0.02]
    used = []
    t = 1.0
    for k, U in enumerate(speeds):
        F = 1.0 - 0.2 * k
        used.append((U, F))
        for rep in (0, 1):   # an earlier estimate (off by 0.01), then the final one at this speed
            z = [zeta1[k] + 0.01 * (1 - rep), 0.08]
            pred = (45.0, 43.0, 47.0) if k else (np.nan,) * 3
            dash.flutter_margin(_margin(t, U, z, [0.002, 0.004], [7.5 + k, 12.5], F, *pred, used=used))
            t += 1.0
    dash.finish()
    rec.disconnect()
    r = Rrd(path)
    [(u, z)] = _plot(r, T['fm_damping'], 'mode_1')
    assert np.allclose(u, speeds, atol=1e-3) and np.allclose(z, zeta1, atol=1e-5)
    [(u2, z2)] = _plot(r, T['fm_damping'], 'mode_2')
    assert np.allclose(z2, 0.08, atol=1e-5)
    bars = _plot(r, T['fm_damping'], 'mode_1_std')
    assert len(bars) == 4
    assert np.allclose([b[1][1] - b[1][0] for b in bars], 2 * 0.002, atol=1e-5)
    [(xf, _)] = _plot(r, T['fm_damping'], 'predicted_flutter')
    assert np.allclose(xf, 45.0, atol=1e-3)
    for name, ref in (('estimate', 45.0), ('low', 43.0), ('high', 47.0)):
        _, v = r.series(f"{T['fm_speed']}/{name}")
        assert v.size == 6 and np.all(v == ref), name    # NaN (first speed) not logged
    _, fr = r.series(f"{T['fm_series']}/frequency_1")
    assert np.array_equal(fr, np.repeat([7.5, 8.5, 9.5, 10.5], 2))
    _, pts = r.column(f"{T['fm_margin']}/estimates", 'Points2D:positions')
    _, ticks = r.column(f"{T['fm_margin']}/ticks", 'Points2D:positions')
    _, labels = r.column(f"{T['fm_margin']}/ticks", 'Points2D:labels')
    ax, bx, ay, by = _axis(np.asarray(ticks[-1]), labels[-1])
    p = np.asarray(pts[-1])
    assert np.allclose(ax + bx * p[:, 0], 0.6 * np.square(speeds), rtol=1e-4)
    assert np.allclose(ay + by * p[:, 1], [1.0, 0.8, 0.6, 0.4], atol=1e-4)
    assert dash.counts['flutter_margin'] == 8 and len(dash.fm_points) == 4
    assert len(r.blueprints) == 2   # the default, then the one with the tab (sent once)
    names = [n for b in r.blueprints for n in _view_names(path, b)]
    assert any(n.startswith('damping ratio vs airspeed') for n in names), names
    assert not any(n.startswith('LDV velocity') for n in names), names    # no twin tab: no twin messages


def _view_names(path, store):
    from rerun.chunk import RrdReader
    s = RrdReader(str(path)).stream(store=store).collect()
    names = []
    for line in s.summary().splitlines():
        if line.startswith('/view/') and 'ViewBlueprint:display_name' in line:
            ent = line.split()[0]
            t = s.reader('log_time', contents=ent).to_arrow_table()
            names += [x[0] for x in t.column(f'{ent}:ViewBlueprint:display_name').to_pylist() if x]
    return names


def test_a_run_without_twin_messages_keeps_the_rig_layout(tmp_path):
    """Reference: the rig's blueprint (blueprint.blueprint without tabs): one blueprint, no /twin or
    /flutter entities, even after status and vibrometer records."""
    path = tmp_path / 'rig.rrd'
    rec = rr.RecordingStream('test', recording_id='rig')
    rec.save(path, default_blueprint=blueprint(30.0))   # as outputs.open_recording
    dash = Dashboard(rec)
    dash.vibrometer_record(_record(0, 1.0, np.zeros(N)))
    dash.finish()
    rec.disconnect()
    r = Rrd(path)
    assert len(r.blueprints) == 1
    names = _view_names(path, r.blueprints[0])
    assert 'vibrometer velocity [m/s]' in names and not any('vs model' in n or 'airspeed' in n for n in names), names
    assert not any(e.startswith(('/twin', '/flutter')) for e in r.entities()), r.entities()


def test_bag2rrd_tells_the_model_streams_from_the_measured_ones(tmp_path):
    """Reference: the records written to the bag. /model/vibrometer/records has the measured
    records' type and sample indices: bag2rrd routes it by name to the model series, so the
    measured series holds the measured samples only (by type alone the model's would be taken
    as re-sent measured records and dropped); residuals and flutter estimates reach their views."""
    from rclpy.serialization import serialize_message

    from deltawing_bringup.bag.writer import BagWriter
    from deltawing_bringup.bag2rrd import convert
    from deltawing_bringup.dashboard.outputs import Outputs
    from deltawing_contract import topics
    rng = np.random.default_rng(3)
    bag, out = tmp_path / 'bag', tmp_path / 'twin.rrd'
    meas, model = [], []
    f = np.arange(129) * 1.0
    with BagWriter(str(bag)) as w:
        for topic in (topics.VIBROMETER_RECORDS, topics.MODEL_RECORDS, topics.TWIN_RESIDUALS, topics.FLUTTER_MARGIN):
            w.add_topic(topic.name, topic.type)
        for seq in range(3):
            t = 1.0 + seq
            v = rng.standard_normal(N) * 0.01
            meas.append(v), model.append(0.5 * v)
            ns = int(t * 1e9)
            w.write(topics.VIBROMETER_RECORDS.name, bytes(serialize_message(_record(seq, t, v))), log_time_ns=ns)
            w.write(topics.MODEL_RECORDS.name, bytes(serialize_message(_record(seq, t, 0.5 * v))), log_time_ns=ns + 1)
            res = _residual(seq, t, f, 1e-6 / (1 + f ** 2), 0.1)
            w.write(topics.TWIN_RESIDUALS.name, bytes(serialize_message(res)), log_time_ns=ns + 2)
        # speeds used never empty: rosbags cannot read an empty float64[] before another field as
        # Fast-CDR writes it (GustChunk.msg)
        fm = _margin(3.0, 20.0, [0.05, 0.08], [0.002, 0.004], [7.5, 12.5], 1.0, used=[(20.0, 1.0)])
        w.write(topics.FLUTTER_MARGIN.name, bytes(serialize_message(fm)), log_time_ns=int(3.5e9))
    dash = convert(bag, Outputs(save=str(out)), progress=False)
    dash.rec.disconnect()
    c = dash.counts
    assert not dash.problems, dash.problems
    assert (c['vibrometer_record'], c['model_record'], c['twin_residual'], c['flutter_margin']) == (3, 3, 3, 1)
    r = Rrd(out)
    assert np.array_equal(r.series(E['vib'])[1], np.concatenate(meas))
    assert np.array_equal(r.series(T['model_vib'])[1], np.concatenate(model))
    assert np.array_equal(r.series(T['rms_ratio'])[1], [1.0, 2.0, 3.0])
    names = [n for b in r.blueprints for n in _view_names(out, b)]
    assert any(n.startswith('LDV velocity') for n in names) and any(n.startswith('damping ratio') for n in names)


def test_a_residual_not_compared_is_named_and_draws_no_spectra(tmp_path):
    """Reference: a residual as twin_residuals publishes it for an INVALIDATED prediction (docs/twin.md:
    n_samples 0, NaN numbers, empty spectra): the verdict says it, no NaN scalar and no plot is
    logged, nothing raises."""
    path = tmp_path / 'nan.rrd'
    rec = rr.RecordingStream('test', recording_id='nan')
    rec.save(path)
    dash = Dashboard(rec)
    m = _stamp(TwinResidual(), 2.0)
    m.n_samples = 0
    m.measured_rms_mps = m.model_rms_mps = m.rms_ratio = m.residual_rms_mps = m.disagreement = float('nan')
    m.bound = 0.1
    dash.twin_residual(m)
    dash.finish()
    rec.disconnect()
    r = Rrd(path)
    ents = r.entities()
    assert _n_scalars(r, f"{T['agreement']}/bound") == 1 and _n_scalars(r, T['rms_ratio']) == 0
    assert _n_scalars(r, f"{T['agreement']}/disagreement") == 0 and f"{T['psd']}/measured" not in ents
    _, docs = r.column(T['verdict'], 'TextDocument:text')
    assert 'nan' in docs[-1][0] and '0 samples' in docs[-1][0]


def _n_scalars(r, path):
    try:
        return r.series(path)[1].size
    except KeyError:   # styled (static SeriesLines) but no value ever logged
        return 0
