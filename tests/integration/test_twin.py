"""The digital twin end to end (issue 17), real processes: daq_sim (a real UDP sender playing a bag)
-> ingest -> follower plant -> model vibrometer -> twin_residuals -> recorder, through `rig launch`
of the shipped scenarios/twin_udp.yaml.

Reference: the bag played is made by the library plant itself (tests/rigtest/plant_bag.py), the
same model the follower runs, with no noise: measured and predicted records must agree (rms within
1 %, measured-vs-model coherence > 0.99), so any disagreement is the twin chain's own (DAQ
resampling, ingest sampler, follower resampling, model vibrometer). A model with its damping raised
50 % (0.04 -> 0.06, structure.yaml's value) must trip the disagreement warning; a lossy stream
(datagrams dropped) must be survived with the gaps named.
"""
import os

import pytest

from deltawing_bringup.twin.report import read_twin, twin_summary

from rigtest.plant_bag import write_plant_bag
from rigtest.rig import TOP, rig

SCENARIO = os.path.join(TOP, 'ros_ws', 'src', 'deltawing_bringup', 'scenarios', 'twin_udp.yaml')
DURATION_S = 12.0   # five 600-sample records at 256 Hz


@pytest.fixture(scope='module')
def tunnel_bag(tmp_path_factory):
    path = tmp_path_factory.mktemp('twin') / 'tunnel'
    write_plant_bag(path, 20.0, duration_s=DURATION_S)
    return str(path)


def _twin(tmp_path, tunnel_bag, *sets, timeout=150):
    port = str(56600 + os.getpid() % 300)
    bag = str(tmp_path / 'twin')
    # max_lag_s 10: the follower's lag resync is the unit tests' (test_follower.py); here a loaded test
    # machine (two workers) must not make it drop the start of a 4x-real-time stream
    args = ['launch', SCENARIO, '--set', f'daq_sim.bag={tunnel_bag}', '--set', 'daq_sim.rate=4',
            '--set', 'delta_wing_sim.max_lag_s=10.0',
            '--set', f'daq_sim.port={port}', '--set', f'ingest.port={port}', '--record', bag]
    for s in sets:
        args += ['--set', s]
    p = rig(args, dict(os.environ))
    out, err = p.communicate(timeout=timeout)
    return p.returncode, out + err, bag


def test_twin_of_the_same_model_agrees_and_a_damper_model_warns(tmp_path, tunnel_bag):
    code, log, bag = _twin(tmp_path / 'same', tunnel_bag)
    assert code == 0, log
    t = read_twin(bag)
    s = twin_summary(t['measured'], t['model'], t['residuals'])
    assert s['pairs'] >= 4 and s['lost'] == 0, s
    ratio = s['measured_over_model_rms']['overall']
    assert abs(ratio - 1) < 0.01, s
    assert all(abs(v - 1) < 0.01 for v in s['measured_over_model_rms']['per_point'].values()), s
    assert s['coherence_mean'] > 0.99, s
    assert s['warnings'] == 0 and 'twin_residuals: state 6' not in log, log
    assert len(t['residuals']) >= s['pairs']   # the live node published one per compared pair

    code, log, bag = _twin(tmp_path / 'damped', tunnel_bag, 'delta_wing_sim.damping_ratio=0.06')
    assert code == 0, log   # a warning is not a failure: the run completes
    assert 'twin_residuals: state 6' in log, log   # State.WARNING, with the point and the bound
    t = read_twin(bag)
    s = twin_summary(t['measured'], t['model'], t['residuals'])
    assert s['warnings'] >= 1 and s['measured_over_model_rms']['overall'] > 1.05, s


def test_a_lossy_stream_is_survived_and_its_gaps_named(tmp_path, tunnel_bag):
    """2 % of the datagrams dropped: the follower's final 'stream ended: N gaps' has N > 0; every
    measured record got a prediction; a record overlapping a named gap (the follower's 'gust
    samples a..b missing (D s at t = T s)') is invalidated, and every invalidated one starts
    before the end of a gap plus the model's settling (named in its reason); the
    compared ones agree within 1 % (pooled rms ratio)."""
    import re
    code, log, bag = _twin(tmp_path, tunnel_bag, 'daq_sim.drop=0.02', 'daq_sim.seed=3')
    assert code == 0, log
    ended = re.findall(r'stream ended: (\d+) gaps', log)
    assert ended and int(ended[-1]) > 0, log
    gaps = [(float(t), float(t) + float(d)) for d, t in re.findall(r'\(([\d.]+) s at t = ([\d.]+) s\)', log)]
    assert gaps, log
    t = read_twin(bag)
    from deltawing_bringup.twin.residuals import INVALIDATED, as_record
    settle = [float(x) for m in t['model'] for x in re.findall(r'([\d.]+) s of settling', as_record(m).status_reason)]
    assert settle, [as_record(m).status_reason for m in t['model']]
    settle = max(settle)
    assert len(t['model']) == len(t['measured']) >= 4   # every measured record got its prediction
    s = twin_summary(t['measured'], t['model'], t['residuals'])
    assert s['lost'] == 0 and s['pairs'] >= 1 and s['compared'] >= 1, s
    assert abs(s['measured_over_model_rms']['overall'] - 1) < 0.01, s
    for m in (as_record(x) for x in t['model']):
        a = m.first_sample_index / m.sample_rate_hz
        b = a + m.velocity_mps.size / m.sample_rate_hz
        hit = any(g0 < b and g1 > a for g0, g1 in gaps)
        near = any(g0 < b and g1 + settle + 0.01 > a for g0, g1 in gaps)
        if hit and a > 0:
            assert m.status == INVALIDATED, (a, b, gaps)
        if m.status == INVALIDATED and a > 0:
            assert near, (a, b, m.status_reason, gaps)
