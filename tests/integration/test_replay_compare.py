"""Replay, the plant-less profile, import/export and bad bags, on a bag the node graph recorded.

The source bag: the tunnel RSC sweep at 20 m/s cut to 3 periods (10.2 s) through the graph
(gust generator, plant, vibrometer near the tip), recorded: /gust, /wing_state, /mode_shapes,
/vibrometer/records. Every check reads bags back with rosbags (an independent rosbag2 reader)
or compares through `rig compare` against the source.
"""
import csv
import os
import signal
import subprocess
import textwrap
import threading
import time
from pathlib import Path

import numpy as np
import pytest
from rosbags.highlevel import AnyReader

from deltawing_bringup import cli
from deltawing_bringup.bag.contents import load
from deltawing_bringup.compare import compare
from deltawing_contract.status import State

from rigtest.procs import start, stop
from rigtest.rig import TOP, rig

SCENARIOS = os.path.join(TOP, 'ros_ws', 'src', 'deltawing_bringup', 'scenarios')
PEERS = os.path.join(TOP, 'tests', 'integration', 'peers')
SOURCE = """
name: tunnel-3-periods
description: the demo's RSC sweep at 20 m/s, 3 periods, vibrometer near the tip
pacing: batch
nodes:
  gust_generator:
    parameters: {config_yaml: "{mode: rsc-sweep, periods: 3}", airspeed_mps: 20.0, chunk_size: 256,
                 window_samples: 4096, duration_s: 10.2}
  delta_wing_sim:
    parameters: {airspeed_mps: 20.0, form: rom, nonlinear: true, inplane_option: modes}
  vibrometer:
    parameters: {scan_mode: single}
"""


def _launch(args, env, timeout=300):
    p = rig(['launch', *args], env)
    try:
        out, err = p.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        stop(p)
        raise
    assert p.returncode == 0, out + err
    return out


@pytest.fixture(scope='module')
def source_bag(tmp_path_factory, ros_domain_id):
    from deltawing_bringup.ros_env import private_env
    d = tmp_path_factory.mktemp('source')
    (d / 'scenario.yaml').write_text(SOURCE)
    log = _launch([str(d / 'scenario.yaml'), '--record', str(d / 'bag')], private_env(ros_domain_id))
    # every test here reads its vibrometer records: a run without any is a failed fixture, with its log
    assert _records(str(d / 'bag')), log
    return str(d / 'bag')


def _read(bag, topic):
    with AnyReader([Path(bag)]) as r:
        conns = [c for c in r.connections if c.topic == topic]
        return [(t, r.deserialize(raw, c.msgtype)) for c, t, raw in r.messages(connections=conns)]


def _records(bag):
    return sorted((m for _, m in _read(bag, '/vibrometer/records')), key=lambda m: m.sequence)


def test_plantless_replay_gives_the_same_metrics(source_bag, tmp_path, ros_env):
    """The plant-less profile (replay of /gust, /wing_state, /mode_shapes + the vibrometer):
    reference: the source run. The re-measured vibrometer records equal the source's sample
    for sample, and `rig compare` finds zero differences in every metric."""
    out = tmp_path / 'plantless'
    log = _launch([os.path.join(SCENARIOS, 'plantless_replay.yaml'), '--set', f'replay.bag={source_bag}',
                   '--record', str(out)], ros_env)
    assert 'every node finished its stream' in log
    src, new = _records(source_bag), _records(str(out))
    assert len(src) >= 3 and [m.sequence for m in new] == [m.sequence for m in src]
    for a, b in zip(src, new):
        assert a.first_sample_index == b.first_sample_index
        assert np.array_equal(a.velocity_mps, b.velocity_mps) and np.array_equal(a.reference_angle_rad, b.reference_angle_rad)
    m = compare(source_bag, str(out), str(tmp_path / 'cmp'))
    assert m['identical'] is True and m['missing_topics']['b'] == []
    assert m['differences']['response_psd_peak_hz']['difference'] == 0.0
    assert m['differences']['vibrometer_psd_peak_hz']['difference'] == 0.0


def _call(service, env):
    p = start([os.path.join(PEERS, 'call_trigger.py'), service], env)
    code, out, err = stop(p, timeout=30) if p.wait(timeout=30) is None else (p.returncode, *p.communicate())
    assert code == 0, out + err
    return out.strip()


def test_replay_offset_latched_pause_resume_and_clock(source_bag, tmp_path, ros_env):
    """`rig replay --start-offset --loop --clock` recorded by `rig record`: the mode shapes
    (latched, at the start of the bag, before the offset) still arrive; every wing-state chunk
    is one the source has at or after the offset (reference: the source's log times); /clock
    stays inside the replayed part of the bag; while paused (~/pause .. ~/resume, 3 s) nothing
    is published (1 s allowed for messages in flight), and playback goes on after ~/resume (the test
    follows the replay's /replay/status: pause once it plays, stop once it plays on after resume)."""
    topics = ['/mode_shapes', '/wing_state']
    src = load(source_bag, topics)
    offset = 0.5 * (src.end_ns - src.start_ns) * 1e-9
    t_off = src.start_ns + int(offset * 1e9)
    after = {m.first_step_index for t, m in _read(source_bag, '/wing_state') if t >= t_off}
    bag = tmp_path / 'replayed'
    rec = rig(['record', *topics, '/clock', '-o', str(bag)], ros_env)
    # the replay's own status (state, messages published) from another process: the test pauses once
    # it plays and stops once it plays again after the resume, however slow discovery is here
    watch = start([os.path.join(PEERS, 'status_watch.py'), '/replay/status', '120'], ros_env)
    latest = {'state': -1, 'n': 0, 'odd': []}

    def follow():   # the only reader of the watcher's stdout (stopped below without communicate)
        for ln in watch.stdout:
            try:
                state, n, _ = ln.split(' ', 2)
                latest.update(state=int(state), n=int(n))
            except ValueError:
                latest['odd'].append(ln)
    follower = threading.Thread(target=follow, daemon=True)
    follower.start()

    def played(more_than, timeout):
        """Wait until the replay plays and has published more than more_than messages; True if so."""
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            if latest['state'] == State.RUNNING and latest['n'] > more_than:
                return True
            time.sleep(0.1)
        return False
    rep = rig(['replay', source_bag, '--topics', *topics, '--start-offset', f'{offset:.6f}', '--loop',
               '--clock', '--rate', '1.0', '--wait-for-subscribers', '1'], ros_env)
    try:
        # mode shapes and a few wing-state chunks (0.33 s apart) out
        assert played(4, timeout=60.0), f'the replay did not play within 60 s: {latest}'
        assert _call('/replay/pause', ros_env) == 'paused'
        t_pause = time.time_ns()
        time.sleep(3.0)
        t_resume = time.time_ns()
        assert _call('/replay/resume', ros_env) == 'playing'
        n_paused = latest['n']   # its status comes every 0.5 s: the count while paused
        assert played(n_paused + 2, timeout=30.0), f'the replay did not play on after ~/resume: {latest}'
        time.sleep(0.5)   # the last ones in flight to the recorder
    finally:
        code, out, err = stop(rep)
        rcode, rout, rerr = stop(rec, timeout=30)
        os.killpg(watch.pid, signal.SIGINT)
        try:
            watch.wait(timeout=10)
        except subprocess.TimeoutExpired:
            os.killpg(watch.pid, signal.SIGKILL)
        follower.join(timeout=5)
    assert code == 0 and 'Traceback' not in err, err
    assert rcode == 0, rerr
    shapes, wing, clock = _read(str(bag), '/mode_shapes'), _read(str(bag), '/wing_state'), _read(str(bag), '/clock')
    assert len(shapes) >= 1 and shapes[0][1].n_modes == 10
    assert len(wing) > 5 and {m.first_step_index for _, m in wing} <= after
    stamps = [m.clock.sec * 1_000_000_000 + m.clock.nanosec for _, m in clock]
    assert clock and min(stamps) >= t_off - 1 and max(stamps) <= src.end_ns
    logged = np.array([t for t, _ in wing])
    assert not np.any((logged > t_pause + 1_000_000_000) & (logged < t_resume))
    assert np.any(logged > t_resume)


def _write_vendor_uff(records, path):
    """A UFF file as vibrometer software writes one, by pyuff itself: geometry (2411) in mm,
    one ASCII dataset 58 per record, velocity in mm/s, no load-case numbering, no rig ids."""
    import pyuff
    from pyuff.datasets.dataset_2411 import prepare_2411
    from pyuff.datasets.dataset_58 import prepare_58
    nodes = sorted({int(r.scan_point_index) for r in records})
    pos = {int(r.scan_point_index): (r.position.x, r.position.y) for r in records}
    sets = [prepare_2411(node_nums=np.array([n + 1 for n in nodes]), def_cs=np.ones(len(nodes), int),
                         disp_cs=np.ones(len(nodes), int), color=np.ones(len(nodes), int),
                         x=np.array([pos[n][0] * 1e3 for n in nodes]), y=np.array([pos[n][1] * 1e3 for n in nodes]),
                         z=np.zeros(len(nodes)), return_full_dict=True)]
    for r in records:
        v = np.asarray(r.velocity_mps) * 1e3
        t0, dt = r.first_sample_index / r.sample_rate_hz, 1 / r.sample_rate_hz
        sets.append(prepare_58(
            binary=0, func_type=1, ver_num=0, load_case_id=0, id1='VPI 4000 scan', id2='', id3='', id4='', id5='',
            rsp_ent_name='VPI4000', rsp_node=int(r.scan_point_index) + 1, rsp_dir=3, ref_ent_name='NONE',
            ref_node=0, ref_dir=0, ord_data_type=4, num_pts=v.size, abscissa_spacing=1, abscissa_min=t0,
            abscissa_inc=dt, z_axis_value=0.0, abscissa_spec_data_type=17, abscissa_len_unit_exp=0,
            abscissa_force_unit_exp=0, abscissa_temp_unit_exp=0, abscissa_axis_units_lab='s',
            ordinate_spec_data_type=11, ordinate_len_unit_exp=1, ordinate_force_unit_exp=0,
            ordinate_temp_unit_exp=0, ordinate_axis_units_lab='mm/s', orddenom_spec_data_type=0,
            orddenom_len_unit_exp=0, orddenom_force_unit_exp=0, orddenom_temp_unit_exp=0,
            orddenom_axis_units_lab='', z_axis_spec_data_type=0, z_axis_len_unit_exp=0, z_axis_force_unit_exp=0,
            z_axis_temp_unit_exp=0, z_axis_axis_units_lab='', data=v, x=t0 + np.arange(v.size) * dt,
            return_full_dict=True))
    pyuff.UFF(str(path)).write_sets(sets, mode='overwrite')


def _vib_metrics_equal(m, tol):
    d = m['differences']
    assert d['vibrometer_psd_peak_hz']['difference'] == 0.0
    assert abs(d['rms_ratio_b_over_a']['vibrometer_rms_mps'] - 1) <= tol
    assert d['psd_max_relative_difference']['vibrometer'] <= tol
    assert d['vibration_shape']['points_compared'] >= 1 and d['vibration_shape']['max_abs_difference_mps'] <= tol


def test_uff_written_by_pyuff_imports_equal_to_the_source(source_bag, tmp_path, capsys):
    """Reference: the source bag's records (read by rosbags), written by pyuff as a vendor file
    (mm, mm/s, ASCII); imported with the unit mapping on the command line, the records and
    the vibrometer metrics equal the source's to the file's ASCII precision (1e-9)."""
    src = _records(source_bag)
    _write_vendor_uff(src, tmp_path / 'vendor.uff')
    bag = tmp_path / 'imported'
    assert cli.main(['import', '--uff', str(tmp_path / 'vendor.uff'), '-o', str(bag), '--unit', 'velocity=mm/s',
                     '--unit', 'length=mm']) == 0
    new = _records(str(bag))
    assert len(new) == len(src)
    for a, b in zip(src, new):
        assert b.first_sample_index == a.first_sample_index and b.sample_rate_hz == pytest.approx(a.sample_rate_hz, rel=1e-12)
        assert np.allclose(b.velocity_mps, a.velocity_mps, rtol=1e-9, atol=1e-12)
        assert b.position.x == pytest.approx(a.position.x, rel=1e-9) and tuple(b.direction.__dict__.values())[:3] == (0.0, 0.0, 1.0)
    m = compare(source_bag, str(bag), str(tmp_path / 'cmp'))
    assert m['missing_topics']['b'] == ['/gust', '/wing_state', '/mode_shapes']
    _vib_metrics_equal(m, 1e-9)


def test_csv_import_with_a_mapping_equals_the_source(source_bag, tmp_path):
    """Reference: the source's records and gust (rosbags), written as CSV in ms, mm/s and deg
    with our own column names; the mapping YAML names them; the imported bag's gust and
    vibrometer metrics equal the source's (1e-9: unit conversions round). The units the names'
    suffixes state (t_ms, v_mm_s, *_deg) agree with the YAML's; X and Y state none, so the YAML
    names length (issue 16: a quantity whose unit nobody states is refused, no longer taken as m)."""
    src = _records(source_bag)
    gust = sorted((m for _, m in _read(source_bag, '/gust')), key=lambda m: m.first_sample_index)
    with open(tmp_path / 'records.csv', 'w', newline='') as f:
        w = csv.writer(f)
        w.writerow(['rec', 'pt', 'X', 'Y', 't_ms', 'v_mm_s', 'probe_deg'])
        for r in src:
            for k, (v, g) in enumerate(zip(r.velocity_mps, r.reference_angle_rad)):
                t = (r.first_sample_index + k) / r.sample_rate_hz
                w.writerow([r.sequence, r.scan_point_id, repr(r.position.x), repr(r.position.y), repr(float(t * 1e3)),
                            repr(float(v) * 1e3), repr(float(np.rad2deg(g)))])
    fs = gust[0].sample_rate_hz
    with open(tmp_path / 'gust.csv', 'w', newline='') as f:
        w = csv.writer(f)
        w.writerow(['t_ms', 'gust_deg'])
        for m in gust:
            for k, g in enumerate(m.angle_rad):
                w.writerow([repr(float((m.first_sample_index + k) / fs * 1e3)), repr(float(np.rad2deg(g)))])
    (tmp_path / 'map.yaml').write_text(textwrap.dedent("""
        columns: {time: t_ms, velocity: v_mm_s, reference: probe_deg, record: rec, point: pt, x: X, y: Y, gust: gust_deg}
        units: {time: ms, velocity: mm/s, reference: deg, gust: deg, length: m}
        airspeed_mps: 20.0
        """))
    bag = tmp_path / 'imported'
    assert cli.main(['import', '--csv', str(tmp_path / 'records.csv'), '--csv', str(tmp_path / 'gust.csv'),
                     '--mapping', str(tmp_path / 'map.yaml'), '-o', str(bag)]) == 0
    m = compare(source_bag, str(bag), str(tmp_path / 'cmp'))
    _vib_metrics_equal(m, 1e-9)
    d = m['differences']
    assert abs(d['rms_ratio_b_over_a']['gust_rms_deg'] - 1) <= 1e-9 and d['psd_max_relative_difference']['gust'] <= 1e-9
    assert d['gust_psd_peak_hz']['difference'] == pytest.approx(0.0, abs=1e-9) and d['coherence']['same_gust'] is True
    new = _records(str(bag))
    assert [r.sequence for r in new] == [r.sequence for r in src]
    assert all(np.allclose(a.reference_angle_rad, b.reference_angle_rad, rtol=1e-12) for a, b in zip(src, new))


def test_export_then_import_round_trips_exactly(source_bag, tmp_path):
    """`rig export --uff` then `rig import --uff`: every record (samples, reference channel,
    point, direction, sequence, first sample, status and reason) and the gust equal the source bit for bit
    (reference: the source read by rosbags), and compare reports no difference. Overrange and
    invalidated records: tests/unit/test_interchange_uff_status.py (review finding 1)."""
    uff = tmp_path / 'run.uff'
    assert cli.main(['export', '--uff', source_bag, str(uff)]) == 0
    import pyuff
    types = list(pyuff.UFF(str(uff)).get_set_types())
    assert types.count(58) >= 2 * len(_records(source_bag)) and 2411 in types
    bag = tmp_path / 'back'
    assert cli.main(['import', '--uff', str(uff), '-o', str(bag)]) == 0
    for a, b in zip(_records(source_bag), _records(str(bag)), strict=True):
        assert (a.sequence, a.scan_point_index, a.scan_point_id, a.first_sample_index, a.sample_rate_hz) == \
               (b.sequence, b.scan_point_index, b.scan_point_id, b.first_sample_index, b.sample_rate_hz)
        assert (a.position.x, a.position.y, a.direction.z) == (b.position.x, b.position.y, b.direction.z)
        assert np.array_equal(a.velocity_mps, b.velocity_mps) and np.array_equal(a.reference_angle_rad, b.reference_angle_rad)
        assert (a.status, a.status_reason) == (b.status, b.status_reason)
    ga = np.concatenate([m.angle_rad for _, m in _read(source_bag, '/gust')])
    gb = np.concatenate([m.angle_rad for _, m in _read(str(bag), '/gust')])
    assert np.array_equal(ga, gb)
    # every difference zero; not `identical`, since compare (issue 16 item 3) also matches FRF
    # points and the source's /wing_state one (the plant's response) has no UFF counterpart
    from deltawing_bringup.compare.metrics import identical
    m = compare(source_bag, str(bag), str(tmp_path / 'cmp'))
    assert identical(m['differences']) and m['frf']['unmatched'] == {'a': ['/wing_state'], 'b': []}


def test_bad_bags_give_every_command_a_clear_error(source_bag, tmp_path, capsys, ros_env):
    """Garbage (not MCAP), a directory without files, a bag cut inside its first chunk, a
    garbage UFF/CSV: every command exits non-zero with a message naming the file, no
    traceback (`bag info` shows a bag cut early as INCOMPLETE: that is its job); the plant-less
    launch on garbage is refused before any node starts. A bag cut half-way is used up to the
    damage, with a warning naming the file."""
    garbage = tmp_path / 'garbage'
    garbage.mkdir()
    (garbage / 'garbage_0.mcap').write_bytes(os.urandom(5000))
    empty = tmp_path / 'empty'
    empty.mkdir()
    mcap = next(Path(source_bag).glob('*.mcap'))
    data = mcap.read_bytes()
    for name, size in (('cut_early', 200), ('cut_half', len(data) // 2)):
        (tmp_path / name).mkdir()
        (tmp_path / name / mcap.name).write_bytes(data[:size])
    (tmp_path / 'junk.uff').write_text('not a universal file\n  -1\n  58\nnonsense\n')
    (tmp_path / 'junk.csv').write_bytes(b'\x00\x01 no header, no columns\n')
    out = tmp_path / 'out'
    for bag, what in ((garbage, 'not an MCAP file'), (empty, 'no .mcap files'), (tmp_path / 'cut_early', 'no messages')):
        for argv in (['compare', str(bag), source_bag, '--out', str(out)], ['compare', source_bag, str(bag), '--out', str(out)],
                     ['replay', str(bag)], ['export', '--uff', str(bag), str(tmp_path / 'x.uff')],
                     ['report', str(bag), '--out', str(out)]) + ((['bag', 'info', str(bag)],) if bag != tmp_path / 'cut_early' else ()):
            code = cli.main(argv)
            err = capsys.readouterr().err
            assert code != 0 and str(bag) in err and 'Traceback' not in err, (argv, err)
            if argv[0] in ('compare', 'replay', 'export'):
                assert what in err, (argv, err)
    for argv, what in ((['import', '--uff', str(tmp_path / 'junk.uff'), '-o', str(tmp_path / 'i1')], 'junk.uff'),
                       (['import', '--csv', str(tmp_path / 'junk.csv'), '-o', str(tmp_path / 'i2')], 'junk.csv'),
                       (['import', '--uff', str(tmp_path / 'missing.uff'), '-o', str(tmp_path / 'i3')], 'no such file')):
        code = cli.main(argv)
        err = capsys.readouterr().err
        assert code != 0 and what in err and 'Traceback' not in err, (argv, err)
    p = rig(['launch', os.path.join(SCENARIOS, 'plantless_replay.yaml'), '--set', f'replay.bag={garbage}'], ros_env)
    o, e = p.communicate(timeout=120)
    # refused before anything starts (the launcher checks the bag a node is to play): one line, exit 2
    assert p.returncode == 2 and 'not an MCAP file' in e and str(garbage) in e and len(e.strip().splitlines()) == 1, o + e
    assert 'started' not in o and 'Traceback' not in o + e, o + e
    half = str(tmp_path / 'cut_half')
    # what the first half of the file holds depends on where the chunks fell: compared (0) or, when
    # it holds no stream in common with A, 'nothing comparable' (3); either way the damage is named
    assert cli.main(['compare', source_bag, half, '--out', str(out)]) in (0, 3)
    err = capsys.readouterr().err
    assert 'incomplete' in err and mcap.name in err
    p = rig(['replay', half, '--rate', '20'], ros_env)
    code, o, e = stop(p, timeout=60) if p.wait(timeout=60) is None else (p.returncode, *p.communicate())
    assert code == 0 and 'incomplete' in e and 'Traceback' not in e, e
