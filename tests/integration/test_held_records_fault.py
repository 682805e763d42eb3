"""A gate that never opens is said, not silent: the vibrometer holds its records while fewer
readers than its records gate asks for listen, the CSV ingest leaves its file unread while its
start gate is shut; after GATE_TIMEOUT_S each reports FAULT with why.

In process (rclpy in this test's private domain), the real nodes; GATE_TIMEOUT_S shortened to
0.3 s for the test, and one record held as the scan would hold it. Reference: the rule itself
(vibrometer/node.py _release_held, ingest_node.py step); the named-reader form says which reader
is missing."""
import time
from types import SimpleNamespace

import rclpy

import vibrometer.node as vnode
from deltawing_contract.status import State


HELD = SimpleNamespace(t_first_s=1.25)   # what the status reads of a held record (its start time)


def _node(monkeypatch, ros_env, *params):
    for k in ('ROS_DOMAIN_ID', 'ROS_AUTOMATIC_DISCOVERY_RANGE'):
        if k in ros_env:
            monkeypatch.setenv(k, ros_env[k])
    monkeypatch.setattr(vnode, 'GATE_TIMEOUT_S', 0.3)
    rclpy.init(args=['--ros-args', *[a for p in params for a in ('-p', p)]])
    node = vnode.VibrometerNode()
    node.instrument = object()      # as after the mode shapes: the records have somewhere to go
    node.held = [HELD]
    return node


def test_records_held_past_the_gate_timeout_are_a_fault_with_their_reason(monkeypatch, ros_env):
    node = _node(monkeypatch, ros_env, 'records_after_subscribers:=3')
    try:
        node._release_held()
        assert node.status.state == State.RUNNING
        assert node.status.reason == '1 records held: waiting for 3 subscribers on /vibrometer/records (0 now)'
        time.sleep(0.4)
        node._release_held()
        assert node.status.state == State.FAULT and node.held == [HELD], node.status.reason
        assert node.status.reason == ('for 0.3 s, 1 records held: waiting for 3 subscribers on /vibrometer/records '
                                      '(0 now)')
        node.destroy_node()
    finally:
        rclpy.try_shutdown()


def test_a_missing_named_reader_is_named(monkeypatch, ros_env):
    node = _node(monkeypatch, ros_env, 'wait_for_readers:=[recorder]')
    try:
        node._release_held()
        assert node.status.reason == '1 records held: waiting for recorder on /vibrometer/records', node.status.reason
        node.destroy_node()
    finally:
        rclpy.try_shutdown()


def test_a_csv_ingest_whose_gate_never_opens_is_a_fault_with_its_reason(monkeypatch, ros_env, tmp_path):
    """The CSV ingest reads nothing while its start gate is shut (the file waits); past
    GATE_TIMEOUT_S that is a FAULT naming the file and the gate's reason, not a silent wait."""
    import yaml

    import deltawing_bringup.ingest_node as inode
    from deltawing_bringup.tunnel import channel_map
    for k in ('ROS_DOMAIN_ID', 'ROS_AUTOMATIC_DISCOVERY_RANGE'):
        if k in ros_env:
            monkeypatch.setenv(k, ros_env[k])
    monkeypatch.setattr(inode, 'GATE_TIMEOUT_S', 0.3)
    raw = yaml.safe_load(open(channel_map.load('channel_map_emulated.yaml').path))
    csv = tmp_path / 'daq.csv'
    raw['daq'].update(source='csv', csv_path=str(csv))
    for c in raw['channels'].values():
        c['column'] = f'ai{c["index"]}'
    (tmp_path / 'map.yaml').write_text(yaml.safe_dump(raw))
    rclpy.init(args=['--ros-args', '-p', f'map:={tmp_path / "map.yaml"}', '-p', 'start_after_subscribers:=2'])
    try:
        node = inode.IngestNode()
        node.step()
        assert node.status.state != State.FAULT
        time.sleep(0.4)
        node.step()
        assert node.status.state == State.FAULT, node.status.reason
        assert node.status.reason.startswith(f'nothing read from file://{csv} after 0.3 s: start gate waiting for 2 '
                                             'subscribers on /gust and /vibrometer/records (0 now)'), node.status.reason
        node.destroy_node()
    finally:
        rclpy.try_shutdown()
