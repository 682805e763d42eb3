"""The replay node: a bag's serialized messages published on its topics with their timing and QoS.

What it does is in replay.py (the `./rig replay` command and the launcher's `replay` node type);
this module holds the rclpy side, imported only once the bag has been read, so a bad bag is
reported before any ROS starts. Parameters: deltawing_contract/parameters.py (NODES['replay']).
"""
from __future__ import annotations

import time

from deltawing_contract import qos, topics
from deltawing_contract.gate import StartGate
from deltawing_contract.interfaces import message_class
from deltawing_contract.node import declare_parameters, stream_readers
from deltawing_contract.reporter import StatusReporter
from deltawing_contract.stamps import NS_PER_S, stamp_ns
from deltawing_contract.status import State
from rclpy.duration import Duration
from rclpy.node import Node
from rclpy.parameter import Parameter
from rosgraph_msgs.msg import Clock
from std_srvs.srv import Trigger

from .bag.contents import load
from .bag.playlist import schedule, topic_qos

END_ACK_S = 10.0   # at the end of the bag: how long reliable readers get to acknowledge everything


class ReplayNode(Node):
    NODE_NAME = 'replay'

    def __init__(self, overrides: dict | None = None, contents=None):
        """overrides: parameter values (the CLI's options); contents: the bag, when already read."""
        given = [Parameter(k, value=v) for k, v in (overrides or {}).items()]
        super().__init__(self.NODE_NAME, parameter_overrides=given)
        self.opts = o = declare_parameters(self)
        self.rate = o['rate']
        self.contents = contents if contents is not None else load(o['bag'], o['topics'] or None)
        self.items = schedule(self.contents, o['start_offset_s'])
        self.pubs = {}
        for name, info in self.contents.topics.items():
            try:
                q = topic_qos(info.offered_qos_profiles)
                self.pubs[name] = self.create_publisher(message_class(info.type), name,
                                                        qos.recorded(q.reliable, q.transient_local, q.depth))
            except (ImportError, AttributeError, ValueError) as exc:
                self.get_logger().error(f'cannot replay {name} [{info.type}]: {exc}; skipped')
        self.pub_clock = self.create_publisher(Clock, topics.CLOCK.name, qos.publisher(topics.CLOCK)) \
            if o['clock'] else None
        self.create_service(Trigger, '~/pause', lambda rq, rs: self._set_paused(True, rs))
        self.create_service(Trigger, '~/resume', lambda rq, rs: self._set_paused(False, rs))
        self.create_service(Trigger, '~/toggle_paused', lambda rq, rs: self._set_paused(not self.paused, rs))
        if self.pub_clock is not None:
            self.create_timer(1.0 / o['clock_rate_hz'], self._publish_clock)
        # per topic: the recorder reads every topic, matched on each before the first message
        self.gate = StartGate(o['start_after_subscribers'], o['start_delay_s'], o['readers_per_topic'],
                              o['wait_for_readers'])
        self.index, self.published, self.loops = 0, 0, 0
        self.paused, self._pause_t = False, None
        self.t_start = None          # monotonic time of playback time 0 (moved on by pauses)
        # bag time of playback time 0 (the offset); catch-up messages do not move it back
        self.t0_ns = self.contents.start_ns + int(round(o['start_offset_s'] * NS_PER_S))
        self.bag_time_ns = self.t0_ns
        self.finished = False
        self.status = StatusReporter(self, self._progress, reason='waiting to start')
        self.status.publish()

    # --- pause / status / clock -------------------------------------------------------------
    def _set_paused(self, paused, response):
        now = time.monotonic()
        if paused and not self.paused:
            self._pause_t = now
        elif not paused and self.paused and self.t_start is not None:
            self.t_start += now - self._pause_t
        elif not paused and self.paused:   # paused before it played: the gate's timeout from now
            self.gate.rearm()
        self.paused = paused
        response.success, response.message = True, 'paused' if paused else 'playing'
        self.status.set(self.status.state, 'paused' if paused else 'playing' if self.t_start is not None
                        else 'waiting to start')
        return response

    def _progress(self):
        return (self.bag_time_ns - self.contents.start_ns) / NS_PER_S if self.published else 0.0, self.published

    def _publish_clock(self):
        if self.t_start is None or self.finished:
            return
        if not self.paused:
            elapsed = (time.monotonic() - self.t_start) * self.rate
            self.bag_time_ns = max(self.bag_time_ns, min(self.t0_ns + int(elapsed * NS_PER_S), self.contents.end_ns))
        self.pub_clock.publish(Clock(clock=stamp_ns(self.bag_time_ns)))

    # --- playback ---------------------------------------------------------------------------
    def _gate_open(self):
        gate_topic = self.opts['gate_topic']
        pub = self.pubs.get(gate_topic) or next(iter(self.pubs.values()), None)
        count = pub.get_subscription_count() if pub is not None else 0
        counts = [(t, p.get_subscription_count()) for t, p in self.pubs.items() if t not in topics.ROS_SYSTEM_TOPICS]
        if self.gate.is_open(count, counts, self._stream_readers):
            return True
        reason = self.gate.waiting_reason(count, pub.topic_name if pub else gate_topic, counts, self._stream_readers)
        # the gate topic's readers may be waited for as long as the user likes; a missing reader on
        # another topic or by name (the recorder) is not coming: FAULT
        if self.gate.overdue():
            self.status.set(State.FAULT, f'nothing played after {self.gate.timeout_s:g} s: {reason}')
            return False
        self.status.set(State.IDLE, reason)
        return False

    def _stream_readers(self):
        """The named-reader check of the contract streams replayed (other topics: the per-topic count)."""
        return stream_readers(self, [t for t in self.pubs if t in topics.STREAM_NAMES])

    def step(self):
        """Publish what is due; seconds until the next item (None when playback ended)."""
        if self.finished:
            return None
        if self.paused:   # before the first message too: playback time 0 is when it first plays
            return 0.05
        if self.t_start is None:
            if not self._gate_open():
                return 0.05
            self.t_start = time.monotonic()
            self.status.set(State.RUNNING, 'playing')
        elapsed = (time.monotonic() - self.t_start) * self.rate
        while self.index < len(self.items) and self.items[self.index].due_s <= elapsed:
            it = self.items[self.index]
            pub = self.pubs.get(it.topic)
            if pub is not None:
                pub.publish(it.data)
                self.published += 1
            if not it.catch_up:
                self.bag_time_ns = it.bag_time_ns
            self.index += 1
        if self.index < len(self.items):
            return (self.items[self.index].due_s - elapsed) / self.rate
        if self.opts['loop']:
            self.index, self.loops = 0, self.loops + 1
            self.t_start = time.monotonic()
            self.bag_time_ns = self.t0_ns   # /clock jumps back, as rosbag2's player does on a loop
            return 0.0
        for pub in self.pubs.values():   # reliable subscribers have everything before we report
            pub.wait_for_all_acked(Duration(seconds=END_ACK_S))
        self.finished = True
        self.status.set(State.IDLE, f'end of bag: {self.published} messages published')
        return None
