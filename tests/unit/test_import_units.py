"""`rig import` reads units, layouts and sample rates from the file (issue 16, item 1).

References: the analytic signal v(t) = A sin(2 pi 12 t) [m/s] at 256 Hz and its positions [m];
the files holding it are written in other units with the exact factors (1 in = 0.0254 m, 1 mm =
1e-3 m, 1 deg = pi/180 rad): UFF by pyuff itself (an independent UFF implementation: datasets 164,
2411, 58), CSVs as vendor software lays them out. Every import must give back the reference in SI.
The must-show: a 12 Hz sine of amplitude A in mm/s imports and the rig's own analysis of the bag
(run_analysis, the library behind `rig report`) gives rms A/sqrt(2) within 0.5 % and its PSD peak
at 12 Hz within one line.
"""
import math

import numpy as np
import pytest

from deltawing_bringup import cli
from deltawing_bringup.interchange.rigdata import from_bag

pyuff = pytest.importorskip('pyuff')

FS, F0, A = 256.0, 12.0, 0.005            # Hz, Hz, m/s
N = 2560                                  # 10 s: 120 periods, 0.1 Hz lines
XYZ = [(0.36195, 0.3429, 0.0), (0.2, 0.1, 0.0), (0.3, 0.25, 0.0)]   # m
TO_SI = {'m/s': 1.0, 'mm/s': 1e-3, 'in/s': 0.0254, 'm': 1.0, 'mm': 1e-3, 'in': 0.0254, 'rad': 1.0}


def _signal(n=N, phase=0.0):
    return A * np.sin(2 * np.pi * F0 * np.arange(n) / FS + phase)


def _58(v_si, label, node, t0=0.0, ord_type=11, name='VIBROMETER', case=0, unit=None):
    """A time response holding v_si written in `unit` (default: the label's) with that label."""
    from pyuff.datasets.dataset_58 import prepare_58
    unit = TO_SI[unit or label]
    data = np.asarray(v_si, float) / unit
    dt = 1.0 / FS
    return prepare_58(
        binary=0, func_type=1, ver_num=0, load_case_id=case, id1='PSV-500 scan', id2='NONE', id3='NONE',
        id4='NONE', id5='NONE', rsp_ent_name=name, rsp_node=node, rsp_dir=3, ref_ent_name='NONE', ref_node=0,
        ref_dir=0, ord_data_type=4, num_pts=data.size, abscissa_spacing=1, abscissa_min=t0, abscissa_inc=dt,
        z_axis_value=0.0, abscissa_spec_data_type=17, abscissa_len_unit_exp=0, abscissa_force_unit_exp=0,
        abscissa_temp_unit_exp=0, abscissa_axis_units_lab='s', ordinate_spec_data_type=ord_type,
        ordinate_len_unit_exp=1, ordinate_force_unit_exp=0, ordinate_temp_unit_exp=0,
        ordinate_axis_units_lab=label or 'NONE', orddenom_spec_data_type=0, orddenom_len_unit_exp=0,
        orddenom_force_unit_exp=0, orddenom_temp_unit_exp=0, orddenom_axis_units_lab='NONE',
        z_axis_spec_data_type=0, z_axis_len_unit_exp=0, z_axis_force_unit_exp=0, z_axis_temp_unit_exp=0,
        z_axis_axis_units_lab='NONE', data=data, x=t0 + np.arange(data.size) * dt, return_full_dict=True)


def _geometry(length_unit, nodes=3):
    from pyuff.datasets.dataset_2411 import prepare_2411
    f = TO_SI[length_unit]
    return prepare_2411(node_nums=np.arange(1, nodes + 1), def_cs=np.ones(nodes, int), disp_cs=np.ones(nodes, int),
                        color=np.ones(nodes, int), x=np.array([p[0] / f for p in XYZ[:nodes]]),
                        y=np.array([p[1] / f for p in XYZ[:nodes]]), z=np.zeros(nodes), return_full_dict=True)


def _164(code, length):
    from pyuff.datasets.dataset_164 import prepare_164
    return prepare_164(units_code=code, units_description='vendor', temp_mode=2, length=float(length), force=1.0,
                       temp=1.0, temp_offset=273.15, return_full_dict=True)


def _write_uff(path, sets):
    pyuff.UFF(str(path)).write_sets(sets, mode='overwrite')
    return str(path)


def _import(args, capsys):
    code = cli.main(['import', *args])
    out = capsys.readouterr()
    return code, out.out, out.err


def _refs():
    return [_signal(phase=p) for p in (0.0, 0.7, 1.9)]


# --- UFF --------------------------------------------------------------------------------------
UFF_CASES = {   # ordinate label, dataset 164 (code, length factor) or None, extra options
    'mm/s with 164 MM': ('mm/s', (5, 1000.0), 'mm', []),
    'mm/s without 164': ('mm/s', None, 'mm', ['--unit', 'length=mm']),
    'm/s with 164 SI': ('m/s', (1, 1.0), 'm', []),
    'm/s without 164': ('m/s', None, 'm', ['--unit', 'length=m']),
    'in/s with 164 IN': ('in/s', (7, 1 / 0.0254), 'in', []),
    'in/s without 164': ('in/s', None, 'in', ['--unit', 'length=in']),
    'no label, 164 MM: mm/s': ('', (5, 1000.0), 'mm', []),
    'no label, 164 inverse factor': ('', (5, 1e-3), 'mm', []),
}


@pytest.mark.parametrize('case', list(UFF_CASES))
def test_uff_in_every_unit_imports_to_the_same_si_velocities(case, tmp_path, capsys):
    """pyuff-written 58s (three points, starts 0, 2.5 and 5 s) in mm/s, m/s, in/s, with and
    without 164: each imports to the reference velocities in m/s (rtol 1e-9: ASCII E20.12),
    positions in m, each record at its own start time, the rate exactly 256 Hz."""
    label, u164, length, extra = UFF_CASES[case]
    refs = _refs()
    sets = ([_164(*u164)] if u164 else []) + [_geometry(length)]
    sets += [_58(v, label, node=i + 1, t0=2.5 * i, case=i + 1, unit=label or f'{length}/s')
             for i, v in enumerate(refs)]
    path = _write_uff(tmp_path / 'scan.uff', sets)
    code, out, err = _import(['--uff', path, '-o', str(tmp_path / 'bag'), *extra], capsys)
    assert code == 0, err
    records, _, _ = from_bag(str(tmp_path / 'bag'))
    assert len(records) == 3
    for i, (r, v) in enumerate(zip(records, refs)):
        assert r.sample_rate_hz == FS and r.first_sample_index == int(2.5 * i * FS)
        np.testing.assert_allclose(r.velocity_mps, v, rtol=1e-9, atol=1e-15)
        assert (r.x_m, r.y_m) == pytest.approx(XYZ[i][:2], rel=1e-9)


def test_uff_units_undetermined_or_contradicted_are_refused_in_one_line(tmp_path, capsys):
    """No ordinate label and no 164: exit 2 with one line naming --unit velocity=; with the unit
    named it imports. A --unit that contradicts the file's label, and a file whose label says m/s
    while its 164 says mm, are refused too (exit 2, one line)."""
    bare = _write_uff(tmp_path / 'bare.uff', [_geometry('m'), _58(_signal(), '', node=1, unit='m/s')])
    code, _, err = _import(['--uff', bare, '-o', str(tmp_path / 'b1'), '--unit', 'length=m'], capsys)
    assert code == 2 and len(err.strip().splitlines()) == 1 and '--unit velocity=' in err, err
    code, _, err = _import(['--uff', bare, '-o', str(tmp_path / 'b2'), '--unit', 'length=m', '--unit', 'velocity=mm/s'],
                           capsys)
    assert code == 0, err
    np.testing.assert_allclose(from_bag(str(tmp_path / 'b2'))[0][0].velocity_mps, _signal() * 1e-3, rtol=1e-9)
    mm = _write_uff(tmp_path / 'mm.uff', [_164(5, 1000.0), _geometry('mm'), _58(_signal(), 'mm/s', node=1)])
    code, _, err = _import(['--uff', mm, '-o', str(tmp_path / 'b3'), '--unit', 'velocity=m/s'], capsys)
    assert code == 2 and len(err.strip().splitlines()) == 1 and 'mm/s' in err and '--unit' in err, err
    code, _, err = _import(['--uff', mm, '-o', str(tmp_path / 'b3'), '--unit', 'length=m'], capsys)
    assert code == 2 and len(err.strip().splitlines()) == 1, err
    self_contra = _write_uff(tmp_path / 'sc.uff', [_164(5, 1000.0), _geometry('mm'), _58(_signal(), 'm/s', node=1)])
    code, _, err = _import(['--uff', self_contra, '-o', str(tmp_path / 'b4')], capsys)
    assert code == 2 and 'contradicts itself' in err and len(err.strip().splitlines()) == 1, err
    nogeo = _write_uff(tmp_path / 'nogeo.uff', [_geometry('mm'), _58(_signal(), 'mm/s', node=1)])
    code, _, err = _import(['--uff', nogeo, '-o', str(tmp_path / 'b5')], capsys)
    assert code == 2 and '--unit length=' in err, err


def test_provenance_names_what_the_file_said_and_what_the_user_gave(tmp_path, capsys):
    """The bag's custom_data says velocity mm/s from the 58 label, length mm from --unit, the
    rate from the abscissa increment, and the options given (was: 'mapping: defaults')."""
    path = _write_uff(tmp_path / 'v.uff', [_geometry('mm'), _58(_signal(), 'mm/s', node=1)])
    code, out, err = _import(['--uff', path, '-o', str(tmp_path / 'bag'), '--unit', 'length=mm'], capsys)
    assert code == 0, err
    cd = from_bag(str(tmp_path / 'bag'))[2].custom_data
    assert cd['mapping'] == 'none' and cd['options'] == '--unit length=mm'
    u = cd['units_and_rates']
    assert "velocity mm/s (file: 58 ordinate units label 'mm/s')" in u and 'length mm (--unit)' in u
    assert 'sample rate 256 Hz (58 abscissa increment' in u and 'time s (file:' in u
    assert 'velocity mm/s' in out


def test_must_show_a_12hz_sine_in_mm_per_s_reports_its_rms_and_peak(tmp_path, capsys):
    """MUST-SHOW. A pyuff 58 in mm/s (164 MM, 2411 in mm) of A sin(2 pi 12 t), A = 5 mm/s, 256 Hz,
    10 s: the rig's analysis of the imported bag gives rms A/sqrt(2) = 3.5355e-3 m/s within 0.5 %
    and the record PSD's peak at 12 Hz within one line (0.1 Hz)."""
    from deltawing_bringup.run_analysis import analyse_run, read_run
    path = _write_uff(tmp_path / 'sine.uff', [_164(5, 1000.0), _geometry('mm', 1), _58(_signal(), 'mm/s', node=1)])
    code, _, err = _import(['--uff', path, '-o', str(tmp_path / 'bag')], capsys)
    assert code == 0, err
    a = analyse_run(read_run(str(tmp_path / 'bag')))
    rms, peak, line = a['vibrometer_rms_mps'], a['vibrometer_psd_peak_hz'], a['vibrometer_psd_resolution_hz']
    print(f'must-show: rms {rms:.7g} m/s (A/sqrt2 = {A / math.sqrt(2):.7g}, ratio {rms / (A / math.sqrt(2)):.7f}); '
          f'peak {peak:.4f} Hz (line {line:.4f} Hz); rate {float(a["vibrometer_sample_rate_hz"])!r} Hz')
    assert rms == pytest.approx(A / math.sqrt(2), rel=5e-3)
    assert abs(peak - F0) <= line and a['vibrometer_sample_rate_hz'] == FS
    # and through `./rig report` itself: exit 0, the same numbers in summary.json
    import json

    from deltawing_bringup import cli
    assert cli.main(['report', str(tmp_path / 'bag'), '--out', str(tmp_path / 'rep')]) == 0, capsys.readouterr().err
    s = json.loads((tmp_path / 'rep' / 'summary.json').read_text())
    assert s['vibrometer_rms_mps'] == pytest.approx(A / math.sqrt(2), rel=5e-3)
    assert abs(s['vibrometer_psd_peak_hz'] - F0) <= s['vibrometer_psd_resolution_hz']


# --- CSV --------------------------------------------------------------------------------------
def _fmt(x, d):
    return f'{x:.{d}f}'


def _check(bag, refs, starts=None, fs=FS):
    records, _, _ = from_bag(bag)
    assert len(records) == len(refs)
    for i, (r, v) in enumerate(zip(records, refs)):
        assert r.sample_rate_hz == fs
        np.testing.assert_allclose(r.velocity_mps, v, rtol=1e-9, atol=1e-12)
        if starts is not None:
            assert r.first_sample_index == starts[i]
    return records


def test_vendor_header_lines_units_in_the_header_and_a_declared_rate(tmp_path, capsys):
    """A Polytec-style export: comment and vendor lines before the header, tab-separated,
    'Time [s]' / 'Velocity [mm/s]', stamps rounded to 5 decimals, 'Sample rate: 256 Hz' declared,
    starting at t = 12.5 s: the reference in m/s at exactly 256 Hz, first sample 12.5 * 256."""
    v = _signal()
    t = 12.5 + np.arange(N) / FS
    lines = ['# Polytec PSV 10.1 ASCII export', '# Scan point 1, channel Vib', 'Sample rate: 256 Hz',
             'Time [s]\tVelocity [mm/s]'] + [f'{_fmt(a, 5)}\t{float(b * 1e3)!r}' for a, b in zip(t, v)]
    (tmp_path / 'psv.txt').write_text('\n'.join(lines) + '\n')
    code, out, err = _import(['--csv', str(tmp_path / 'psv.txt'), '-o', str(tmp_path / 'bag'),
                              '--record-samples', str(N)], capsys)
    assert code == 0, err
    _check(str(tmp_path / 'bag'), [v], [int(12.5 * FS)])
    assert "file header 'Sample rate: 256 Hz'" in from_bag(str(tmp_path / 'bag'))[2].custom_data['units_and_rates']


def test_long_multi_point_file_with_time_restarting_per_point(tmp_path, capsys):
    """Long format, 'point,t (s),velocity (mm/s)', each point's time restarting at its own start
    (0, 0.25, 0 s), stamps rounded to 4 decimals, no declared rate (was refused): three records,
    the reference velocities, each at its own start, rate snapped to exactly 256 Hz (not the
    256.0x a median of rounded steps gives)."""
    refs, starts = _refs(), [0, 64, 0]
    rows = ['point,t (s),velocity (mm/s)']
    for pid, v, k0 in zip(('P001', 'P002', 'P003'), refs, starts):
        rows += [f'{pid},{_fmt((k0 + k) / FS, 4)},{float(x * 1e3)!r}' for k, x in enumerate(v)]
    (tmp_path / 'long.csv').write_text('\n'.join(rows) + '\n')
    code, out, err = _import(['--csv', str(tmp_path / 'long.csv'), '-o', str(tmp_path / 'bag')], capsys)
    assert code == 0, err
    recs = _check(str(tmp_path / 'bag'), refs, starts)
    assert [r.scan_point_id for r in recs] == ['P001', 'P002', 'P003'] and [r.scan_point_index for r in recs] == [0, 1, 2]
    # no x/y and no mapping point: each point placed at the default, and said so (was silent)
    for pid in ('P001', 'P002', 'P003'):
        assert f'point {pid}: no x/y column and no mapping point: placed at x = 0.36195 m, y = 0.3429 m' in out + err


def test_wide_file_a_column_per_point_with_a_units_line(tmp_path, capsys):
    """Wide format: 'time,P001,P002,P003' with a units line 's,mm/s,in/s,m/s' under it; points'
    positions from the mapping's points: three records equal to the reference in m/s."""
    refs = _refs()
    rows = ['time,P001,P002,P003', 's,mm/s,in/s,m/s']
    rows += [f'{float(k / FS)!r},{float(refs[0][k] * 1e3)!r},{float(refs[1][k] / 0.0254)!r},{float(refs[2][k])!r}' for k in range(N)]
    (tmp_path / 'wide.csv').write_text('\n'.join(rows) + '\n')
    (tmp_path / 'map.yaml').write_text('points: {P001: [0.36195, 0.3429], P002: [0.2, 0.1], P003: [0.3, 0.25]}\n')
    code, out, err = _import(['--csv', str(tmp_path / 'wide.csv'), '-o', str(tmp_path / 'bag'),
                              '--mapping', str(tmp_path / 'map.yaml')], capsys)
    assert code == 0, err
    recs = _check(str(tmp_path / 'bag'), refs, [0, 0, 0])
    assert [(r.scan_point_id, r.x_m, r.y_m) for r in recs] == [('P001', 0.36195, 0.3429), ('P002', 0.2, 0.1),
                                                               ('P003', 0.3, 0.25)]
    assert 'placed at' not in out + err


def test_reference_channel_in_volts_with_its_calibration(tmp_path, capsys):
    """'time [s],velocity [mm/s],ref [V]' with --column reference=ref --calibration
    reference=2.0deg/V: the reference kept as rad = V * 2 * pi / 180; without the calibration,
    exit 2 in one line; a second --column velocity= is an error (exit 2), not a replacement."""
    v = _signal(1024)
    volts = 0.8 * np.cos(2 * np.pi * 3.0 * np.arange(1024) / FS)
    rows = ['time [s],velocity [mm/s],ref [V]'] + [f'{float(k / FS)!r},{float(v[k] * 1e3)!r},{float(volts[k])!r}' for k in range(1024)]
    (tmp_path / 'ref.csv').write_text('\n'.join(rows) + '\n')
    base = ['--csv', str(tmp_path / 'ref.csv'), '--column', 'reference=ref', '--record-samples', '1024']
    code, out, err = _import([*base, '-o', str(tmp_path / 'bag'), '--calibration', 'reference=2.0deg/V'], capsys)
    assert code == 0, err
    (r,) = _check(str(tmp_path / 'bag'), [v])
    np.testing.assert_allclose(r.reference_angle_rad, volts * 2.0 * np.pi / 180, rtol=1e-12)
    code, _, err = _import([*base, '-o', str(tmp_path / 'bag2')], capsys)
    assert code == 2 and '--calibration reference=' in err and len(err.strip().splitlines()) == 1, err
    code, _, err = _import([*base, '-o', str(tmp_path / 'bag3'), '--column', 'velocity=velocity',
                            '--column', 'velocity=ref'], capsys)
    assert code == 2 and 'given twice' in err, err


def test_csv_unknown_units_and_contradictions_are_refused(tmp_path, capsys):
    """A velocity column 'vib' with no unit anywhere: exit 2, one line; a --unit contradicting
    'velocity [mm/s]': exit 2, one line."""
    rows = ['time [s],vib'] + [f'{float(k / FS)!r},{float(x)!r}' for k, x in enumerate(_signal(600))]
    (tmp_path / 'u.csv').write_text('\n'.join(rows) + '\n')
    code, _, err = _import(['--csv', str(tmp_path / 'u.csv'), '--column', 'velocity=vib', '-o', str(tmp_path / 'b')],
                           capsys)
    assert code == 2 and len(err.strip().splitlines()) == 1 and '--unit velocity=' in err, err
    rows = ['time [s],velocity [mm/s]'] + [f'{float(k / FS)!r},{float(x)!r}' for k, x in enumerate(_signal(600))]
    (tmp_path / 'c.csv').write_text('\n'.join(rows) + '\n')
    code, _, err = _import(['--csv', str(tmp_path / 'c.csv'), '--unit', 'velocity=m/s', '-o', str(tmp_path / 'b')],
                           capsys)
    assert code == 2 and len(err.strip().splitlines()) == 1 and 'mm/s' in err, err


def test_rate_from_rounded_stamps_is_exact_and_a_12hz_tone_stays_at_12hz(tmp_path, capsys):
    """Stamps at 4 decimals (a median step gives 256.016 Hz and moved the tone to 11.947 Hz): the
    rate is exactly 256 Hz and the analysed peak is 12 Hz within a line. Stamps at 3 decimals
    over 16 samples allow several whole rates (250-257 Hz): refused (exit 2), asking for a declared
    rate; with --sample-rate 256 it imports; a declared 250 Hz the stamps exclude is refused (exit 2)."""
    from deltawing_bringup.run_analysis import analyse_run, read_run
    v = _signal()
    rows = ['time_s,velocity_mps'] + [f'{_fmt(k / FS, 4)},{float(x)!r}' for k, x in enumerate(v)]
    (tmp_path / 'r.csv').write_text('\n'.join(rows) + '\n')
    code, _, err = _import(['--csv', str(tmp_path / 'r.csv'), '-o', str(tmp_path / 'bag'), '--record-samples', str(N)],
                           capsys)
    assert code == 0, err
    (r,) = _check(str(tmp_path / 'bag'), [v])
    a = analyse_run(read_run(str(tmp_path / 'bag')))
    assert abs(a['vibrometer_psd_peak_hz'] - F0) <= a['vibrometer_psd_resolution_hz']
    rows = ['time_s,velocity_mps'] + [f'{_fmt(k / FS, 3)},{float(x)!r}' for k, x in enumerate(v[:16])]
    (tmp_path / 'coarse.csv').write_text('\n'.join(rows) + '\n')
    code, _, err = _import(['--csv', str(tmp_path / 'coarse.csv'), '-o', str(tmp_path / 'b2')], capsys)
    assert code == 2 and 'not determined exactly' in err and '--sample-rate' in err, err
    code, _, err = _import(['--csv', str(tmp_path / 'coarse.csv'), '-o', str(tmp_path / 'b3'), '--sample-rate', '256'],
                           capsys)
    assert code == 0, err
    code, _, err = _import(['--csv', str(tmp_path / 'r.csv'), '-o', str(tmp_path / 'b4'), '--sample-rate', '250'], capsys)
    assert code == 2 and 'not the declared 250 Hz' in err, err


def test_declared_increment_and_no_time_column(tmp_path, capsys):
    """'dt = 0.00390625 s' in the header, one velocity column 'v (in/s)', no time column: the
    reference in m/s at exactly 256 Hz."""
    v = _signal(600)
    rows = ['% DAQ log', 'dt = 0.00390625 s', 'v (in/s)'] + [f'{float(x / 0.0254)!r}' for x in v]
    (tmp_path / 'd.csv').write_text('\n'.join(rows) + '\n')
    code, _, err = _import(['--csv', str(tmp_path / 'd.csv'), '-o', str(tmp_path / 'bag')], capsys)
    assert code == 0, err
    _check(str(tmp_path / 'bag'), [v], [0])


# --- audit 16: units in axis labels, wide lists, declared rates, suffixes, decimal commas ---------
def test_uff_axis_labels_state_units_and_a_contradiction_with_164_is_refused(tmp_path, capsys):
    """F1. UFF 58 record 8 has an axis label beside the units label (pyuff's ordinate_axis_lab /
    abscissa_axis_lab). Reference: the analytic sine written by pyuff in mm/s, the unit stated only
    in the axis label 'Velocity (mm/s)' (units label blank): with a 164 SI (m, so velocity m/s) the
    file states two units, refused naming both (exit 2; was imported as m/s, 1000x); without 164 it
    imports to the reference in m/s. An abscissa labelled 'Time (ms)' with the increment in ms
    (3.90625) imports at exactly 256 Hz (was 0.256 Hz); one whose units label says s is refused."""
    def relabel(s, **labs):
        s.update(labs)
        return s
    ax = relabel(_58(_signal(), '', node=1, unit='mm/s'), ordinate_axis_lab='Velocity (mm/s)')
    si = _write_uff(tmp_path / 'si.uff', [_164(1, 1.0), _geometry('m', 1), ax])
    code, _, err = _import(['--uff', si, '-o', str(tmp_path / 'b1')], capsys)
    assert code == 2 and len(err.strip().splitlines()) == 1, err
    assert "axis label 'Velocity (mm/s)'" in err and 'dataset 164' in err and 'Traceback' not in err, err
    bare = _write_uff(tmp_path / 'bare.uff', [_geometry('m', 1), ax])
    code, _, err = _import(['--uff', bare, '-o', str(tmp_path / 'b2'), '--unit', 'length=m'], capsys)
    assert code == 0, err
    _check(str(tmp_path / 'b2'), [_signal()])
    ms = _58(_signal(), 'mm/s', node=1)
    ms.update(abscissa_axis_lab='Time (ms)', abscissa_axis_units_lab='NONE', abscissa_inc=1e3 / FS,
              x=np.arange(N) * 1e3 / FS)
    path = _write_uff(tmp_path / 'ms.uff', [_164(5, 1000.0), _geometry('mm', 1), ms])
    code, _, err = _import(['--uff', path, '-o', str(tmp_path / 'b3')], capsys)
    assert code == 0, err
    _check(str(tmp_path / 'b3'), [_signal()])
    ms['abscissa_axis_units_lab'] = 's'
    path = _write_uff(tmp_path / 'ms2.uff', [_164(5, 1000.0), _geometry('mm', 1), ms])
    code, _, err = _import(['--uff', path, '-o', str(tmp_path / 'b4')], capsys)
    assert code == 2 and "'Time (ms)'" in err and "units label 's'" in err and len(err.strip().splitlines()) == 1, err


def _wide_rows(refs, delim=',', dec='.'):
    rows = [delim.join(['time [s]', 'P001 [mm/s]', 'P002 [mm/s]'])]
    for k in range(len(refs[0])):
        rows.append(delim.join(f'{x:.10f}'.replace('.', dec) for x in (k / FS, refs[0][k] * 1e3, refs[1][k] * 1e3)))
    return rows


def test_wide_file_with_the_documented_column_list(tmp_path, capsys):
    """F2. '--column velocity=P001,P002' (docs/replay.md's list form) on a wide file: two records,
    P001 and P002, equal to the reference sines (printed to 10 decimals of mm/s); was refused 'no
    file has the column'. A list naming a column the file lacks is refused (exit 2)."""
    refs = _refs()[:2]
    (tmp_path / 'w.csv').write_text('\n'.join(_wide_rows(refs)) + '\n')
    code, _, err = _import(['--csv', str(tmp_path / 'w.csv'), '-o', str(tmp_path / 'b'),
                            '--column', 'velocity=P001,P002'], capsys)
    assert code == 0, err
    recs, _, _ = from_bag(str(tmp_path / 'b'))
    assert [r.scan_point_id for r in recs] == ['P001', 'P002']
    for r, v in zip(recs, refs):
        assert r.sample_rate_hz == FS
        np.testing.assert_allclose(r.velocity_mps, v, atol=1e-13)
    code, _, err = _import(['--csv', str(tmp_path / 'w.csv'), '-o', str(tmp_path / 'b2'),
                            '--column', 'velocity=P001,P009'], capsys)
    assert code == 2 and "'P009'" in err and len(err.strip().splitlines()) == 1, err


def test_a_rounded_declared_increment_is_read_at_its_printed_precision(tmp_path, capsys):
    """F3. 'dt = 0.0039 s' (1/256 s printed to 4 decimals: 253.16 to 259.74 Hz) over 3-decimal
    stamps of a 256 Hz record: reference rate exactly 256 Hz (was refused, exit 1: 'not the
    declared 256.41 Hz'). 'dt = 0.0041 s' (241.0 to 247.0 Hz) with the same stamps contradicts
    them: refused naming both, exit 2."""
    v = _signal(1024)
    body = ['t [s],velocity [mm/s]'] + [f'{k / FS:.3f},{float(x * 1e3)!r}' for k, x in enumerate(v)]
    (tmp_path / 'd.csv').write_text('# PSV export\n# dt = 0.0039 s\n' + '\n'.join(body) + '\n')
    code, _, err = _import(['--csv', str(tmp_path / 'd.csv'), '-o', str(tmp_path / 'b'), '--record-samples', '1024'],
                           capsys)
    assert code == 0, err
    _check(str(tmp_path / 'b'), [v])
    (tmp_path / 'e.csv').write_text('# dt = 0.0041 s\n' + '\n'.join(body) + '\n')
    code, _, err = _import(['--csv', str(tmp_path / 'e.csv'), '-o', str(tmp_path / 'b2')], capsys)
    assert code == 2 and "'dt = 0.0041 s'" in err and '256.0' in err and len(err.strip().splitlines()) == 1, err


@pytest.mark.parametrize('decl', ['Sample Rate [Hz]: 250', 'Sampling Rate (Hz) = 250', 'Fs: 250',
                                  'Sampling frequency [kHz]: 0.25'])
def test_vendor_rate_declarations_are_read_and_a_contradiction_refused(decl, tmp_path, capsys):
    """F4. Vendor-style declarations of 250 Hz (unit in brackets before the colon, 'Sampling
    Rate', 'Fs') over full-precision stamps of the 256 Hz reference: refused, naming the stamps'
    256 Hz and the declaration (exit 2; 'Sample Rate [Hz]: 250' was ignored and 256 taken
    silently). The same declaration saying 256 imports at exactly 256 Hz, from the header."""
    v = _signal(600)
    body = ['t [s],velocity [mm/s]'] + [f'{k / FS:.8f},{float(x * 1e3)!r}' for k, x in enumerate(v)]
    (tmp_path / 'a.csv').write_text(f'# {decl}\n' + '\n'.join(body) + '\n')
    code, _, err = _import(['--csv', str(tmp_path / 'a.csv'), '-o', str(tmp_path / 'b')], capsys)
    assert code == 2 and 'not the declared 250 Hz' in err and '256.0000' in err and decl in err, err
    ok = decl.replace('0.25', '0.256') if 'kHz' in decl else decl.replace('250', '256')
    (tmp_path / 'o.csv').write_text(f'# {ok}\n' + '\n'.join(body) + '\n')
    code, _, err = _import(['--csv', str(tmp_path / 'o.csv'), '-o', str(tmp_path / 'b2')], capsys)
    assert code == 0, err
    _check(str(tmp_path / 'b2'), [v])
    assert f"file header '{ok}'" in from_bag(str(tmp_path / 'b2'))[2].custom_data['units_and_rates']


@pytest.mark.parametrize('header', ['t_ms,velocity_mm_s', 't_ms,v_mm_s', 'time_ms,v_mm_s'])
def test_millisecond_and_mm_per_s_name_suffixes(header, tmp_path, capsys):
    """F5. docs/replay.md's name suffixes: 't_ms' / 'time_ms' (time in ms) with 'velocity_mm_s' /
    'v_mm_s'; stamps 1000 k / 256 printed to 3 decimals of ms. Reference: the sine in m/s at exactly
    256 Hz (was refused 'no time column')."""
    v = _signal(600)
    rows = [header] + [f'{1e3 * k / FS:.3f},{float(x * 1e3)!r}' for k, x in enumerate(v)]
    (tmp_path / 's.csv').write_text('\n'.join(rows) + '\n')
    code, _, err = _import(['--csv', str(tmp_path / 's.csv'), '-o', str(tmp_path / 'b')], capsys)
    assert code == 0, err
    _check(str(tmp_path / 'b'), [v], [0])


def test_semicolon_file_with_decimal_commas(tmp_path, capsys):
    """F6. A European export: ';' between cells, ',' decimals, 'Sample rate: 256 Hz'. Reference: the
    two sines printed to 10 decimals (was refused 'not a CSV file'). One cell with a decimal point
    among them is refused in one line naming the line (exit 2)."""
    refs = _refs()[:2]
    rows = _wide_rows(refs, ';', ',')
    (tmp_path / 'eu.csv').write_text('# Sample rate: 256 Hz\n' + '\n'.join(rows) + '\n')
    code, _, err = _import(['--csv', str(tmp_path / 'eu.csv'), '-o', str(tmp_path / 'b')], capsys)
    assert code == 0, err
    for r, v in zip(from_bag(str(tmp_path / 'b'))[0], refs):
        assert r.sample_rate_hz == FS
        np.testing.assert_allclose(r.velocity_mps, v, atol=1e-13)
    rows[5] = rows[5].replace(',', '.', 1)
    (tmp_path / 'mix.csv').write_text('\n'.join(rows) + '\n')
    code, _, err = _import(['--csv', str(tmp_path / 'mix.csv'), '-o', str(tmp_path / 'b2')], capsys)
    assert code == 2 and 'mix.csv:6' in err and 'decimal point' in err and len(err.strip().splitlines()) == 1, err


def test_one_column_with_decimal_commas(tmp_path, capsys):
    """One velocity column in mm/s with decimal commas under 'velocity [mm/s]' and a declared 256 Hz.
    Reference: the sine printed to 10 decimals (was refused as 'no header ... (2 columns)': each
    '0,1234' split at its comma)."""
    v = _refs()[0]
    rows = ['velocity [mm/s]'] + [f'{x * 1e3:.10f}'.replace('.', ',') for x in v]
    (tmp_path / 'one.csv').write_text('# Sample rate: 256 Hz\n' + '\n'.join(rows) + '\n')
    code, _, err = _import(['--csv', str(tmp_path / 'one.csv'), '-o', str(tmp_path / 'b'),
                            '--record-samples', str(N)], capsys)
    assert code == 0, err
    _check(str(tmp_path / 'b'), [v], [0])
