"""The plant node's follow mode (parameter follow=true; docs/twin.md): the digital twin's plant.

A thin adapter of delta_wing_sim.follower: subscribes /gust (the measured stream, e.g. from the
tunnel ingest), steps the plant at the measured gust and airspeed, and publishes
<namespace>/wing_state, <namespace>/mode_shapes and <namespace>/plant/progress. No back-pressure
on the source (a tunnel does not wait), no gust-generator service calls, no /clock.
The callback only queues the chunk; a worker thread steps the plant, so the backlog (and the lag
behind the newest measured sample) is visible to the follower, which drops it above max_lag_s.
The gust probe's station (GustChunk.reference_station_x_m) goes to the follower, which shifts the
samples' times by the convection delay to the plant's reference station.
Status on /plant/status: RUNNING; WARNING for STICKY_S after a gap, a resync or a source restart and while the lag
exceeds half of max_lag_s (the reason says how much, in seconds and samples); IDLE 'stream ended'
once the source ended (a chunk with end_of_stream, or the ingest / replay reporting IDLE after it
ran, with every chunk up to its end taken) and every /model/wing_state reader has it all.
"""
from __future__ import annotations

import collections
import threading
import time

import numpy as np
from delta_wing_msgs.msg import GustChunk, ModeShapes, PlantProgress, RigStatus, WingStateChunk
from deltawing_contract import qos, topics
from deltawing_contract.gate import StartGate
from deltawing_contract.limits import ACK_TIMEOUT_S, MAX_AIRSPEED_MPS
from deltawing_contract.node import gate_shut
from deltawing_contract.reporter import StatusReporter
from deltawing_contract.stamps import seconds, stamp
from deltawing_contract.status import State
from rclpy.duration import Duration

from delta_wing_sim.follower import Follower, MeasuredGust

#: A gap or a resync keeps the status at WARNING this long (wall clock) [s].
STICKY_S = 2.0
#: After the source said it ended, a chunk still missing up to its end is waited for this long [s].
END_GRACE_S = 1.0
#: Sources whose IDLE (after having run) ends the measured stream.
SOURCES = ('ingest', 'replay')


class FollowMode:
    def __init__(self, node, p):
        from delta_wing_sim.node import mode_shapes_message
        self.node, self.plant = node, node.plant
        self.follower = Follower(self.plant, max_lag_s=p['max_lag_s'], airspeed_tol_mps=p['airspeed_tolerance_mps'],
                                 max_airspeed_mps=MAX_AIRSPEED_MPS)
        ns = p['namespace']
        t = {k: topics.in_namespace(v, ns) for k, v in (
            ('state', topics.WING_STATE), ('modes', topics.MODE_SHAPES), ('progress', topics.PLANT_PROGRESS))}
        pub = node.create_publisher
        self.pub_state = pub(WingStateChunk, t['state'].name, qos.publisher(t['state']))
        self.pub_modes = pub(ModeShapes, t['modes'].name, qos.publisher(t['modes']))
        self.pub_progress = pub(PlantProgress, t['progress'].name, qos.publisher(t['progress']))
        self.inbox = collections.deque()
        self.wake = threading.Event()
        self.end_of_stream = False          # a chunk said so
        self.source_end = None              # (monotonic time, stream end time) a source reported
        self.source_ran = set()
        self.ended = False
        self.sequence = 0
        self.compute_s = self.publish_s = 0.0   # thread CPU of the follower and of publishing [s]
        self.t_first_s = None                   # stream time of the first measured sample
        self.warn_until, self.warn_reason = 0.0, ''
        self.gate = StartGate(p['start_after_subscribers'], readers=p['wait_for_readers'])
        node.create_subscription(GustChunk, topics.GUST.name, self.on_gust, qos.subscription(topics.GUST))
        for name in SOURCES:
            st = topics.status_topic(name)
            node.create_subscription(RigStatus, st.name, lambda m, n=name: self.on_source_status(n, m),
                                     qos.subscription(st))
        self.status = node.status = StatusReporter(node, self._progress, reason='waiting for the measured gust',
                                                   log=True)
        self.pub_modes.publish(mode_shapes_message(self.plant.model, node.flutter_hz))
        self.publish_progress()
        self.status.publish()
        self.running = True
        self.worker = threading.Thread(target=self._work, daemon=True, name='follower')
        self.worker.start()
        node.context.on_shutdown(self.stop)
        node.get_logger().info(f'follower plant: U = {self.plant.U} m/s, {self.plant.config.form}, backend '
                               f'{self.plant.backend}, publishing under {ns or "/"}; max lag {p["max_lag_s"]:g} s')

    def stop(self):
        self.running = False
        self.wake.set()

    # --- executor thread: cheap ------------------------------------------------------------------
    def on_gust(self, msg):
        self.inbox.append(MeasuredGust(msg.sequence, msg.first_sample_index, msg.sample_rate_hz,
                                       np.asarray(msg.angle_rad, dtype=np.float64), msg.airspeed_mps,
                                       seconds(msg.header.stamp), float(msg.reference_station_x_m)))
        if msg.end_of_stream:
            self.end_of_stream = True
        self.wake.set()

    def on_source_status(self, name, msg):
        if msg.state != State.IDLE:
            self.source_ran.add(name)
            self.source_end = None
        elif name in self.source_ran and self.source_end is None:
            self.source_end = (time.monotonic(), msg.sim_time_s)
            self.wake.set()

    # --- worker thread -------------------------------------------------------------------------
    def _work(self):
        while self.running:
            self.wake.wait(0.05)
            self.wake.clear()
            try:
                self._round()
            except Exception as exc:   # one line, never a silent dead thread
                if not self.running:
                    return             # the node is shutting down under us
                self.status.set(State.FAULT, f'follower stopped: {type(exc).__name__}: {exc}')
                return

    def _round(self):
        f = self.follower
        if f.diverged:
            return
        if gate_shut(self.node, self.gate, self.pub_state, self.status):
            return
        got = False
        while self.inbox:
            chunk = self.inbox.popleft()
            self.t_first_s = chunk.t0_s if self.t_first_s is None else self.t_first_s
            f.offer(chunk)
            got = True
        if got:
            self.ended = False
        # one chunk at a time: new chunks reach the backlog meanwhile, so the lag is seen
        while f.backlog and self.running:
            while self.inbox:
                f.offer(self.inbox.popleft())
            c0 = time.thread_time()
            blocks = f.process(max_chunks=1)
            c1 = time.thread_time()
            self._publish(blocks)
            self.compute_s += c1 - c0                     # the follower: resampling and plant steps
            self.publish_s += time.thread_time() - c1     # messages out (conversion, DDS write)
        if f.diverged:
            self.status.set(State.DIVERGED, f'{f.diverged}; run stopped')
            return
        if self._stream_over():
            if not self.ended:
                self._publish(f.finish())
                if not self.pub_state.wait_for_all_acked(Duration(seconds=ACK_TIMEOUT_S)):
                    self.node.get_logger().warning(f'not every {self.pub_state.topic_name} reader acknowledged '
                                                   f'within {ACK_TIMEOUT_S:g} s')
                self.ended = True
            self.status.set(State.IDLE, f'stream ended: {self._counts()}')
            return
        if self.ended or f.t_newest_s is None:
            return
        self._say()

    def _stream_over(self):
        if self.inbox or self.follower.backlog:
            return False
        if self.end_of_stream:
            return True
        if self.source_end is None:
            return False
        t_said, t_end = self.source_end
        have = self.follower.t_newest_s or 0.0
        return have >= t_end - 1e-9 or time.monotonic() - t_said > END_GRACE_S

    def _publish(self, blocks):
        from delta_wing_sim.node import wing_state_message
        for b in blocks:
            self.pub_state.publish(wing_state_message(self.plant, self.sequence, b.first_step_index, b.gust_sequence,
                                                      b.t0_s, b.q, b.q_dot, b.w_m, b.w_dot_mps, b.gust_angle_rad))
            self.sequence += 1
        for e in self.follower.events:
            if e.kind in ('gap', 'resync', 'refused', 'restart'):
                self.warn_until, self.warn_reason = time.monotonic() + STICKY_S, e.reason
                self.node.get_logger().warning(e.reason)
            else:
                self.node.get_logger().info(e.reason)
        self.follower.events.clear()
        if blocks:
            self.publish_progress()

    def _say(self):
        f = self.follower
        lag = f.lag_s
        fs = f.backlog[0].sample_rate_hz if f.backlog else (f._seg.fs if f._seg is not None else 0.0)
        if f.max_lag_s and lag > 0.5 * f.max_lag_s:
            self.status.set(State.WARNING, f'lagging {lag:.3f} s ({int(round(lag * fs))} samples) behind the '
                                           f'measured stream (max_lag_s {f.max_lag_s:g} s)')
        elif time.monotonic() < self.warn_until:
            self.status.set(State.WARNING, self.warn_reason)
        else:
            self.status.set(State.RUNNING, f'following U = {self.plant.U:g} m/s; {self._counts()}')

    def _counts(self):
        f = self.follower
        span = (f.t_state_s - self.t_first_s) if f.t_state_s is not None and self.t_first_s is not None else 0.0
        speed = f'{span / self.compute_s:.0f}' if self.compute_s > 0 else '-'
        return (f'{f.gaps} gaps ({f.gap_samples} samples), {f.resyncs} resyncs ({f.dropped_samples} samples '
                f'dropped), {f.duplicates} duplicate chunks, {f.restarts} restarts, {f.airspeed_switches} airspeed '
                f'switches; {span:.2f} s of stream in {self.compute_s:.3f} s '
                f'of follower compute ({speed} x real time) + {self.publish_s:.3f} s publishing')

    def _progress(self):
        f = self.follower
        return (f.t_state_s or 0.0), self.sequence - 1

    def publish_progress(self):
        f = self.follower
        m = PlantProgress()
        t = f.t_state_s or 0.0
        m.header.stamp = stamp(t)
        m.next_gust_sample_index = int(f._next_k or 0)
        m.last_gust_sequence = int(f._gust_sequence)
        m.sim_time_s = float(t)
        m.airspeed_mps = float(self.plant.U)
        self.pub_progress.publish(m)
