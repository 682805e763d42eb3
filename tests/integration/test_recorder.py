"""The recorder as a process: what a multi-process publisher sends comes back from two independent
readers (rosbags; mcap + mcap-ros2-support), crash safety, and keeping up with the rig's rate."""
import os
import signal
import subprocess
import sys
import time

import pytest
import yaml
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
from rosbags.highlevel import AnyReader
from rosbags.rosbag2 import Reader
from pathlib import Path

from rigtest.procs import start, stop
from rigtest.rig import rig

TYPES = ['GustChunk', 'WingStateChunk', 'ModeShapes', 'VibrometerRecord', 'ScanPointResult',
         'RigStatus', 'PlantProgress']


def _wait_for_file(path, timeout=20.0):
    end = time.monotonic() + timeout
    while time.monotonic() < end and not os.path.exists(path):
        time.sleep(0.1)
    assert os.path.exists(path), f'{path} never appeared'


def _record_test_publisher(tmp_path, ros_env, count, rate, payload, extra=()):
    bag = str(tmp_path / 'bag')
    rec = rig(['record', '--all', '-o', bag, '--meta', 'scenario=recorder-test', 'seed=7', *extra], ros_env)
    _wait_for_file(os.path.join(bag, 'bag_0.mcap'))
    pub = subprocess.run([sys.executable, '-m', 'deltawing_bringup.cli', 'publish-test', '--count', str(count),
                          '--rate', str(rate), '--payload', str(payload), '--wait-subscribers', '20'],
                         env=ros_env, capture_output=True, text=True, timeout=300)
    assert pub.returncode == 0, pub.stderr
    time.sleep(1.0)
    code, out, err = stop(rec, timeout=30)
    assert code == 0, err
    return bag


def _expected_arrays(index, payload):
    return [float(index + k) for k in range(payload)]


def test_every_message_read_back_by_two_readers(tmp_path, ros_env):
    """References: the publisher's own values (sequence i, arrays i..i+payload-1), decoded by
    rosbags (independent CDR + rosbag2 reader) and by mcap-ros2-support from the stored schemas."""
    count, payload = 40, 16
    bag = _record_test_publisher(tmp_path, ros_env, count, 50, payload)

    # Reader 1: rosbags, through metadata.yaml, its own MCAP reader and the definitions in the bag.
    with AnyReader([Path(bag)]) as reader:
        seen = {}
        for conn, _, raw in reader.messages():
            seen.setdefault(conn.topic, []).append(reader.deserialize(raw, conn.msgtype))
        assert sorted(seen) == sorted(f'/test/{t}' for t in TYPES)
        for conn in reader.connections:
            assert conn.ext.offered_qos_profiles, conn.topic
            assert conn.digest.startswith('RIHS01_')
    for topic, msgs in seen.items():
        assert len(msgs) == count, topic
        if hasattr(msgs[0], 'sequence'):
            assert [m.sequence for m in msgs] == list(range(count))
    chunks = seen['/test/WingStateChunk']
    for i, m in enumerate(chunks):
        assert m.q.tolist() == _expected_arrays(i, payload)
        assert m.w_dot_mps.tolist() == _expected_arrays(i, payload)

    # Reader 2: mcap's own reader + mcap-ros2-support's decoder (uses the ros2msg schema text).
    path = os.path.join(bag, 'bag_0.mcap')
    with open(path, 'rb') as f:
        reader2 = make_reader(f, decoder_factories=[DecoderFactory()])
        header = reader2.get_header()
        summary = reader2.get_summary()
        assert header.profile == 'ros2'
        assert summary is not None and summary.chunk_indexes and summary.statistics.message_count == count * 7
        assert all(s.encoding == 'ros2msg' for s in summary.schemas.values())
        assert all(c.message_encoding == 'cdr' and 'offered_qos_profiles' in c.metadata
                   and c.metadata['topic_type_hash'].startswith('RIHS01_') for c in summary.channels.values())
        metadata = {m.name: m.metadata for m in reader2.iter_metadata()}
        assert 'serialized_metadata' in metadata['rosbag2']
        assert metadata['deltawing_rig']['scenario'] == 'recorder-test'
        got = [(ch.topic, m.log_time, m.publish_time, dec) for _, ch, m, dec in reader2.iter_decoded_messages()]
    gust = [d for t, _, _, d in got if t == '/test/GustChunk']
    assert [g.sequence for g in gust] == list(range(count))
    assert [list(g.angle_rad) for g in gust] == [_expected_arrays(i, payload) for i in range(count)]
    assert all(pub <= log for _, log, pub, _ in got)  # log = receive time, publish = send time
    meta = yaml.safe_load(open(os.path.join(bag, 'metadata.yaml')))['rosbag2_bagfile_information']
    assert meta['message_count'] == 7 * count and meta['storage_identifier'] == 'mcap'


def test_rerun_opens_the_bag(tmp_path, ros_env):
    """Reference: Rerun's own MCAP loader (`rerun mcap convert`) accepts the file, `rrd verify` passes."""
    bag = _record_test_publisher(tmp_path, ros_env, 10, 50, 8)
    rrd = str(tmp_path / 'bag.rrd')
    conv = subprocess.run(['rerun', 'mcap', 'convert', os.path.join(bag, 'bag_0.mcap'), '-o', rrd],
                          capture_output=True, text=True, timeout=120)
    assert conv.returncode == 0, conv.stderr
    ver = subprocess.run(['rerun', 'rrd', 'verify', rrd], capture_output=True, text=True, timeout=120)
    assert ver.returncode == 0, ver.stderr


def test_kill_9_then_repair(tmp_path, ros_env):
    """kill -9 mid-run: the file still opens up to its last complete chunk, and `bag repair` makes
    a whole bag that rosbags reads, with contiguous sequence numbers from 0 (nothing lost before
    the last flushed chunk, nothing duplicated)."""
    bag = str(tmp_path / 'bag')
    rec = rig(['record', '--all', '-o', bag, '--chunk-size', '20000'], ros_env)
    _wait_for_file(os.path.join(bag, 'bag_0.mcap'))
    pub = rig(['publish-test', '--count', '100000', '--rate', '100', '--payload', '200',
               '--types', 'WingStateChunk', '--wait-subscribers', '20'], ros_env)
    time.sleep(6.0)
    os.killpg(rec.pid, signal.SIGKILL)
    rec.wait(timeout=10)
    stop(pub)
    assert not os.path.exists(os.path.join(bag, 'metadata.yaml'))

    info = subprocess.run([sys.executable, '-m', 'deltawing_bringup.cli', 'bag', 'info', bag, '--json'],
                          env=ros_env, capture_output=True, text=True, timeout=120)
    assert info.returncode == 1 and 'incomplete' in info.stderr, info.stderr   # a killed bag is not whole
    before = yaml.safe_load(info.stdout)
    n = before['message_count']
    assert n > 50 and not before['files'][0]['complete'] and not before['complete']
    assert before['topics']['/test/WingStateChunk']['sequence_gaps'] == []

    rep = subprocess.run([sys.executable, '-m', 'deltawing_bringup.cli', 'bag', 'repair', bag],
                         env=ros_env, capture_output=True, text=True, timeout=120)
    assert rep.returncode == 0, rep.stderr
    assert 'NOT complete' in rep.stdout and 'Traceback' not in rep.stderr   # the cut is recorded as a gap
    with AnyReader([Path(bag)]) as reader:
        seqs = [reader.deserialize(raw, c.msgtype).sequence for c, _, raw in reader.messages()]
    assert seqs == list(range(n))
    with open(os.path.join(bag, 'bag_0.mcap'), 'rb') as f:
        assert make_reader(f).get_summary().statistics.message_count == n


@pytest.mark.parametrize('content', [b'', b'garbage that is not mcap at all' * 10, b'\x89MCAP0\r\n\x01\x05'])
def test_bad_files_give_clear_errors(tmp_path, ros_env, content):
    """A truncated or garbage file: a clear one-line error or an empty-but-valid report, never a traceback."""
    bag = tmp_path / 'bad'
    bag.mkdir()
    (bag / 'bad_0.mcap').write_bytes(content)
    for action in ('info', 'repair'):
        out = subprocess.run([sys.executable, '-m', 'deltawing_bringup.cli', 'bag', action, str(bag)],
                             env=ros_env, capture_output=True, text=True, timeout=60)
        assert 'Traceback' not in out.stderr, out.stderr
        if content[:8] != b'\x89MCAP0\r\n':   # not a bag at all: bad input, exit 2 (a damaged bag: 1)
            assert out.returncode == 2 and 'not an MCAP file' in out.stderr and len(out.stderr.splitlines()) == 1


def test_keeps_up_with_ten_times_the_rig_rate(tmp_path, ros_env):
    """The rig's data rate is about 0.16 MB/s (plant at U/dx ~ 790 steps/s x 23 float64, plus gust
    and 256 Hz vibrometer); ten times that, ~1.7 MB/s in 210 msg/s, must arrive complete."""
    count, payload, rate = 150, 1000, 30   # 7 topics x 30/s x 8 kB = 1.7 MB/s for 5 s
    bag = _record_test_publisher(tmp_path, ros_env, count, rate, payload)
    with Reader(bag) as reader:
        per_topic = {c.topic: c.msgcount for c in reader.connections}
    assert per_topic == {f'/test/{t}': count for t in TYPES}


def test_pause_resume_and_sigterm(tmp_path, ros_env):
    """Pause drops what arrives while paused (one sequence gap, seen by `bag info`); SIGTERM
    finalises the bag like SIGINT (metadata.yaml written, file complete)."""
    peer = os.path.join(os.path.dirname(__file__), 'peers', 'call_trigger.py')
    bag = str(tmp_path / 'bag')
    rec = rig(['record', '/test/GustChunk', '-o', bag], ros_env)
    _wait_for_file(os.path.join(bag, 'bag_0.mcap'))
    pub = rig(['publish-test', '--count', '100000', '--rate', '50', '--types', 'GustChunk',
               '--wait-subscribers', '20'], ros_env)
    time.sleep(3.0)
    t_pause = time.monotonic()
    for service in ('/recorder/pause', '/recorder/resume'):
        call = subprocess.run([sys.executable, peer, service], env=ros_env, capture_output=True,
                              text=True, timeout=60)
        assert call.returncode == 0, call.stderr
        if service.endswith('pause'):
            time.sleep(2.0)
    window_s = time.monotonic() - t_pause  # the pause lies inside this window
    time.sleep(2.0)
    rec.send_signal(signal.SIGTERM)
    code, _, err = stop(rec, timeout=30)
    stop(pub)
    assert code == 0, err
    assert os.path.exists(os.path.join(bag, 'metadata.yaml'))
    info = subprocess.run([sys.executable, '-m', 'deltawing_bringup.cli', 'bag', 'info', bag, '--json'],
                          env=ros_env, capture_output=True, text=True, timeout=60)
    summary = yaml.safe_load(info.stdout)
    assert summary['files'][0]['complete']
    gaps = summary['topics']['/test/GustChunk']['sequence_gaps']
    assert len(gaps) == 1
    # about 2 s at 50 Hz missing (lower bound loose: a loaded publisher may fall below 50 Hz)
    assert 0.5 * 2.0 * 50 < gaps[0][1] - gaps[0][0] < 1.2 * window_s * 50


def test_a_stream_published_before_the_recorder_matched_is_reported_lost(tmp_path, ros_env):
    """A real publisher process sends 5 /wing_state chunks before any reader, then 5 once the recorder
    matched. Reference: the RTPS writer numbering (1, 2, ...): the recorder with --require-complete
    finalises the bag, names the 5 it never got and exits 3 (bag/audit.py); the bag holds the last 5."""
    peer = os.path.join(os.path.dirname(__file__), 'peers', 'early_stream.py')
    pub = start([peer, '5', '30'], ros_env)
    assert pub.stdout.readline().strip() == 'published before any reader'
    bag = str(tmp_path / 'bag')
    rec = rig(['record', '--all', '--require-complete', '-o', bag], ros_env)
    assert pub.wait(timeout=60) == 0
    time.sleep(0.5)
    code, out, err = stop(rec, timeout=30)
    assert code == 3, out + err
    assert ('rig record: LOST: /wing_state: the first 5 messages were published before the recorder matched and are '
            'not in the bag') in err
    with AnyReader([Path(bag)]) as r:
        conns = [c for c in r.connections if c.topic == '/wing_state']
        seqs = [r.deserialize(raw, c.msgtype).sequence for c, _, raw in r.messages(connections=conns)]
    assert seqs == [5, 6, 7, 8, 9]
