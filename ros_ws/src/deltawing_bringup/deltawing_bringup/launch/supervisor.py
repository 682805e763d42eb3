"""The launcher's ROS side: watches every node's RigStatus and runs the scenario timeline.

Simulation time is the largest sim_time_s any node reports; a timeline action fires once when it
is reached, as a service call whose answer (accepted or refused with a reason) is printed.
Batch mode: the gust generator holds the stream at every timeline time (parameter hold_at_s); once
the actions due there have been answered the supervisor releases it (~/release_hold), so an action
takes effect at the first gust sample at or after its time, not wherever the batch had got to.
"""
import os
import time

import rclpy
import yaml
from rclpy.signals import SignalHandlerOptions
from delta_wing_msgs.msg import RigStatus
from deltawing_contract import qos, topics
from deltawing_contract.interfaces import message_class
from deltawing_contract.status import ACTIVE, State
from deltawing_contract.topics import SOURCE_NODES, STATUS_TOPICS
from std_srvs.srv import Trigger

#: Timeline action -> (service type, service name).
SERVICES = {'set_gust': topics.SET_GUST, 'set_airspeed': topics.SET_AIRSPEED, 'set_scan': topics.SET_SCAN}


GRAPH_CHECK_S = 1.0     # how often the graph is checked for a second run on the same domain
SERVICE_WAIT_S = 10.0   # how long a due action waits for its node's service to appear
CATCH_UP_TOL_S = 0.1    # a consumer within this of the sources' end time has caught up
CONSUMER_LAG_S = 0.05   # the vibrometer's time trails its input by its interpolation stencil
STALL_S = 10.0          # a consumer whose time has not moved for this long (or not started this long
                        # after the stream ended) fails the run


def lagging_consumers(status, sources, watched, moved_at, now):
    """Consumers (vibrometer, dashboard) still running behind the sources' end time: the launcher
    waits for them before it stops the graph, unless their time has not moved for STALL_S."""
    t_end = max(status[n].sim_time_s for n in sources)
    return [n for n in watched if n not in sources and n in status
            and status[n].state in ACTIVE
            and status[n].sim_time_s < t_end - CATCH_UP_TOL_S
            and now - moved_at.get(n, now) < STALL_S]


#: Consumers whose output is the run's product: the vibrometer (its records). One that never starts
#: or stalls fails the run; the others (the dashboard, the twin's monitors, which time themselves by
#: their own inputs and timeouts) are waited for while they lag, never failed for it.
MUST_FINISH = ('vibrometer',)


def unfinished_consumers(status, sources, watched, ever_active, moved_at, ended_at, now):
    """(waiting, failed) once the sources have ended: consumers still to wait for (lagging, or not
    started yet for less than STALL_S since the end), and why each MUST_FINISH consumer that will
    not finish fails the run: one that never left its waiting state (no mode shapes, no status at
    all) or stalled behind the end. Such a run made less than it was asked for: it is not complete."""
    t_end = max(status[n].sim_time_s for n in sources)
    waiting = lagging_consumers(status, sources, watched, moved_at, now)
    failed = []
    for n in watched:
        if n in sources or n in waiting or n not in MUST_FINISH:
            continue
        st = status.get(n)
        if st is None or n not in ever_active:
            if now - ended_at < STALL_S:
                waiting.append(n)
            else:
                said = f"its status: '{st.reason}'" if st is not None else 'no status from it'
                failed.append(f'{n} never started ({said}) by {STALL_S:g} s after the stream ended')
        elif st.state in ACTIVE and st.sim_time_s < t_end - CATCH_UP_TOL_S:
            failed.append(f'{n} stalled at t = {st.sim_time_s:.3f} s of {t_end:.3f} s for {STALL_S:g} s '
                          f"(its status: '{st.reason}')")
    return waiting, failed


def _say(msg):
    print(f'[launch] {msg}', flush=True)


class Supervisor:
    def __init__(self, scenario, holds=()):
        rclpy.init(signal_handler_options=SignalHandlerOptions.NO)  # the launcher handles signals
        self.node = rclpy.create_node('rig_launcher')
        self.scenario = scenario
        self.status = {}
        self.ever_active = set()
        self.pending = list(scenario.timeline)
        self.stop_requested = False
        self.moved_at = {}          # node -> wall time its sim_time_s last changed
        self.said_waiting = False
        self.ended_at = None        # wall time the sources were first seen ended
        self.calls = []
        status_qos = qos.subscription(topics.status_topic('rig_launcher'), depth=5)
        self.watched = [n.name for n in scenario.nodes if n.name in STATUS_TOPICS]
        # the sources end the stream; consumers (the vibrometer) just stop receiving
        self.sources = [n for n in self.watched if n in SOURCE_NODES]
        for name in self.watched:
            self.node.create_subscription(RigStatus, STATUS_TOPICS[name],
                                          lambda m, n=name: self._on_status(n, m), status_qos)
        self.clients = {a: self.node.create_client(message_class(t), s) for a, (t, s) in SERVICES.items()}
        self.holds = list(holds)
        self.release = self.node.create_client(Trigger, topics.RELEASE_HOLD[1])
        self.releasing = None   # (hold time, future) of a release call in flight
        self.waiting_since = None
        self.failed = False          # the scenario ended without completing (a divergence)
        self.checked_graph_at = time.monotonic()
        self.twice = []              # node names seen twice on the domain at the last graph check

    def _on_status(self, name, msg):
        old = self.status.get(name)
        if old is None or old.sim_time_s != msg.sim_time_s:
            self.moved_at[name] = time.monotonic()
        self.status[name] = msg
        if msg.state != State.IDLE or msg.sim_time_s > 0:  # it has run (maybe already done)
            self.ever_active.add(name)
        if old is None or old.state != msg.state:
            _say(f'{name}: state {msg.state} ({msg.reason})')

    @property
    def sim_time_s(self):
        return max((m.sim_time_s for m in self.status.values()), default=0.0)

    def spin_once(self, timeout):
        rclpy.spin_once(self.node, timeout_sec=timeout)
        while self.pending and self.pending[0].at_s <= self._time_for(self.pending[0]):
            action = self.pending[0]
            if action.action != 'stop' and not self.clients[action.action].service_is_ready():
                self.waiting_since = self.waiting_since or time.monotonic()
                if time.monotonic() - self.waiting_since < SERVICE_WAIT_S:
                    break     # the node is still starting: try again on the next spin
            self.waiting_since = None
            self._fire(self.pending.pop(0))
        for action, future in list(self.calls):
            if future.done():
                self.calls.remove((action, future))
                r = future.result()
                _say(f'{action}: {"accepted" if r.accepted else "REFUSED"}: {r.reason}')
        self._release_hold()

    def _time_for(self, action):
        """The time an action is judged by: a scan change by the vibrometer's own time (it runs
        behind the stream; within its filter lag of the hold), everything else by the stream's."""
        if action.action == 'set_scan' and 'vibrometer' in self.status:
            return self.status['vibrometer'].sim_time_s + CONSUMER_LAG_S
        return self.sim_time_s

    def _release_hold(self):
        """Release the stream's hold once every action due at it has been answered."""
        if self.releasing is not None:
            t_hold, future = self.releasing
            if not future.done():
                return
            self.releasing = None
            if not future.result().success:   # not holding yet: ask again
                self.holds.insert(0, t_hold)
                return
            _say(f'gust generator: {future.result().message}')
        if not self.holds or self.calls or self.stop_requested or self.holds[0] > self.sim_time_s + 1e-9:
            return
        if any(a.at_s <= self.holds[0] for a in self.pending):
            return
        if not self.release.service_is_ready():
            return   # the generator is starting or gone; the launcher watches the processes
        self.releasing = (self.holds.pop(0), self.release.call_async(Trigger.Request()))

    def _fire(self, action):
        _say(f't = {self.sim_time_s:.3f} s: {action.action} {action.args or ""}')
        if action.action == 'stop':
            self.stop_requested = True
            return
        req = message_class(SERVICES[action.action][0]).Request()
        if action.action == 'set_gust':
            req.config_yaml = yaml.safe_dump(action.args['config'], default_flow_style=True)
        elif action.action == 'set_airspeed':
            req.airspeed_mps = float(action.args['airspeed_mps'])
        else:
            scan = action.args['scan']
            req.pattern = scan.get('pattern', 'points')
            req.x_m, req.y_m = [float(v) for v in scan.get('x_m', [])], [float(v) for v in scan.get('y_m', [])]
            req.grid_nx, req.grid_ny = int(scan.get('grid_nx', 0)), int(scan.get('grid_ny', 0))
            req.dwell_samples = int(scan.get('dwell_samples', 600))
        client = self.clients[action.action]
        if not client.service_is_ready():
            _say(f'{action.action}: service {SERVICES[action.action][1]} not available; skipped')
            return
        self.calls.append((action.action, client.call_async(req)))

    def stream_ended(self) -> set:
        """Nodes whose last status is IDLE 'stream ended...' (their stream is out and acknowledged)."""
        return {n for n, st in self.status.items() if st.state == State.IDLE and st.reason.startswith('stream ended')}

    def problem(self):
        """Why the run cannot go on ('' if it can): a node reports FAULT, or another run shares the domain."""
        faulted = [n for n in self.watched if n in self.status and self.status[n].state == State.FAULT]
        if faulted:
            return f'{faulted[0]} reports FAULT: {self.status[faulted[0]].reason}'
        now = time.monotonic()
        if now - self.checked_graph_at >= GRAPH_CHECK_S:
            self.checked_graph_at = now
            names = [n for n, _ in self.node.get_node_names_and_namespaces()]
            twice = sorted({n for n in names if names.count(n) > 1 and n in self.watched})
            seen_before, self.twice = self.twice, twice
            if twice and twice == seen_before:   # twice in a row: not a node of ours starting or dying
                return (f'another run shares ROS_DOMAIN_ID {os.environ.get("ROS_DOMAIN_ID")}: two nodes named '
                        f'{", ".join(twice)}; the topics would mix, so this run stops')
        return ''

    def finished(self, stop_when):
        """A reason string when the scenario is over, else None (self.failed: it did not complete)."""
        if self.stop_requested:
            return 'timeline stop'
        diverged = [n for n in self.sources if n in self.status and self.status[n].state == State.DIVERGED]
        if diverged:   # the plant stopped the run (the generator then waits on back-pressure for ever)
            self.failed = True
            return f'{diverged[0]} diverged: {self.status[diverged[0]].reason}'
        if stop_when == 'end_of_stream' and self.sources and all(
                n in self.ever_active and self.status[n].state not in ACTIVE for n in self.sources):
            now = time.monotonic()
            self.ended_at = self.ended_at or now   # reset below when a source runs again
            waiting, failed = unfinished_consumers(self.status, self.sources, self.watched, self.ever_active,
                                                   self.moved_at, self.ended_at, now)
            if failed:
                self.failed = True
                return '; '.join(failed)
            if waiting:   # a batch run ends long before a loaded consumer has processed it all
                if not self.said_waiting:
                    self.said_waiting = True
                    _say(f'stream ended; waiting for {", ".join(waiting)} to process it')
                return None
            return 'every node finished its stream'
        self.ended_at = None
        return None

    def close(self):
        self.node.destroy_node()
        rclpy.try_shutdown()
