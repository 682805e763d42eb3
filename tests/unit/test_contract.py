"""deltawing_contract: the graph contract written once (constants checked against the generated
messages, parameter tables against the nodes' own expectations, stamps against integer ns)."""
import pytest
from delta_wing_msgs.msg import RigStatus, VibrometerRecord

from deltawing_contract import parameters, stamps, topics
from deltawing_contract.gate import StartGate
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
