"""The launcher's start gates (launch.launcher.start_gate): counted readers and the named recorder."""
import os

import pytest

from deltawing_bringup.launch.launcher import start_gate
from deltawing_bringup.launch.scenario import load as load_scenario
from deltawing_contract.topics import RECORDER_NODE
from rigtest.rig import TOP

SCENARIOS = os.path.join(TOP, 'ros_ws', 'src', 'deltawing_bringup', 'scenarios')


def _gates(name, record=True):
    sc = load_scenario(os.path.join(SCENARIOS, name))
    return {n.name: start_gate(n, sc.nodes, record) for n in sc.nodes}


def test_the_gust_gate_counts_every_gust_reader_and_names_the_recorder():
    """Reference: the nodes that subscribe /gust, read from their code (delta_wing_sim/node.py,
    follow_node.py, flutter_monitor_node.py, rerun_bridge.py) and the recorder: the flutter-margin
    scenario has plant + flutter monitor + recorder = 3 (stop 21 counted 2 and lost 144 chunks)."""
    g = _gates('flutter_margin_steps.yaml')
    assert g['gust_generator']['start_after_subscribers'] == 3
    for name in ('gust_generator', 'delta_wing_sim', 'vibrometer'):
        assert g[name]['wait_for_readers'] == [RECORDER_NODE], (name, g[name])
    assert g['flutter_monitor'] is None
    assert 'wait_for_readers' not in _gates('flutter_margin_steps.yaml', record=False)['gust_generator']


def test_twin_and_plantless_gates_count_their_readers_by_module():
    """Reference: the readers read from each scenario by hand. twin_udp: the ingest waits for the
    recorder on its streams; the follower plant (namespace /model) for the model vibrometer reading
    /model/wing_state and the recorder; the model vibrometer's records for the recorder and the twin
    residuals; the twin node's residuals for the recorder.
    plantless_replay: the replay for the vibrometer and the recorder on /wing_state."""
    rec = {'wait_for_readers': [RECORDER_NODE]}
    g = _gates('twin_udp.yaml')
    assert g['ingest'] == {'start_after_subscribers': 1, 'start_delay_s': 1.0, 'readers_per_topic': 1, **rec}
    assert g['delta_wing_sim'] == {'start_after_subscribers': 2, **rec}
    assert g['daq_sim'] == {'start_after_subscribers': 1, 'start_delay_s': 1.5, 'gate_node': 'ingest'}
    assert g['vibrometer'] == {'records_after_subscribers': 2, **rec}   # the model vibrometer: recorder, twin
    assert g['twin_residuals'] == rec
    g = _gates('plantless_replay.yaml')
    assert g['replay'] == {'start_after_subscribers': 2, 'start_delay_s': 1.5, 'readers_per_topic': 1, **rec}
    assert g['vibrometer'] == {'records_after_subscribers': 1, **rec}


@pytest.mark.parametrize('name', sorted(os.listdir(SCENARIOS)))
def test_every_shipped_scenario_names_the_recorder_only_when_it_records(name):
    """Every gated source of every shipped scenario waits for the recorder by name when the run
    records, and for no name when it does not (the count alone)."""
    for record in (True, False):
        for node, gate in _gates(name, record).items():
            if gate is not None and 'daq_sim' not in node:
                assert gate.get('wait_for_readers') == ([RECORDER_NODE] if record else None), (name, node, gate)
