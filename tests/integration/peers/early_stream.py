"""A /wing_state publisher that starts before its recorder: `early_stream.py N LIMIT_S` publishes N
WingStateChunks (sequence 0..N-1) with nobody listening (volatile: they are gone), then waits for one
reader, publishes N more and waits until they are acknowledged. What a recorder that matched late
sees: publication sequence numbers N+1..2N."""
import sys
import time

import rclpy
from delta_wing_msgs.msg import WingStateChunk
from deltawing_contract import qos, topics
from rclpy.duration import Duration

from rigtest.peer import run_peer


def send(node, n, limit_s):
    pub = node.create_publisher(WingStateChunk, topics.WING_STATE.name, qos.publisher(topics.WING_STATE))
    for i in range(2 * n):
        if i == n:
            print('published before any reader', flush=True)
            end = time.monotonic() + limit_s
            while not pub.get_subscription_count():
                if time.monotonic() > end:
                    print('no reader came', flush=True)
                    return 1
                rclpy.spin_once(node, timeout_sec=0.05)
        m = WingStateChunk()
        m.sequence = i
        pub.publish(m)
    pub.wait_for_all_acked(Duration(seconds=5.0))
    print('published', flush=True)
    return 0


if __name__ == '__main__':
    sys.exit(run_peer('early_stream', lambda node: send(node, int(sys.argv[1]), float(sys.argv[2]))))
