"""vibrometer node: the scanning laser vibrometer on the plant's wing-state stream.

Subscribes /mode_shapes (transient-local, once) and /wing_state. The instrument library
(vibrometer.instrument: anti-alias filter, own 256 Hz clock, noise, dropouts, scan schedule)
turns the modal velocities into velocity records at the scan points; each finished record goes
out on /vibrometer/records (VibrometerRecord) and the point's results (rms, rms / (h omega_F),
spectrum, dominant frequencies, response relative to the gust probe) on /vibrometer/results
(ScanPointResult). Status on /vibrometer/status. Service /vibrometer/set_scan (SetScan),
validated; a refused scan leaves the running one untouched.
Parameters (deltawing_contract/parameters.py): config_file (default config/vibrometer.yaml);
scan_mode (single | grid), grid_nx, grid_ny, noise_std_mps, seed override that file when given;
flutter_frequency_hz (0: take it from ModeShapes).
follow_records=true (the digital twin's model vibrometer, docs/twin.md; vibrometer.follow): reads
<namespace>/mode_shapes and <namespace>/wing_state (the follower plant) and the measured
/vibrometer/records, and publishes for each measured record the predicted one (same point,
direction, samples and stamps; no noise, no dropouts; invalidated with the reason where the model
cannot cover it) on <namespace>/vibrometer/records as soon as the model's state covers it. Its
status time is the stream time up to which every measured record it holds has been answered; it
goes IDLE 'stream ended' once the follower plant (/plant/status) says its stream ended and the
records left are out and acknowledged. Records from a tunnel DAQ (an ingest publishes /ingest/stats):
predicted through the DAQ-rate chain (vibrometer.antialias.DaqRateSampler) at /ingest/stats
declared_rate_hz, the rate the ingest makes its LDV records at, with the measured records' own
sample rate and the band rule daq_bandwidth_hz, as tunnel/ldv.py makes them; else (the emulated
vibrometer's records) the filter at the plant rate, vibrometer.yaml's rate and band.
"""
import dataclasses
import math
import time

import numpy as np
from delta_wing_msgs.msg import ModeShapes, ScanPointResult, VibrometerRecord, WingStateChunk
from delta_wing_msgs.srv import SetScan
from delta_wing_msgs.msg import IngestStatus, RigStatus
from deltawing_contract import qos, topics
from deltawing_contract.gate import GATE_TIMEOUT_S, StartGate
from deltawing_contract.limits import ACK_TIMEOUT_S
from deltawing_contract.node import declare_parameters, gate_shut, main_of, stream_readers
from deltawing_contract.reporter import StatusReporter
from deltawing_contract.stamps import seconds, stamp
from deltawing_contract.status import State
from rclpy.duration import Duration
from rclpy.node import Node

from vibrometer import scan as scan_mod
from vibrometer.antialias import daq_bandwidth_hz
from vibrometer.config import build_schedule, load_config, settings_from_config
from vibrometer.follow import MeasuredRecord, RecordPredictor, model_settle_s
from vibrometer.instrument import Vibrometer
from vibrometer.scan import ScanPoint
from vibrometer.shapes import mode_values_at
from vibrometer.spectra import analyse_point


def record_message(rec, sequence) -> VibrometerRecord:
    """The VibrometerRecord of an instrument record (also the tunnel ingest's LDV records)."""
    m = VibrometerRecord()
    m.header.stamp, m.header.frame_id = stamp(rec.t_first_s), topics.FRAME_ID
    m.sequence = int(sequence)
    m.scan_point_index, m.scan_point_id = rec.point.index, rec.point.id
    m.position.x, m.position.y = float(rec.point.x_m), float(rec.point.y_m)
    m.direction.x, m.direction.y, m.direction.z = (float(v) for v in rec.point.direction)
    m.sample_rate_hz, m.first_sample_index = rec.sample_rate_hz, rec.first_sample_index
    m.velocity_mps = rec.velocity_mps.tolist()
    m.reference_angle_rad = rec.reference_angle_rad.tolist()
    m.status, m.status_reason, m.n_dropouts = rec.status, rec.status_reason, rec.n_dropouts
    return m


class VibrometerNode(Node):
    NODE_NAME = 'vibrometer'

    def __init__(self):
        super().__init__(self.NODE_NAME)
        p = declare_parameters(self)   # deltawing_contract/parameters.py; None = from vibrometer.yaml
        self.config = load_config(p['config_file'] or None)
        for section, key, name in (('scan', 'mode', 'scan_mode'), ('scan', 'nx', 'grid_nx'), ('scan', 'ny', 'grid_ny'),
                                   ('instrument', 'noise_std_mps', 'noise_std_mps'), ('instrument', 'seed', 'seed')):
            if p[name] is not None:
                self.config[section][key] = p[name]
        self.settings, self.schedule, self.spectrum = settings_from_config(self.config)
        self.flutter_hz = p['flutter_frequency_hz']
        if p['follow_records']:
            self.follow = FollowRecords(self, p['namespace'],
                                        StartGate(p['records_after_subscribers'], readers=p['wait_for_readers']))
            return
        self.shapes = None
        self.instrument = None
        self.backlog = []
        self.records = {}          # (point index, x, y) -> recent valid records
        self.sequence = 0
        self.thickness_m = float('nan')
        pub, t = self.create_publisher, topics
        self.pub_rec = pub(VibrometerRecord, t.VIBROMETER_RECORDS.name, qos.publisher(t.VIBROMETER_RECORDS))
        self.pub_res = pub(ScanPointResult, t.VIBROMETER_RESULTS.name, qos.publisher(t.VIBROMETER_RESULTS))
        self.create_subscription(ModeShapes, t.MODE_SHAPES.name, self.on_modes, qos.subscription(t.MODE_SHAPES))
        self.create_subscription(WingStateChunk, t.WING_STATE.name, self.on_state, qos.subscription(t.WING_STATE))
        self.create_service(SetScan, t.SET_SCAN[1], self.on_set_scan)
        # records wait until their readers (recorder, dashboard, twin) are matched: none is lost
        self.records_gate = StartGate(p['records_after_subscribers'], readers=p['wait_for_readers'])
        self.held, self.held_since = [], None
        self.create_timer(0.1, lambda: self.held and self._release_held())
        self.status = StatusReporter(self, self._progress, reason='waiting for mode shapes')
        self.status.publish()

    def on_modes(self, msg):
        self.shapes = msg
        self.thickness_m = msg.thickness_m
        if self.flutter_hz <= 0:
            self.flutter_hz = msg.flutter_frequency_hz
        self._build_instrument(self.schedule)
        for chunk in self.backlog:
            self.on_state(chunk)
        self.backlog = []

    def _build_instrument(self, schedule):
        s = self.shapes
        W = mode_values_at(s.x_m, s.y_m, s.triangles, s.shapes, schedule.points)
        self.instrument = Vibrometer(self.settings, schedule, W)
        self.schedule = schedule

    def on_state(self, msg):
        if self.instrument is None:
            self.backlog.append(msg)
            return
        q_dot = np.asarray(msg.q_dot).reshape(-1, msg.n_modes)
        t_first = seconds(msg.header.stamp)
        try:
            done = self.instrument.feed(msg.first_step_index, t_first, msg.dt_s, q_dot, msg.gust_angle_rad)
        except ValueError as exc:
            self.status.set(State.FAULT, f'wing state chunk {msg.sequence} refused: {exc}')
            return
        self.held.extend(done)
        self._release_held()

    def _release_held(self):
        """Publish the records held, once the records gate is open; the status says why they wait."""
        if self.instrument is None:
            return
        n = self.pub_rec.get_subscription_count()
        if self.held and not self.records_gate.is_open(n, (), self._records_readers):
            self.held_since = self.held_since or time.monotonic()
            why = (f'{len(self.held)} records held: '
                   f'{self.records_gate.waiting_reason(n, topics.VIBROMETER_RECORDS.name, (), self._records_readers)}')
            if time.monotonic() - self.held_since > GATE_TIMEOUT_S:   # a reader that never comes: said
                self.status.set(State.FAULT, f'for {GATE_TIMEOUT_S:g} s, {why}')
            else:
                self.status.set(State.RUNNING, why)
            return
        self.held_since = None
        for rec in self.held:
            self.publish_record(rec)
        self.held = []
        if self.instrument.finished:
            self.status.set(State.IDLE, 'scan complete')
        else:
            self.status.set(State.RUNNING, f'{len(self.schedule.points)} scan points')

    def _records_readers(self):
        return stream_readers(self, [self.pub_rec.topic_name])

    def publish_record(self, rec):
        m = record_message(rec, self.sequence)
        self.sequence += 1
        self.pub_rec.publish(m)
        # averaged per point of the scan the record was taken in (a held record of an old scan
        # is not averaged with the new scan's point of the same index)
        recent = self.records.setdefault((rec.point.index, rec.point.x_m, rec.point.y_m), [])
        recent.append(rec)
        del recent[:-self.spectrum.n_averages]
        self.publish_result(recent, m.header.stamp)

    def publish_result(self, records, header_stamp):
        r = analyse_point(records, self.spectrum, self.thickness_m, self.flutter_hz)
        point = records[-1].point
        m = ScanPointResult()
        m.header.stamp, m.header.frame_id = header_stamp, topics.FRAME_ID
        m.scan_point_index, m.scan_point_id = point.index, point.id
        m.position.x, m.position.y = float(point.x_m), float(point.y_m)
        m.record_sequences = [int(s) for s in r.record_sequences]
        m.rms_velocity_mps, m.rms_velocity_normalised = float(r.rms_velocity_mps), float(r.rms_velocity_normalised)
        m.thickness_m, m.flutter_frequency_hz = float(r.thickness_m), float(r.flutter_frequency_hz)
        sp = r.spectrum
        m.frequency_resolution_hz, m.window, m.averaging = float(sp.resolution_hz), sp.window, sp.averaging
        m.n_averages = int(sp.n_averages)
        m.spectrum_mps = np.asarray(sp.amplitude, dtype=float).tolist()
        m.dominant_frequencies_hz = np.asarray(r.dominant_frequencies_hz, dtype=float).tolist() or [math.nan]
        m.dominant_amplitudes_mps = np.asarray(r.dominant_amplitudes_mps, dtype=float).tolist() or [math.nan]
        m.reference_frequency_hz = float(r.reference_frequency_hz)
        m.response_magnitude, m.response_phase_rad = float(r.response_magnitude), float(r.response_phase_rad)
        m.status, m.status_reason = int(r.status), r.status_reason
        self.pub_res.publish(m)

    def on_set_scan(self, request, response):
        scan = dict(self.config['scan'])
        try:
            problem = scan_mod.request_error(request.pattern, len(request.x_m), int(request.grid_nx),
                                             int(request.grid_ny), int(request.dwell_samples),
                                             self.spectrum.nperseg)
            if problem:
                raise ValueError(problem)
            start = self.instrument.next_sample_index if self.instrument else 0
            scan['start_time_s'] = start / self.settings.sample_rate_hz
            fs, dwell = self.settings.sample_rate_hz, int(request.dwell_samples)
            if request.pattern == 'grid':
                scan.update(mode='grid', nx=int(request.grid_nx), ny=int(request.grid_ny))
                schedule = build_schedule(scan, fs, dwell)
            elif request.pattern == 'points':
                if len(request.x_m) != len(request.y_m) or not len(request.x_m):
                    raise ValueError('an empty scan, or x_m and y_m of different lengths')
                pts = scan_mod.points_from_xy(np.column_stack([request.x_m, request.y_m]))
                schedule = scan_mod.ScanSchedule.from_seconds(pts, fs, dwell, scan.get('move_time_s', 0.0),
                                                              scan['start_time_s'], scan.get('cycles', 1))
            else:
                raise ValueError(f"pattern must be 'grid' or 'points', not {request.pattern!r}")
        except (ValueError, KeyError, TypeError) as exc:
            response.accepted, response.reason, response.n_points = False, f'refused: {exc}', len(self.schedule.points)
            self.get_logger().warning(response.reason)
            return response
        if self.instrument is not None:   # keep the sampler and its filter state (Vibrometer.reschedule)
            s = self.shapes
            dropped = self.instrument.reschedule(
                schedule, mode_values_at(s.x_m, s.y_m, s.triangles, s.shapes, schedule.points))
            if dropped:
                self.get_logger().info(f'set scan: {dropped} open record(s) dropped (the head moved)')
            self.schedule = schedule
        elif self.shapes is not None:
            self._build_instrument(schedule)
        else:
            self.schedule = schedule
        self.records = {}     # averages restart: point indices now name the new scan's points
        if request.pattern == 'grid':
            self.config['scan'] = scan
        response.accepted, response.reason, response.n_points = True, 'scan set', len(schedule.points)
        return response

    def _progress(self):
        """The time up to which every record is out (the start of the first one held, if any)."""
        if self.instrument is None:
            return 0.0, self.sequence - 1
        if self.held:
            return self.held[0].t_first_s, self.sequence - 1
        return self.instrument.next_sample_index / self.settings.sample_rate_hz, self.sequence - 1


MAX_BACKLOG = 4000   # messages held before the first measured record (~200 s of 0.05 s wing-state chunks)


class FollowRecords:
    """The model vibrometer's ROS side: vibrometer.follow.RecordPredictor between the topics."""

    def __init__(self, node, namespace, gate=None):
        self.node = node
        self.gate = gate or StartGate()   # the records gate: predicted records wait for their readers
        self.held = []                    # predicted records while it is shut
        self.predictor = None
        self.modes = None
        self.daq_rate_hz = None  # /ingest/stats declared_rate_hz: the records come from a tunnel DAQ
        self.backlog = []        # wing-state chunks and measured records before the predictor is built
        self.ended = False
        t = {k: topics.in_namespace(v, namespace) for k, v in (
            ('modes', topics.MODE_SHAPES), ('state', topics.WING_STATE), ('records', topics.VIBROMETER_RECORDS))}
        self.pub = node.create_publisher(VibrometerRecord, t['records'].name, qos.publisher(t['records']))
        node.create_subscription(ModeShapes, t['modes'].name, self.on_modes, qos.subscription(t['modes']))
        node.create_subscription(WingStateChunk, t['state'].name, self.on_state, qos.subscription(t['state']))
        node.create_subscription(VibrometerRecord, topics.VIBROMETER_RECORDS.name, self.on_measured,
                                 qos.subscription(topics.VIBROMETER_RECORDS))
        node.create_subscription(IngestStatus, topics.INGEST_STATS.name, self.on_ingest_stats,
                                 qos.subscription(topics.INGEST_STATS))
        plant_status = topics.status_topic('delta_wing_sim')
        node.create_subscription(RigStatus, plant_status.name, self.on_plant_status, qos.subscription(plant_status))
        self.sequence = 0
        self.refused = 0         # malformed messages (one log line each, counted in the status)
        self.acking = None       # monotonic deadline while waiting for the readers' acknowledgements
        node.create_timer(0.1, self._poll_acks)
        self.status = node.status = StatusReporter(node, self._progress, reason=f'waiting for {t["modes"].name}')
        self.status.publish()
        self.names = t

    def on_modes(self, msg):
        if self.modes is None:
            self.modes = msg
            self._build()

    def on_ingest_stats(self, msg):
        rate = float(msg.declared_rate_hz)
        if self.daq_rate_hz is not None or not (math.isfinite(rate) and rate > 0):
            return
        self.daq_rate_hz = rate
        if self.predictor is not None and self.predictor.daq_rate_hz is None:
            self._refuse(f'{topics.INGEST_STATS.name} came after the model vibrometer started: '
                         f'predicting at the plant rate, not through the {rate:g} Hz DAQ-rate chain')
        self._build()

    def _build(self, final=False):
        """The predictor, once the mode shapes and the first measured record (its sample rate) are in
        and it is known whether the records come from a DAQ: an ingest's /ingest/stats publisher is
        discovered with its records publisher (same node), its latched stats come within a second.
        final (the stream ended): with what is known."""
        if self.predictor is not None or self.modes is None:
            return
        first = next((m for kind, m in self.backlog if kind == 'record' and math.isfinite(m.sample_rate_hz)
                      and m.sample_rate_hz > 0), None)
        if not final and (first is None or (self.daq_rate_hz is None
                                            and self.node.count_publishers(topics.INGEST_STATS.name) > 0)):
            return
        msg, s, daq = self.modes, self.node.settings, None
        try:
            if self.daq_rate_hz is not None and first is not None:
                fs = float(first.sample_rate_hz)
                s = dataclasses.replace(s, sample_rate_hz=fs, bandwidth_hz=daq_bandwidth_hz(s.bandwidth_hz, fs))
                daq = self.daq_rate_hz
            self.predictor = RecordPredictor(s, msg.x_m, msg.y_m, msg.triangles, msg.shapes, daq_rate_hz=daq,
                                             settle_s=model_settle_s(msg.natural_frequencies_hz, msg.damping_ratios))
        except (ValueError, ZeroDivisionError) as exc:
            self.modes = None
            self._refuse(f'mode shapes refused (model vibrometer not built): {exc}')
            return
        chain = (f'the DAQ-rate chain at {daq:g} Hz (records at {s.sample_rate_hz:g} Hz, band {s.bandwidth_hz:g} Hz)'
                 if daq else f'the filter at the plant rate (records at {s.sample_rate_hz:g} Hz)')
        self.node.get_logger().info(f'model vibrometer: {chain}; {self.predictor.settle_s:.3f} s of settling '
                                    f'after a model gap')
        backlog, self.backlog = self.backlog, []
        for kind, m in backlog:
            (self.on_state if kind == 'state' else self.on_measured)(m)

    def on_state(self, msg):
        if self.predictor is None:
            self.backlog.append(('state', msg))
            if len(self.backlog) > MAX_BACKLOG and self.backlog[0][0] == 'state':
                del self.backlog[0]        # no measured record yet: keep the newest (a model gap)
            return
        try:
            if msg.n_modes != self.predictor.n_modes:
                raise ValueError(f'{msg.n_modes} modes, the mode shapes have {self.predictor.n_modes}')
            done = self.predictor.feed_state(msg.first_step_index, seconds(msg.header.stamp), msg.dt_s, msg.q_dot,
                                             msg.gust_angle_rad)
        except ValueError as exc:
            self._refuse(f'model wing state chunk {msg.sequence} refused: {exc}')
            return
        self.ended = False
        self._publish(done)
        bad = f'; {self.refused} malformed messages refused' if self.refused else ''
        self.status.set(State.RUNNING, f'predicting records from {self.names["state"].name}{bad}')

    def on_measured(self, msg):
        if self.predictor is None:
            self.backlog.append(('record', msg))
            self._build()
            return
        point = ScanPoint(int(msg.scan_point_index), msg.scan_point_id, float(msg.position.x), float(msg.position.y),
                          (float(msg.direction.x), float(msg.direction.y), float(msg.direction.z)))
        try:
            done = self.predictor.add(MeasuredRecord(int(msg.sequence), point, float(msg.sample_rate_hz),
                                                     int(msg.first_sample_index), len(msg.velocity_mps)))
        except ValueError as exc:
            self._refuse(str(exc))
            return
        self._publish(done)

    def _refuse(self, what):
        """A malformed message: one log line, counted in the status; the node goes on."""
        self.refused += 1
        self.node.get_logger().warning(what)
        self.status.set(State.WARNING, f'{self.refused} malformed messages refused; last: {what}')

    def on_plant_status(self, msg):
        if msg.state != State.IDLE or not msg.reason.startswith('stream ended') or self.ended or self.acking:
            return
        self._build(final=True)
        if self.predictor is not None:
            self._publish(self.predictor.end('the model stream ended'))
        self.acking = time.monotonic() + ACK_TIMEOUT_S   # _poll_acks: never blocks the executor

    def _poll_acks(self):
        if self.held:
            self._publish([])
        if self.acking is None or self.held:   # the end is said only once every record is out
            return
        acked = self.pub.wait_for_all_acked(Duration(seconds=0))
        if not acked and time.monotonic() < self.acking:
            return
        if not acked:
            self.node.get_logger().warning(f'not every {self.pub.topic_name} reader acknowledged within '
                                           f'{ACK_TIMEOUT_S:g} s')
        self.acking = None
        self.ended = True
        self.status.set(State.IDLE, f'stream ended: {self.sequence} predicted records')

    def _publish(self, records):
        self.held.extend(records)
        if not self.held or gate_shut(self.node, self.gate, self.pub, self.status):
            return
        records, self.held = self.held, []
        for rec in records:
            self.pub.publish(record_message(rec, self.sequence))
            self.sequence += 1
            if rec.status_reason:
                self.node.get_logger().warning(f'predicted record {rec.sequence} (measured '
                                               f'{rec.schedule_number}): {rec.status_reason}')

    def _progress(self):
        """Stream time up to which every measured record held has been answered."""
        p = self.predictor
        if p is None:
            return 0.0, self.sequence - 1
        n = p.covered_until
        if p._pending:
            n = min(n, min(r.first_sample_index for r in p._pending))
        return n / p.fs, self.sequence - 1


main = main_of(VibrometerNode)


if __name__ == '__main__':
    main()
