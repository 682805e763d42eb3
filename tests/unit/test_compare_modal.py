"""rig compare / rig report as a modal tester expects (issue 16 item 3), on bags made from the
libraries without ROS (gust + library plant written with BagWriter, as rigtest/plant_bag.py does;
vibrometer records built as messages): H1 against the plant's discrete transfer function, damping
of an analytic single-mode FRF, disjoint bags, point matching, report on every theory scenario."""
import argparse
import json
import math

import numpy as np
import pytest
import yaml
from rclpy.serialization import serialize_message

from delta_wing_msgs.msg import GustChunk, VibrometerRecord, WingStateChunk
from delta_wing_sim.plant import build_plant
from delta_wing_sim.plant.linear import linear_system
from deltawing_bringup import report as report_mod
from deltawing_bringup.bag.writer import BagWriter
from deltawing_bringup.compare import cli as compare_cli
from deltawing_bringup.compare import compare, frf
from deltawing_bringup.run_analysis import analyse_run, read_run
from gust_generator.sources.factory import build_source

from rigtest.plant_bag import DX_M, QOS
from rigtest.rig import TOP

SCENARIOS = f'{TOP}/ros_ws/src/deltawing_bringup/scenarios'
GUST_CONFIG = f'{TOP}/ros_ws/src/gust_generator/config'
T0_NS = 1_000_000_000
FS_VIB = 256.0


def write_bag(path, U=None, g=None, *, nonlinear=False, start=0, chunk=256, records=(), plant_out=True,
              initial_w_over_h=None):
    """A bag with /gust (samples start.. of g, at U / dx) and, if plant_out, /wing_state of the
    library plant run on all of g (so a recording that starts at `start` sees the settled
    response), plus the given VibrometerRecord messages. Returns the plant (None without g)."""
    plant = None
    with BagWriter(str(path)) as w:
        if g is not None:
            fs = U / DX_M
            n = g.size
            w.add_topic('/gust', 'delta_wing_msgs/msg/GustChunk', QOS['reliable_latched'])
            if plant_out:
                plant = build_plant(U, form='rom', nonlinear=nonlinear, inplane_option='modes')
                if initial_w_over_h:
                    plant.disturb_w_over_h(initial_w_over_h)
                r = plant.run(g)
                w.add_topic('/wing_state', 'delta_wing_msgs/msg/WingStateChunk', QOS['reliable'])
            for seq, k in enumerate(range(start, n, chunk)):
                e = min(n, k + chunk)
                gm = GustChunk(sequence=seq, first_sample_index=k, sample_rate_hz=fs, airspeed_mps=U, mode='test',
                               angle_rad=g[k:e].tolist(), instantaneous_frequency_hz=[math.nan] * (e - k),
                               end_of_stream=e == n)
                gm.header.stamp.sec, gm.header.stamp.nanosec = int(k / fs), int((k / fs) % 1 * 1e9)
                t = T0_NS + int(e / fs * 1e9)
                w.write('/gust', bytes(serialize_message(gm)), t)
                if plant_out:
                    wm = WingStateChunk(sequence=seq, first_step_index=k, gust_sequence=seq, airspeed_mps=U,
                                        dt_s=1 / fs, n_modes=r.q.shape[1], q=r.q[k:e].ravel().tolist(),
                                        q_dot=r.q_dot[k:e].ravel().tolist(), w_m=(r.w_over_h[k:e] * plant.h).tolist(),
                                        w_dot_mps=r.w_dot_m_s[k:e].tolist(), gust_angle_rad=g[k:e].tolist(),
                                        thickness_m=plant.h)
                    wm.header.stamp = gm.header.stamp
                    w.write('/wing_state', bytes(serialize_message(wm)), t + 1000)
        if records:
            w.add_topic('/vibrometer/records', 'delta_wing_msgs/msg/VibrometerRecord', QOS['reliable'])
            for m in records:
                t = T0_NS + int((m.first_sample_index + len(m.velocity_mps)) / FS_VIB * 1e9)
                w.write('/vibrometer/records', bytes(serialize_message(m)), t)
    return plant


def record(seq, pid, x, y, first, v, ref):
    m = VibrometerRecord(sequence=seq, scan_point_index=int(pid[1:]) if pid[1:].isdigit() else 900 + seq,
                         scan_point_id=pid, sample_rate_hz=FS_VIB, first_sample_index=first,
                         velocity_mps=list(map(float, v)), reference_angle_rad=list(map(float, ref)))
    m.position.x, m.position.y = x, y
    m.direction.z = 1.0
    m.header.stamp.sec = int(first / FS_VIB)
    return m


def resonator_records(points, n_cycles=3, n=600, f0=10.0, zeta=0.03, seed=0):
    """Records of a scan: broadband reference (white noise, rad) through a discrete resonator at f0
    scaled by a gain per point; points: [(id, x, y, gain)], n_cycles records per point."""
    rng = np.random.default_rng(seed)
    from scipy import signal
    wn = 2 * np.pi * f0
    b, a = signal.bilinear([wn * 2 * zeta, 0], [1, 2 * zeta * wn, wn ** 2], FS_VIB)
    recs, seq, first = [], 0, 0
    for _ in range(n_cycles):
        for pid, x, y, gain in points:
            ref = 0.01 * rng.standard_normal(n + 400)
            v = gain * signal.lfilter(b, a, ref)
            recs.append(record(seq, pid, x, y, first, v[400:], ref[400:]))
            seq += 1
            first += n
    return recs


def velocity_transfer(plant, f):
    """Reference: the linear plant's velocity at the measurement point per unit gust sample, from
    its own discrete state space (LinearSystem: x^{t+1} = Phi x^t + Gam g^{t+1}): the output row
    of w/h (C on the q block) moved to the q' block times h, i.e. w' = W_meas . q', solved at
    z = e^{i w dt} like LinearSystem.transfer."""
    ls = linear_system(plant)
    na, n = ls.n_aero, ls.n_modes
    Cv = np.zeros_like(ls.C)
    Cv[na:na + n] = ls.C[na + n:na + 2 * n] * plant.h
    out = []
    for fi in f:
        z = np.exp(2j * np.pi * fi * ls.dt)
        out.append(Cv @ np.linalg.solve(z * np.eye(ls.Phi.shape[0]) - ls.Phi, ls.Gam * z))
    return np.array(out), ls


def test_h1_of_the_linear_plant_equals_its_discrete_transfer_function(tmp_path):
    """Broadband periodic gust (multisine, 0.1 deg per line, every 3rd line of a 4096-sample
    period from 0.96 to 29 Hz, Schroeder phases) into the linear library plant at 20 m/s,
    recorded after 16384 samples (20.8 s) of settling, 5 periods. H1 of the point /wing_state
    (what compare computes: Hann segments of 4096 samples, or boxcar sweep periods, either is
    leakage-free at the drive lines of a periodic input) against velocity_transfer: magnitude
    within 1e-6 relative and phase within 1e-4 deg at every drive frequency (measured here:
    2e-14; what is left is the transient after settling and rounding)."""
    U, N = 20.0, 4096
    fs = U / DX_M
    lines = np.arange(5, 152, 3)
    ph = -np.pi * lines * (lines - 1) / lines.size
    t = np.arange(16384 + 5 * N)
    g = sum(np.radians(0.1) * np.cos(2 * np.pi * k * t / N + p) for k, p in zip(lines, ph))
    bag = tmp_path / 'ms'
    plant = write_bag(bag, U, g, start=16384)
    run = read_run(bag)
    a = analyse_run(run)
    pts = frf.point_frfs(run, a)
    assert pts[0]['id'] == frf.PLANT_POINT_ID
    fr = pts[0]['frf']
    f_drive = lines * fs / N
    k = np.array([int(np.argmin(np.abs(fr['f'] - f))) for f in f_drive])
    assert np.allclose(fr['f'][k], f_drive, rtol=1e-9)
    want, _ = velocity_transfer(plant, f_drive)
    got = fr['H1'][k]
    mag_err = np.abs(np.abs(got) / np.abs(want) - 1)
    ph_err = np.degrees(np.abs(np.angle(got / want)))
    print(f'|H1| max rel error {mag_err.max():.2e}, phase max error {ph_err.max():.3f} deg over {lines.size} lines; '
          f'H2 vs H1 {np.max(np.abs(fr["H2"][k] / got - 1)):.1e}')
    assert mag_err.max() < 1e-6 and ph_err.max() < 1e-4
    assert np.allclose(fr['H2'][k], got, rtol=1e-6)       # no noise: H1 = H2, coherence 1 at the drive lines
    assert np.all(fr['coherence'][k] > 0.999)


def _sdof(f, fn, zeta, A=0.7 * np.exp(0.6j), m=1.3):
    """Analytic mobility (velocity per force) of a viscous single-degree-of-freedom system."""
    w, wn = 2 * np.pi * f, 2 * np.pi * fn
    return A * 1j * w / (m * (wn ** 2 - w ** 2 + 2j * zeta * wn * w))


@pytest.mark.parametrize('fn,zeta,df', [(8.0, 0.02, 0.016), (12.3, 0.05, 0.05), (30.0, 0.005, 0.01)])
def test_half_power_and_circle_fit_damping_of_a_single_mode(fn, zeta, df):
    """Reference: the analytic SDOF mobility's own f_n and zeta, both estimators within 1 %
    (half-power: >= 10 lines in the half-power band; the circle fit is exact on any grid)."""
    f = np.arange(0, 60, df)
    (pk,) = frf.peaks({'f': f, 'H1': _sdof(f, fn, zeta), 'coherence': None}, max_peaks=1)
    hp, cf = pk['half_power'], pk['circle_fit']
    assert hp['lines_in_band'] >= 10
    assert hp['natural_frequency_hz'] == pytest.approx(fn, rel=0.01)
    assert hp['damping_ratio'] == pytest.approx(zeta, rel=0.01)
    assert cf['natural_frequency_hz'] == pytest.approx(fn, rel=1e-6)
    assert cf['damping_ratio'] == pytest.approx(zeta, rel=1e-4)


def test_circle_fit_on_the_vibrometer_lines():
    """0.427 Hz lines (600 samples at 256 Hz), zeta 1 %: one line in the half-power band, so the
    half-power estimate is off, but the circle fit on 5 lines still gives f_n, zeta within 1 %."""
    f = np.arange(301) * FS_VIB / 600
    (pk,) = frf.peaks({'f': f, 'H1': _sdof(f, 8.1, 0.01), 'coherence': None}, max_peaks=1)
    assert pk['circle_fit']['natural_frequency_hz'] == pytest.approx(8.1, rel=0.01)
    assert pk['circle_fit']['damping_ratio'] == pytest.approx(0.01, rel=0.01)


def _compare_cli(a, b, out, *extra):
    p = argparse.ArgumentParser()
    compare_cli.add_arguments(p)
    return compare_cli.run(p.parse_args([str(a), str(b), '--out', str(out), *extra]))


def test_disjoint_bags_exit_3_with_what_each_holds(tmp_path, capsys):
    """A gust-generator bag (/gust only) against an imported-style bag (/vibrometer/records only):
    nothing comparable, exit 3, each bag's topics listed (stdout, report.md, metrics.json),
    identical False (today's bug: identical True)."""
    fs = 20.0 / DX_M
    g = np.radians(0.75) * np.sin(2 * np.pi * 10 * np.arange(int(2 * fs)) / fs)
    write_bag(tmp_path / 'gust', 20.0, g, plant_out=False)
    write_bag(tmp_path / 'vib', records=resonator_records([('P001', 0.3, 0.1, 1.0)], n_cycles=2))
    rc = _compare_cli(tmp_path / 'gust', tmp_path / 'vib', tmp_path / 'out')
    out = capsys.readouterr().out
    assert rc == 3
    assert 'nothing comparable' in out
    assert '/gust (GustChunk' in out and '/vibrometer/records (VibrometerRecord, 2 messages)' in out
    assert 'identical: True' not in out
    m = json.loads((tmp_path / 'out' / 'metrics.json').read_text())
    assert m['comparable'] == [] and m['identical'] is False
    assert list(m['holds']['a']) == ['/gust'] and list(m['holds']['b']) == ['/vibrometer/records']
    text = (tmp_path / 'out' / 'report.md').read_text()
    assert 'nothing comparable' in text and '| B | /vibrometer/records |' in text


def test_points_matched_by_id_then_position_and_unmatched_named(tmp_path, capsys):
    """A scans P001, P002, P003; B scans P001 (same id, moved 8 mm: matched by id), Q7 3 mm from
    P002 (matched by position within 5 mm), Q9 far from everything. Unmatched: P003 of A and Q9
    of B, named in metrics.json and report.md; with a 2 mm tolerance Q7 is unmatched too. The
    FRF peak of each matched point is the resonator's 10 Hz within two lines."""
    pa = [('P001', 0.30, 0.10, 1.0), ('P002', 0.25, 0.20, 0.5), ('P003', 0.35, 0.30, 0.8)]
    pb = [('P001', 0.308, 0.10, 1.0), ('Q7', 0.25, 0.203, 0.5), ('Q9', 0.10, 0.05, 0.2)]
    write_bag(tmp_path / 'a', records=resonator_records(pa, seed=1))
    write_bag(tmp_path / 'b', records=resonator_records(pb, seed=2))
    assert _compare_cli(tmp_path / 'a', tmp_path / 'b', tmp_path / 'out') == 0
    out = capsys.readouterr().out
    m = json.loads((tmp_path / 'out' / 'metrics.json').read_text())
    s = m['frf']
    pairs = {(r['a'], r['b']): r for r in s['matched']}
    assert set(pairs) == {('P001', 'P001'), ('P002', 'Q7')}
    assert pairs[('P001', 'P001')]['matched_by'] == 'id'
    assert pairs[('P002', 'Q7')]['matched_by'] == 'position'
    assert pairs[('P002', 'Q7')]['distance_m'] == pytest.approx(0.003, abs=1e-9)
    assert s['unmatched'] == {'a': ['P003'], 'b': ['Q9']}
    assert s['tolerance_m'] == 0.005
    line = FS_VIB / 600
    for r in s['matched']:
        assert r['resolution_a_hz'] == pytest.approx(line) and r['resolution_b_hz'] == pytest.approx(line)
        assert abs(r['peak_a']['frequency_hz'] - 10.0) <= 2 * line
    assert m['differences']['vibration_shape']['only_in_a'] == ['P003']
    assert m['identical'] is False
    text = (tmp_path / 'out' / 'report.md').read_text()
    assert 'unmatched in A: P003; unmatched in B: Q9' in text
    assert 'unmatched points (tolerance 5 mm): A [\'P003\'], B [\'Q9\']' in out
    assert s['ods']['frequencies_hz'] and abs(s['ods']['frequencies_hz'][0] - 10.0) <= 2 * line
    row = {p['id']: p for p in s['ods']['a'][0]['points']}
    assert row['P002']['magnitude'] == pytest.approx(0.5 * row['P001']['magnitude'], rel=0.3)
    for png in ('frf.png', 'ods.png', 'nyquist.png', 'vibration_shapes.png'):
        assert (tmp_path / 'out' / png).stat().st_size > 10_000
    assert _compare_cli(tmp_path / 'a', tmp_path / 'b', tmp_path / 'out2', '--match-tolerance-mm', '2') == 0
    m2 = json.loads((tmp_path / 'out2' / 'metrics.json').read_text())
    assert m2['frf']['unmatched'] == {'a': ['P002', 'P003'], 'b': ['Q7', 'Q9']}


def _theory_gust(name):
    """(U, gust config, duration, initial w/h) of a shipped theory scenario."""
    sc = yaml.safe_load(open(f'{SCENARIOS}/{name}.yaml'))
    gp = sc['nodes']['gust_generator']['parameters']
    pp = sc['nodes']['delta_wing_sim']['parameters']
    cfg = yaml.safe_load(gp['config_yaml']) if 'config_yaml' in gp else \
        yaml.safe_load(open(f'{GUST_CONFIG}/{gp["config_file"]}'))
    return float(gp['airspeed_mps']), cfg, float(gp['duration_s']), pp.get('initial_w_over_h')


THEORY = sorted(p.split('/')[-1][:-5] for p in __import__('glob').glob(f'{SCENARIOS}/theory_*.yaml'))


def _report(bag, out):
    p = argparse.ArgumentParser()
    report_mod.add_arguments(p)
    return report_mod.run(p.parse_args([str(bag), '--out', str(out)]))


@pytest.mark.parametrize('name', THEORY)
def test_report_exits_0_on_every_theory_scenario_bag(name, tmp_path, capsys):
    """A bag of each shipped theory scenario (its gust and airspeed, the nonlinear library plant,
    the first 1.5 s: short) has no vibrometer records; rig report exits 0 and reports the
    plant point's FRF (was KeyError 'vibrometer_records')."""
    U, cfg, duration, w0 = _theory_gust(name)
    fs = U / DX_M
    n = int(min(duration, 1.5) * fs)
    g = np.asarray(build_source(cfg, fs).samples(0, n, fs), float)
    write_bag(tmp_path / 'bag', U, g, nonlinear=True, initial_w_over_h=w0)
    assert _report(tmp_path / 'bag', tmp_path / 'out') == 0
    s = json.loads((tmp_path / 'out' / 'summary.json').read_text())
    assert s['vibrometer_records'] == 0 and s['frf_points'][0]['id'] == '/wing_state'
    assert 'response_rms_w_over_h' in s and (tmp_path / 'out' / 'spectra.png').exists()


def test_report_exits_0_on_gust_only_and_records_only_bags(tmp_path, capsys):
    """The gust_rsc_sweep scenario records /gust only; an imported bag may hold only records
    (a grid under a harmonic reference: an operating rms shape; under a broadband one: said not
    to be one). Both exit 0; a bag with none of the rig topics exits 1 naming what it holds."""
    fs = 20.0 / DX_M
    g = np.radians(0.75) * np.sin(2 * np.pi * 10 * np.arange(int(3 * fs)) / fs)
    write_bag(tmp_path / 'gust', 20.0, g, plant_out=False)
    assert _report(tmp_path / 'gust', tmp_path / 'o1') == 0
    pts = [('P001', 0.30, 0.10, 1.0), ('P002', 0.25, 0.20, 0.5), ('P003', 0.35, 0.30, 0.8)]
    write_bag(tmp_path / 'vib', records=resonator_records(pts))
    assert _report(tmp_path / 'vib', tmp_path / 'o2') == 0
    s = json.loads((tmp_path / 'o2' / 'summary.json').read_text())
    assert s['vibration_shape_kind']['operating'] is False        # broadband reference
    assert {p['id'] for p in s['frf_points']} == {'P001', 'P002', 'P003'}
    assert 'ods.png' in s['figures'] and 'vibration_shape.png' in s['figures']
    t = np.arange(600) / FS_VIB
    harm = [record(i, pid, x, y, 600 * i, gain * np.sin(2 * np.pi * 10.24 * t + 0.3), 0.01 * np.sin(2 * np.pi * 10.24 * t))
            for i, (pid, x, y, gain) in enumerate(pts)]
    write_bag(tmp_path / 'harm', records=harm)
    assert _report(tmp_path / 'harm', tmp_path / 'o3') == 0
    s = json.loads((tmp_path / 'o3' / 'summary.json').read_text())
    assert s['vibration_shape_kind']['operating'] is True
    assert s['vibration_shape_kind']['frequency_hz'] == pytest.approx(10.24, abs=FS_VIB / 600)
    # a 5.00 Hz gust lies between the records' 0.427 Hz lines: named at its own frequency (reference:
    # the tone's), not at the nearest line (5.12 Hz)
    harm5 = [record(i, pid, x, y, 600 * i, gain * np.sin(2 * np.pi * 5.0 * t + 0.3), 0.01 * np.sin(2 * np.pi * 5.0 * t))
             for i, (pid, x, y, gain) in enumerate(pts)]
    write_bag(tmp_path / 'harm5', records=harm5)
    assert _report(tmp_path / 'harm5', tmp_path / 'o4') == 0
    s = json.loads((tmp_path / 'o4' / 'summary.json').read_text())
    assert s['vibration_shape_kind']['frequency_hz'] == pytest.approx(5.0, abs=0.01)
    assert '(5.00 Hz)' in s['vibration_shape_kind']['note']


def test_dashboard_spectra_on_log_axes_with_labelled_frequency_ticks():
    """dashboard.spectra.loglog (the log-log PSD the dashboard logs): x = log10 f on the box, a
    tick per 1-2-5 frequency in the range labelled in Hz at its own log position, y decades
    labelled; reference: the log10 mapping itself."""
    from deltawing_bringup.dashboard.spectra import LOG_BOX, loglog
    f = np.linspace(0, 128, 257)
    p = 1e-3 / (1 + ((f - 10) / 0.5) ** 2)
    line, ticks, labels = loglog(f, p, 0.5, 100)
    assert line[0, 0] == pytest.approx(0.0) and line[-1, 0] == pytest.approx(LOG_BOX[0])
    hz = [(lab, x) for (x, _), lab in zip(ticks, labels) if lab.endswith('Hz')]
    assert [lab for lab, _ in hz] == ['0.5 Hz', '1 Hz', '2 Hz', '5 Hz', '10 Hz', '20 Hz', '50 Hz', '100 Hz']
    for lab, x in hz:
        assert x == pytest.approx(np.log10(float(lab[:-3]) / 0.5) / np.log10(200) * LOG_BOX[0])
    peak = line[np.argmin(line[:, 1])]            # highest point (y drawn downwards)
    assert peak[0] == pytest.approx(np.log10(10 / 0.5) / np.log10(200) * LOG_BOX[0])
    assert '1e-3' in labels


@pytest.mark.parametrize('opt', [('--ods-hz', 'ten'), ('--ods-hz', '10,-2'), ('--ods-hz', ','),
                                 ('--match-tolerance-mm', '-1'), ('--frf-segment', '8')])
def test_bad_modal_options_are_refused(opt, tmp_path, capsys):
    """A bad ODS frequency list, tolerance or segment: argparse exit 2 with the option named."""
    with pytest.raises(SystemExit) as e:
        _compare_cli(tmp_path, tmp_path, tmp_path / 'o', *opt)
    assert e.value.code == 2 and opt[0] in capsys.readouterr().err


def test_peaks_stay_inside_the_band_the_reference_excites():
    """A sweep reference over 2-37 Hz with 0.8 % of its power in harmonics up to 80 Hz, and an H1
    that is a single-degree-of-freedom resonance at 12 Hz (zeta 0.1) plus a one-line spike at
    43 Hz where only harmonics excite (as an RSC sweep gave at 30 m/s): the spike is above the
    Gxx >= 1e-3 max threshold and has coherence 1, but lies outside the band holding 98 % of the
    reference's power, so the one peak reported is the resonance. Reference: the SDOF mobility."""
    from deltawing_bringup.compare.frf import excited_band, peaks
    f = np.arange(0.0, 128.0, 0.25)
    gxx = np.where((f >= 2.0) & (f <= 37.0), 1.0, 0.0)
    gxx += np.where((f > 37.0) & (f <= 80.0), 0.008 * gxx.sum() / np.count_nonzero((f > 37.0) & (f <= 80.0)), 0.0)
    fn, zeta = 12.0, 0.1
    H = 1j * f / (fn ** 2 - f ** 2 + 2j * zeta * fn * f)
    H[f == 43.0] = 50.0 * np.abs(H).max()
    band = excited_band(f, gxx)
    assert band[f == 12.0].all() and not band[f == 43.0].any()
    assert 2.0 - 0.5 <= f[band].min() and f[band].max() <= 40.0
    found = peaks({'f': f, 'H1': H, 'coherence': np.ones_like(f), 'Gxx': gxx})
    assert found and abs(found[0]['frequency_hz'] - fn) <= 0.25
    assert all(abs(p['frequency_hz'] - 43.0) > 1.0 for p in found)
