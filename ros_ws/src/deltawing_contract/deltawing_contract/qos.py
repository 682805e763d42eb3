"""rclpy QoS profiles of the rig's topics, built from topics.py (the only place QoS is written)."""
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from .topics import Topic


def _profile(topic: Topic, keep_all: bool, depth=None) -> QoSProfile:
    return QoSProfile(history=HistoryPolicy.KEEP_ALL if keep_all else HistoryPolicy.KEEP_LAST,
                      depth=int(depth or topic.depth), reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.TRANSIENT_LOCAL if topic.latched else DurabilityPolicy.VOLATILE)


def publisher(topic: Topic, depth=None) -> QoSProfile:
    """The publisher profile of a topic (depth may be set per run, e.g. the gust window)."""
    return _profile(topic, False, depth)


def subscription(topic: Topic, depth=None) -> QoSProfile:
    """The reader profile: keep-all for streams, else the topic's depth (or this one)."""
    return _profile(topic, topic.keep_all_readers, depth)
