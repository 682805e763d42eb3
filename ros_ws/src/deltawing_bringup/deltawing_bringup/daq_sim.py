"""daq_sim node (`./rig daq-sim`; launcher node type `daq_sim`): the DAQ stream emulator.

Plays a rig bag (its gust and the plate velocity at the measurement point, turned into volts by
the inverse of a channel map's calibration) or synthetic signals as a tunnel DAQ program would
stream them: blocks of every channel at the DAQ rate, over UDP (tunnel/frame.py) or as std_msgs
topics (Float64MultiArray blocks, or one Float64 per sample, per channel as the map says), at real
time or `rate` times faster, with dropped, duplicated and reordered datagrams, clock drift and
noise on demand (seeded). Users test a tunnel set-up with it before the tunnel runs; the tests use
it as the real sender process. Parameters: deltawing_contract/parameters.py NODES['daq_sim'].
"""
from __future__ import annotations

import socket
import sys
import time

from deltawing_contract import qos, topics
from deltawing_contract.gate import StartGate
from deltawing_contract.interfaces import message_class
from deltawing_contract.limits import ACK_TIMEOUT_S
from deltawing_contract.node import declare_parameters, run_node
from deltawing_contract.parameters import ParameterError
from deltawing_contract.reporter import StatusReporter
from deltawing_contract.status import State
from rclpy.duration import Duration
from rclpy.node import Node
from rclpy.parameter import Parameter

from .tunnel import channel_map
from .tunnel.emulator import Datagrams, signals_from_bag, synthetic_signals, volts



class DaqSimNode(Node):
    NODE_NAME = 'daq_sim'

    def __init__(self, overrides=None):
        super().__init__(self.NODE_NAME, parameter_overrides=[Parameter(k, value=v) for k, v in (overrides or {}).items()])
        p = self.p = declare_parameters(self)
        if not p['map']:
            raise ValueError('daq_sim: no channel map given (parameter map)')
        self.cmap = cmap = channel_map.load(p['map'])
        if bool(p['bag']) == bool(p['synthetic']):
            raise ValueError('daq_sim: give a bag to play or synthetic signals (one of them)')
        if p['bag']:
            self.duration_s, self.signals = signals_from_bag(p['bag'], cmap)
            if p['duration_s']:
                self.duration_s = min(self.duration_s, p['duration_s'])
        else:
            if not p['duration_s']:
                raise ValueError('daq_sim: synthetic signals need duration_s')
            try:
                self.duration_s, self.signals = p['duration_s'], synthetic_signals(p['synthetic'], cmap)
            except ValueError as exc:
                raise ValueError(f'daq_sim: synthetic {exc}') from None
        daq = cmap.daq
        self.fs, self.block = daq['sample_rate_hz'], daq['block_samples']
        self.n_total = int(self.duration_s * self.fs)
        if self.n_total < 1:
            raise ValueError(f'daq_sim: {self.duration_s:g} s at {self.fs:g} Hz is not one sample to send')
        self.transport = p['transport'] or ('topics' if daq['source'] == 'topics' else 'udp')
        self.rate = p['rate']
        self.clock_factor = 1.0 + p['drift_ppm'] * 1e-6   # the DAQ's second is this many PC seconds short
        self.net = Datagrams(self.fs, p['drop'], p['duplicate'], p['reorder'], p['noise_v'], p['seed'], p['float64'])
        if self.transport == 'udp':
            self.target = (p['host'], p['port'] or daq['port'])
            self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
            self.sock.setsockopt(socket.SOL_SOCKET, socket.SO_SNDBUF, 8 << 20)
            self.where = f'udp://{self.target[0]}:{self.target[1]}'
        else:
            self.pubs = {c.index: (self.create_publisher(message_class(c.type), c.topic, qos.publisher(topics.WING_STATE)),
                                   c.type) for c in cmap.channels if c.topic}
            if not self.pubs:
                raise ValueError(f'{cmap.path}: transport topics needs a topic: for every channel')
            self.where = 'topics ' + ', '.join(c.topic for c in cmap.channels if c.topic)
        self.gate = StartGate(p['start_after_subscribers'], p['start_delay_s'])
        self.next_index = 0
        self.t0 = None
        self.status = StatusReporter(self, lambda: (self.next_index / self.fs, self.net.sequence - 1),
                                     reason=f'{cmap.name}: {self.duration_s:g} s at {self.fs:g} Hz to {self.where}')
        self.create_timer(0.002, self.pump)
        self.get_logger().info(self.status.reason + f', rate {self.rate:g}')

    def _readers(self):
        """How many ingests listen: by its status topic (UDP), by its subscriptions (topics; other
        readers such as a recorder do not count, they would open the gate before the ingest)."""
        if self.transport == 'udp':
            return self.count_publishers(topics.status_topic(self.p['gate_node'] or 'ingest').name)
        node = self.p['gate_node']
        return min(sum(not node or i.node_name == node for i in self.get_subscriptions_info_by_topic(pub.topic_name))
                   for pub, _ in self.pubs.values())

    def pump(self):
        if self.next_index >= self.n_total:
            return
        if self.t0 is None:
            if not self.gate.is_open(self._readers()):
                return
            self.t0 = time.monotonic()
            self.status.set(State.RUNNING, f'streaming to {self.where}')
        elapsed = (time.monotonic() - self.t0) * self.rate * self.clock_factor
        while self.next_index < self.n_total and (self.next_index + self.block) / self.fs <= elapsed:
            n = min(self.block, self.n_total - self.next_index)
            self.send(self.next_index, volts(self.cmap, self.signals, self.next_index, n))
            self.next_index += n
        if self.next_index >= self.n_total:
            self.end()

    def send(self, first, block):
        if self.transport == 'udp':
            for data in self.net.datagrams(first, block):
                self.sock.sendto(data, self.target)
            return
        self.net.sequence += 1
        for index, (pub, kind) in self.pubs.items():
            cls = message_class(kind)
            if kind.endswith('MultiArray'):
                pub.publish(cls(data=block[:, index].tolist()))
            else:
                for v in block[:, index]:
                    pub.publish(cls(data=float(v)))

    def end(self):
        if self.transport == 'udp':
            for data in self.net.flush():
                self.sock.sendto(data, self.target)
        else:   # the ingest has every block before we say the stream ended
            for pub, _ in self.pubs.values():
                pub.wait_for_all_acked(Duration(seconds=ACK_TIMEOUT_S))
        n = self.net
        self.status.set(State.IDLE, f'stream ended: {self.next_index} samples in {n.sequence} blocks; '
                                    f'{n.dropped} dropped, {n.duplicated} duplicated, {n.reordered} reordered')
        self.get_logger().info(self.status.reason)


def main(args=None):
    sys.exit(run_node(DaqSimNode, args))


# --- ./rig daq-sim ------------------------------------------------------------------------------
def add_arguments(parser):
    from deltawing_contract import cli_types as T
    parser.add_argument('--map', required=True, type=channel_map.option, help='channel map of the DAQ to emulate (docs/tunnel.md)')
    src = parser.add_mutually_exclusive_group(required=True)
    src.add_argument('--bag', help='a rig bag to play (gust and the response at the measurement point)')
    src.add_argument('--synthetic', metavar="'ROLE=sine:F:A ...'",
                     help='synthetic sines, one per channel role of the map: F in Hz, > 0 and below the '
                          "DAQ's Nyquist frequency (daq.sample_rate_hz / 2), A the amplitude in SI units")
    parser.add_argument('--duration', type=T.float_in('s', 0.0), default=0.0,
                        help='length to play [s] (0: the whole bag; --synthetic needs it)')
    parser.add_argument('--rate', type=T.float_in('x real time', 0.0, exclusive=True, maximum=1000.0), default=1.0,
                        help='play speed, times real time (x), in (0, 1000]')
    parser.add_argument('--transport', choices=('udp', 'topics'), help='how datagrams go out (default: the map\'s daq.source)')
    parser.add_argument('--port', type=T.port, help='UDP port to send to, 1..65535 (default: the map\'s daq.port)')
    parser.add_argument('--drop', type=float, default=0.0, help='fraction of datagrams dropped')
    parser.add_argument('--duplicate', type=float, default=0.0, help='fraction of datagrams sent twice')
    parser.add_argument('--reorder', type=float, default=0.0, help='fraction of datagrams swapped with the next')
    parser.add_argument('--drift-ppm', type=float, default=0.0, help='DAQ clock drift against the PC [ppm]')
    parser.add_argument('--noise-v', type=float, default=0.0, help='Gaussian noise on every channel [V]')
    parser.add_argument('--seed', type=int, default=0, help='seed of the faults and the noise')
    parser.add_argument('--domain-id', help='ROS_DOMAIN_ID (topics transport) (default: $ROS_DOMAIN_ID, else 0)')


def run(args) -> int:
    import os

    import rclpy
    if args.domain_id is not None:
        os.environ['ROS_DOMAIN_ID'] = str(args.domain_id)
    cmap = channel_map.load(args.map)   # bad map or signals: one line, exit 2, before ROS starts
    if args.synthetic:
        try:
            synthetic_signals(args.synthetic, cmap)
        except ValueError as exc:
            raise ValueError(f'--synthetic {exc}') from None
    overrides = {'map': args.map, 'bag': args.bag or '', 'synthetic': args.synthetic or '',
                 'duration_s': float(args.duration), 'rate': float(args.rate), 'drop': float(args.drop),
                 'duplicate': float(args.duplicate), 'reorder': float(args.reorder), 'drift_ppm': float(args.drift_ppm),
                 'noise_v': float(args.noise_v), 'seed': int(args.seed)}
    if args.transport:
        overrides['transport'] = args.transport
    if args.port is not None:
        overrides['port'] = int(args.port)
    rclpy.init()
    try:
        try:
            node = DaqSimNode(overrides)
        except (ParameterError, ValueError, OSError) as exc:
            print(f'rig daq-sim: {exc}', file=sys.stderr)
            return 2
        while rclpy.ok() and (node.t0 is None or node.status.state != State.IDLE):
            rclpy.spin_once(node, timeout_sec=0.01)
        print(node.status.reason)
        node.destroy_node()
        return 0
    except KeyboardInterrupt:
        return 130
    finally:
        rclpy.try_shutdown()


if __name__ == '__main__':
    main()
