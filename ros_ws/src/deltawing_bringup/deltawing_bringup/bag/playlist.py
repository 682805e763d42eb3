"""What replay publishes and when: the bag's messages on a time line, QoS per topic (no ROS).

Timing follows rosbag2's player: message i is due at (log_time_i - t_start) / rate after the
start, t_start = first log time + start offset. Transient-local topics (latched: mode shapes,
statuses, the gust stream) are "delivered even when starting at an offset": the latest message of
each such topic before the offset is published first, at time 0, like a late joiner of the live
rig would have received it from the publisher's history.

QoS of a replayed topic (rosbag2's adapt_offer_to_recorded_offers): reliable if every recorded
publisher offered reliable, transient-local if every one offered transient-local, else best
effort / volatile. History keep-last with the recorded depth; a recorded depth of 0 means the
middleware did not report it (what discovery gives), and then the depth is 1000: a batch-mode bag
bursts hundreds of chunks within milliseconds, and a reliable keep-last writer drops unacknowledged
samples past its depth (rosbag2's default of 10 would lose data here).
"""
from __future__ import annotations

from dataclasses import dataclass

from .contents import BagContents

DEFAULT_DEPTH = 1000


@dataclass
class TopicQos:
    reliable: bool
    transient_local: bool
    depth: int


def topic_qos(offered_qos_profiles) -> TopicQos:
    offers = [q for q in offered_qos_profiles or [] if isinstance(q, dict)]
    reliable = bool(offers) and all(q.get('reliability') == 'reliable' for q in offers)
    latched = bool(offers) and all(q.get('durability') == 'transient_local' for q in offers)
    depths = [int(q.get('depth') or 0) for q in offers]
    depth = max(depths) if depths and max(depths) > 0 else DEFAULT_DEPTH
    if not offers:  # unknown: what a default ROS publisher offers
        reliable = True
    return TopicQos(reliable, latched, depth)


@dataclass
class Item:
    due_s: float        # after the start of playback, at rate 1 (divide by the rate)
    bag_time_ns: int    # the message's log time (what /clock shows)
    topic: str
    data: bytes
    catch_up: bool = False   # a latched message from before the offset


class OffsetError(ValueError):
    """A start offset outside the bag: a refused option (exit 2), not a damaged bag."""


def schedule(contents: BagContents, start_offset_s: float = 0.0):
    """Items in publishing order. Raises OffsetError (a ValueError) for an offset outside the bag."""
    if start_offset_s < 0:
        raise OffsetError(f'start offset must be >= 0 s, got {start_offset_s}')
    t0 = contents.start_ns + int(round(start_offset_s * 1e9))
    if contents.messages and t0 > contents.end_ns:
        raise OffsetError(f'start offset {start_offset_s} s is past the end of the bag '
                         f'({(contents.end_ns - contents.start_ns) * 1e-9:.3f} s long)')
    latched = {n for n, t in contents.topics.items() if topic_qos(t.offered_qos_profiles).transient_local}
    catch_up, items = {}, []
    for m in contents.messages:
        if m.log_time_ns < t0:
            if m.topic in latched:
                catch_up[m.topic] = m      # the latest one before the offset
            continue
        items.append(Item((m.log_time_ns - t0) * 1e-9, m.log_time_ns, m.topic, m.data))
    first = sorted(catch_up.values(), key=lambda m: m.log_time_ns)
    return [Item(0.0, m.log_time_ns, m.topic, m.data, True) for m in first] + items
