"""`./rig publish-test`: publish every rig message type with sequence numbers, at a set rate.

For checking a recorder, a dashboard or a network without the rig: topics /test/<Type>, reliable,
each message a populated instance whose `sequence` counts up from 0 per topic. Stops after
--count messages per topic (or on SIGINT/SIGTERM).
"""
import signal
import sys
import time

import rclpy
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rclpy.signals import SignalHandlerOptions

TYPES = ['GustChunk', 'WingStateChunk', 'ModeShapes', 'VibrometerRecord', 'ScanPointResult',
         'RigStatus', 'PlantProgress']


def sample(cls, index, payload):
    """A message of cls for step index: sequence = index, arrays of `payload` float64 values."""
    msg = cls()
    fields = msg.get_fields_and_field_types()
    for name, kind in fields.items():
        if kind == 'sequence<double>':
            setattr(msg, name, [float(index + k) for k in range(payload)])
    if 'sequence' in fields:
        msg.sequence = index
    if 'last_sequence' in fields:
        msg.last_sequence = index
    if 'last_gust_sequence' in fields:
        msg.last_gust_sequence = index
    now = time.time_ns()
    msg.header.stamp.sec, msg.header.stamp.nanosec = now // 10**9, now % 10**9
    return msg


def _types(text):
    """A message type of TYPES (a typo refused before anything starts)."""
    from deltawing_contract.cli_types import OptionError
    if text not in TYPES:
        raise OptionError(f'{text!r} is not a rig message type (known: {", ".join(TYPES)})')
    return text


def add_arguments(parser):
    from deltawing_contract import cli_types as T
    parser.add_argument('--rate', type=T.float_in('Hz', 0.0, exclusive=True, maximum=10000.0), default=50.0,
                        help='messages per second per topic [Hz], > 0, at most 10000')
    parser.add_argument('--count', type=T.positive_int, default=100, help='messages per topic, >= 1')
    parser.add_argument('--payload', type=T.int_in(0, 1 << 20, 'values'), default=64,
                        help='float64 values per array field, 0..1048576')
    parser.add_argument('--types', nargs='+', type=_types, default=TYPES, metavar='TYPE',
                        help=f'message types to publish, of: {" ".join(TYPES)} (default: all)')
    parser.add_argument('--wait-subscribers', type=T.float_in('s', 0.0), default=5.0,
                        help='wait up to this long [s] (>= 0) for a subscriber on every topic first')


def run(args) -> int:
    import delta_wing_msgs.msg as m
    stop = {'flag': False}
    rclpy.init(signal_handler_options=SignalHandlerOptions.NO)
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, lambda *_: stop.update(flag=True))
    node = rclpy.create_node('test_publisher')
    qos = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)
    pubs = {t: node.create_publisher(getattr(m, t), f'/test/{t}', qos) for t in args.types}
    end = time.monotonic() + args.wait_subscribers
    while time.monotonic() < end and not all(p.get_subscription_count() for p in pubs.values()):
        rclpy.spin_once(node, timeout_sec=0.05)
    period = 1.0 / args.rate
    t0 = time.monotonic()
    sent = 0
    for i in range(args.count):
        if stop['flag']:
            break
        for t, p in pubs.items():
            p.publish(sample(getattr(m, t), i, args.payload))
            sent += 1
        delay = t0 + (i + 1) * period - time.monotonic()
        if delay > 0:
            time.sleep(delay)
    time.sleep(0.5)  # let reliable delivery finish before the publishers go away
    print(f'published {sent} messages on {len(pubs)} topics', file=sys.stderr)
    node.destroy_node()
    rclpy.try_shutdown()
    return 0
