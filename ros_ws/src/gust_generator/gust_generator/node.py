"""gust_generator node: publishes the gust stream in chunks, paced by the plant or the clock.

Topics: /gust (delta_wing_msgs/GustChunk; reliable, transient-local so a late plant still gets
the first window), /gust_generator/status (RigStatus). Subscribes /plant/progress
(PlantProgress) for back-pressure: in batch mode at most `window_samples` are published beyond the
plant's next needed sample. In live mode chunks go out as wall-clock time reaches them.
Changing the gust: service ~/set_gust (SetGust, YAML config) or the parameter `config_yaml`; a
bad value is refused with the reason and the running gust is untouched.
Changing the airspeed: service ~/set_airspeed (SetAirspeed; the plant's /plant/set_airspeed
validates and calls it) or the parameter `airspeed_mps`: from the next chunk on the stream is
sampled at the new U / dx and its chunks carry the new U (GustStream.retime); the plant follows.

Parameters (deltawing_contract/parameters.py, NODES['gust_generator']): config_file, config_yaml,
airspeed_mps, box_length_m (the lattice box dx: one sample per aerodynamic step, rate = U / dx),
chunk_size, and the flow control of gust_generator/flow.py: window_samples, pacing, duration_s,
start_after_subscribers / start_delay_s (the start gate), hold_at_s (batch timeline holds,
released by ~/release_hold), resume_from_progress / resume_wait_s (a restarted generator resumes the
plant's stream), max_airspeed_mps (a run-time change beyond it is refused here too).
"""
import yaml
from delta_wing_msgs.msg import GustChunk, PlantProgress
from delta_wing_msgs.srv import SetAirspeed, SetGust
from deltawing_contract import qos, topics
from deltawing_contract.gate import StartGate
from deltawing_contract.limits import ACK_TIMEOUT_S, airspeed_error
from deltawing_contract.node import declare_parameters, gate_shut, main_of, stream_readers
from deltawing_contract.reporter import StatusReporter
from deltawing_contract.stamps import split
from deltawing_contract.status import State
from rcl_interfaces.msg import SetParametersResult
from rclpy.duration import Duration
from rclpy.node import Node
from std_srvs.srv import Trigger

from gust_generator.config import load_text, load_yaml, resolve
from gust_generator.flow import FlowControl
from gust_generator.stream import GustStream


class GustGeneratorNode(Node):
    NODE_NAME = 'gust_generator'

    def __init__(self):
        super().__init__(self.NODE_NAME)
        p = declare_parameters(self)   # deltawing_contract/parameters.py: names, types, ranges
        config = load_text(p['config_yaml']) if p['config_yaml'] else load_yaml(resolve(p['config_file']))
        self.box_length_m = p['box_length_m']
        self.max_airspeed_mps = p['max_airspeed_mps']
        self.airspeed = p['airspeed_mps']
        self.pacing = p['pacing']
        self.stream = GustStream(config, self.airspeed / self.box_length_m, p['chunk_size'], p['duration_s'] or None)
        self.flow = FlowControl(self.stream, self.pacing, p['window_samples'],
                                StartGate(p['start_after_subscribers'], p['start_delay_s'], readers=p['wait_for_readers']),
                                p['hold_at_s'] or [],
                                p['resume_from_progress'], p['resume_wait_s'])
        self.reason = self._describe()
        window = p['window_samples']
        depth = max(1, window // self.stream.chunk_size + 2) if window > 0 else topics.GUST.depth
        self.pub = self.create_publisher(GustChunk, topics.GUST.name, qos.publisher(topics.GUST, depth))
        self.status = StatusReporter(self, lambda: (self.stream.time_of(self.stream.next_index), self.stream.sequence - 1),
                                     period_s=None)
        # the plant's progress is latched: the latest one also tells a restarted generator where to resume
        self.create_subscription(PlantProgress, topics.PLANT_PROGRESS.name, self.on_progress,
                                 qos.subscription(topics.PLANT_PROGRESS))
        self.create_service(SetGust, topics.SET_GUST[1], self.on_set_gust)
        self.create_service(SetAirspeed, topics.GENERATOR_SET_AIRSPEED[1], self.on_set_airspeed)
        self.create_service(Trigger, topics.RELEASE_HOLD[1], self.on_release_hold)
        self.add_on_set_parameters_callback(self.on_parameters)
        self.create_timer(0.005, self.pump)
        self.create_timer(0.5, self.publish_status)
        self.publish_status()
        self.get_logger().info(self.reason)

    @property
    def sample_rate_hz(self) -> float:
        """U / dx: the stream's own rate (it changes with the airspeed, GustStream.retime)."""
        return self.stream.sample_rate_hz

    def _describe(self) -> str:
        return f'{self.stream.mode} at {self.sample_rate_hz:.2f} Hz, {self.pacing} mode'

    # --- flow control (gust_generator/flow.py decides, this publishes) ---------------------------
    def on_progress(self, msg):
        index = int(msg.next_gust_sample_index)
        if self.flow.wants_resume(index):
            if msg.airspeed_mps > 0 and msg.airspeed_mps != self.airspeed:   # the plant runs at another U
                self._set_airspeed(msg.airspeed_mps)
            self.stream.seek(index, int(msg.last_gust_sequence) + 1, time_s=msg.sim_time_s)
            self.reason = (f'{self._describe()}, resumed at '
                           f'sample {index} (sequence {self.stream.sequence}) from the plant\'s progress')
            self.get_logger().info(self.reason)
        self.flow.on_progress(index)
        self.pump()

    def pump(self):
        """Publish every chunk that flow control allows now (bounded per call, so services run)."""
        plant = self.count_publishers(topics.PLANT_PROGRESS.name) > 0
        was_holding = self.flow.holding
        for _ in range(256):
            chunk = self.flow.next_chunk(self.pub.get_subscription_count(), plant, self._gust_readers)
            if chunk is None:
                break
            self.publish_chunk(chunk)
            if self.stream.finished:
                self.flush()
                self.publish_status()
        if self.flow.holding and not was_holding:
            self.get_logger().info(f'holding at t = {self.flow.hold_time_s:g} s (sample {self.stream.next_index}) '
                                   'for the timeline')
            self.publish_status()

    def _gust_readers(self):
        return stream_readers(self, [topics.GUST.name])

    def flush(self):
        """At the end of the stream: wait until every reader (plant, recorder) has acknowledged every
        chunk before saying 'stream ended', so the launcher may stop this process without losing
        samples still in flight (a reliable writer's unacknowledged samples die with it)."""
        if not self.pub.wait_for_all_acked(Duration(seconds=ACK_TIMEOUT_S)):
            self.get_logger().warning(f'not every /gust reader acknowledged the stream within {ACK_TIMEOUT_S:g} s')

    def on_release_hold(self, request, response):
        response.success, response.message = self.flow.release()
        if response.success:
            self.get_logger().info(response.message)
        self.pump()
        return response

    def publish_chunk(self, c):
        msg = GustChunk()
        msg.header.stamp.sec, msg.header.stamp.nanosec = split(c['t0_s'])
        msg.header.frame_id = topics.FRAME_ID
        msg.sequence = c['sequence']
        msg.first_sample_index = c['first_sample_index']
        msg.sample_rate_hz = c['sample_rate_hz']
        msg.reference_station_x_m = 0.0
        msg.airspeed_mps = self.airspeed
        msg.mode = c['mode']
        msg.angle_rad = c['angle_rad'].tolist()
        msg.instantaneous_frequency_hz = c['instantaneous_frequency_hz'].tolist()
        msg.end_of_stream = c['end_of_stream']
        self.pub.publish(msg)

    # --- run-time changes ----------------------------------------------------------------------
    def _reconfigure(self, text):
        try:
            config = yaml.safe_load(text)
        except yaml.YAMLError as exc:
            return False, f'refused: not valid YAML ({exc})'
        if not isinstance(config, dict) or 'mode' not in config:
            return False, 'refused: the gust config must be a YAML mapping with a mode'
        ok, reason = self.stream.reconfigure(config)
        if ok:   # one call site per severity (rclpy refuses a change at the same site)
            self.get_logger().info(f'set gust: {reason}')
        else:
            self.get_logger().warning(f'set gust: {reason}')
        if ok:
            self.reason = self._describe()
        return ok, reason

    def _set_airspeed(self, U):
        """Re-time the stream to U / dx from its next chunk; (accepted, reason)."""
        problem = airspeed_error(U)   # the rig's one airspeed rule (the plant checks the same)
        if not problem and float(U) > self.max_airspeed_mps:
            problem = f'airspeed must be finite and in (0, {self.max_airspeed_mps:g}] m/s, got {float(U):g}'
        if problem:
            ok, reason = False, f'refused: {problem}'
        else:
            U = float(U)
            ok, reason = self.stream.retime(U / self.box_length_m)
        if ok:
            self.airspeed = U
            reason = f'U = {U:g} m/s, gust at {reason}'
            self.reason = self._describe()
            self.get_logger().info(f'set airspeed: {reason}')
        else:
            self.get_logger().warning(f'set airspeed: {reason}')
        return ok, reason

    def on_set_airspeed(self, request, response):
        response.accepted, response.reason = self._set_airspeed(request.airspeed_mps)
        response.airspeed_mps = float(self.airspeed)
        self.publish_status()
        return response

    def on_set_gust(self, request, response):
        response.accepted, response.reason = self._reconfigure(request.config_yaml)
        response.active_config_yaml = yaml.safe_dump(self.stream.config)
        self.publish_status()
        return response

    def on_parameters(self, params):
        for param in params:
            if param.name == 'config_yaml' and param.value:
                ok, reason = self._reconfigure(param.value)
                if not ok:
                    return SetParametersResult(successful=False, reason=reason)
            elif param.name == 'airspeed_mps':
                ok, reason = self._set_airspeed(param.value)
                if not ok:
                    return SetParametersResult(successful=False, reason=reason)
            elif param.name not in ('config_yaml',):
                return SetParametersResult(successful=False,
                                           reason=f'{param.name} is fixed at start; change the gust with config_yaml '
                                                  'and the airspeed with airspeed_mps')
        return SetParametersResult(successful=True)

    def publish_status(self):
        """Report the stream's state now (published at once when it changed)."""
        if self.stream.finished:
            changed = self.status.set(State.IDLE, 'stream ended')
        elif self.flow.holding:
            changed = self.status.set(State.HOLDING, f'holding at t = {self.flow.hold_time_s:g} s for the timeline')
        elif not self.flow.started and (why := gate_shut(self, self.flow.gate, self.pub, self.status)):
            # shut past its timeout, gate_shut has said FAULT (a named reader, the recorder, not coming)
            changed = self.status.state != State.FAULT and self.status.set(State.RUNNING,
                                                                           f'{self.reason}; start gate: {why}')
        else:
            changed = self.status.set(State.SWEEPING if 'sweep' in self.stream.mode else State.RUNNING, self.reason)
        if not changed:
            self.status.publish()


main = main_of(GustGeneratorNode)


if __name__ == '__main__':
    main()
