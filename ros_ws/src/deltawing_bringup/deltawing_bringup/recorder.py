"""Recorder node: records rig topics, serialized (never decoded), into a rosbag2/MCAP bag.

Like `ros2 bag record`: topics by name, --all, a regex, excludes; new topics are picked up as
they appear, and the rig's own (deltawing_contract.topics.DATA_TOPICS) are subscribed at once with
the contract's QoS, so a batch stream that starts between two discovery rounds is not missed. Each
topic is subscribed with the reliability and durability its publishers offer (reliable + keep-all
when they are reliable, so the recorder drops nothing it can keep up with),
and the offered QoS profiles and type hash are stored in the bag. Log time = receive time and
publish time = the publisher's send time (the middleware's message info); with --use-sim-time
(batch runs) log time = the simulation clock (/clock) at receipt and publish time = receive time,
so a batch run's bag lasts its simulated time and plays at tunnel pace (custom data time_base).
Pause/resume: services ~/pause, ~/resume (std_srvs/Trigger). SIGINT/SIGTERM finalise the bag.
"""
import re
import signal
import struct
import sys
import time

import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions
from std_srvs.srv import Trigger

from deltawing_contract import cli_types as T
from deltawing_contract import qos, topics
from deltawing_contract.stamps import NS_PER_S
from deltawing_contract.interfaces import message_class
from deltawing_contract.lifetime import die_with_parent

from .bag.audit import INCOMPLETE, StreamAudit
from .bag.writer import CHUNK_MESSAGES, CHUNK_SIZE, BagWriter

DEFAULT_EXCLUDES = topics.ROS_SYSTEM_TOPICS
CLOCK_TOPIC = topics.CLOCK.name
#: The contract's streams (keep-all readers: nothing may be dropped): audited for lost messages.
STREAMS = topics.STREAM_NAMES


def clock_ns(cdr: bytes) -> int:
    """The time of a serialized rosgraph_msgs/Clock (CDR: 4-byte encapsulation, int32 sec, uint32 nanosec)."""
    order = '<' if cdr[1] & 1 else '>'
    sec, nanosec = struct.unpack_from(order + 'iI', cdr, 4)
    return sec * NS_PER_S + nanosec
class TopicFilter:
    """Which topics to record: explicit names, all, or a regex; minus excludes (names or regex)."""

    def __init__(self, topics=(), all_topics=False, regex=None, exclude=()):
        self.topics = set(topics)
        self.all = all_topics
        self.regex = re.compile(regex) if regex else None
        self.exclude = [re.compile(e) for e in exclude]
        if not (self.topics or self.all or self.regex):
            raise ValueError('nothing to record: give topics, --all or --regex')

    def __call__(self, name: str) -> bool:
        if name in self.topics:
            return True
        if any(e.fullmatch(name) for e in self.exclude):
            return False
        if self.all or (self.regex and self.regex.search(name)):
            return name not in DEFAULT_EXCLUDES
        return False


class Recorder(Node):
    """Subscribes to wanted topics as they appear and writes every message to a BagWriter."""

    def __init__(self, writer: BagWriter, wanted: TopicFilter, discovery_period_s=0.2, use_sim_time=False):
        super().__init__(topics.RECORDER_NODE)
        self.writer = writer
        self.use_sim_time = use_sim_time
        self.sim_time_ns = None   # the latest /clock (use_sim_time: the log time of what arrives now)
        self.wanted = wanted
        self.paused = False
        self.received = 0
        self._subs = {}
        self._early = {}   # contract topics subscribed before any publisher was seen: name -> Topic
        self.audit = StreamAudit(STREAMS)
        for t in topics.DATA_TOPICS:
            if self.wanted(t.name) or (use_sim_time and t.name == CLOCK_TOPIC):
                self._subscribe_early(t)
        self.create_timer(discovery_period_s, self.discover)
        self.create_service(Trigger, '~/pause', self._pause)
        self.create_service(Trigger, '~/resume', self._resume)
        self.discover()

    def _subscribe_early(self, t):
        """The rig's own topics are known before they appear: subscribed at once with the contract's
        QoS, so a stream that starts before the next discovery round (a batch run) is not missed."""
        self._subs[t.name] = self.create_subscription(
            message_class(t.type), t.name, lambda data, info, n=t.name: self._on_message(n, data, info),
            qos.matching([qos.publisher(t)]), raw=True)
        self._early[t.name] = t

    def _register_early(self, name, infos):
        """An early topic into the bag: the QoS and type hash its publishers offer (the contract's
        if none is visible yet: the message came before the graph said who sent it)."""
        t = self._early.pop(name)
        offered = [i.qos_profile for i in infos] or [qos.publisher(t)]
        self.writer.add_topic(name, t.type, [qos.to_metadata(q) for q in offered],
                              str(infos[0].topic_type_hash) if infos else None)
        self.audit.publishers(name, len(infos))
        self.get_logger().info(f'recording {name} [{t.type}]')

    def _early_fits(self, name, types, infos):
        """Whether the early subscription serves these publishers: the contract's type, and QoS the
        contract reader matches (a best-effort or volatile foreign writer needs its own reader)."""
        t = self._early[name]
        return types[0] == t.type and qos.reader_matches(qos.matching([qos.publisher(t)]),
                                                         [i.qos_profile for i in infos])

    def discover(self):
        for name, types in self.get_topic_names_and_types():
            wanted = self.wanted(name) or (self.use_sim_time and name == CLOCK_TOPIC)   # the time base
            if name in self._early:
                infos = self.get_publishers_info_by_topic(name)
                if not infos:
                    continue
                if self._early_fits(name, types, infos):
                    self._register_early(name, infos)
                    continue
                self.destroy_subscription(self._subs.pop(name))   # subscribed again below, as offered
                self.get_logger().info(f'{name}: its publishers offer another type or QoS than the contract')
                del self._early[name]
            if name in self._subs and name in STREAMS:
                self.audit.publishers(name, self.count_publishers(name))
            if name in self._subs or not wanted:
                continue
            infos = self.get_publishers_info_by_topic(name)
            if not infos:
                continue
            msgtype = types[0]
            offered = [i.qos_profile for i in infos]
            try:
                cls = message_class(msgtype)
                self.writer.add_topic(name, msgtype, [qos.to_metadata(q) for q in offered],
                                      str(infos[0].topic_type_hash))
            except (ImportError, AttributeError, KeyError, ValueError) as exc:
                self.get_logger().error(f'cannot record {name} [{msgtype}]: {exc}')
                self._subs[name] = None
                continue
            self._subs[name] = self.create_subscription(
                cls, name, lambda data, info, t=name: self._on_message(t, data, info),
                qos.matching(offered), raw=True)
            self.audit.publishers(name, len(infos))
            self.get_logger().info(f'recording {name} [{msgtype}]')

    def _on_message(self, topic, data, info):
        if topic in self._early:   # before discovery named its publishers
            self._register_early(topic, self.get_publishers_info_by_topic(topic))
        self.audit.message(topic, info.get('publication_sequence_number') or 0)   # a pause is not a loss
        if self.paused:
            return
        self.received += 1
        log_time = info['received_timestamp']
        if self.use_sim_time:   # as rosbag2 with use_sim_time: the simulation clock at receipt
            if topic == CLOCK_TOPIC:
                self.sim_time_ns = max(self.sim_time_ns or 0, clock_ns(data))
            log_time = self.sim_time_ns or 0
        self.writer.write(topic, data, log_time_ns=log_time, publish_time_ns=info['received_timestamp'],
                          sequence=info.get('publication_sequence_number') or 0)

    def _pause(self, request, response):
        self.paused, response.success, response.message = True, True, 'paused'
        return response

    def _resume(self, request, response):
        self.paused, response.success, response.message = False, True, 'recording'
        return response


def record(bag_dir, wanted: TopicFilter, *, duration_s=None, writer_kwargs=None, args=None, use_sim_time=False):
    """Run a recorder until SIGINT/SIGTERM or duration_s, then finalise the bag.
    Returns (messages recorded, the StreamAudit of the streams)."""
    stop = {'flag': False}

    def _stop(signum, frame):
        stop['flag'] = True

    die_with_parent()   # started by the launcher: SIGTERM (finalise the bag) when the launcher dies
    writer = BagWriter(bag_dir, **(writer_kwargs or {}))   # a bad path fails here, before any ROS
    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP):
        signal.signal(sig, _stop)
    node = Recorder(writer, wanted, use_sim_time=use_sim_time)
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    end = None if duration_s is None else time.monotonic() + duration_s
    try:
        while not stop['flag'] and (end is None or time.monotonic() < end):
            executor.spin_once(timeout_sec=0.05)
        for _ in range(20):  # take what already arrived before closing
            executor.spin_once(timeout_sec=0.01)
    finally:
        writer.close()
        count, audit = node.received, node.audit
        node.destroy_node()
        rclpy.try_shutdown()
    return count, audit


def _project_version():
    import subprocess
    try:
        return subprocess.run(['git', 'describe', '--always', '--dirty'], capture_output=True,
                              text=True, timeout=5, cwd=__file__.rsplit('/', 1)[0]).stdout.strip() or '0.1.0'
    except (OSError, subprocess.SubprocessError):
        return '0.1.0'


def _key_value(text):
    """--meta KEY=VALUE: a non-empty key and its value (the value may be empty, or hold '=')."""
    key, eq, _ = str(text).partition('=')
    if not eq or not key.strip():
        from deltawing_contract.cli_types import OptionError
        raise OptionError(f'{text}: expected KEY=VALUE')
    return text


def add_arguments(parser):
    parser.add_argument('topics', nargs='*', help='topics to record')
    parser.add_argument('--all', '-a', action='store_true', help='record every topic (but /rosout, /parameter_events)')
    parser.add_argument('--regex', '-e', help='record topics matching this regular expression')
    parser.add_argument('--exclude', '-x', nargs='*', default=[], help='regular expressions of topics not to record')
    parser.add_argument('-o', '--output', required=True, help='bag directory to create')
    parser.add_argument('--compression', choices=['zstd', 'lz4', 'none'], default='zstd', help='MCAP chunk compression')
    parser.add_argument('--chunk-size', type=T.int_in(1024, 1 << 30, 'bytes'), default=CHUNK_SIZE,
                        help='MCAP chunk size, uncompressed [bytes]; a damaged chunk is lost whole')
    parser.add_argument('--chunk-messages', type=T.int_in(1, 1 << 20, 'messages'), default=CHUNK_MESSAGES,
                        help='MCAP chunk length in messages at most; a damaged chunk loses at most this many')
    parser.add_argument('--max-bag-size', type=T.int_in(1 << 16, None, 'bytes'), help='split to a new file above this size [bytes]')
    parser.add_argument('--max-bag-duration', type=T.float_in('s', 0.0, exclusive=True), help='split to a new file after this long [s]')
    parser.add_argument('--duration', type=T.float_in('s', 0.0, exclusive=True), help='stop after this long [s] (default: until SIGINT/SIGTERM)')
    parser.add_argument('--use-sim-time', action='store_true',
                        help='log time = the latest /clock (simulation time) at receipt, as rosbag2 with use_sim_time; '
                             'the receive time is kept as publish time (a batch run then plays at tunnel pace)')
    parser.add_argument('--meta', nargs='*', default=[], metavar='KEY=VALUE', type=_key_value,
                        help='custom metadata (scenario, parameters, seeds), each KEY=VALUE; project version is added')
    parser.add_argument('--require-complete', action='store_true',
                        help=f'exit {INCOMPLETE} (the bag still finalised) when a stream lost messages: published before '
                             'the recorder matched, or gaps in its publication sequence (default: only report them; '
                             'a recording started on a running graph misses its start by design)')


def run(args) -> int:
    try:
        wanted = TopicFilter(args.topics, args.all, args.regex, args.exclude)
        custom = dict(kv.split('=', 1) for kv in args.meta)
    except (ValueError, re.error) as exc:
        print(f'rig record: {exc}', file=sys.stderr)
        return 2
    custom.setdefault('project_version', _project_version())
    custom.setdefault('recorded_by', 'rig record')
    custom['time_base'] = 'simulation' if args.use_sim_time else 'receive'
    kwargs = dict(compression=args.compression, chunk_size=args.chunk_size, chunk_messages=args.chunk_messages,
                  split_size_bytes=args.max_bag_size, split_duration_s=args.max_bag_duration,
                  custom_data=custom)
    try:
        n, audit = record(args.output, wanted, duration_s=args.duration, writer_kwargs=kwargs,
                          use_sim_time=args.use_sim_time)
    except FileExistsError as exc:
        print(f'rig record: {exc}', file=sys.stderr)
        return 2
    print(f'recorded {n} messages to {args.output}')
    for line in audit.unjudged():
        print(f'rig record: {line}')
    losses = audit.losses()
    for line in losses:
        print(f'rig record: LOST: {line}', file=sys.stderr, flush=True)
    return INCOMPLETE if losses and args.require_complete else 0
