"""twin_residuals node (launcher node type `twin_residuals`): the twin's verdict on every measured record.

Subscribes /vibrometer/records (the tunnel's measured VibrometerRecord) and
/model/vibrometer/records (the model vibrometer's prediction of each), pairs and compares them with
the ROS-free library twin/residuals.py (TwinMonitor: rms, PSD, H1 and coherence, the disagreement,
docs/twin.md) and publishes one TwinResidual per pair on /twin/residuals. Status (/twin/status):
IDLE before the first record and once no record has come for QUIET_S (or twice a record's length)
with none waiting; RUNNING while comparing; WARNING (the point, the disagreement and the bound)
after warn_after records in a row above the bound. A measured record whose prediction does not
come within pair_timeout_s is lost: logged and counted in the status reason. It never reports
FAULT for what it measures (a consumer must not end a run), and its sim_time_s is the end of the
latest measured record it has resolved, so the launcher waits for it only while records wait.
Parameters: deltawing_contract/parameters.py NODES['twin_residuals'].
"""
import time

import numpy as np
from delta_wing_msgs.msg import TwinResidual, VibrometerRecord
from deltawing_contract import qos, topics
from deltawing_contract.gate import StartGate
from deltawing_contract.node import declare_parameters, gate_shut, main_of
from deltawing_contract.reporter import StatusReporter
from deltawing_contract.stamps import float_array, split
from deltawing_contract.status import State
from rclpy.node import Node

from .twin.residuals import TwinMonitor, as_record

QUIET_S = 3.0      # no record for this long (wall time) and none waiting: IDLE
STEP_S = 0.1


def _floats(a):
    return float_array(np.asarray(a, float).ravel())   # [NaN] for none (README, Interfaces)


def residual_message(r, sequence) -> TwinResidual:
    """The TwinResidual of a library Residual (NaN, and [NaN] arrays, for a pair not compared)."""
    m = TwinResidual()
    rec = r.measured
    m.header.stamp.sec, m.header.stamp.nanosec = split(rec.stamp_s)
    m.header.frame_id = topics.FRAME_ID
    m.sequence, m.measured_sequence, m.model_sequence = int(sequence), int(rec.sequence), int(r.model.sequence)
    m.scan_point_index, m.scan_point_id = int(rec.scan_point_index), rec.scan_point_id
    m.position.x, m.position.y, m.position.z = rec.position
    m.sample_rate_hz, m.first_sample_index = float(rec.sample_rate_hz), int(rec.first_sample_index)
    m.n_samples = int(r.n_samples)
    m.measured_rms_mps, m.model_rms_mps = float(r.measured_rms_mps), float(r.model_rms_mps)
    m.rms_ratio, m.residual_rms_mps = float(r.rms_ratio), float(r.residual_rms_mps)
    m.frequency_hz = _floats(r.frequency_hz)
    m.measured_psd, m.model_psd = _floats(r.measured_psd), _floats(r.model_psd)
    m.h1_measured_mag, m.h1_measured_phase_rad = _floats(np.abs(r.h1_measured)), _floats(np.angle(r.h1_measured))
    m.h1_model_mag, m.h1_model_phase_rad = _floats(np.abs(r.h1_model)), _floats(np.angle(r.h1_model))
    m.coherence_measured, m.coherence_model = _floats(r.coherence_measured), _floats(r.coherence_model)
    m.disagreement, m.bound, m.warning = float(r.disagreement), float(r.bound), bool(r.warning)
    return m


class TwinResidualsNode(Node):
    NODE_NAME = 'twin_residuals'

    def __init__(self):
        super().__init__(self.NODE_NAME)
        p = declare_parameters(self)
        self.monitor = TwinMonitor(p['bound'], p['nperseg'], p['pair_timeout_s'], p['warn_after'])
        for topic, take in ((topics.VIBROMETER_RECORDS, self.monitor.add_measured),
                            (topics.MODEL_RECORDS, self.monitor.add_model)):
            self.create_subscription(VibrometerRecord, topic.name, lambda msg, t=take: self._on_record(t, msg),
                                     qos.subscription(topic))
        self.pub = self.create_publisher(TwinResidual, topics.TWIN_RESIDUALS.name, qos.publisher(topics.TWIN_RESIDUALS))
        self.gate = StartGate(readers=p['wait_for_readers'])   # residuals wait for the recorder (by name)
        self.held = []          # residuals while the gate is shut
        self.sequence = 0
        self.refused = 0         # malformed records (counted in the status)
        self.t_last, self.quiet_s = None, QUIET_S
        self.status = StatusReporter(self, self._progress, reason=(
            f'waiting for records on {topics.VIBROMETER_RECORDS.name} and {topics.MODEL_RECORDS.name}'))
        self.create_timer(STEP_S, self.step)
        self.get_logger().info(f'measured versus model records: bound {p["bound"]:g}, nperseg {p["nperseg"]}, '
                               f'warning after {p["warn_after"]} in a row, pair timeout {p["pair_timeout_s"]:g} s')

    def _on_record(self, take, msg):
        try:
            rec = as_record(msg)
        except (ValueError, TypeError) as exc:   # a malformed message: one line, counted, never fatal
            self.refused += 1
            self.get_logger().warning(f'{msg.__class__.__name__} refused: {exc}')
            return
        self.t_last = time.monotonic()
        self.quiet_s = max(QUIET_S, 2.0 * rec.velocity_mps.size / rec.sample_rate_hz)
        self.held.extend(take(rec, self.t_last))
        self._release()
        self.step()

    def _release(self):
        if not self.held or gate_shut(self, self.gate, self.pub, self.status):
            return
        for r in self.held:
            self.pub.publish(residual_message(r, self.sequence))
            self.sequence += 1
        self.held = []

    def _progress(self):
        return self.monitor.t_resolved_s, self.sequence - 1

    def step(self):
        now = time.monotonic()
        self._release()
        for rec in self.monitor.expire(now):
            self.get_logger().warning(f'measured record {rec.sequence} (point {rec.scan_point_id}, first sample '
                                      f'{rec.first_sample_index}) lost: no model record within '
                                      f'{self.monitor.pair_timeout_s:g} s')
        s = self.monitor.run
        counts = (f'{s.pairs} pairs ({s.not_compared} not compared), {s.warnings} warnings, {s.lost} lost, '
                  f'{self.monitor.pending} waiting' + (f', {self.refused} malformed refused' if self.refused else ''))
        if self.t_last is None:
            return
        if not self.monitor.pending and not self.held and now - self.t_last > self.quiet_s:
            last = f'; last warning: {self.monitor.warning_reason}' if s.warnings else ''
            self.status.set(State.IDLE, f'no records for {self.quiet_s:g} s; {counts}{last}')
        elif self.monitor.warning:
            self.status.set(State.WARNING, self.monitor.warning_reason)
        else:
            r = self.monitor.last
            last = '' if r is None else (
                f'; last {r.measured.scan_point_id}: disagreement {r.disagreement:.3g} (bound {r.bound:g})'
                if r.compared else f'; last {r.measured.scan_point_id} not compared ({r.reason})')
            self.status.set(State.RUNNING, counts + last)


main = main_of(TwinResidualsNode)


if __name__ == '__main__':
    main()
