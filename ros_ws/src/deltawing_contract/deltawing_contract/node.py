"""The ROS side every rig node shares: its parameters declared from parameters.py, and main()."""
import faulthandler
import signal
import sys

import rclpy
import rclpy.executors
from rcl_interfaces.msg import ParameterDescriptor

from .lifetime import die_with_parent
from .parameters import ParameterError, check, table
from .status import State


def declare_parameters(node, name: str = None) -> dict:
    """Declare the node's parameters (parameters.NODES[name]) and return their checked values.

    Declared with dynamic typing, so a float parameter given as an integer is taken; the value is
    then converted and range-checked here, and a parameter given to the node that it does not
    declare (a misspelt name in a params file) is refused: ParameterError names the key."""
    name = name or node.get_name()
    specs = table(name)
    values = {}
    for p in specs.values():
        descriptor = ParameterDescriptor(description=p.describe(), dynamic_typing=True)
        values[p.name] = node.declare_parameter(p.name, p.default, descriptor).value
    given = set(getattr(node, '_parameter_overrides', {}) or {})
    unknown = sorted(given - set(specs) - {'use_sim_time', 'start_type_description_service'})
    values.update({k: None for k in unknown})
    return check(name, values)


def stream_readers(node, topic_names) -> list:
    """(topic, names of the nodes subscribed to it) for each of these streams: what a start gate
    with named readers checks (gate.StartGate.readers). The graph's view: a name listed is a
    subscription discovered, not yet proof of a match (the gate's count is)."""
    return [(t, frozenset(i.node_name for i in node.get_subscriptions_info_by_topic(t))) for t in topic_names]


def gate_shut(node, gate, pub, status) -> str:
    """A source's start gate on one stream publisher: why it is shut now ('' = open). While shut
    past its timeout (gate.StartGate.overdue: a reader named or on another topic is not coming)
    the node's status goes FAULT with that reason (once), so the launcher ends the run."""
    count, topic = pub.get_subscription_count(), pub.topic_name

    def named():
        return stream_readers(node, [topic])
    if gate.is_open(count, (), named):
        return ''
    why = gate.waiting_reason(count, topic, (), named)
    if gate.overdue() and status.state != State.FAULT:
        status.set(State.FAULT, f'nothing sent for {gate.timeout_s:g} s: start gate {why}')
    return why


def run_node(node_class, args=None, prog=None) -> int:
    """main() of a rig node: init, spin until Ctrl-C/SIGTERM/shutdown, clean up; the exit code.

    A node that cannot start with its parameters or configuration (ValueError, ParameterError,
    OSError) prints one line and exits 2, without a traceback: the launcher shows that line."""
    die_with_parent()
    # a node that hangs can be asked where: SIGUSR1 dumps every thread's stack to stderr (its log);
    # the launcher does so before it kills a node that does not stop
    faulthandler.register(signal.SIGUSR1, all_threads=True)
    rclpy.init(args=args)
    node = None
    try:
        node = node_class()
        rclpy.spin(node)
    except (KeyboardInterrupt, rclpy.executors.ExternalShutdownException):
        pass
    except (ParameterError, ValueError, OSError) as exc:
        if node is None:
            print(f'{prog or getattr(node_class, "NODE_NAME", node_class.__name__)}: cannot start: {exc}',
                  file=sys.stderr, flush=True)
            return 2
        raise
    except RuntimeError:
        # SIGINT shut the context down between the wait and the take: rclpy then raises "Unable to
        # convert call argument" from take_message (seen on stop); a shutdown, not a failure
        if rclpy.ok():
            raise
    finally:
        _bounded_teardown(node)
    return 0


#: The node's teardown (destroy_node, rclpy shutdown) may take this long [s]; seen in full test runs:
#: a node whose stream had ended hung in rclpy's destroy_node (Node.destroy_when_not_in_use) for
#: more than the launcher's 10 s grace while its peers stopped at the same moment. Everything it
#: published was out and acknowledged by then, so it says where it hung and exits.
TEARDOWN_S = 5.0


def _bounded_teardown(node) -> None:
    import os
    import threading

    def overdue():
        print(f'teardown took more than {TEARDOWN_S:g} s (rclpy/DDS): exiting without it; where it hung:',
              file=sys.stderr, flush=True)
        faulthandler.dump_traceback(file=sys.stderr, all_threads=True)
        sys.stdout.flush()
        try:   # what ROS's C logging still holds in stdio buffers must reach the log: os._exit skips it
            import ctypes
            ctypes.CDLL(None).fflush(None)
        except (OSError, AttributeError):
            pass
        os._exit(0)
    watchdog = threading.Timer(TEARDOWN_S, overdue)
    watchdog.daemon = True
    watchdog.start()
    try:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    finally:
        watchdog.cancel()


def main_of(node_class):
    """A console-script main() for node_class."""
    def main(args=None):
        sys.exit(run_node(node_class, args))
    return main
