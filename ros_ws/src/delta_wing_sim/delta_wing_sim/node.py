"""delta_wing_sim node: the aeroelastic plant in lockstep with the gust stream.

Subscribes /gust (GustChunk). For every in-order chunk it steps the library plant
(delta_wing_sim.plant, the same code the batch analyses use) once per gust sample and publishes
/wing_state (WingStateChunk), /clock (simulation time), /plant/progress (PlantProgress, the
generator's back-pressure) and /plant/status (RigStatus). The mode shapes go out once on
/mode_shapes (ModeShapes, transient-local). A lost gust chunk makes the plant hold and report a
fault (lockstep.py); divergence stops it with state DIVERGED and the reason.
Airspeed: the gust stream carries it (each chunk is sampled at U / dx for the U it names, the
plant's step is dx / U), and the plant switches U when it takes the first chunk at a new U, so plant,
gust and vibrometer change speed at the same gust sample. Service /plant/set_airspeed
(SetAirspeed): validated against the plant's range here, then passed to the gust generator's
/gust_generator/set_airspeed, which re-times the stream from its next chunk; refused (and nothing
changed) if the value is out of range or no generator answers.
Parameters: deltawing_contract/parameters.py (NODES['delta_wing_sim']): airspeed_mps; form,
nonlinear, inplane_option and config_file (plant.yaml and overrides of it); flutter_frequency_hz
(for v/(h omega_F) downstream; 0 = unknown); initial_w_over_h (start from q = q_1 e_1 with this w/h
at the measurement point, Plant.disturb_w_over_h: the small disturbance that lets the LCO above
flutter grow without a gust); stall_timeout_s (no gust chunk for this long while running: status
FAULT 'waiting for gust', the plant holds and invents nothing; the next in-order chunk resumes it);
start_after_subscribers (the start gate); damping_ratio (modal damping of every mode in place of
structure.yaml's, both modes). follow=true: the follower of the digital twin (follow_node.py,
docs/twin.md) in place of the lockstep loop; namespace puts /wing_state, /mode_shapes and
/plant/progress under it ('/model'), in either mode.
"""
import time

import numpy as np
from delta_wing_msgs.msg import GustChunk, ModeShapes, PlantProgress, RigStatus, WingStateChunk
from delta_wing_msgs.srv import SetAirspeed
from deltawing_contract import qos, topics
from deltawing_contract.gate import StartGate
from deltawing_contract.limits import ACK_TIMEOUT_S, MAX_AIRSPEED_MPS, airspeed_error
from deltawing_contract.node import declare_parameters, gate_shut, main_of
from deltawing_contract.reporter import StatusReporter
from deltawing_contract.stamps import seconds, stamp
from deltawing_contract.status import State
from rclpy.callback_groups import ReentrantCallbackGroup
from rclpy.duration import Duration
from rclpy.node import Node
from rosgraph_msgs.msg import Clock

from delta_wing_sim.lockstep import GustPiece, Lockstep
from delta_wing_sim.plant import PlantConfig, build_plant


def plant_from_parameters(p):
    """The plant of the node's parameters: plant.yaml (+ form, nonlinear, inplane_option, the
    calibration knobs damping_ratio, stiffening_scale, gust_gain) and structure.yaml (its
    damping_ratio unless the node or plant.yaml gives one), started as initial_w_over_h says, its
    time loop loaded."""
    # damping_ratio, stiffening_scale, gust_gain: plant.yaml's calibration knobs (None: the file's)
    overrides = {k: p[k] for k in ('form', 'nonlinear', 'inplane_option', 'damping_ratio', 'stiffening_scale',
                                   'gust_gain') if p[k] is not None}
    config = PlantConfig.from_yaml(p['config_file'] or None, **overrides)
    plant = build_plant(p['airspeed_mps'], config=config)
    if p['initial_w_over_h']:
        plant.disturb_w_over_h(p['initial_w_over_h'])
    plant.warm_up()
    return plant


def wing_state_message(plant, sequence, first_step, gust_sequence, t_row0_s, q, q_dot, w_m, w_dot, gust):
    """The WingStateChunk of plant steps first_step.. (row k: the state after that step, at
    t_row0_s + k dt)."""
    m = WingStateChunk()
    m.header.stamp = stamp(t_row0_s)
    m.header.frame_id = topics.FRAME_ID
    m.sequence = int(sequence)
    m.first_step_index = int(first_step)
    m.gust_sequence = int(gust_sequence)
    m.airspeed_mps = float(plant.U)
    m.dt_s = plant.dt
    m.n_modes = plant.n
    m.q = np.asarray(q).ravel().tolist()
    m.q_dot = np.asarray(q_dot).ravel().tolist()
    m.measurement_x_m, m.measurement_y_m = (float(v) for v in plant.model.measurement_point_m)
    m.w_m = np.asarray(w_m).tolist()
    m.w_dot_mps = np.asarray(w_dot).tolist()
    m.gust_angle_rad = np.asarray(gust).tolist()
    m.thickness_m = plant.h
    return m


def mode_shapes_message(model, flutter_hz):
    x, y = model.mesh_points
    m = ModeShapes()
    m.header.frame_id = topics.FRAME_ID
    m.n_modes, m.n_points = model.n_modes, int(x.size)
    m.x_m, m.y_m = x.tolist(), y.tolist()
    m.triangles = model.mesh_triangles.T.astype(np.uint32).ravel().tolist()
    m.shapes = model.mode_values(x, y).ravel().tolist()
    sx, sy = model.mode_slopes(x, y)
    m.slopes_x, m.slopes_y = sx.ravel().tolist(), sy.ravel().tolist()
    m.natural_frequencies_hz = [float(f) for f in model.frequencies_hz]
    m.damping_ratios = [float(z) for z in model.damping_ratio]
    m.thickness_m, m.youngs_modulus_pa = float(model.thickness_m), float(model.youngs_modulus_pa)
    m.density_kg_m3 = float(model.density_kg_m3)
    m.flutter_frequency_hz = float(flutter_hz)
    return m


class PlantNode(Node):
    NODE_NAME = 'delta_wing_sim'

    def __init__(self):
        super().__init__(self.NODE_NAME)
        p = declare_parameters(self)   # deltawing_contract/parameters.py: names, types, ranges
        self.plant = plant_from_parameters(p)
        self.flutter_hz = p['flutter_frequency_hz']
        ns = p['namespace']
        if p['follow']:
            from delta_wing_sim.follow_node import FollowMode
            self.follow = FollowMode(self, p)
            return
        self.stall_timeout_s = p['stall_timeout_s']
        self.t_last_gust = None   # monotonic time of the last gust chunk
        self.lock = Lockstep(self.plant.U * self.plant.dt, MAX_AIRSPEED_MPS)
        self.sim_time_s = 0.0     # stream time of the next gust sample the plant needs
        self.sequence = 0
        pub, t = self.create_publisher, {k: topics.in_namespace(v, ns) for k, v in (
            ('state', topics.WING_STATE), ('modes', topics.MODE_SHAPES), ('progress', topics.PLANT_PROGRESS))}
        self.pub_state = pub(WingStateChunk, t['state'].name, qos.publisher(t['state']))
        self.pub_modes = pub(ModeShapes, t['modes'].name, qos.publisher(t['modes']))
        self.pub_progress = pub(PlantProgress, t['progress'].name, qos.publisher(t['progress']))
        self.pub_clock = pub(Clock, topics.CLOCK.name, qos.publisher(topics.CLOCK))
        self.create_subscription(GustChunk, topics.GUST.name, self.on_gust, qos.subscription(topics.GUST))
        # the service awaits the generator's answer: both in a reentrant group, or the pending call
        # would hold the node's default (mutually exclusive) group and block the answer (deadlock)
        airspeed_group = ReentrantCallbackGroup()
        self.generator_holding_at = None   # when the generator last said it holds (timeline): not a stall
        generator_status = topics.status_topic('gust_generator')
        self.create_subscription(RigStatus, generator_status.name, self.on_generator_status,
                                 qos.subscription(generator_status))
        self.create_service(SetAirspeed, topics.SET_AIRSPEED[1], self.on_set_airspeed, callback_group=airspeed_group)
        self.generator_airspeed = self.create_client(SetAirspeed, topics.GENERATOR_SET_AIRSPEED[1],
                                                     callback_group=airspeed_group)
        self.status = StatusReporter(self, lambda: (self.sim_time_s, self.sequence - 1), reason='waiting for gust',
                                     log=True)
        self.create_timer(0.25, self.check_stall)
        self.gate = StartGate(p['start_after_subscribers'], readers=p['wait_for_readers'])
        self.end_seen = False
        self.create_timer(0.05, self.process)
        self.publish_mode_shapes()
        self.publish_progress()
        self.status.publish()
        self.get_logger().info(f'plant ready: U = {self.plant.U} m/s, dt = {self.plant.dt * 1e3:.4f} ms, '
                               f'{self.plant.config.form}, backend {self.plant.backend}')

    # --- the loop ------------------------------------------------------------------------------
    def on_gust(self, msg):
        if self.status.state == State.DIVERGED:
            return
        self.t_last_gust = time.monotonic()
        offer = self.lock.offer(GustPiece(msg.sequence, msg.first_sample_index, msg.sample_rate_hz,
                                          np.asarray(msg.angle_rad, dtype=np.float64), msg.airspeed_mps,
                                          seconds(msg.header.stamp)))
        if offer:
            self.get_logger().warning(offer.reason)
            if offer.refusal.is_fault:
                self.status.set(State.FAULT, offer.reason)
            return
        self.end_seen = self.end_seen or msg.end_of_stream
        self.process()

    def process(self):
        """Step through every in-order chunk held. Start gate: not before start_after_subscribers
        readers (vibrometer, recorder) listen on /wing_state, so none of them misses the start. The
        gate is asked on every timer tick, before any gust arrives, so it is open by the first chunk
        (a live stream does not wait at t = 0 for the plant's own view of its readers)."""
        if self.status.state == State.DIVERGED:
            return
        if gate_shut(self, self.gate, self.pub_state, self.status) or self.lock.waiting == 0:
            return
        while (piece := self.lock.take()) is not None:
            self.advance(piece)
            if self.status.state == State.DIVERGED:
                return
        end_of_stream = self.end_seen and self.lock.waiting == 0
        if self.lock.fault:
            self.status.set(State.FAULT, self.lock.fault)
        elif end_of_stream:
            if self.status.state != State.IDLE:   # first time: every reader has it all, then say so
                self._flush()
            self.status.set(State.IDLE, 'stream ended')
        else:
            self.status.set(State.RUNNING, f'U = {self.plant.U:g} m/s')

    def _flush(self):
        """Wait until the readers of /wing_state (vibrometer, recorder) acknowledged every chunk, so
        the launcher may stop this process at 'stream ended' without losing samples in flight."""
        if not self.pub_state.wait_for_all_acked(Duration(seconds=ACK_TIMEOUT_S)):
            self.get_logger().warning(f'not every /wing_state reader acknowledged within {ACK_TIMEOUT_S:g} s')

    def on_generator_status(self, msg):
        # it says so every 0.5 s while it holds; a dead generator stops saying it
        self.generator_holding_at = time.monotonic() if msg.state == State.HOLDING else None

    def check_stall(self):
        """Running, but no gust for stall_timeout_s (the generator died or stalled): say so."""
        if (self.stall_timeout_s > 0 and self.t_last_gust is not None and self.status.state == State.RUNNING
                and not (self.generator_holding_at and time.monotonic() - self.generator_holding_at < 2.0)
                and time.monotonic() - self.t_last_gust > self.stall_timeout_s):
            self.status.set(State.FAULT,
                            f'waiting for gust: no chunk for {self.stall_timeout_s:g} s; holding at gust sample '
                            f'{self.lock.next_index} (t = {self.sim_time_s:.4f} s)')

    def advance(self, piece):
        first = piece.first_sample_index
        if piece.airspeed_mps != self.plant.U:   # the stream changed speed here (lockstep.py)
            self.get_logger().info(f'airspeed {self.plant.U:g} -> {piece.airspeed_mps:g} m/s at gust sample {first} '
                                   f'(t = {piece.t0_s:.6f} s), dt = {1e3 / piece.sample_rate_hz:.4f} ms')
            self.plant.set_airspeed(piece.airspeed_mps)
        result = self.plant.run(piece.angle_rad)
        n = result.n_steps
        self.sim_time_s = piece.t0_s + n * self.plant.dt
        if n:
            self.publish_state(first, piece.sequence, piece.angle_rad[:n], result, piece.t0_s)
        self.publish_progress()
        if result.diverged:
            self.status.set(State.DIVERGED,
                            f'{result.reason} at t = {self.sim_time_s:.4f} s; run stopped')

    def publish_state(self, first, gust_seq, angle, r, t0_s):
        dt = self.plant.dt
        # row k is the state after step first + k
        self.pub_state.publish(wing_state_message(self.plant, self.sequence, first, gust_seq, t0_s + dt, r.q,
                                                  r.q_dot, r.w_over_h * self.plant.h, r.w_dot_m_s, angle))
        self.sequence += 1
        self.pub_clock.publish(Clock(clock=stamp(t0_s + r.n_steps * dt)))

    def publish_progress(self):
        m = PlantProgress()
        m.header.stamp = stamp(self.sim_time_s)
        m.next_gust_sample_index = self.lock.next_index
        m.last_gust_sequence = self.lock.last_sequence or 0
        m.sim_time_s = self.sim_time_s
        m.airspeed_mps = float(self.plant.U)
        self.pub_progress.publish(m)

    def publish_mode_shapes(self):
        self.pub_modes.publish(mode_shapes_message(self.plant.model, self.flutter_hz))

    async def on_set_airspeed(self, request, response):
        """Validate, then let the gust generator re-time the stream; the plant follows the stream."""
        U = request.airspeed_mps
        response.accepted = False
        if airspeed_error(U):
            response.reason = f'refused: {airspeed_error(U)}'
        elif not self.generator_airspeed.service_is_ready():
            response.reason = ('refused: no gust generator answers /gust_generator/set_airspeed, and the plant '
                               'steps at the rate of the gust it is given; airspeed unchanged')
        else:
            answer = await self.generator_airspeed.call_async(SetAirspeed.Request(airspeed_mps=float(U)))
            response.accepted = answer.accepted
            response.reason = (f'U = {U:g} m/s: {answer.reason}; the plant switches when it takes that chunk'
                               if answer.accepted else f'refused by the gust generator: {answer.reason}')
        response.airspeed_mps = float(U if response.accepted else self.plant.U)
        if response.accepted:
            self.get_logger().info(response.reason)
        else:
            self.get_logger().warning(response.reason)
        return response


    def destroy_node(self):
        follow = getattr(self, 'follow', None)
        if follow is not None:
            follow.stop()
            follow.worker.join(timeout=2.0)
        super().destroy_node()


main = main_of(PlantNode)


if __name__ == '__main__':
    main()
