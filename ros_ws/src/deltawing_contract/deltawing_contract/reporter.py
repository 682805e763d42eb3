"""A node's RigStatus, reported one way by every node: latched, on every change and every 0.5 s."""
import threading

from delta_wing_msgs.msg import RigStatus

from . import qos, topics
from .stamps import split
from .status import FAILED, State

PERIOD_S = 0.5


class StatusReporter:
    """Holds the node's state and reason; ``progress()`` -> (sim_time_s, last_sequence) fills the rest.

    ``set`` publishes at once when the state or reason changes and logs the change (error level for
    FAULT and DIVERGED) when ``log`` is true; a timer republishes every ``period_s``, so a reader
    sees a node that stopped reporting as gone. Thread-safe: a worker thread may ``set`` while the
    executor's timer publishes (one lock around the state, the reason and the message build)."""

    def __init__(self, node, progress=lambda: (0.0, 0), name: str = None, state=State.IDLE, reason='',
                 log=False, period_s=PERIOD_S):
        self.node, self.progress, self.log = node, progress, log
        self.name = name or node.get_name()
        topic = topics.status_topic(self.name)
        self.pub = node.create_publisher(RigStatus, topic.name, qos.publisher(topic))
        self.state, self.reason = State(state), reason
        self._lock = threading.RLock()
        if period_s:   # None: the node refreshes its status itself
            node.create_timer(period_s, self.publish)

    def set(self, state, reason: str) -> bool:
        """New state and reason; True (and published) if either changed."""
        state = State(state)
        with self._lock:
            if (state, reason) == (self.state, self.reason):
                return False
            self.state, self.reason = state, reason
        if self.log:
            # one call site per severity: rclpy refuses a severity change at the same call site
            if state in FAILED:
                self.node.get_logger().error(reason)
            else:
                self.node.get_logger().info(reason)
        self.publish()
        return True

    def publish(self):
        with self._lock:
            m = RigStatus()
            sim_time_s, last_sequence = self.progress()
            m.header.stamp.sec, m.header.stamp.nanosec = split(sim_time_s)
            m.node, m.state, m.reason = self.name, int(self.state), self.reason
            m.sim_time_s, m.last_sequence = float(sim_time_s), int(max(0, last_sequence))
        self.pub.publish(m)
