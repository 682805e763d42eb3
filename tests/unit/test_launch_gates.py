"""The launcher's start gates (launch.launcher.start_gate): counted readers and the named recorder."""
import os

from deltawing_bringup.launch.launcher import start_gate
from deltawing_bringup.launch.scenario import load as load_scenario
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
        assert g[name]['wait_for_readers'] == ['recorder'], (name, g[name])
    assert g['flutter_monitor'] is None
    assert 'wait_for_readers' not in _gates('flutter_margin_steps.yaml', record=False)['gust_generator']
