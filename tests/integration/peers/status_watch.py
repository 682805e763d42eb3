"""Print every RigStatus of one status topic as a line 'state last_sequence reason' (flushed), so a
test can follow a node from another process: argv status_topic max_seconds."""
import sys
import time

import rclpy
from delta_wing_msgs.msg import RigStatus
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

from rigtest.peer import run_peer


def main():
    topic, max_s = sys.argv[1], float(sys.argv[2])

    def body(node):
        qos = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)
        node.create_subscription(RigStatus, topic, lambda m: print(m.state, m.last_sequence, m.reason, flush=True),
                                 qos)
        end = time.monotonic() + max_s
        while time.monotonic() < end:
            rclpy.spin_once(node, timeout_sec=0.1)
        return 0
    return run_peer('status_watch', body)


if __name__ == '__main__':
    sys.exit(main())
