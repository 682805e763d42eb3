"""A gate that never opens is said, not silent: the vibrometer holds its records while fewer
readers than its records gate asks for listen, the CSV ingest leaves its file unread while its
start gate is shut, the gust generator sends nothing while the recorder it waits for is
missing; after GATE_TIMEOUT_S each reports FAULT with why.

In process (rclpy in this test's private domain), the real nodes; GATE_TIMEOUT_S shortened to
1 s for the test, and one record held as the scan would hold it. Reference: the rule itself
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
    monkeypatch.setattr(vnode, 'GATE_TIMEOUT_S', 1.0)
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
        time.sleep(1.2)
        node._release_held()
        assert node.status.state == State.FAULT and node.held == [HELD], node.status.reason
        assert node.status.reason == ('for 1 s, 1 records held: waiting for 3 subscribers on /vibrometer/records '
                                      '(0 now)')
        node.destroy_node()
    finally:
        rclpy.try_shutdown()


def test_a_missing_named_reader_is_named_and_the_records_go_once_it_reads(monkeypatch, ros_env):
    """Waiting for 'recorder' by name: the reason names it; another node's subscription does not
    open the gate, a node called recorder subscribing does (the graph's node names), and the held
    record is published."""
    import numpy as np

    from delta_wing_msgs.msg import VibrometerRecord
    from deltawing_contract import qos, topics
    from vibrometer.instrument import Record
    from vibrometer.scan import ScanPoint
    node = _node(monkeypatch, ros_env, 'wait_for_readers:=[recorder]')
    node.instrument, node.thickness_m = SimpleNamespace(finished=False, next_sample_index=600), 0.001
    v = 0.01 * np.sin(2 * np.pi * 10.0 * np.arange(600) / 256.0)
    node.held = [Record(0, ScanPoint(0, 'P001', 0.3, 0.1), 0, 256.0, v, 0.1 * v)]
    readers = []
    try:
        node._release_held()
        assert node.status.reason == '1 records held: waiting for recorder on /vibrometer/records', node.status.reason

        def reader(name):
            r = rclpy.create_node(name)
            r.create_subscription(VibrometerRecord, topics.VIBROMETER_RECORDS.name, lambda m: None,
                                  qos.subscription(topics.VIBROMETER_RECORDS))
            readers.append(r)

        def release_for(seconds):
            end = time.monotonic() + seconds
            while node.held and time.monotonic() < end:
                time.sleep(0.15)   # past gate.NAMES_PERIOD_S: the names are asked again
                node._release_held()
        reader('dashboard_like')
        release_for(1.0)
        assert node.held and 'waiting for recorder' in node.status.reason, node.status.reason
        reader(topics.RECORDER_NODE)
        release_for(10.0)
        assert node.held == [] and node.sequence == 1, node.status.reason
        node.destroy_node()
    finally:
        for r in readers:
            r.destroy_node()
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
    monkeypatch.setattr(inode, 'GATE_TIMEOUT_S', 1.0)
    raw = yaml.safe_load(open(channel_map.load('channel_map_emulated.yaml').path))
    csv = tmp_path / 'daq.csv'
    raw['daq'].update(source='csv', csv_path=str(csv))
    for c in raw['channels'].values():
        c['column'] = f'ai{c["index"]}'
    (tmp_path / 'map.yaml').write_text(yaml.safe_dump(raw))
    rclpy.init(args=['--ros-args', '-p', f'map:={tmp_path / "map.yaml"}', '-p', 'start_after_subscribers:=2'])
    try:
        node = inode.IngestNode()
        node.t_start = time.monotonic()   # from now: building the node may take longer than 1 s here
        node.step()
        assert node.status.state != State.FAULT, node.status.reason
        time.sleep(1.2)
        node.step()
        assert node.status.state == State.FAULT, node.status.reason
        assert node.status.reason.startswith(f'nothing read from file://{csv} after 1 s: start gate waiting for 2 '
                                             'subscribers on /gust and /vibrometer/records (0 now)'), node.status.reason
        node.destroy_node()
    finally:
        rclpy.try_shutdown()


def test_a_gust_generator_whose_recorder_never_reads_is_a_fault(monkeypatch, ros_env):
    """The gust generator sends nothing while the recorder it waits for by name does not read /gust
    (its status says so); GATE_TIMEOUT_S later that is a FAULT (the launcher then ends the run)."""
    import deltawing_contract.gate as gate
    import gust_generator.node as gnode
    for k in ('ROS_DOMAIN_ID', 'ROS_AUTOMATIC_DISCOVERY_RANGE'):
        if k in ros_env:
            monkeypatch.setenv(k, ros_env[k])
    monkeypatch.setattr(gate, 'GATE_TIMEOUT_S', 1.0)
    rclpy.init(args=['--ros-args', '-p', 'wait_for_readers:=[recorder]'])
    try:
        node = gnode.GustGeneratorNode()
        node.flow.gate.rearm()   # its timeout from now: building the node may take longer than 1 s here
        node.pump()
        node.publish_status()
        assert node.status.state == State.RUNNING and node.stream.sequence == 0
        assert node.status.reason.endswith('; start gate: waiting for recorder on /gust'), node.status.reason
        time.sleep(1.2)
        node.pump()
        node.publish_status()
        assert node.status.state == State.FAULT and node.stream.sequence == 0, node.status.reason
        assert node.status.reason == 'nothing sent for 1 s: start gate waiting for recorder on /gust'
        node.destroy_node()
    finally:
        rclpy.try_shutdown()
