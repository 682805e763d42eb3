"""deltawing_contract: the graph contract written once (constants checked against the generated
messages, parameter tables against the nodes' own expectations, stamps against integer ns)."""
import ast
from pathlib import Path

import pytest
from delta_wing_msgs.msg import RigStatus, VibrometerRecord

from deltawing_contract import parameters, stamps, topics
from deltawing_contract.gate import NAMES_PERIOD_S, StartGate
from deltawing_contract.interfaces import message_class
from deltawing_contract.limits import BOX_LENGTH_M, MAX_AIRSPEED_MPS, airspeed_error
from deltawing_contract.parameters import ParameterError, check
from deltawing_contract.status import ACTIVE, RecordStatus, State


def test_states_equal_the_generated_message_constants():
    """Reference: rosidl's generated RigStatus / VibrometerRecord constants."""
    for s in State:
        assert getattr(RigStatus, f'STATE_{s.name}') == s
    for s in RecordStatus:
        assert getattr(VibrometerRecord, f'STATUS_{s.name}') == s
    assert State.HOLDING in ACTIVE and State.IDLE not in ACTIVE


def test_every_topic_type_resolves_to_a_message_class():
    for t in topics.DATA_TOPICS:
        assert message_class(t.type).__name__ == t.type.rsplit('/', 1)[1]
    for srv_type, name in (topics.SET_GUST, topics.SET_AIRSPEED, topics.SET_SCAN, topics.RELEASE_HOLD):
        assert hasattr(message_class(srv_type), 'Request') and name.startswith('/')
    with pytest.raises(ValueError):
        message_class('std_msgs/String')


@pytest.mark.parametrize('t_s', [0.0, 1.0, 0.9999999996, 12.3456789012, 1e5 + 0.5])
def test_stamp_round_trip_with_carry(t_s):
    """Reference: the integer nanosecond count round(t * 1e9) (nanosec never reaches 1e9)."""
    sec, nanosec = stamps.split(t_s)
    assert 0 <= nanosec < 1_000_000_000 and sec * 10**9 + nanosec == round(t_s * 1e9)
    st = stamps.stamp(t_s)
    assert stamps.nanoseconds(st) == round(t_s * 1e9) and abs(stamps.seconds(st) - t_s) < 1e-9


def test_parameters_take_integers_for_floats_and_refuse_the_rest():
    p = check('delta_wing_sim', {'airspeed_mps': 30})
    assert p['airspeed_mps'] == 30.0 and isinstance(p['airspeed_mps'], float)
    assert p['form'] is None   # not set: the node takes plant.yaml's value
    bad = [('airspeed_mps', 'fast', 'must be a number'), ('airspeed_mps', -5, 'must be in (0, 60]'),
           ('airspeed_mps', 1000.0, 'must be in (0, 60]'), ('airspeed_mps', True, 'must be a number'),
           ('form', 'fluid', "must be one of 'rom', 'full'"), ('nonlinear', 1, 'true or false'),
           ('airspeed_mps', float('nan'), 'finite'), ('airspeed_mpz', 20.0, 'unknown parameter')]
    for key, value, words in bad:
        with pytest.raises(ParameterError) as e:
            check('delta_wing_sim', {key: value})
        assert words in str(e.value) and str(e.value).startswith(f'delta_wing_sim.{key}:')
    with pytest.raises(ParameterError, match='whole number'):
        check('gust_generator', {'chunk_size': 2.5})
    assert check('gust_generator', {'chunk_size': 64.0})['chunk_size'] == 64
    with pytest.raises(ParameterError, match=r'must be in \[1, 65536\]'):
        check('gust_generator', {'chunk_size': 0})
    with pytest.raises(ParameterError, match=r'must be in \[0, inf\) \[s\]'):
        check('gust_generator', {'hold_at_s': [1.0, -2.0]})


def test_parameter_defaults_are_valid_and_limits_agree():
    for node in parameters.NODES:
        check(node, {})   # every default passes its own checks
    assert check('gust_generator', {})['box_length_m'] == BOX_LENGTH_M == 0.381 / 15
    assert airspeed_error(20) == '' and 'in (0, 60]' in airspeed_error(60.5) and airspeed_error(float('nan'))
    assert airspeed_error(MAX_AIRSPEED_MPS) == '' and 'number' in airspeed_error('x')


def test_start_gate_waits_for_readers_then_the_delay():
    now = [0.0]
    gate = StartGate(2, 1.5, clock=lambda: now[0])
    assert not gate.is_open(1)
    now[0] = 5.0
    assert not gate.is_open(2)            # readers matched at t = 5: the delay starts
    now[0] = 6.0
    assert not gate.is_open(2) and 'start delay' in gate.waiting_reason(2, '/gust')
    now[0] = 6.5
    assert gate.is_open(2) and gate.is_open(0)   # open stays open
    assert StartGate().is_open(0)
    with pytest.raises(ValueError):
        StartGate(-1)


def test_the_launcher_validates_every_node_type_it_has_a_table_for():
    """Reference: the parameter tables; a node type without its validation entry made the launcher raise
    KeyError (a traceback) on every scenario with that node."""
    from deltawing_bringup.launch.scenario import NODE_MODULES
    from deltawing_bringup.launch.validate import CHECKS
    assert set(CHECKS) == set(parameters.NODES) == set(NODE_MODULES)


# --- the node files hold no contract literals of their own (issue 13) -----------------------------
SRC = Path(__file__).resolve().parents[2] / 'ros_ws' / 'src'
QOS_NAMES = {'QoSProfile', 'ReliabilityPolicy', 'DurabilityPolicy', 'HistoryPolicy', 'LivelinessPolicy'}
MESSAGES_WITH_CONSTANTS = {'RigStatus', 'VibrometerRecord', 'ScanPointResult', 'IngestStatus'}
TIME_CONSTANTS = {1e9, 1e-9, 10**9}


def _node_files():
    """Every module outside the contract package that defines an rclpy Node subclass."""
    for path in sorted(SRC.glob('*/*/**/*.py')):
        if 'deltawing_contract' in path.parts or 'test' in path.parts:
            continue
        tree = ast.parse(path.read_text(), str(path))
        if any(isinstance(n, ast.ClassDef) and any(getattr(b, 'id', getattr(b, 'attr', None)) == 'Node'
                                                     for b in n.bases) for n in ast.walk(tree)):
            yield path, tree


def _docstrings(tree):
    return {id(n.body[0].value) for n in ast.walk(tree)
            if isinstance(n, (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef))
            and n.body and isinstance(n.body[0], ast.Expr) and isinstance(n.body[0].value, ast.Constant)}


def test_node_files_hold_no_qos_stamp_status_or_topic_literals():
    """Independent check of the contract's rule by reading the source (ast): QoS is built only in
    deltawing_contract.qos, seconds <-> stamps only in stamps, states and record statuses only in
    status, topic names only in topics."""
    files = list(_node_files())
    names = {p.name for p, _ in files}
    assert {'node.py', 'recorder.py', 'replay_node.py', 'ingest_node.py', 'daq_sim.py'} <= names, names
    found = []
    for path, tree in files:
        docs = _docstrings(tree)
        for n in ast.walk(tree):
            where = f'{path.relative_to(SRC)}:{getattr(n, "lineno", "?")}'
            if isinstance(n, ast.Name) and n.id in QOS_NAMES or isinstance(n, ast.alias) and n.name in QOS_NAMES:
                found.append(f'{where}: QoS {getattr(n, "id", None) or n.name}')
            elif isinstance(n, ast.Attribute) and getattr(n.value, 'id', None) in MESSAGES_WITH_CONSTANTS \
                    and n.attr.isupper():
                found.append(f'{where}: status constant {n.attr}')
            elif isinstance(n, ast.Constant) and id(n) not in docs:
                v = n.value
                if isinstance(v, (int, float)) and not isinstance(v, bool) and v in TIME_CONSTANTS:
                    found.append(f'{where}: time constant {v!r}')
                elif isinstance(v, str) and v.startswith('/') and len(v) > 1:
                    found.append(f'{where}: topic literal {v!r}')
    assert not found, '\n'.join(found)


def test_null_is_refused_by_the_table_itself_unless_the_default_is_from_the_config_file():
    """Reference: the table's rule (a None default means 'from the config file'): the plant's
    airspeed (default 20 m/s) null is refused by parameters.check, not only by the launcher; the
    vibrometer's scan_mode (default None) null is its config file's value."""
    with pytest.raises(ParameterError, match='must not be null'):
        check('delta_wing_sim', {'airspeed_mps': None})
    assert check('vibrometer', {'scan_mode': None})['scan_mode'] is None


def test_short_topics_names_each_topic_without_its_readers():
    """Reference: the rule by hand: with the recorder required on every topic, a source of /gust (2
    readers), /vibrometer/records (1) and /tunnel/channels (0) waits for /tunnel/channels only."""
    from deltawing_contract.gate import short_topics
    counts = [('/gust', 2), ('/vibrometer/records', 1), ('/tunnel/channels', 0)]
    assert short_topics(counts, 1) == ['/tunnel/channels']
    assert short_topics(counts, 0) == []
    assert short_topics(counts, 2) == ['/vibrometer/records', '/tunnel/channels']


def test_reader_matches_follows_dds_request_offered():
    """Reference: the DDS request/offered rule: a reliable reader matches reliable writers only, a
    transient-local reader transient-local writers only; best effort and volatile readers match all."""
    from rclpy.qos import DurabilityPolicy as D, QoSProfile, ReliabilityPolicy as R
    from deltawing_contract.qos import reader_matches

    def prof(r, d):
        return QoSProfile(depth=1, reliability=r, durability=d)
    rel_tl, rel_vol, be_vol = prof(R.RELIABLE, D.TRANSIENT_LOCAL), prof(R.RELIABLE, D.VOLATILE), prof(R.BEST_EFFORT, D.VOLATILE)
    assert reader_matches(rel_tl, [rel_tl]) and not reader_matches(rel_tl, [rel_vol])
    assert reader_matches(rel_vol, [rel_tl, rel_vol]) and not reader_matches(rel_vol, [be_vol])
    assert reader_matches(be_vol, [rel_tl, rel_vol, be_vol])


def test_the_gate_also_waits_for_a_reader_on_every_topic():
    """Reference: the rule by hand: required 1 on /gust, no delay, per_topic 1: open only once
    /tunnel/channels has its reader too, and the reason names that topic; then it stays open."""
    gate = StartGate(1, 0.0, per_topic=1, clock=lambda: 0.0)
    counts = [('/gust', 1), ('/tunnel/channels', 0)]
    assert not gate.is_open(0, counts)
    assert gate.waiting_reason(0, '/gust', counts) == 'waiting for 1 subscribers on /gust (0 now)'
    assert not gate.is_open(1, counts)
    assert gate.waiting_reason(1, '/gust', counts) == 'waiting for 1 reader(s) on /tunnel/channels'
    assert gate.is_open(1, [('/gust', 1), ('/tunnel/channels', 1)]) and gate.is_open(0, counts)
    assert not StartGate(per_topic=1).is_open(0, [('/gust', 0)]) and StartGate(per_topic=1).is_open(0, [('/gust', 1)])


def test_the_gate_waits_for_its_named_readers_on_every_stream():
    """Reference: the rule by hand (stop 21's CI failure: a flutter-margin run's /gust gate counted 2
    readers, plant and flutter monitor, before the recorder matched; 144 chunks were not recorded).
    required 2 met by other readers: still shut until 'recorder' reads /gust, the reason says so; the
    names are asked for only while the gate waits on them, at most every NAMES_PERIOD_S (a graph
    query); then it stays open."""
    asked, now = [], [0.0]

    def readers(names):
        def query():
            asked.append(1)
            return [('/gust', frozenset(names))]
        return query
    gate = StartGate(2, 0.0, readers=['recorder'], clock=lambda: now[0])
    assert not gate.is_open(1, (), readers({'delta_wing_sim'})) and not asked   # the count first
    assert not gate.is_open(2, (), readers({'delta_wing_sim', 'flutter_monitor'})) and len(asked) == 1
    # within NAMES_PERIOD_S the names asked last stand (these callables are not called)
    assert gate.waiting_reason(2, '/gust', (), readers({'recorder'})) == 'waiting for recorder on /gust'
    assert not gate.is_open(2, (), readers({'delta_wing_sim', 'recorder'})) and len(asked) == 1
    now[0] = NAMES_PERIOD_S
    assert gate.is_open(2, (), readers({'delta_wing_sim', 'recorder'})) and len(asked) == 2
    asked.clear()
    assert gate.is_open(0, (), readers(set())) and not asked
    assert not StartGate(readers=['recorder']).is_open(0, [], [('/wing_state', frozenset())])
    assert StartGate().is_open(0, [], [('/wing_state', frozenset())])   # no names: the count alone


def test_a_gate_whose_count_is_met_but_not_its_named_reader_is_overdue_after_the_timeout():
    """Reference: the rule by hand (gate.StartGate.overdue): the count may be waited for as long as
    the user likes (never overdue); once it and the delay are met, a named reader still missing
    GATE_TIMEOUT_S later is overdue; an open gate never is."""
    from deltawing_contract.gate import GATE_TIMEOUT_S
    now = [0.0]
    gate = StartGate(1, 1.0, readers=['recorder'], clock=lambda: now[0])
    nobody = [('/gust', frozenset({'delta_wing_sim'}))]
    now[0] = 10 * GATE_TIMEOUT_S
    assert not gate.is_open(0, (), nobody) and not gate.overdue()          # the count: wait on
    assert not gate.is_open(1, (), nobody) and not gate.overdue()          # met at 10 T: the delay
    now[0] += 1.0 + GATE_TIMEOUT_S - 0.01
    assert not gate.is_open(1, (), nobody) and not gate.overdue()
    now[0] += 0.02
    assert not gate.is_open(1, (), nobody) and gate.overdue()
    assert gate.is_open(1, (), [('/gust', frozenset({'recorder'}))]) and not gate.overdue()
    free = StartGate(readers=['recorder'], clock=lambda: now[0])   # no count: from its creation
    now[0] += GATE_TIMEOUT_S + 0.01
    assert not free.is_open(0, (), nobody) and free.overdue()
    free.rearm()   # a replay resumed after a pause before it played: the timeout from now
    assert not free.overdue()
    now[0] += GATE_TIMEOUT_S + 0.01
    assert free.overdue()


def test_gate_shut_faults_a_plant_whose_named_reader_never_comes():
    """Reference: the rule (node.gate_shut, the plant's and the follower's gate): shut while the
    recorder does not read the stream; past the gate's timeout the status goes FAULT once, with the
    gate's reason; open as soon as a subscriber called recorder is listed."""
    from types import SimpleNamespace

    from deltawing_contract.node import gate_shut
    from deltawing_contract.status import State
    now, names = [0.0], ['vibrometer']
    node = SimpleNamespace(get_subscriptions_info_by_topic=lambda t: [SimpleNamespace(node_name=n) for n in names])
    pub = SimpleNamespace(get_subscription_count=lambda: len(names), topic_name='/wing_state')
    sets = []
    status = SimpleNamespace(state=State.RUNNING, set=lambda s, r: (sets.append((s, r)), setattr(status, 'state', s)))
    gate = StartGate(1, readers=['recorder'], clock=lambda: now[0])
    assert gate_shut(node, gate, pub, status) == 'waiting for recorder on /wing_state' and sets == []
    now[0] = gate.timeout_s + 1.0
    assert gate_shut(node, gate, pub, status) and gate_shut(node, gate, pub, status)
    assert sets == [(State.FAULT, f'nothing sent for {gate.timeout_s:g} s: start gate waiting for recorder on '
                                  '/wing_state')]
    names.append('recorder')
    now[0] += 1.0
    assert gate_shut(node, gate, pub, status) == ''


@pytest.mark.parametrize('value,words', [
    ('recorder', 'must be a list of str'), ([1, 2], 'must be a string'), (['recorder'] * 65, 'at most 64 items'),
    ([''], 'an empty name'), (None, None)])
def test_wait_for_readers_garbage_is_refused_naming_the_key(value, words):
    """Reference: the table's rules (parameters.Param.convert): the named readers are a list of at
    most 64 non-empty node names; null is 'none' (its default)."""
    if words is None:
        assert check('gust_generator', {'wait_for_readers': value})['wait_for_readers'] is None
        return
    for node in ('gust_generator', 'delta_wing_sim', 'vibrometer', 'replay', 'ingest', 'twin_residuals'):
        with pytest.raises(ParameterError, match=words) as e:
            check(node, {'wait_for_readers': value})
        assert str(e.value).startswith(f'{node}.wait_for_readers:')
