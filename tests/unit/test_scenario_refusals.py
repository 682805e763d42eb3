"""A corpus of bad scenarios and launch command lines (issue 14): each is refused before anything
starts, with exit 2 and one line naming the file and line (or the option) and the key.
Reference: the contract's parameter tables (deltawing_contract/parameters.py) and the config
files' own loaders; 'nothing started' is checked by making any process start fail the test."""
import argparse
import os
import subprocess
import textwrap

import pytest

from deltawing_bringup.launch import launcher

BASE = {
    'gust_generator': "{config_file: harmonic.yaml, airspeed_mps: 20.0, duration_s: 2.0}",
    'delta_wing_sim': "{airspeed_mps: 20.0}",
    'vibrometer': "{scan_mode: single}",
}


def _scenario(tmp_path, **nodes):
    params = dict(BASE, **nodes)
    body = '\n'.join(f'  {n}:\n    parameters: {p}' for n, p in params.items() if p is not None)
    path = tmp_path / 'bad.yaml'
    path.write_text(f'name: bad\nnodes:\n{body}\n')
    return path


# (node, its parameters, what the one line must say); the line is the node's parameters line
BAD_PARAMETERS = [
    ('delta_wing_sim', "{airspeed_mps: -20.0}", 'airspeed_mps: must be in (0, 60] [m/s], got -20'),
    ('delta_wing_sim', "{airspeed_mps: fast}", "airspeed_mps: must be a number [m/s], got 'fast'"),
    ('delta_wing_sim', "{airspeed_mps: 1000}", 'airspeed_mps: must be in (0, 60]'),
    ('delta_wing_sim', "{airspeed_mps: .nan}", 'airspeed_mps: must be finite'),
    ('delta_wing_sim', "{airspeed_mps: 20.0, form: fluid}", "form: must be one of 'rom', 'full'"),
    ('delta_wing_sim', "{airspeed_mps: 20.0, nonlinear: maybe}", 'nonlinear: must be true or false'),
    ('delta_wing_sim', "{airspeed_mps: 20.0, inplane_option: none}", "inplane_option: must be one of"),
    ('delta_wing_sim', "{airspeed_mps: 20.0, initial_w_over_h: 5.0}", 'initial_w_over_h: must be in [-1, 1]'),
    ('delta_wing_sim', "{airspeed_mps: 20.0, stall_timeout_s: -1}", 'stall_timeout_s: must be in [0, inf)'),
    ('delta_wing_sim', "{airspeed_mps: 20.0, airspeed: 20}", 'airspeed: unknown parameter'),
    ('delta_wing_sim', "{airspeed_mps: 20.0, config_file: /no/such/plant.yaml}", 'no such plant config file'),
    ('gust_generator', "{config_file: harmonic.yaml, airspeed_mps: 20.0, chunk_size: 0}", 'chunk_size: must be in [1'),
    ('gust_generator', "{config_file: harmonic.yaml, airspeed_mps: 20.0, chunk_size: 2.5}",
     'chunk_size: must be a whole number'),
    ('gust_generator', "{config_file: harmonic.yaml, airspeed_mps: 20.0, pacing: warp}", "pacing: must be one of"),
    ('gust_generator', "{config_file: harmonic.yaml, airspeed_mps: 20.0, window_samples: -5}", 'window_samples'),
    ('gust_generator', "{config_file: harmonic.yaml, airspeed_mps: 20.0, duration_s: -2}", 'duration_s'),
    ('gust_generator', "{config_file: nothing.yaml, airspeed_mps: 20.0}", 'no such gust config file'),
    ('gust_generator', "{config_yaml: '{mode: tornado}', airspeed_mps: 20.0}", 'config_yaml: gust config'),
    ('gust_generator', "{config_yaml: '[1, 2]', airspeed_mps: 20.0}", 'a gust config must be a YAML mapping'),
    ('gust_generator', "{config_yaml: '{mode: harmonic, frequency_hz: -3}', airspeed_mps: 20.0}", 'config_yaml'),
    ('gust_generator', "{config_yaml: '{mode: harmonic, frequncy_hz: 3}', airspeed_mps: 20.0}", "frequncy_hz: unknown key"),
    ('gust_generator', "{config_file: harmonic.yaml, airspeed_mps: 59.0}",
     'the gust generator runs at 59 m/s but the plant at 20 m/s'),
    ('gust_generator', "{config_file: harmonic.yaml, airspeed_mps: 20.0, box_length_m: 0}", 'box_length_m'),
    ('gust_generator', "{config_file: harmonic.yaml, airspeed_mps: 20.0, hold_at_s: [-1.0]}", 'hold_at_s'),
    ('gust_generator', "{config_file: harmonic.yaml, airspeed_mps: 20.0, hold_at_s: 3}", 'hold_at_s: must be a list'),
    ('vibrometer', "{scan_mode: spiral}", "scan_mode: must be one of 'single', 'grid'"),
    ('vibrometer', "{scan_mode: grid, grid_nx: 1000}", 'grid_nx: must be in [1, 64]'),
    ('vibrometer', "{noise_std_mps: -1.0}", 'noise_std_mps: must be in [0, 10]'),
    ('vibrometer', "{seed: -3}", 'seed: must be in [0'),
    ('vibrometer', "{config_file: /no/such/vibrometer.yaml}", 'no such vibrometer config file'),
    ('vibrometer', "{scan_mode: single, dwell: 600}", 'dwell: unknown parameter'),
    ('delta_wing_sim', "[airspeed_mps, 20]", 'parameters of'),
]


def _refused(argv, capsys, monkeypatch):
    """Run `rig launch ARGV` in this process; (exit code, stderr lines). Starting a process fails."""
    def no_process(*a, **k):
        raise AssertionError(f'a process was started: {a[0] if a else k}')
    monkeypatch.setattr(subprocess, 'Popen', no_process)
    parser = argparse.ArgumentParser()
    launcher.add_arguments(parser)
    code = launcher.run(parser.parse_args(argv))
    err = capsys.readouterr().err
    return code, [ln for ln in err.splitlines() if ln.strip()]


@pytest.mark.parametrize('node, params, words', BAD_PARAMETERS, ids=[f'{n}-{w[:30]}' for n, _, w in BAD_PARAMETERS])
def test_bad_node_parameters_are_refused_before_anything_starts(node, params, words, tmp_path, capsys, monkeypatch):
    path = _scenario(tmp_path, **{node: params})
    line = next(i for i, ln in enumerate(path.read_text().splitlines(), 1) if ln.strip() == f'{node}:')
    code, err = _refused([str(path)], capsys, monkeypatch)
    assert code == 2 and len(err) == 1, err
    assert err[0].startswith(f'rig launch: {path}:') and words in err[0], err
    if 'parameters of' not in words:
        # the line of the node (the parameters are on the next line, in flow style)
        assert int(err[0].split(f'{path}:')[1].split(':')[0]) in (line, line + 1), err


BAD_FILES = [
    ('not: [valid', 'not valid YAML'),
    ('', 'empty scenario file'),
    ('name: x\n', "missing required key 'nodes'"),
    ('name: x\nnodes: {}\n', 'nodes must name at least one node'),
    ('name: x\nnodes:\n  warp_drive: {}\n', "unknown node 'warp_drive'"),
    ('name: x\npacing: warp\nnodes:\n  vibrometer: {}\n', "pacing must be 'batch' or 'live'"),
    ('name: x\ncolour: red\nnodes:\n  vibrometer: {}\n', "unknown key 'colour'"),
    ('name: x\nnodes:\n  gust_generator: {}\ntimeline:\n  - {at_s: 1.0, action: set_airspeed, airspeed_mps: 500}\n',
     'timeline set_airspeed: airspeed must be finite and in (0, 60] m/s, got 500'),
    ('name: x\nnodes:\n  gust_generator: {}\ntimeline:\n  - {at_s: -1.0, action: stop}\n', 'at_s must be >= 0'),
    ('name: x\nnodes:\n  gust_generator: {}\ntimeline:\n  - {at_s: 1.0, action: explode}\n', "unknown action 'explode'"),
    ('name: x\nnodes:\n  replay: {}\n', 'the bag to replay is not given'),
    ('name: x\nnodes:\n  replay:\n    parameters: {bag: /no/such/bag}\n', 'no such bag /no/such/bag'),
    # audit 17: a module python -m cannot find, refused before anything starts (was: the others ran)
    ('name: x\nnodes:\n  vibrometer: {}\n  other:\n    module: no.such.module\n',
     "bad.yaml:5: nodes.other.module: no Python module 'no.such.module' can be found"),
    ('name: x\nnodes:\n  other:\n    module: 3\n', 'bad.yaml:4: nodes.other.module: must be a Python module name'),
    # audit 20: booleans are booleans (the string 'false' was taken as true)
    ('name: x\nnodes:\n  vibrometer:\n    required: "false"\n',
     "bad.yaml:4: nodes.vibrometer.required: must be true or false, got str 'false'"),
    # audit 21: a key given twice at any level, both lines named (PyYAML keeps the last silently)
    ('name: x\nnodes:\n  delta_wing_sim:\n    parameters:\n      form: rom\n      form: full\n',
     "bad.yaml:6: nodes.delta_wing_sim.parameters.form: duplicate key 'form' (first given on line 5)"),
    ('name: x\nnodes:\n  vibrometer: {}\ntimeline:\n  - {at_s: 1.0, action: stop, at_s: 2.0}\n',
     "bad.yaml:5: timeline[0].at_s: duplicate key 'at_s' (first given on line 5)"),
    ('name: x\nname: y\nnodes:\n  vibrometer: {}\n', "bad.yaml:2: name: duplicate key 'name' (first given on line 1)"),
    # audit 22: a null where the parameter has a default (was a leaked TypeError under another key)
    ('name: x\nnodes:\n  delta_wing_sim:\n    parameters:\n      airspeed_mps: null\n',
     'bad.yaml:5: nodes.delta_wing_sim.parameters.airspeed_mps: must not be null'),
]


@pytest.mark.parametrize('text, words', BAD_FILES, ids=[w[:30] for _, w in BAD_FILES])
def test_bad_scenario_files_are_refused(text, words, tmp_path, capsys, monkeypatch):
    path = tmp_path / 'bad.yaml'
    path.write_text(textwrap.dedent(text))
    code, err = _refused([str(path)], capsys, monkeypatch)
    assert code == 2 and len(err) == 1 and words in err[0] and f'{path}' in err[0], err


BAD_OPTIONS = [
    # audit 23: a --set's error names the --set and its own reason (was the derived gust_generator key)
    (['--set', 'delta_wing_sim.airspeed_mps=-3'], 'rig launch: --set delta_wing_sim.airspeed_mps=-3: must be in (0, 60]'),
    (['--set', 'delta_wing_sim.airspeed_mps=abc'],
     "rig launch: --set delta_wing_sim.airspeed_mps=abc: must be a number [m/s], got 'abc'"),
    (['--set', 'delta_wing_sim.airspeed_mps=-1'], 'rig launch: --set delta_wing_sim.airspeed_mps=-1: must be in (0, 60]'),
    (['--set', 'delta_wing_sim.airspeed_mpz=30'],
     "rig launch: --set delta_wing_sim.airspeed_mpz=30: unknown parameter 'airspeed_mpz' of delta_wing_sim"),
    # audit 22: an empty value (was None, a leaked TypeError blamed on the gust config's line)
    (['--set', 'delta_wing_sim.airspeed_mps='], 'rig launch: --set delta_wing_sim.airspeed_mps=: empty value'),
    (['--set', 'delta_wing_sim.airspeed_mps=null'], 'rig launch: --set delta_wing_sim.airspeed_mps=null: must not be null'),
    # audit 18: outputs probed before anything starts (root passes os.access on /proc)
    (['--dashboard', '/proc/x.rrd'], 'rig launch: --dashboard /proc/x.rrd: nodes.rerun_bridge.parameters.save: cannot write'),
    (['--log-dir', '/proc/x'], 'rig launch: --log-dir /proc/x: cannot write there'),
    (['--record', '/proc/x/bag'], 'rig launch: --record /proc/x/bag: cannot write into /proc'),
    (['--set', 'plant.airspeed_mps=30'], "no node 'plant'"),
    (['--set', 'airspeed_mps'], 'expected NODE.PARAM=VALUE'),
    (['--set', 'vibrometer.seed=[unclosed'], 'value is not YAML'),
    (['--domain-id', '500'], '--domain-id 500: a ROS domain id must be in 0..101'),
    (['--domain-id', 'abc'], '--domain-id abc: a ROS domain id is a whole number'),
    (['--dashboard', 'holo'], "--dashboard 'holo': expected serve, spawn or a FILE.rrd"),
    (['--record', '/proc/no/such/dir/bag'], '--record /proc/no/such/dir/bag: cannot write into /proc'),
]


@pytest.mark.parametrize('extra, words', BAD_OPTIONS, ids=[w[:30] for _, w in BAD_OPTIONS])
def test_bad_launch_options_are_refused(extra, words, tmp_path, capsys, monkeypatch):
    path = _scenario(tmp_path)
    code, err = _refused([str(path), *extra], capsys, monkeypatch)
    assert code == 2 and len(err) == 1 and words in err[0], err


def test_record_onto_an_existing_bag_is_refused(tmp_path, capsys, monkeypatch):
    (tmp_path / 'bag').mkdir()
    code, err = _refused([str(_scenario(tmp_path)), '--record', str(tmp_path / 'bag')], capsys, monkeypatch)
    assert code == 2 and len(err) == 1 and 'already exists' in err[0], err


def test_environment_domain_id_is_validated(tmp_path, capsys, monkeypatch):
    monkeypatch.setenv('ROS_DOMAIN_ID', '4000')
    code, err = _refused([str(_scenario(tmp_path))], capsys, monkeypatch)
    assert code == 2 and err == ['rig launch: ROS_DOMAIN_ID 4000: a ROS domain id must be in 0..101 (the ids whose '
                                 'DDS ports are valid on Linux), got 4000'], err


def test_a_good_scenario_passes_validation(tmp_path):
    """The same base scenario with nothing wrong validates (so the refusals above are the edits)."""
    from deltawing_bringup.launch.scenario import load
    from deltawing_bringup.launch.validate import validate
    checked = validate(load(_scenario(tmp_path)))
    assert checked['delta_wing_sim']['airspeed_mps'] == 20.0 and checked['vibrometer']['scan_mode'] == 'single'


def test_set_of_one_airspeed_sets_the_tunnels_airspeed():
    """Issue 13 must-show: `--set delta_wing_sim.airspeed_mps=30` (an integer) runs the rig at 30 m/s:
    the plant and the generator get 30.0 (the airspeed is one setting), checked like the file's."""
    import os

    from deltawing_bringup.launch.launcher import _apply_overrides
    from deltawing_bringup.launch.scenario import load
    from deltawing_bringup.launch.validate import validate
    top = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    sc = load(os.path.join(top, 'ros_ws/src/deltawing_bringup/scenarios/tunnel_20ms_rsc_sweep.yaml'))
    _apply_overrides(sc, ['delta_wing_sim.airspeed_mps=30'])
    checked = validate(sc)
    assert checked['delta_wing_sim']['airspeed_mps'] == checked['gust_generator']['airspeed_mps'] == 30.0
    assert isinstance(checked['delta_wing_sim']['airspeed_mps'], float)


@pytest.mark.parametrize('node, params, key', [
    ('vibrometer', '{follow_records: true, namespace: /model, noise_std_mps: 0.001}', 'noise_std_mps'),
    ('vibrometer', '{follow_records: true, scan_mode: grid}', 'scan_mode'),
    ('delta_wing_sim', '{follow: true, namespace: /model, stall_timeout_s: 5.0}', 'stall_timeout_s')])
def test_a_follow_mode_refuses_what_does_not_apply(tmp_path, node, params, key):
    """The twin's model vibrometer samples at the measured records' points and times and adds no
    noise; the follower never waits for a gust generator: such settings would be ignored silently."""
    from deltawing_bringup.launch.scenario import ScenarioError, load
    from deltawing_bringup.launch.validate import validate
    path = tmp_path / 'sc.yaml'
    path.write_text(f'name: t\nnodes:\n  {node}:\n    parameters: {params}\n')
    with pytest.raises(ScenarioError, match=f'{key}: does not apply with'):
        validate(load(str(path)))


def test_a_bad_file_value_is_refused_even_under_a_set(tmp_path, capsys, monkeypatch):
    """Audit 29: the file must be valid on its own (duration_s: -4 with --set ...duration_s=1 ran, rc 0)."""
    path = _scenario(tmp_path, gust_generator="{config_file: harmonic.yaml, airspeed_mps: 20.0, duration_s: -4}")
    code, err = _refused([str(path), '--set', 'gust_generator.duration_s=1'], capsys, monkeypatch)
    assert code == 2 and len(err) == 1, err
    assert err[0].startswith(f'rig launch: {path}:4: nodes.gust_generator.parameters.duration_s: must be in [0'), err


SCENARIOS = os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))),
                         'ros_ws/src/deltawing_bringup/scenarios')


@pytest.mark.parametrize('scenario, node', [('plantless_replay.yaml', 'replay'), ('tunnel_ingest_udp.yaml', 'daq_sim')])
@pytest.mark.parametrize('junk', ['text', 'empty_dir', 'dir_of_text'])
def test_a_bag_parameter_must_name_an_mcap_bag(tmp_path, capsys, monkeypatch, scenario, node, junk):
    """Audit 19: --set replay.bag=JUNK (a text file, an empty directory) started the replay, which then
    failed 'not an MCAP file'; now the magic bytes of every file of the bag are read first."""
    bag = tmp_path / 'junk'
    if junk == 'text':
        bag.write_text('not a bag\n')
    else:
        bag.mkdir()
        if junk == 'dir_of_text':
            (bag / 'junk_0.mcap').write_text('not a bag\n')
    given = f'{node}.bag={bag}'
    code, err = _refused([os.path.join(SCENARIOS, scenario), '--set', given], capsys, monkeypatch)
    assert code == 2 and len(err) == 1, err
    assert err[0].startswith(f'rig launch: --set {given}: nodes.{node}.parameters.bag: not a bag: '), err
    assert ('no .mcap files' if junk == 'empty_dir' else 'is not an MCAP file') in err[0], err


@pytest.mark.parametrize('spec, words', [('nosuch=sine:5:1', "'nosuch' is not a role of a channel of"),
                                         ('gust_angle=sine:1e6:0.01', 'Nyquist')])
def test_daq_sim_synthetic_signals_are_checked_against_the_map(tmp_path, capsys, monkeypatch, spec, words):
    """The launcher checks synthetic signals with the run's channel map (roles, below the DAQ's
    Nyquist) before anything starts; it started the graph and the daq_sim exited 2."""
    given = ['--set', f'daq_sim.synthetic={spec}', '--set', "daq_sim.bag=''", '--set', 'daq_sim.duration_s=2']
    code, err = _refused([os.path.join(SCENARIOS, 'tunnel_ingest_udp.yaml'), *given], capsys, monkeypatch)
    assert code == 2 and len(err) == 1 and 'nodes.daq_sim.parameters.synthetic' in err[0] and words in err[0], err


def test_a_gust_config_file_out_of_range_names_its_line(tmp_path, capsys, monkeypatch):
    """Audit 28: amplitude_deg: 45 in a gust config given by --set gust_generator.config_file= was
    refused with no file, line or key."""
    gust = tmp_path / 'g.yaml'
    gust.write_text('mode: harmonic\nfrequency_hz: 10.0\namplitude_deg: 45\n')
    given = f'gust_generator.config_file={gust}'
    code, err = _refused([str(_scenario(tmp_path)), '--set', given], capsys, monkeypatch)
    assert code == 2 and len(err) == 1, err
    assert err[0].startswith(f'rig launch: --set {given}: nodes.gust_generator.parameters.config_file: gust '
                             f'config: {gust}:3: amplitude_deg: 45 deg is beyond small-angle validity'), err


def test_a_module_is_looked_up_without_importing_it():
    """Audit 17: python -m MODULE must find the module; the check imports nothing (no ROS)."""
    import sys

    from deltawing_bringup.launch.validate import _module_found
    before = set(sys.modules)
    assert _module_found('delta_wing_sim.node') and _module_found('deltawing_bringup.rerun_bridge')
    assert not _module_found('no.such.module') and not _module_found('delta_wing_sim.no_node')
    assert not _module_found('a b') and not _module_found('')
    assert 'delta_wing_sim.node' not in set(sys.modules) - before and 'rclpy' not in set(sys.modules) - before
