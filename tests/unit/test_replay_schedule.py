"""Replay's time line and QoS (bag/playlist.py), from bags written with BagWriter (no ROS graph)."""
import pytest
import yaml

from deltawing_bringup.bag.contents import load
from deltawing_bringup.bag.playlist import DEFAULT_DEPTH, schedule, topic_qos
from deltawing_bringup.bag.writer import BagWriter

LATCHED = [{'history': 'keep_last', 'depth': 0, 'reliability': 'reliable', 'durability': 'transient_local'}]
VOLATILE = [{'history': 'keep_last', 'depth': 0, 'reliability': 'reliable', 'durability': 'volatile'}]
T0 = 5_000_000_000


@pytest.fixture
def bag(tmp_path):
    """/mode_shapes once at t0 (latched), a latched /plant/status at t0 + 0.2 s and + 0.6 s, and
    /wing_state every 10 ms for 1 s (volatile); payloads are arbitrary bytes (never decoded)."""
    path = tmp_path / 'bag'
    with BagWriter(str(path)) as w:
        w.add_topic('/mode_shapes', 'delta_wing_msgs/msg/ModeShapes', LATCHED)
        w.add_topic('/plant/status', 'delta_wing_msgs/msg/RigStatus', LATCHED)
        w.add_topic('/wing_state', 'delta_wing_msgs/msg/WingStateChunk', VOLATILE)
        w.write('/mode_shapes', b'modes', T0)
        for i in range(100):
            w.write('/wing_state', f'w{i}'.encode(), T0 + 1_000_000 + i * 10_000_000)
            if i in (20, 60):
                w.write('/plant/status', f's{i}'.encode(), T0 + i * 10_000_000 + 2_000_000)
    return str(path)


def test_timing_is_the_recorded_log_time(bag):
    """Reference: the log times written: due = log time - first log time, bag order kept."""
    items = schedule(load(bag))
    assert [i.data for i in items[:3]] == [b'modes', b'w0', b'w1']
    ws = [i for i in items if i.topic == '/wing_state']
    assert [round(i.due_s, 9) for i in ws] == [round(0.001 + k * 0.01, 9) for k in range(100)]
    assert not any(i.catch_up for i in items)


def test_offset_delivers_the_latest_latched_message_first(bag):
    """Start 0.5 s in: first the mode shapes and the status of t = 0.202 s (the latest latched
    messages before the offset; not the later one), then the volatile stream from 0.5 s on,
    due times counted from the offset."""
    items = schedule(load(bag), 0.5)
    assert [(i.topic, i.data, i.catch_up, i.due_s) for i in items[:2]] == [
        ('/mode_shapes', b'modes', True, 0.0), ('/plant/status', b's20', True, 0.0)]
    ws = [i for i in items if i.topic == '/wing_state']
    assert ws[0].data == b'w50' and ws[0].due_s == pytest.approx(0.001, abs=1e-9) and len(ws) == 50
    assert [i.data for i in items if i.topic == '/plant/status'] == [b's20', b's60']
    with pytest.raises(ValueError, match='past the end of the bag'):
        schedule(load(bag), 2.0)
    with pytest.raises(ValueError, match='>= 0'):
        schedule(load(bag), -1.0)


def test_topic_filter_and_recorded_qos(bag):
    """--topics keeps only those; QoS as recorded (rosbag2's rule: reliable / transient-local
    only when every offer says so), depth 0 (not reported by discovery) -> DEFAULT_DEPTH."""
    c = load(bag, ['/wing_state'])
    assert set(c.topics) == {'/wing_state'} and len(c.messages) == 100
    q = topic_qos(load(bag).topics['/mode_shapes'].offered_qos_profiles)
    assert (q.reliable, q.transient_local, q.depth) == (True, True, DEFAULT_DEPTH)
    mixed = LATCHED + [dict(VOLATILE[0], reliability='best_effort', depth=7)]
    q = topic_qos(yaml.safe_load(yaml.safe_dump(mixed)))
    assert (q.reliable, q.transient_local, q.depth) == (False, False, 7)


def test_replay_refuses_an_out_of_range_option_in_one_line_before_any_output(bag, capsys):
    """Audit items 14, 26: --start-offset past the end was exit 1; --rate 1e12 printed an info line
    before its refusal. Both: exit 2, one line naming the option, nothing else printed."""
    from deltawing_bringup import cli
    for argv, names in ((['replay', bag, '--start-offset', '1e9'], '--start-offset'),
                        (['replay', bag, '--rate', '1e12'], '--rate')):
        code = cli.main(argv)
        out, err = capsys.readouterr()
        assert code == 2 and out == '' and len(err.splitlines()) == 1 and names in err, (argv, out, err)
