"""`./rig replay BAG`: publish a recorded bag on the rig's topics, like `ros2 bag play`.

The bag's serialized messages are published as they are (rclpy's publish(bytes), no decoding), on
publishers with each topic's recorded QoS, at the recorded inter-message timing divided by
--rate (bag/playlist.py: timing, QoS, transient-local catch-up at a start offset). Services
~/pause, ~/resume, ~/toggle_paused (std_srvs/Trigger) as in rosbag2's player; --clock publishes
the bag time on /clock (rosgraph_msgs/Clock). Status on ~/status (RigStatus: idle while waiting
for subscribers, running while playing, idle 'end of bag' at the end), so the launcher can run it
as the source of a plant-less scenario (scenarios/plantless_replay.yaml).

Also a node for the launcher: `python -m deltawing_bringup.replay --ros-args -p bag:=...`, with
the parameters of deltawing_contract/parameters.py (NODES['replay']); the node itself is
replay_node.py (rclpy is imported only after the bag has been read).
"""
from __future__ import annotations

import signal
import sys

from .bag.contents import load
from .bag.playlist import OffsetError, schedule
from .bag.reader import BagError, exit_status


def time_base(contents) -> str:
    """What the bag's log times are (recorder --use-sim-time: simulation time of a batch run)."""
    base = contents.custom_data.get('time_base', 'receive')
    if base == 'simulation':
        return 'log times are simulation time (a batch run recorded on /clock): played at tunnel pace'
    return 'log times are receive (wall-clock) times: played at the pace the run was recorded'


def spin(overrides: dict, contents=None) -> int:
    """Run the replay node until the end of the bag (or SIGINT/SIGTERM); exit status.

    overrides: parameter values (deltawing_contract NODES['replay']) on top of --ros-args."""
    import rclpy
    from deltawing_contract.parameters import ParameterError
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.signals import SignalHandlerOptions

    from .replay_node import ReplayNode

    stop = {'flag': False}

    def _stop(signum, frame):
        stop['flag'] = True

    rclpy.init(args=sys.argv, signal_handler_options=SignalHandlerOptions.NO)
    signal.signal(signal.SIGINT, _stop)
    signal.signal(signal.SIGTERM, _stop)
    node = None
    try:
        try:
            node = ReplayNode(overrides, contents)
        except (BagError, ParameterError, ValueError) as exc:
            print(f'rig replay: {exc}', file=sys.stderr, flush=True)
            return 2 if isinstance(exc, (ParameterError, OffsetError)) else exit_status(exc)
        for p in node.contents.problems:
            node.get_logger().warning(p)
        executor = SingleThreadedExecutor()
        executor.add_node(node)
        node.get_logger().info(f'replaying {len(node.items)} messages on {len(node.pubs)} topics from '
                               f'{node.contents.path} at rate {node.rate:g}; {time_base(node.contents)}')
        while not stop['flag']:
            wait = node.step()
            if wait is None and node.opts['exit_at_end']:
                break
            executor.spin_once(timeout_sec=0.05 if wait is None else min(max(wait, 0.0), 0.05))
        for _ in range(5):
            executor.spin_once(timeout_sec=0.01)
        node.get_logger().info(f'published {node.published} messages')
        return 0
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()


def add_arguments(parser):
    from deltawing_contract import cli_types as T
    parser.add_argument('bag', type=T.existing_path, help='bag directory (or one .mcap file)')
    parser.add_argument('--rate', '-r', type=T.float_in('x real time', 0.0, exclusive=True, maximum=1000.0),
                        default=1.0, help='playback speed in times real time (x): 2 plays twice as fast as '
                                          'recorded, 0.5 at half speed; in (0, 1000]')
    parser.add_argument('--topics', nargs='+', default=[], help='replay only these topics (default: all)')
    parser.add_argument('--loop', '-l', action='store_true', help='start again at the end')
    parser.add_argument('--start-offset', type=T.float_in('s', 0.0), default=0.0, metavar='S',
                        help='start S seconds into the bag [s], within its length (latched topics still delivered)')
    parser.add_argument('--clock', action='store_true', help='publish the bag time on /clock')
    parser.add_argument('--clock-rate', type=T.hertz, default=40.0, help='/clock rate [Hz]')
    parser.add_argument('--wait-for-subscribers', type=T.non_negative_int, default=0, metavar='N',
                        help='start when N subscribers listen on --gate-topic (0: start at once)')
    parser.add_argument('--gate-topic', default='/wing_state', metavar='TOPIC',
                        help='the topic whose subscribers --wait-for-subscribers counts (default: /wing_state)')


def run(args) -> int:
    """Every check before the first line is printed: a refused option is one line, exit 2."""
    from deltawing_contract.parameters import ParameterError, check
    opts = dict(bag=args.bag, rate=float(args.rate), loop=args.loop, start_offset_s=float(args.start_offset),
                clock=args.clock, clock_rate_hz=float(args.clock_rate), start_after_subscribers=args.wait_for_subscribers,
                gate_topic=args.gate_topic, exit_at_end=True)
    if args.topics:
        opts['topics'] = list(args.topics)
    try:
        check('replay', opts)
    except ParameterError as exc:
        print(f'rig replay: {exc}', file=sys.stderr)
        return 2
    try:
        contents = load(args.bag, args.topics or None)
    except BagError as exc:
        print(f'rig replay: {exc}', file=sys.stderr)
        return exit_status(exc)   # 2: not a bag at all; 1: a bag with nothing to play
    try:
        schedule(contents, args.start_offset)
    except OffsetError as exc:
        print(f'rig replay: --start-offset {args.start_offset:g} s: {exc}', file=sys.stderr)
        return 2
    missing = sorted(set(args.topics) - set(contents.topics))
    if missing:
        print(f'rig replay: not in {args.bag}: {", ".join(missing)}', file=sys.stderr)
    for p in contents.problems:
        print(f'rig replay: warning: {p}', file=sys.stderr)
    print(f'rig replay: {time_base(contents)}', file=sys.stderr)
    return spin(opts, contents)


def main():
    """Entry point of the launcher's `replay` node (parameters from --ros-args)."""
    from deltawing_contract.lifetime import die_with_parent
    die_with_parent()
    sys.exit(spin({}))


if __name__ == '__main__':
    main()
