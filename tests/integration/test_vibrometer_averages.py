"""The vibrometer's point results average the records of one point of one scan: a record of an
old scan's point 0 (held while the head moved) is not averaged with the new scan's point 0.

In process (rclpy in this test's private domain), the real node; records built as the instrument
builds them (instrument.Record, 600 samples at 256 Hz of a 10 Hz sine). Reference: the rule itself
(vibrometer/node.py publish_record: averages keyed by point index and position)."""
import numpy as np
import rclpy

import vibrometer.node as vnode
from vibrometer.instrument import Record
from vibrometer.scan import ScanPoint


def _record(seq, point):
    t = np.arange(600) / 256.0
    return Record(seq, point, seq * 600, 256.0, 0.01 * np.sin(2 * np.pi * 10.0 * t), 1e-3 * np.sin(2 * np.pi * 10.0 * t))


def test_a_new_scans_point_of_the_same_index_starts_its_own_average(monkeypatch, ros_env):
    for k in ('ROS_DOMAIN_ID', 'ROS_AUTOMATIC_DISCOVERY_RANGE'):
        if k in ros_env:
            monkeypatch.setenv(k, ros_env[k])
    rclpy.init()
    try:
        node = vnode.VibrometerNode()
        node.thickness_m = 0.001
        results = []
        monkeypatch.setattr(node.pub_res, 'publish', results.append)
        old, new = ScanPoint(0, 'P001', 0.30, 0.10), ScanPoint(0, 'P001', 0.20, 0.05)
        for seq, point in enumerate((old, old, new, old)):
            node.publish_record(_record(seq, point))
        assert [list(r.record_sequences) for r in results] == [[0], [0, 1], [2], [0, 1, 3]]
        assert [(r.position.x, r.position.y) for r in results] == [(0.30, 0.10)] * 2 + [(0.20, 0.05), (0.30, 0.10)]
        node.destroy_node()
    finally:
        rclpy.try_shutdown()
