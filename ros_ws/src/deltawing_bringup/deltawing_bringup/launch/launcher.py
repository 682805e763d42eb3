"""`./rig launch SCENARIO.yaml [--live] [--record BAG]`: run the rig's nodes as processes.

Before anything starts, the whole scenario is checked (launch/validate.py: every node's module
can be found, every parameter against the contract's tables (the file's own values too, under a
--set), every config file, channel map and bag a parameter names, the shared airspeed, the
timeline, the --record, --dashboard FILE.rrd and --log-dir paths, probed writable) and refused with
file, line and key (or the --set / option given): exit 2, nothing started.
Every node is its own process (`python -m MODULE --ros-args --params-file ...`) in its own process
group, on ROS_DOMAIN_ID (--domain-id, else $ROS_DOMAIN_ID, else a free private one) with
localhost-only discovery; a domain other participants already use is refused (an asked-for one)
or left for another free one (a picked one), and a second run that joins during the run ends it.
The launcher watches every node and the recorder: one that exits, or reports FAULT, ends the run
within seconds with its reason and the tail of its log. Every child dies with the launcher,
whatever kills it (parent-death signal, deltawing_contract/lifetime.py). The run ends at the
scenario's end (every source idle, a timeline stop, or duration_s), on Ctrl-C, SIGTERM or SIGHUP.
Shutdown is SIGINT to every node (SIGKILL after a grace period), the recorder last so it keeps
every message. Exit status: 0 when the run completed and every process stopped cleanly, 1 when
it did not (a node or the recorder failed, a fault, a divergence), 2 for a refused scenario.
The timeline runs in simulation time, read from the nodes' RigStatus reports.
--dashboard [serve|spawn|FILE.rrd] adds the Rerun bridge (rerun_bridge node, started first and
counted by the start gates so it misses nothing; the run drains before stopping it).
"""
from __future__ import annotations

import os
import signal
import subprocess
import sys
import tempfile
import time

import yaml

from deltawing_contract import topics
from deltawing_contract.lifetime import ENV as LAUNCHER_PID_ENV

from ..bag.audit import INCOMPLETE
from ..ros_env import pick_domain_id, private_env, requested_domain_id
from .scenario import Scenario, ScenarioError

GRACE_S = 10.0
DRAIN_S = 2.0   # before stopping the nodes, let the recorder take what is still in flight
CLEAN_EXITS = (0, -signal.SIGINT, -signal.SIGTERM)
# Nodes with a `pacing` parameter: the gust generator paces the graph (the others follow it).
PACED_MODULES = ('gust_generator.node',)


def say(msg):
    print(f'[launch] {msg}', flush=True)


def start_gate(spec, nodes, record: bool, holds=()) -> dict | None:
    """The start-gate parameters the launcher gives a source node: nothing goes out before its
    readers in this scenario listen (counted, by module: a node's scenario name is free), and, when
    recording, before the recorder reads each of its streams (by name: a count can be met by other
    readers first). None: the node has no gate."""
    def has(module):
        return int(any(n.module == module for n in nodes))

    def wing_readers(ns):   # the vibrometers reading a plant's wing state (its namespace's)
        return sum(1 for n in nodes if n.module == 'vibrometer.node'
                   and (n.parameters.get('namespace') or '').rstrip('/') == ns)
    rec, bridge = int(record), has('deltawing_bringup.rerun_bridge')   # the dashboard reads /gust, /wing_state
    named = {'wait_for_readers': [topics.RECORDER_NODE]} if record else {}
    if spec.module == 'gust_generator.node':
        # /gust's readers: every plant (the twin's follower too), the flutter monitor, recorder, dashboard
        plants = sum(1 for n in nodes if n.module == 'delta_wing_sim.node')
        gate = {'start_after_subscribers': plants + has('deltawing_bringup.flutter_monitor_node') + rec + bridge,
                'start_delay_s': 1.5 if record else 0.0, **named}
        if holds:   # batch: the stream waits at each timeline time (supervisor.py)
            gate['hold_at_s'] = list(holds)
        return gate
    if spec.module == 'deltawing_bringup.replay':
        # a replayed bag in place of the plant: play when the vibrometer and recorder listen
        return {'start_after_subscribers': wing_readers('') + rec + bridge,
                'start_delay_s': 1.5 if record else 0.0, 'readers_per_topic': rec, **named}
    if spec.module == 'deltawing_bringup.ingest_node':
        # tunnel data out only when the recorder (and dashboard) listen on /gust
        return {'start_after_subscribers': rec + bridge, 'start_delay_s': 1.0 if record else 0.0,
                'readers_per_topic': rec, **named}
    if spec.module == 'deltawing_bringup.daq_sim':
        # the emulated DAQ sends when the ingest is up (and the recorder has matched its topics)
        ingest = has('deltawing_bringup.ingest_node')
        return {'start_after_subscribers': int(ingest or record),
                'start_delay_s': 1.5 if record else 0.5, 'gate_node': 'ingest' if ingest else ''}
    if spec.module == 'delta_wing_sim.node':
        # step only when the vibrometer and the recorder listen on /wing_state (or the namespace's)
        ns = (spec.parameters.get('namespace') or '').rstrip('/')
        return {'start_after_subscribers': wing_readers(ns) + rec + bridge, **named}
    if spec.module == 'deltawing_bringup.twin_residuals_node':
        # the residuals wait for the recorder (their only reader the launcher knows of)
        return named or None
    if spec.module == 'vibrometer.node' and spec.parameters.get('follow_records'):
        # the model vibrometer's predicted records wait for the recorder and the twin residuals
        return {'records_after_subscribers': rec + has('deltawing_bringup.twin_residuals_node'), **named}
    if spec.module == 'vibrometer.node':
        # the records wait for their readers: recorder, dashboard, twin nodes, model vibrometers
        followers = sum(1 for n in nodes if n.module == 'vibrometer.node' and n.parameters.get('follow_records'))
        twin = has('deltawing_bringup.twin_residuals_node') + has('deltawing_bringup.flutter_monitor_node')
        return {'records_after_subscribers': rec + bridge + twin + followers, **named}
    return None


class NodeProcess:
    def __init__(self, spec, env, workdir, live, gate=None):
        self.spec = spec
        params = dict(spec.parameters)
        for key, value in (gate or {}).items():
            params.setdefault(key, value)
        if live and spec.module in PACED_MODULES:
            params['pacing'] = 'live'
        self.params_file = os.path.join(workdir, f'{spec.name}.params.yaml')
        with open(self.params_file, 'w') as f:
            yaml.safe_dump({'/**': {'ros__parameters': params}}, f)
        self.log_path = os.path.join(workdir, f'{spec.name}.log')
        self.log = open(self.log_path, 'w')
        self.proc = subprocess.Popen(
            [sys.executable, '-m', spec.module, '--ros-args', '--params-file', self.params_file],
            env=env, stdout=self.log, stderr=subprocess.STDOUT, start_new_session=True)
        self.reported = False

    def poll(self):
        return self.proc.poll()

    def tail(self, n=15):
        self.log.flush()
        with open(self.log_path) as f:
            return ''.join(f.readlines()[-n:])

    def interrupt(self):
        if self.proc.poll() is None:
            os.killpg(self.proc.pid, signal.SIGINT)

    def wait_or_kill(self, timeout):
        try:
            return self.proc.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            try:   # where it hangs: every node dumps its threads' stacks to its log on SIGUSR1 (run_node)
                os.killpg(self.proc.pid, signal.SIGUSR1)
                self.proc.wait(timeout=1.0)
            except (subprocess.TimeoutExpired, ProcessLookupError):
                pass
            if self.proc.poll() is None:
                os.killpg(self.proc.pid, signal.SIGKILL)
            return self.proc.wait()



class Launcher:
    def __init__(self, scenario: Scenario, live=False, record=None, domain_id=None, workdir=None,
                 domain_fixed=None):
        self.scenario = scenario
        self.live = live or scenario.pacing == 'live'
        # a batch run with the plant (the /clock source) is recorded in simulation time: its bag lasts
        # what it simulated and plays at tunnel pace; live runs (and a batch run without /clock) in wall time
        self.sim_time_log = not self.live and any(n.module == 'delta_wing_sim.node' for n in scenario.nodes)
        # batch mode runs far ahead of any service call: the gust stream holds at every timeline time
        # with a gust generator, so each action lands at its exact sample (live: as the clock allows)
        has_generator = any(n.module == 'gust_generator.node' for n in scenario.nodes)
        self.holds = [] if self.live or not has_generator else sorted({float(a.at_s) for a in scenario.timeline})
        self.record = record
        self.domain_fixed = domain_id is not None if domain_fixed is None else domain_fixed
        self.env = private_env(domain_id)
        self.env[LAUNCHER_PID_ENV] = str(os.getpid())
        self.workdir = workdir   # made in start(): a refused launch leaves nothing behind
        self.nodes = []
        self.recorder = None
        self.failed = []
        self._stop = False
        self.signal_name = None
        self.domain_lock = None   # held for the whole run (claim_domain)

    def claim_domain(self, tries=10):
        """Make sure no other run or participant is on the run's domain (ScenarioError if asked-for
        and taken): this host's domain lock first (cannot miss a run that has just started), then
        DDS discovery (other hosts' or non-rig participants)."""
        from ..domain_probe import nodes_on_domain
        from ..ros_env import DomainLock
        for _ in range(tries):
            domain = int(self.env['ROS_DOMAIN_ID'])
            lock = DomainLock(domain)
            holder = lock.acquire()
            # a held lock: its run's nodes are there, wait long enough to name them
            others = nodes_on_domain(domain, **({'wait_s': 5.0} if holder else {}))
            if not holder and not others:
                self.domain_lock = lock
                return domain
            lock.release()
            listed = ", ".join(others[:6]) + (" ..." if len(others) > 6 else "")
            who = ' and '.join(x for x in (f'another rig run ({holder})' if holder else '',
                                           f'{len(others)} other node(s) ({listed})' if others else '') if x)
            if self.domain_fixed:
                raise ScenarioError(f'ROS_DOMAIN_ID {domain} is in use by {who}; '
                                    'two runs on one domain would mix their topics: give another --domain-id')
            new = pick_domain_id()
            say(f'ROS_DOMAIN_ID {domain} is in use ({who}); moving to {new}')
            self.env['ROS_DOMAIN_ID'] = str(new)
        raise ScenarioError(f'no free ROS domain found in {tries} tries; give one with --domain-id')

    # --- processes -----------------------------------------------------------------------------
    def _start_recorder(self):
        meta = [f'scenario={self.scenario.name}', f'scenario_file={os.path.abspath(self.scenario.path)}',
                f'pacing={"live" if self.live else "batch"}', f'ros_domain_id={self.env["ROS_DOMAIN_ID"]}']
        for n in self.scenario.nodes:
            meta.append(f'parameters.{n.name}={yaml.safe_dump(n.parameters, default_flow_style=True).strip()}')
        os.makedirs(os.path.dirname(os.path.abspath(self.record)), exist_ok=True)
        self.recorder_log = os.path.join(self.workdir, 'recorder.log')
        log = open(self.recorder_log, 'w')
        self.recorder = subprocess.Popen(
            [sys.executable, '-m', 'deltawing_bringup.cli', 'record', '--all', '--require-complete', '-o', self.record,
             *(['--use-sim-time'] if self.sim_time_log else []), '--meta', *meta], env=self.env, stdout=log, stderr=subprocess.STDOUT, start_new_session=True)
        first = os.path.join(self.record, f'{os.path.basename(os.path.normpath(self.record))}_0.mcap')
        end = time.monotonic() + 30
        while not os.path.exists(first):
            if self.recorder.poll() is not None or time.monotonic() > end:
                raise RuntimeError(f'recorder did not start; see {log.name}')
            time.sleep(0.05)
        say(f'recording to {self.record} (recorder pid {self.recorder.pid})')

    def start(self):
        self.workdir = self.workdir or tempfile.mkdtemp(prefix=f'rig-launch-{self.scenario.name}-')
        say(f'scenario {self.scenario.name}: ROS_DOMAIN_ID={self.env["ROS_DOMAIN_ID"]}, '
            f'{"live" if self.live else "batch"} pacing, logs in {self.workdir}')
        if self.record:
            self._start_recorder()
        for spec in self.scenario.nodes:
            gate = start_gate(spec, self.scenario.nodes, bool(self.record), self.holds)
            self.nodes.append(NodeProcess(spec, self.env, self.workdir, self.live, gate))
            say(f'started {spec.name} (pid {self.nodes[-1].proc.pid})')
            if spec.name == 'rerun_bridge' and spec.parameters.get('serve'):
                self._relay_dashboard_url(self.nodes[-1])

    def _relay_dashboard_url(self, bridge, timeout=20.0):
        """Print the URL the bridge really serves (it may have moved to a free port): its own lines."""
        end = time.monotonic() + timeout
        while time.monotonic() < end and bridge.poll() is None:
            lines = [ln.strip() for ln in bridge.tail(40).splitlines() if ln.startswith('[rerun_bridge]')]
            web = [ln for ln in lines if ln.startswith('[rerun_bridge] web:')]
            if web:
                for ln in lines:
                    if 'taken' in ln or ln in web:
                        say(f'dashboard{ln[len("[rerun_bridge]"):]}')
                return
            time.sleep(0.1)
        say(f'dashboard: the bridge has not said its URL yet; see {bridge.log_path}')

    def check_processes(self):
        """Nodes and recorder that exited: each is a failure while the run goes on; the reason, or ''."""
        reason = ''
        for n in self.nodes:
            code = n.poll()
            if code is not None and not n.reported:
                n.reported = True
                if self._stop and code in CLEAN_EXITS:
                    continue
                self.failed.append(n.spec.name)
                last = _last_line(n.tail())
                say(f'FAILED: {n.spec.name} exited with code {code}{": " + last if last else ""}. '
                    f'Last lines of {n.log_path}:\n{n.tail()}')
                reason = reason or f'{n.spec.name} exited with code {code}{": " + last if last else ""}'
        if self.recorder is not None and not self._stop and self.recorder.poll() is not None \
                and 'recorder' not in self.failed:
            self.failed.append('recorder')
            reason = reason or f'the recorder exited with code {self.recorder.returncode} (see {self.recorder_log})'
            say(f'FAILED: {reason}; what it wrote so far is in {self.record}')
        return reason

    def shutdown(self, finished=()):
        """Stop every process. finished: nodes whose last status said their stream had ended (all
        they made was out and acknowledged): one that then does not exit within GRACE_S is killed
        and named, with where it hung, but the run it completed is not failed for it."""
        self._stop = True
        if self.recorder is not None or any(n.spec.name == 'rerun_bridge' for n in self.nodes):
            time.sleep(DRAIN_S)  # a reliable writer's unacknowledged samples die with its process
        for n in reversed(self.nodes):
            n.interrupt()
        for n in reversed(self.nodes):
            code = n.wait_or_kill(GRACE_S)
            n.reported = n.reported or code not in CLEAN_EXITS   # said here, once (not again by check_processes)
            if code not in CLEAN_EXITS and n.spec.name in finished:
                say(f'warning: {n.spec.name} had ended its stream but did not exit within {GRACE_S:g} s of the '
                    f'stop (code {code}): killed; nothing it made is lost. Where it hung, from {n.log_path}:\n'
                    f'{n.tail(25)}')
            elif code not in CLEAN_EXITS and n.spec.name not in self.failed:
                self.failed.append(n.spec.name)
                say(f'FAILED: {n.spec.name} did not stop cleanly (code {code}); log {n.log_path}')
        self.check_processes()
        if self.recorder is not None:
            if self.recorder.poll() is None:
                os.killpg(self.recorder.pid, signal.SIGINT)
            try:
                code = self.recorder.wait(timeout=60)
            except subprocess.TimeoutExpired:
                os.killpg(self.recorder.pid, signal.SIGKILL)
                code = self.recorder.wait()
            if code == INCOMPLETE:   # finalised, but a stream lost messages: the run made less than its bag says
                self.failed.append('recording incomplete')
                with open(self.recorder_log) as f:
                    lost = [ln.strip().removeprefix('rig record: LOST: ') for ln in f if 'LOST: ' in ln]
                say(f'FAILED: bag finalised but incomplete: {self.record}: ' + '; '.join(lost))
            elif code not in CLEAN_EXITS:
                if 'recorder' not in self.failed:
                    self.failed.append('recorder')
                    say(f'FAILED: recorder exited with code {code}')
                say(f'the bag may be torn: `rig bag info {self.record}` names the damage, '
                    f'`rig bag repair {self.record}` recovers every intact chunk')
            else:
                say(f'bag finalised: {self.record}')

    # --- the run -------------------------------------------------------------------------------
    def run(self) -> int:
        for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP):   # SIGHUP: the terminal was closed
            signal.signal(sig, self._on_signal)
        from .supervisor import Supervisor  # rclpy only from here on
        try:
            self.start()
        except Exception as exc:  # noqa: BLE001 - whatever stops the start, what was started is stopped
            say(f'FAILED to start: {exc}')
            self.failed.append('start')
            self.shutdown()
            say(f'run failed: {", ".join(self.failed)}')
            return 1
        os.environ.update({k: self.env[k] for k in ('ROS_DOMAIN_ID', 'ROS_AUTOMATIC_DISCOVERY_RANGE')})
        supervisor = Supervisor(self.scenario, holds=self.holds)
        t_end = None if self.scenario.duration_s is None else time.monotonic() + self.scenario.duration_s
        reason = 'all nodes exited'
        try:
            while not self._stop:
                supervisor.spin_once(0.05)
                problem = self.check_processes()   # a node or the recorder died (named in self.failed)
                if not problem:
                    problem = supervisor.problem()  # a node reports FAULT, another run joined the domain
                    if problem:
                        self.failed.append(problem.split(':')[0])
                if problem:
                    reason = problem
                    break
                done = supervisor.finished(self.scenario.stop_when)
                if done:
                    reason = done
                    if supervisor.failed:
                        self.failed.append(done)
                    break
                if t_end is not None and time.monotonic() > t_end:
                    reason = f'duration_s = {self.scenario.duration_s} s reached'
                    break
            else:
                reason = f'{self.signal_name or "signal"} received'
        finally:
            finished = supervisor.stream_ended()
            supervisor.close()
            say(f'stopping: {reason}')
            self.shutdown(finished)
        if self.failed:
            say(f'run failed: {", ".join(self.failed)}')
            return 1
        say('run complete')
        return 0

    def _on_signal(self, signum, frame):
        self.signal_name = signal.Signals(signum).name
        self._stop = True


def _last_line(text):
    """The last non-empty line of a log tail (the one-line reason a node gave before it exited)."""
    lines = [ln.strip() for ln in text.splitlines() if ln.strip()]
    return lines[-1][:300] if lines else ''


def add_arguments(parser):
    parser.add_argument('scenario', help='scenario YAML file (see scenarios/)')
    parser.add_argument('--live', action='store_true', help='pace to wall-clock time (as in the tunnel)')
    parser.add_argument('--record', metavar='BAG', help='record every topic to this new rosbag2/MCAP bag directory (its '
                        'parent must be writable; default: not recorded)')
    parser.add_argument('--domain-id', metavar='N', help='ROS_DOMAIN_ID, 0..101 (default: $ROS_DOMAIN_ID if set, '
                        'else a free private one)')
    parser.add_argument('--log-dir', metavar='DIR', help='where node logs go; made if missing, must be writable '
                        '(default: a new temp dir)')
    parser.add_argument('--dashboard', action='append', nargs='?', const='serve', metavar='serve|spawn|FILE.rrd',
                        help='add the Rerun bridge: serve (gRPC + web viewer, the default), spawn, or save to '
                             'FILE.rrd (its directory must be writable); may be given more than once '
                             '(default: no dashboard)')
    parser.add_argument('--set', action='append', default=[], metavar='NODE.PARAM=VALUE',
                        help='override a node parameter (a YAML value, not empty, in the unit of the '
                             'parameter table deltawing_contract/parameters.py; default: the scenario\'s), '
                             'e.g. replay.bag=out/demo/bag; may be given more than once')


def _apply_overrides(scenario, items):
    """--set NODE.PARAM=VALUE (VALUE read as YAML) onto the scenario's node parameters.

    The airspeed is one setting of the tunnel: --set of the plant's or the generator's airspeed_mps
    sets both (unless both are --set), so `--set delta_wing_sim.airspeed_mps=30` runs the rig at 30."""
    nodes = {n.name: n for n in scenario.nodes}
    shared = ('gust_generator', 'delta_wing_sim')
    explicit = {i.partition('=')[0] for i in items}
    todo = [(item, item) for item in items]   # (what to set, the option the user gave)
    for item in items:
        key, _, value = item.partition('=')
        node, _, param = key.partition('.')
        if param == 'airspeed_mps' and node in shared:
            other = shared[1 - shared.index(node)]
            if other in nodes and f'{other}.airspeed_mps' not in explicit:
                todo.append((f'{other}.airspeed_mps={value}', item))
    for item, given in todo:
        key, sep, value = item.partition('=')
        node, dot, param = key.partition('.')
        if not (sep and dot and param):
            raise ScenarioError(f'--set {item!r}: expected NODE.PARAM=VALUE')
        if node not in nodes:
            raise ScenarioError(f'--set {item!r}: no node {node!r} in {scenario.path} '
                                f'(nodes: {", ".join(nodes)})')
        if not value.strip():
            raise ScenarioError(f'--set {given}: empty value; give NODE.PARAM=VALUE (a string parameter '
                                f"left empty: NODE.PARAM='')")
        try:
            parsed = yaml.safe_load(value)
        except yaml.YAMLError as exc:
            raise ScenarioError(f'--set {item!r}: value is not YAML: {getattr(exc, "problem", None) or exc}') from None
        nodes[node].parameters[param] = parsed
        nodes[node].where[param] = f'--set {given}'
        if item == given:   # the user's own --set (checked on its own first, validate.py)
            scenario.overrides.append((given, node, param, parsed))


def _add_dashboard(scenario, outputs):
    """--dashboard: the scenario's rerun_bridge node (added first if absent) gets these outputs."""
    from .scenario import NODE_MODULES, NodeSpec, ScenarioError
    if not outputs:
        return
    spec = next((n for n in scenario.nodes if n.name == 'rerun_bridge'), None)
    if spec is None:
        spec = NodeSpec('rerun_bridge', NODE_MODULES['rerun_bridge'])
        scenario.nodes.insert(0, spec)
    for out in outputs:
        if out in ('serve', 'spawn'):
            spec.parameters[out] = True
        elif out.endswith('.rrd'):
            spec.parameters['save'] = os.path.abspath(out)
            spec.where['save'] = f'--dashboard {out}'
        else:
            raise ScenarioError(f'--dashboard {out!r}: expected serve, spawn or a FILE.rrd')


def run(args) -> int:
    from .scenario import load
    from .validate import validate
    try:
        domain = requested_domain_id(args.domain_id)
        scenario = load(args.scenario)
        _add_dashboard(scenario, args.dashboard or [])
        _apply_overrides(scenario, args.set)
        validate(scenario, args.record)
        if args.log_dir:
            from deltawing_contract.cli_types import output_dir
            try:
                output_dir(args.log_dir)
            except ValueError as exc:
                raise ScenarioError(f'--log-dir {exc}') from None
    except (ScenarioError, ValueError) as exc:
        print(f'rig launch: {exc}', file=sys.stderr)
        return 2
    if args.log_dir:
        os.makedirs(args.log_dir, exist_ok=True)
    launcher = Launcher(scenario, args.live, args.record, domain, args.log_dir)
    try:
        launcher.claim_domain()
    except ScenarioError as exc:
        print(f'rig launch: {exc}', file=sys.stderr)
        return 2
    return launcher.run()
