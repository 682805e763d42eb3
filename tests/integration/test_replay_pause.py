"""The replay node paused before its first message: playback time 0 is when it first plays.

In process (rclpy in this test's private domain), no readers needed (start gate 0). Reference: the
rule itself. Before the fix a pause taken before the first step set playback time 0 inside the
pause and ~/resume then moved it on by the whole pause, so nothing played for that long after it."""
import time

import rclpy
from rclpy.serialization import serialize_message
from std_srvs.srv import Trigger

from delta_wing_msgs.msg import GustChunk
from deltawing_bringup.bag.writer import BagWriter
from deltawing_bringup.replay_node import ReplayNode
from rigtest.plant_bag import QOS


def test_a_pause_before_playback_starts_plays_at_once_after_resume(tmp_path, ros_env, monkeypatch):
    for k in ('ROS_DOMAIN_ID', 'ROS_AUTOMATIC_DISCOVERY_RANGE'):
        if k in ros_env:
            monkeypatch.setenv(k, ros_env[k])
    bag = tmp_path / 'bag'
    with BagWriter(str(bag)) as w:   # three gust chunks 0.5 s apart
        w.add_topic('/gust', 'delta_wing_msgs/msg/GustChunk', QOS['reliable'])
        for seq in range(3):
            w.write('/gust', bytes(serialize_message(GustChunk(sequence=seq))), 1_000_000_000 + seq * 500_000_000)
    rclpy.init()
    try:
        node = ReplayNode({'bag': str(bag)})
        node._set_paused(True, Trigger.Response())
        time.sleep(0.2)
        assert node.step() == 0.05 and node.published == 0   # paused: nothing, not started
        time.sleep(0.8)
        node._set_paused(False, Trigger.Response())
        node.step()
        assert node.published >= 1   # the first messages (due at playback time 0) at once
        node.destroy_node()
    finally:
        rclpy.try_shutdown()
