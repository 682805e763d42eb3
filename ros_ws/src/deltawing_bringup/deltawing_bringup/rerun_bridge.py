"""rerun_bridge node (`./rig dashboard`): the rig's topics, live, in the Rerun dashboard.

A thin adapter: every message goes as it is to dashboard.Dashboard, the library bag2rrd uses too,
so a live run and its bag look the same. Subscribes /gust, /wing_state, /mode_shapes
(transient-local), /vibrometer/records, /vibrometer/results, the digital twin's
/model/vibrometer/records, /model/wing_state and /twin/residuals, the flutter-margin monitor's
/flutter_margin (their tabs appear with their first message) and every RigStatus topic it
discovers (*/status: /twin/status and /flutter_margin/status too). Publishes /rerun_bridge/status: last_sequence is the last /wing_state
sequence logged (what a backlog check compares with the plant's), sim_time_s the time reached.
Outputs (parameters): save (an .rrd path), serve (gRPC server + web viewer, ports grpc_port /
web_port, a taken one replaced by a free one; both bind 127.0.0.1 unless `bind` names another
address), spawn (native viewer). It prints the URLs it really serves (`[rerun_bridge] web: URL`). mesh_fps, exaggeration, w_over_h_limit and
spectra_period_s shape the view (dashboard/logger.py).
On SIGINT/SIGTERM it first drains what DDS has already delivered (until nothing came for 0.5 s),
logs the final spectra and closes the file: a stopped run loses nothing that reached the bridge.
"""
import signal
import sys
import time

import rclpy
from delta_wing_msgs.msg import (FlutterMargin, GustChunk, ModeShapes, RigStatus, ScanPointResult, TwinResidual,
                                 VibrometerRecord, WingStateChunk)
from deltawing_contract import qos, topics
from deltawing_contract.lifetime import die_with_parent
from deltawing_contract.node import declare_parameters
from deltawing_contract.parameters import ParameterError
from deltawing_contract.stamps import split
from deltawing_contract.status import State
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions

from deltawing_contract import cli_types

from .dashboard import Dashboard
from .ros_env import domain_error
from .dashboard.logger import EXAGGERATION, MESH_FPS, W_OVER_H_LIMIT
from .dashboard.outputs import Outputs, open_recording

NAME = 'rerun_bridge'


class BridgeNode(Node):
    def __init__(self):
        super().__init__(NAME)
        p = declare_parameters(self)   # deltawing_contract/parameters.py; None = the library's default
        mesh_fps = p['mesh_fps'] or MESH_FPS
        exaggeration = p['exaggeration'] or EXAGGERATION
        outputs = Outputs(save=p['save'] or None, serve=p['serve'], spawn=p['spawn'],
                          grpc_port=p['grpc_port'], web_port=p['web_port'], bind=p['bind'] or '127.0.0.1',
                          server_memory_limit=f"{p['server_memory_mib']}MiB")
        if not outputs.any():
            raise ValueError("rerun_bridge: no output; set 'save' (an .rrd path), 'serve' or 'spawn'")
        if outputs.save and not outputs.save.endswith('.rrd'):
            raise ValueError(f"rerun_bridge: save must name an .rrd file, got {outputs.save!r}")
        opened = open_recording(outputs, exaggeration)
        self.opened = opened
        self.dash = Dashboard(opened.recording, mesh_fps=mesh_fps, exaggeration=exaggeration,
                              w_over_h_limit=p['w_over_h_limit'] or W_OVER_H_LIMIT,
                              spectra_period_s=p['spectra_period_s'])
        for note in opened.notes:
            print(f'[rerun_bridge] {note}', flush=True)
        for kind, url in opened.urls.items():
            print(f'[rerun_bridge] {kind}: {url}', flush=True)
        self.n_data = 0   # data callbacks so far (the drain watches it)
        self.n_errors = 0
        for topic, kind, method in ((topics.GUST, GustChunk, self.dash.gust),
                                    (topics.WING_STATE, WingStateChunk, self.dash.wing_state),
                                    (topics.MODE_SHAPES, ModeShapes, self.dash.mode_shapes),
                                    (topics.VIBROMETER_RECORDS, VibrometerRecord, self.dash.vibrometer_record),
                                    (topics.VIBROMETER_RESULTS, ScanPointResult, self.dash.scan_result),
                                    # the digital twin and the flutter-margin monitor (dashboard/twin.py)
                                    (topics.MODEL_RECORDS, VibrometerRecord, self.dash.model_vibrometer_record),
                                    (topics.MODEL_WING_STATE, WingStateChunk, self.dash.model_wing_state),
                                    (topics.TWIN_RESIDUALS, TwinResidual, self.dash.twin_residual),
                                    (topics.FLUTTER_MARGIN, FlutterMargin, self.dash.flutter_margin)):
            self.create_subscription(kind, topic.name, self._cb(topic.name, method), qos.subscription(topic))
        self.status_topics = set()
        self.own_status = topics.status_topic(NAME)
        self.pub_status = self.create_publisher(RigStatus, self.own_status.name, qos.publisher(self.own_status))
        self.discover_status_topics()
        self.create_timer(1.0, self.discover_status_topics)
        self.create_timer(0.5, self.publish_status)
        self.publish_status()

    def _cb(self, topic, method):
        def callback(msg):
            self.n_data += 1
            try:
                method(msg)
            except (ValueError, IndexError, TypeError) as exc:   # a malformed message: say which, go on
                self.n_errors += 1
                self.get_logger().error(f'{topic}: message not shown: {exc}')
        return callback

    def discover_status_topics(self):
        for topic, types in self.get_topic_names_and_types():
            if topic.endswith(topics.STATUS_SUFFIX) and topics.STATUS_TYPE in types and topic not in self.status_topics \
                    and topic != self.own_status.name:
                self.status_topics.add(topic)
                self.create_subscription(RigStatus, topic, self._cb(topic, self.dash.status),
                                         qos.subscription(topics.status_topic(NAME), depth=10))

    def publish_status(self, final=False):
        d = self.dash
        m = RigStatus()
        t = d.sim_time_s
        m.header.stamp.sec, m.header.stamp.nanosec = split(t)
        m.node = NAME
        c = d.counts
        m.state = int(State.RUNNING if (c['wing_state'] or c['model_wing_state']) and not final else State.IDLE)
        twin = ', '.join(f'{c[k]} {what}' for k, what in (('model_record', 'model records'),
                                                          ('twin_residual', 'residuals'),
                                                          ('flutter_margin', 'flutter estimates')) if c[k])
        m.reason = (f"{'stopped; ' if final else ''}{c['wing_state']} wing-state, {c['gust']} gust, "
                    f"{c['vibrometer_record']} records, {c['mesh_frames']} plate frames"
                    f"{f', {twin}' if twin else ''}"
                    f"{f', {self.n_errors} messages not shown' if self.n_errors else ''}")
        m.sim_time_s = t
        m.last_sequence = d.last_wing_sequence or 0
        self.pub_status.publish(m)

    def drain(self, quiet_s=0.5, limit_s=10.0):
        """Take what DDS already delivered: spin until no data callback for quiet_s."""
        end, last, seen = time.monotonic() + limit_s, time.monotonic(), self.n_data
        while time.monotonic() < end and time.monotonic() - last < quiet_s:
            rclpy.spin_once(self, timeout_sec=0.05)
            if self.n_data != seen:
                seen, last = self.n_data, time.monotonic()


def main(args=None):
    die_with_parent()
    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    stop = []
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, lambda *_: stop.append(True))
    node = None
    try:
        node = BridgeNode()
        while not stop:
            rclpy.spin_once(node, timeout_sec=0.1)
        node.drain()
        node.dash.finish()
        node.publish_status(final=True)
        c = node.dash.counts
        print(f'[rerun_bridge] stopped: {c}', flush=True)
    except (ParameterError, ValueError, OSError) as exc:
        print(f'{NAME}: cannot start: {exc}', file=sys.stderr, flush=True)
        return 2
    finally:
        if node is not None:
            node.opened.close()
            node.destroy_node()
        rclpy.try_shutdown()
    return 0


# --- ./rig dashboard ----------------------------------------------------------------------------
def add_arguments(parser):
    parser.add_argument('--serve', action='store_true', help='gRPC server + web viewer on --bind (the default)')
    parser.add_argument('--spawn', action='store_true', help='native Rerun viewer (needs a display)')
    parser.add_argument('--save', metavar='FILE.rrd', type=cli_types.output_file('.rrd'),
                        help='write the recording to this .rrd file')
    parser.add_argument('--grpc-port', type=cli_types.port, default=9876, help='gRPC port (a free one if taken)')
    parser.add_argument('--web-port', type=cli_types.port, default=9090, help='web viewer port (a free one if taken)')
    parser.add_argument('--bind', type=cli_types.bind_address, default='127.0.0.1', metavar='ADDR',
                        help='address the servers listen on: an explicit lab-network address (or 0.0.0.0) '
                             'to be reachable from other machines')
    parser.add_argument('--server-memory-mib', type=cli_types.int_in(16, 65536, 'MiB'), default=256,
                        help='data the served recording keeps for viewers that connect late [MiB]; rerun drops '
                             'the oldest beyond it')
    parser.add_argument('--mesh-fps', type=cli_types.positive_float, default=MESH_FPS,
                        help='plate frames per second of simulation time')
    parser.add_argument('--exaggeration', type=cli_types.positive_float, default=EXAGGERATION,
                        help='deflection scale of the plate mesh')
    parser.add_argument('--domain-id', type=cli_types.from_error(domain_error, int, 'domain id'),
                        help="ROS_DOMAIN_ID of the run to watch (`rig launch` prints it) (default: $ROS_DOMAIN_ID, else 0)")


def run(args) -> int:
    import os
    if args.domain_id is not None:
        os.environ['ROS_DOMAIN_ID'] = str(args.domain_id)
    serve = args.serve or not (args.spawn or args.save)
    params = {'serve': 'true' if serve else 'false', 'spawn': 'true' if args.spawn else 'false',
              'save': args.save or '', 'grpc_port': args.grpc_port, 'web_port': args.web_port, 'bind': args.bind,
              'server_memory_mib': args.server_memory_mib,
              'mesh_fps': float(args.mesh_fps), 'exaggeration': float(args.exaggeration)}
    ros_args = [NAME, '--ros-args']
    for k, v in params.items():
        if v != '':
            ros_args += ['-p', f'{k}:={v}']
    return main(ros_args)


if __name__ == '__main__':
    sys.exit(main())
