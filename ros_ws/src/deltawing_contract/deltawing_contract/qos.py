"""rclpy QoS profiles: the rig's topics (built from topics.py), and the profiles the recorder and
replay take from other publishers and from a bag (the only place QoS is written)."""
from rclpy.duration import Infinite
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


def matching(offered, depth: int = 1000) -> QoSProfile:
    """A reader that matches every offered profile: reliable/transient-local only if every
    publisher offers it (the recorder's rule, as rosbag2's); keep-all when reliable."""
    reliable = bool(offered) and all(int(q.reliability) == int(ReliabilityPolicy.RELIABLE) for q in offered)
    latched = bool(offered) and all(int(q.durability) == int(DurabilityPolicy.TRANSIENT_LOCAL) for q in offered)
    return QoSProfile(
        history=HistoryPolicy.KEEP_ALL if reliable else HistoryPolicy.KEEP_LAST, depth=depth,
        reliability=ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT,
        durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE)


def reader_matches(reader: QoSProfile, offered) -> bool:
    """Whether this reader matches every offered writer profile (DDS request/offer: a reliable
    reader needs reliable writers, a transient-local one transient-local writers)."""
    rel, tl = int(ReliabilityPolicy.RELIABLE), int(DurabilityPolicy.TRANSIENT_LOCAL)
    return all((int(reader.reliability) != rel or int(q.reliability) == rel)
               and (int(reader.durability) != tl or int(q.durability) == tl) for q in offered)


def recorded(reliable: bool, transient_local: bool, depth: int) -> QoSProfile:
    """The publisher profile a topic was recorded with (replay offers what was offered)."""
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=int(depth),
                      reliability=ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT,
                      durability=DurabilityPolicy.TRANSIENT_LOCAL if transient_local else DurabilityPolicy.VOLATILE)


_INF = (2147483647, 4294967295)  # rosbag2's spelling of an infinite duration


def _duration(d):
    ns = d.nanoseconds
    if d == Infinite or ns >= 0x7FFFFFFFFFFFFFFF:
        return {'sec': _INF[0], 'nsec': _INF[1]}
    return {'sec': ns // 1_000_000_000, 'nsec': ns % 1_000_000_000}


def to_metadata(q) -> dict:
    """rclpy QoSProfile -> the rosbag2 metadata v9 QoS dict."""
    names = {'history': {1: 'keep_last', 2: 'keep_all'}, 'reliability': {1: 'reliable', 2: 'best_effort'},
             'durability': {1: 'transient_local', 2: 'volatile'}, 'liveliness': {1: 'automatic', 3: 'manual_by_topic'}}
    return {'history': names['history'].get(int(q.history), 'unknown'), 'depth': int(q.depth),
            'reliability': names['reliability'].get(int(q.reliability), 'unknown'),
            'durability': names['durability'].get(int(q.durability), 'unknown'),
            'deadline': _duration(q.deadline), 'lifespan': _duration(q.lifespan),
            'liveliness': names['liveliness'].get(int(q.liveliness), 'unknown'),
            'liveliness_lease_duration': _duration(q.liveliness_lease_duration),
            'avoid_ros_namespace_conventions': bool(q.avoid_ros_namespace_conventions)}
