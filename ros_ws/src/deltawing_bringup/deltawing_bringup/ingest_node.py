"""ingest node (`./rig ingest --map MAP.yaml`; launcher node type `ingest`): real tunnel data in.

Reads a DAQ stream described by a channel map (tunnel/channel_map.py, docs/tunnel.md) from UDP
datagrams (tunnel/frame.py), std_msgs topics (Float64/Float32 one sample per message, or
Float64MultiArray/Float32MultiArray a block) or a CSV file the DAQ program is still writing, and
publishes the rig's own interfaces, so every downstream tool (recorder, dashboards, report,
compare, export, replay) works on tunnel data unchanged:
  /gust (GustChunk)                 the gust probe, calibrated to rad, at the DAQ rate
  /vibrometer/records (VibrometerRecord)  each LDV channel cut into records by the vibrometer library
  /tunnel/channels (ChannelChunk)   every other calibrated channel (airspeed, cylinder rate, ...)
  /ingest/stats (IngestStatus)      received, lost, duplicated, reordered; rate; clock offset/drift
  /ingest/status (RigStatus)        waiting / running / stream ended / fault, with the reason
Lost samples are NaN at their own index. Parameters: deltawing_contract/parameters.py NODES['ingest'].
"""
from __future__ import annotations

import collections
import os
import socket
import threading
import time

import numpy as np
from delta_wing_msgs.msg import ChannelChunk, GustChunk, IngestStatus, VibrometerRecord
from deltawing_contract import qos, topics
from deltawing_contract.limits import ACK_TIMEOUT_S, SHM_SEGMENT_BYTES
from deltawing_contract.gate import GATE_TIMEOUT_S, StartGate
from deltawing_contract.interfaces import message_class
from deltawing_contract.node import declare_parameters, run_node, stream_readers
from deltawing_contract.reporter import StatusReporter
from deltawing_contract.stamps import split
from deltawing_contract.status import State
from rclpy.duration import Duration
from rclpy.node import Node
from std_msgs.msg import Float64MultiArray

from .tunnel import channel_map
from .tunnel.assembler import Assembler
from .tunnel.frame import FrameError, decode
from .tunnel.ingest import Ingest
from .tunnel.sources import ChannelStreams, CsvTail
from vibrometer.node import record_message





class UdpReceiver:
    """A thread that takes datagrams off the socket as they come (arrival time kept)."""

    def __init__(self, bind, port):
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 8 << 20)
        self.sock.bind((bind, port))
        self.sock.settimeout(0.1)
        self.queue = collections.deque()
        self.stop = False
        self.thread = threading.Thread(target=self._run, daemon=True)
        self.thread.start()

    def _run(self):
        while not self.stop:
            try:
                data, _ = self.sock.recvfrom(65536)
            except socket.timeout:
                continue
            except OSError:
                return
            self.queue.append((data, time.monotonic()))

    def close(self):
        self.stop = True
        self.thread.join(timeout=1.0)
        self.sock.close()


def unused_options(cmap, port=None, bind=None, csv_path=None) -> str:
    """Why an ingest option is refused for this map ('' if none): each source reads its own options
    (udp: port, bind; csv: csv_path), and one the map's daq.source does not read is a mistake
    (a --csv given to a UDP map would otherwise be ignored while the ingest listens on UDP)."""
    src = cmap.daq['source']
    for name, value, used_by in (('port', port, 'udp'), ('bind', bind, 'udp'), ('csv', csv_path, 'csv')):
        if value not in (None, '') and src != used_by:
            return (f'--{name} {value}: {cmap.path} has daq.source {src}, which does not read --{name} '
                    f'(only source {used_by} does); change daq.source in the map to read {used_by}')
    return ''


class IngestNode(Node):
    NODE_NAME = 'ingest'

    def __init__(self):
        super().__init__(self.NODE_NAME)
        p = declare_parameters(self)
        if not p['map']:
            raise ValueError('ingest: no channel map given (parameter map, or ./rig ingest --map MAP.yaml)')
        self.cmap = cmap = channel_map.load(p['map'])
        daq = cmap.daq
        why = unused_options(cmap, p['port'], p['bind'], p['csv_path'])
        if why:
            raise ValueError('ingest: ' + why.replace('--csv', 'csv_path').replace('--', ''))
        self.source = daq['source']
        self.idle_end_s, self.wait_timeout_s = p['idle_end_s'], p['wait_timeout_s']
        self.core = Ingest(cmap)
        if self.core.burst_bytes > SHM_SEGMENT_BYTES:   # deltawing_contract.limits: measured in bench_ingest
            fit = SHM_SEGMENT_BYTES / (self.core.burst_bytes / cmap.records['chunk_s'])
            self.get_logger().warning(
                f'{cmap.path}: records.chunk_s = {cmap.records["chunk_s"]:g} s makes {self.core.burst_bytes / 1024:.0f} KiB '
                f'of chunks at once, more than the {SHM_SEGMENT_BYTES // 1024} KiB shared-memory segment: chunks '
                f'that do not fit arrive 100 ms late; records.chunk_s below {fit:.3g} s keeps them in')
        self.assembler = Assembler(daq['n_channels'], daq['sample_rate_hz'], daq['reorder_window_s'],
                                   daq['rate_tolerance'])
        self.udp = self.csv = self.streams = None
        if self.source == 'udp':
            bind, port = p['bind'] or daq['bind'], p['port'] or daq['port']
            self.address = f'udp://{bind}:{port}'
            try:
                self.udp = UdpReceiver(bind, port)
            except OSError as exc:   # a bad address or a port in use: name both
                raise ValueError(f'ingest: cannot listen on {self.address} (bind {bind}, port {port}): '
                                 f'{exc.strerror or exc}') from None
        elif self.source == 'csv':
            path = p['csv_path'] or daq['csv_path']
            if not path:
                raise ValueError(f'{cmap.path}: source csv needs daq.csv_path (or the csv_path parameter)')
            self.address = f'file://{path}'
            self.csv = CsvTail(path, {c.index: c.column for c in cmap.channels}, daq['time_column'],
                               daq['sample_rate_hz'], daq['n_channels'])
        else:
            self._subscribe_topics(cmap)
        pub = self.create_publisher
        self.pub_gust = pub(GustChunk, topics.GUST.name, qos.publisher(topics.GUST))
        self.pub_rec = pub(VibrometerRecord, topics.VIBROMETER_RECORDS.name, qos.publisher(topics.VIBROMETER_RECORDS))
        self.pub_chan = pub(ChannelChunk, topics.TUNNEL_CHANNELS.name, qos.publisher(topics.TUNNEL_CHANNELS))
        self.streams_out = (self.pub_gust, self.pub_rec, self.pub_chan)
        self.pub_stats = pub(IngestStatus, topics.INGEST_STATS.name, qos.publisher(topics.INGEST_STATS))
        self.status = StatusReporter(self, self._progress, reason=f'waiting for data on {self.address}')
        self.t_start, self.t_last_data, self.ended = time.monotonic(), None, False
        # the start gate: publish nothing before the launcher's readers (recorder, dashboard) listen
        # per topic: the recorder on /tunnel/channels too (the dashboard does not read it)
        self.gate = StartGate(p['start_after_subscribers'], p['start_delay_s'], p['readers_per_topic'],
                              p['wait_for_readers'])
        self.held = []   # blocks taken while the gate was closed
        self.bad_frames = 0
        self.create_timer(0.01, self.step)
        self.create_timer(1.0, self.publish_stats)
        self.get_logger().info(f'ingest of {cmap.name} ({len(cmap.channels)} channels at '
                               f'{daq["sample_rate_hz"]:g} Hz) from {self.address}')

    def _subscribe_topics(self, cmap):
        block = cmap.daq['block_topic']
        self.streams = ChannelStreams(cmap.daq['n_channels'], [c.index for c in cmap.channels if c.topic or block])
        if block:
            self.address = f'topic {block}'
            self.create_subscription(Float64MultiArray, block, self._on_block, qos.subscription(topics.WING_STATE))
            return
        self.address = 'topics ' + ', '.join(c.topic for c in cmap.channels)
        for c in cmap.channels:
            kind = message_class(c.type)
            self.create_subscription(kind, c.topic, lambda m, k=c.index: self._on_sample(k, m),
                                     qos.subscription(topics.WING_STATE))

    def _on_sample(self, column, msg):
        self.streams.add(column, msg.data)
        self.t_last_data = time.monotonic()

    def _on_block(self, msg):
        data = np.asarray(msg.data, float).reshape(-1, self.cmap.daq['n_channels'])
        for c in self.streams.channels:
            self.streams.add(c, data[:, c])
        self.streams.received -= len(self.streams.channels) - 1
        self.t_last_data = time.monotonic()

    # --- the loop ------------------------------------------------------------------------------
    def step(self):
        now = time.monotonic()
        if self.csv is not None and not self._gate_open():
            if now - self.t_start > GATE_TIMEOUT_S and self.status.state != State.FAULT:
                self.status.set(State.FAULT, f'nothing read from {self.address} after {GATE_TIMEOUT_S:g} s: '
                                             f'start gate {self._gate_reason()}')
            return   # the file waits for us
        blocks = []
        if self.udp is not None:
            while self.udp.queue:
                data, arrival = self.udp.queue.popleft()
                try:
                    self.assembler.add(decode(data), arrival)
                except FrameError as exc:
                    self.bad_frames += 1
                    self._problem(f'datagram refused: {exc}')
                    continue
                self.t_last_data = arrival
            blocks = self.assembler.release(now)
        elif self.csv is not None:
            try:
                blocks = self.csv.poll()
            except ValueError as exc:
                self.status.set(State.FAULT, str(exc))
                return
            if blocks:
                self.t_last_data = now
        else:
            blocks = self.streams.pop()
        self.held += blocks
        if not self._gate_open():
            if self.held and now - self.t_start > GATE_TIMEOUT_S and self.status.state != State.FAULT:
                self.status.set(State.FAULT, f'data arrive but nothing goes out after {GATE_TIMEOUT_S:g} s: start gate '
                                             f'{self._gate_reason()}')
            return
        for first, volts in self.held:
            self._publish(*self.core.feed(first, volts))
        self.held = []
        self._health(now)

    def _gate_open(self):
        return self.gate.is_open(self._readers(), self._topic_readers(), self._named_readers)

    def _gate_reason(self):
        return self.gate.waiting_reason(self._readers(), f'{topics.GUST.name} and {topics.VIBROMETER_RECORDS.name}',
                                        self._topic_readers(), self._named_readers)

    def _named_readers(self):
        return stream_readers(self, [p.topic_name for p in self.streams_out])

    def _topic_readers(self):
        return [(p.topic_name, p.get_subscription_count()) for p in self.streams_out]

    def _readers(self):
        """Readers matched on both streams every reader of the rig takes, /gust and /vibrometer/records
        (the recorder's subscription on /tunnel/channels is the gate's per-topic count)."""
        return min(pub.get_subscription_count() for pub in (self.pub_gust, self.pub_rec))

    def _health(self, now):
        if self.t_last_data is None:
            waited = now - self.t_start
            if self.wait_timeout_s and waited > self.wait_timeout_s:
                self.status.set(State.FAULT, f'no data on {self.address} for {self.wait_timeout_s:g} s')
            return
        if now - self.t_last_data > self.idle_end_s:
            if not self.ended:   # the sender stopped: what is held goes out, the stream has ended
                if self.udp is not None:
                    for first, volts in self.assembler.release(now, flush=True):
                        self._publish(*self.core.feed(first, volts))
                self._publish(self.core.flush(), [])
                self._flush_readers()
                self.ended = True
                self.publish_stats()
                self.status.set(State.IDLE, f'stream ended: no data on {self.address} for {self.idle_end_s:g} s; '
                                            f'{self._counts()}')
            return
        self.ended = False
        self.status.set(State.RUNNING, f'receiving from {self.address}')

    def _flush_readers(self):
        """Every reader (recorder, dashboard) has all we published before we say the stream ended,
        so the launcher may stop us then without losing what is in flight."""
        for pub in self.streams_out:
            if not pub.wait_for_all_acked(Duration(seconds=ACK_TIMEOUT_S)):
                self.get_logger().warning(f'not every {pub.topic_name} reader acknowledged within {ACK_TIMEOUT_S:g} s')

    def _counts(self):
        a = self.assembler
        if self.udp is not None:
            return (f'{a.received} datagrams, {a.lost} lost, {a.duplicated} duplicated, {a.reordered} reordered, '
                    f'{a.samples_lost} samples lost')
        if self.csv is not None:
            return f'{self.csv.rows} rows, {self.csv.lost} missing'
        return f'{self.streams.received} messages'

    def _problem(self, text):
        self.assembler._problem(text)

    def _progress(self):
        return (self.core.next_index or 0) / self.core.fs, self.core.record_sequence - 1

    # --- out -----------------------------------------------------------------------------------
    def _publish(self, chunks, records):
        for c in chunks:
            stamp = split(c.first_sample_index / c.sample_rate_hz)
            if c.kind == 'gust':
                m = GustChunk()
                m.header.stamp.sec, m.header.stamp.nanosec = stamp
                m.header.frame_id = topics.FRAME_ID
                m.sequence, m.first_sample_index, m.sample_rate_hz = c.sequence, c.first_sample_index, c.sample_rate_hz
                m.reference_station_x_m, m.airspeed_mps = float(c.channel.station_x_m), float(c.airspeed_mps)
                m.mode = 'measured'
                m.angle_rad = c.values.tolist()
                m.instantaneous_frequency_hz = [float('nan')] * c.values.size
                self.pub_gust.publish(m)
            else:
                m = ChannelChunk()
                m.header.stamp.sec, m.header.stamp.nanosec = stamp
                m.header.frame_id = topics.FRAME_ID
                ch = c.channel
                m.sequence, m.channel, m.role, m.unit = c.sequence, ch.name, ch.role, ch.si_unit
                m.scale, m.offset, m.si_factor, m.map_unit = float(ch.scale), float(ch.offset), float(ch.si_factor), ch.unit
                m.first_sample_index, m.sample_rate_hz = c.first_sample_index, c.sample_rate_hz
                m.values, m.n_lost = c.values.tolist(), c.n_lost
                self.pub_chan.publish(m)
        for rec in records:
            self.pub_rec.publish(record_message(rec, self.core.record_sequence))
            self.core.record_sequence += 1

    def publish_stats(self):
        a = self.assembler
        m = IngestStatus()
        m.header.stamp.sec, m.header.stamp.nanosec = split(self._progress()[0])
        m.source, m.address = self.source, self.address
        if self.udp is not None:
            m.received, m.lost, m.duplicated, m.reordered = a.received, a.lost, a.duplicated, a.reordered
            m.samples, m.samples_lost = a.samples, a.samples_lost
            m.stream_rate_hz = float(a.stream_rate_hz)
            m.clock_offset_s, m.clock_drift_ppm = a.clock
            problems = list(a.problems)
        elif self.csv is not None:
            m.received, m.lost = self.csv.rows, self.csv.lost
            m.samples, m.samples_lost = self.csv.rows + self.csv.lost, self.csv.lost
            m.stream_rate_hz = float(self.cmap.daq['sample_rate_hz'])
            problems = list(self.csv.problems)
        else:
            m.received, m.samples = self.streams.received, self.streams.next_index
            m.stream_rate_hz = float('nan')
            problems = []
        m.declared_rate_hz = float(self.cmap.daq['sample_rate_hz'])
        if self.bad_frames:
            problems.append(f'{self.bad_frames} datagrams were not valid frames')
        m.problems = problems or ['']
        self.pub_stats.publish(m)

    def destroy_node(self):
        if self.udp is not None:
            self.udp.close()
        super().destroy_node()


def main(args=None):
    import sys
    sys.exit(run_node(IngestNode, args))


# --- ./rig ingest -------------------------------------------------------------------------------
def _csv_to_follow(text):
    """--csv: a file the DAQ program writes (it may not exist yet: the ingest waits for it), in a
    directory that exists."""
    from deltawing_contract.cli_types import OptionError
    folder = os.path.dirname(os.path.abspath(text))
    if os.path.isdir(text):
        raise OptionError(f'{text}: is a directory, a CSV file expected')
    if not os.path.isdir(folder):
        raise OptionError(f'{text}: no such directory {folder}')
    return text


def add_arguments(parser):
    from deltawing_contract import cli_types as T
    parser.add_argument('--map', required=True, type=channel_map.option, help='the channel map (docs/tunnel.md); its daq.source says what is read')
    parser.add_argument('--port', type=T.port, help="UDP port, 1..65535; only for a map of daq.source udp "
                                                    "(default: the map's daq.port)")
    parser.add_argument('--bind', type=T.bind_address, help="UDP listen address, an IP of this machine; only for a map "
                                                            "of daq.source udp (default: the map's daq.bind, 127.0.0.1)")
    parser.add_argument('--csv', type=_csv_to_follow,
                        help="CSV file to follow (it may appear later; its directory must exist); only for a map of daq.source csv, refused for a udp or topics map "
                             "(default: the map's daq.csv_path)")
    parser.add_argument('--wait-timeout', type=T.float_in('s', 0.0), default=0.0,
                        help='FAULT after this long without data [s]; 0 = wait')
    parser.add_argument('--domain-id', help='ROS_DOMAIN_ID to publish on (default: $ROS_DOMAIN_ID, else 0)')


def run(args) -> int:
    cmap = channel_map.load(args.map)   # a bad map or an option it does not read: one line, exit 2, no ROS
    why = unused_options(cmap, args.port, args.bind, args.csv)
    if why:
        raise ValueError(why)
    if args.domain_id is not None:
        os.environ['ROS_DOMAIN_ID'] = str(args.domain_id)
    ros = ['--ros-args', '-p', f'map:={args.map}', '-p', f'wait_timeout_s:={float(args.wait_timeout)}']
    for key, value in (('port', args.port), ('bind', args.bind), ('csv_path', args.csv)):
        if value is not None:
            ros += ['-p', f'{key}:={value}']
    return run_node(IngestNode, ['ingest', *ros], prog='rig ingest')


if __name__ == '__main__':
    main()
