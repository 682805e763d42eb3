"""flutter_monitor node (launcher node type `flutter_monitor`): the flutter margin from measured data.

Subscribes /vibrometer/records (velocity with the gust probe's angle as reference channel) and
/gust (the airspeed of each chunk, by stream time), feeds the ROS-free library
twin/flutter_margin.py (FlutterMonitor: H1 over a sliding window at one airspeed, the LSCF flutter
pair, the Zimmerman-Weissenburger margin, its extrapolation against dynamic pressure; docs/twin.md)
and publishes a FlutterMargin on /flutter_margin every update_period_s of stream time (of the
records), and once more at the end of the gust stream. Updates that fall due while the node is
busy are coalesced into one at the newest record (a live monitor shows the present, not a
backlog). Status (/flutter_margin/status): IDLE until records come and after QUIET_S without any;
RUNNING with the latest estimate in the reason (or why there is none yet), with the count of
records and gust chunks refused (malformed: one log line each, never a crash). Its progress
(sim_time_s) runs ahead of the last published estimate only while no estimate is due, so an
end-of-stream stop waits for the final /flutter_margin. It never reports
FAULT for what it measures (a consumer must not end a run); its sim_time_s is the end of the
newest record it has taken. Parameters: deltawing_contract/parameters.py NODES['flutter_monitor'].
"""
import math
import time

from delta_wing_msgs.msg import FlutterMargin, GustChunk, VibrometerRecord
from deltawing_contract import qos, topics
from deltawing_contract.node import declare_parameters, main_of
from deltawing_contract.reporter import StatusReporter
from deltawing_contract.stamps import float_array, seconds, split
from deltawing_contract.status import RecordStatus, State
from rclpy.node import Node

from .twin.flutter_margin import FlutterMonitor

QUIET_S = 3.0      # no record for this long (wall time): IDLE
STEP_S = 0.05


def margin_message(e) -> FlutterMargin:
    """The FlutterMargin of a library FlutterMarginEstimate."""
    m = FlutterMargin()
    m.header.stamp.sec, m.header.stamp.nanosec = split(e.stamp_s)
    m.header.frame_id = topics.FRAME_ID
    m.sequence = int(e.sequence)
    for name in ('airspeed_mps', 'dynamic_pressure_pa', 'window_s', 'margin', 'margin_std', 'margin_normalised',
                 'predicted_flutter_speed_mps', 'predicted_flutter_speed_low_mps', 'predicted_flutter_speed_high_mps'):
        setattr(m, name, float(getattr(e, name)))
    m.n_records = int(e.n_records)
    for name in ('frequency_hz', 'damping_ratio', 'frequency_std_hz', 'damping_ratio_std', 'speeds_used_mps',
                 'margins_used'):
        setattr(m, name, float_array(getattr(e, name)))   # [NaN] for none (README, Interfaces)
    m.valid, m.reason = bool(e.valid), str(e.reason)
    return m


class FlutterMonitorNode(Node):
    NODE_NAME = 'flutter_monitor'

    def __init__(self):
        super().__init__(self.NODE_NAME)
        p = declare_parameters(self)
        band = list(p['band_hz'])
        if len(band) != 2 or not band[0] < band[1]:
            raise ValueError(f'flutter_monitor: band_hz must be [low, high] with low < high, got {band}')
        self.monitor = FlutterMonitor(p['window_s'], p['settle_s'], band, p['air_density_kg_m3'], p['nperseg'],
                                      airspeed_step_mps=p['airspeed_step_mps'], scan_point_id=p['scan_point_id'])
        self.period_s = p['update_period_s']
        self.create_subscription(VibrometerRecord, topics.VIBROMETER_RECORDS.name, self._on_record,
                                 qos.subscription(topics.VIBROMETER_RECORDS))
        self.create_subscription(GustChunk, topics.GUST.name, self._on_gust, qos.subscription(topics.GUST))
        self.pub = self.create_publisher(FlutterMargin, topics.FLUTTER_MARGIN.name, qos.publisher(topics.FLUTTER_MARGIN))
        self.t_data = 0.0            # end of the newest record taken [stream s]
        self.next_update = None      # stream time of the next estimate
        self.due = self.ended = False
        self.t_stream_end = None     # stream time the gust stream ended at
        self.t_wall = None
        self.n_records = 0
        self.refused = {'records': 0, 'gust chunks': 0}
        self.t_published = 0.0       # t_data of the last published estimate
        self.t_last_stamp = -math.inf  # window end of the last published estimate [stream s]
        self.status = StatusReporter(self, self._progress,
                                     reason=f'waiting for records on {topics.VIBROMETER_RECORDS.name}')
        self.create_timer(STEP_S, self.step)
        from sdypy import EMA  # noqa: F401  (loaded now: its first import takes seconds, not with the first window)
        self.get_logger().info(f'flutter margin: window {p["window_s"]:g} s, settle {p["settle_s"]:g} s, band '
                               f'{band[0]:g}-{band[1]:g} Hz, nperseg {p["nperseg"]}, every {self.period_s:g} s')

    def _progress(self):
        """(sim_time_s, sequence): the newest data only when no estimate of it is pending."""
        return (self.t_published if self.due else self.t_data), self.monitor.sequence

    def _refuse(self, what, why):
        self.refused[what] += 1
        self.get_logger().warning(f'{what[:-1]} refused ({self.refused[what]} so far): {why}')

    def _on_gust(self, msg):
        if len(msg.angle_rad) or msg.end_of_stream:
            n = len(self.monitor.segments)
            t0 = seconds(msg.header.stamp)
            why = self.monitor.add_gust_chunk(t0, msg.airspeed_mps, len(msg.angle_rad), msg.sample_rate_hz)
            if why:
                self._refuse('gust chunks', why)
                if msg.end_of_stream:
                    self.t_stream_end = t0
                    self._check_end()
                return
            if len(self.monitor.segments) > n:
                seg = self.monitor.segments[-1]
                self.get_logger().info(f'airspeed {seg.airspeed:g} m/s from t = {seg.t_start:.3f} s')
            if msg.end_of_stream:   # the final estimate once the records have caught up with this time
                self.t_stream_end = t0 + len(msg.angle_rad) / msg.sample_rate_hz
                self._check_end()

    def _on_record(self, msg):
        if msg.status != RecordStatus.VALID:
            return
        t0 = seconds(msg.header.stamp)
        why = self.monitor.add_record(t0, msg.first_sample_index, msg.sample_rate_hz, msg.velocity_mps,
                                      msg.reference_angle_rad, msg.scan_point_id or str(msg.scan_point_index))
        if why:
            self._refuse('records', why)
            return
        self.n_records += 1
        self.t_wall = time.monotonic()
        self.t_data = max(self.t_data, t0 + len(msg.velocity_mps) / msg.sample_rate_hz)
        if self.next_update is None:
            self.next_update = self.t_data + self.period_s
        if self.t_data >= self.next_update:
            self.due = True
        self._check_end(len(msg.velocity_mps) / msg.sample_rate_hz)

    def _check_end(self, record_s=0.0):
        """The stream has ended and no whole record can still come: one last estimate, then IDLE."""
        self.record_s = max(getattr(self, 'record_s', 0.0), record_s)
        if self.t_stream_end is not None and self.n_records and not self.ended and \
                self.t_data > self.t_stream_end - self.record_s - 1e-6:
            self.due = self.ended = True

    def step(self):
        if self.due:
            e = self.monitor.estimate(self.t_data)
            self.t_wall = time.monotonic()   # quiet counts from the end of the work, not from before it
            if e is not None:   # None: the /gust chunk of this time has not come yet; try again
                self.due = False
                self.next_update = self.t_data + self.period_s
                if e.stamp_s > self.t_last_stamp:   # the same window again (an undecided airspeed step
                    self.pub.publish(margin_message(e))   # holds its end): already published
                    self.t_last_stamp = e.stamp_s
                self.t_published = self.t_data
                # after the stream's end the node is done (IDLE): the launcher need not wait for it
                self.status.set(State.IDLE if self.ended else State.RUNNING,
                                ('stream ended; ' if self.ended else '') + self._summary(e) + self._refusals())
        elif self.t_wall is not None and time.monotonic() - self.t_wall > QUIET_S:
            self.status.set(State.IDLE, f'no record for {QUIET_S:g} s; {self.n_records} records taken'
                            + self._refusals())

    def _refusals(self):
        n = {k: v for k, v in self.refused.items() if v}
        out = ('; refused: ' + ', '.join(f'{v} {k}' for k, v in n.items())) if n else ''
        if self.monitor.unused_records:
            out += (f'; {self.monitor.unused_records} records of other scan points not used (point '
                    f'{self.monitor.point_used!r})')
        return out

    @staticmethod
    def _summary(e):
        head = f'{e.airspeed_mps:g} m/s: '
        if not e.valid:
            head += e.reason
        else:
            head += (f'{e.frequency_hz[0]:.2f} Hz / zeta {e.damping_ratio[0]:.3f}, {e.frequency_hz[1]:.2f} Hz / zeta '
                     f'{e.damping_ratio[1]:.3f}, F = {e.margin:.3g}')
        if math.isfinite(e.predicted_flutter_speed_mps):
            head += (f'; predicted flutter {e.predicted_flutter_speed_mps:.2f} m/s '
                     f'[{e.predicted_flutter_speed_low_mps:.2f}, {e.predicted_flutter_speed_high_mps:.2f}] from '
                     f'{len(e.speeds_used_mps)} airspeeds')
        return head


main = main_of(FlutterMonitorNode)


if __name__ == '__main__':
    main()
