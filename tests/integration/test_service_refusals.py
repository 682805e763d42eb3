"""Service misuse (issue 14): every rig service refuses what it cannot honour, at once, and the
node lives on. Real node processes over DDS, a peer process as the caller. Reference: the limits
of deltawing_contract.limits (the one source the services and the launcher share)."""
import json
import os

import pytest

from deltawing_contract.limits import MAX_DWELL_SAMPLES

from rigtest.procs import start, stop

PEER = os.path.join(os.path.dirname(__file__), 'peers', 'call_service.py')

SCAN_BAD = [
    ({'pattern': 'points', 'x_m': [0.3], 'y_m': [0.1], 'dwell_samples': 1}, 'dwell_samples must be in [600,'),
    ({'pattern': 'points', 'x_m': [0.3], 'y_m': [0.1], 'dwell_samples': 4_000_000_000},
     f'dwell_samples must be in [600, {MAX_DWELL_SAMPLES}]'),
    ({'pattern': 'points', 'x_m': [0.3], 'y_m': [0.1], 'dwell_samples': 0}, 'dwell_samples must be in'),
    ({'pattern': 'grid', 'grid_nx': 1000, 'grid_ny': 1000, 'dwell_samples': 600}, 'a grid needs 1 <= grid_nx'),
    ({'pattern': 'grid', 'grid_nx': 0, 'grid_ny': 4, 'dwell_samples': 600}, 'a grid needs 1 <= grid_nx'),
    ({'pattern': 'points', 'x_m': [], 'y_m': [], 'dwell_samples': 600}, 'a scan needs 1 to 4096 points'),
    ({'pattern': 'points', 'x_m': [0.3] * 5000, 'y_m': [0.1] * 5000, 'dwell_samples': 600}, 'a scan needs 1 to 4096'),
    ({'pattern': 'points', 'x_m': [0.3, 0.2], 'y_m': [0.1], 'dwell_samples': 600}, 'of different lengths'),
    ({'pattern': 'points', 'x_m': [0.1], 'y_m': [0.3], 'dwell_samples': 600}, 'is outside the plate'),
    ({'pattern': 'spiral', 'dwell_samples': 600}, "pattern must be 'grid' or 'points'"),
]
AIRSPEED_BAD = [-5.0, 0.0, float('nan'), float('inf'), 61.0, 1000.0]


def _call(env, srv_type, name, requests):
    p = start([PEER, srv_type, name, json.dumps(requests)], env)
    _, out, err = stop(p, timeout=120) if p.wait(timeout=120) is None else (p.returncode, *p.communicate())
    assert p.returncode == 0, err
    return [json.loads(line) for line in out.splitlines() if line.startswith('{')]


@pytest.fixture
def vibrometer(ros_env):
    p = start(['-m', 'vibrometer.node'], ros_env)
    yield p
    stop(p)


def test_set_scan_refuses_what_it_cannot_honour_and_lives_on(vibrometer, ros_env):
    requests = [r for r, _ in SCAN_BAD] + [{'pattern': 'grid', 'grid_nx': 4, 'grid_ny': 4, 'dwell_samples': 600}]
    answers = _call(ros_env, 'delta_wing_msgs/srv/SetScan', '/vibrometer/set_scan', requests)
    assert len(answers) == len(requests)
    for (req, words), a in zip(SCAN_BAD, answers):
        assert a['accepted'] is False and a['reason'].startswith('refused: ') and words in a['reason'], (req, a)
        assert a['seconds'] < 2.0, a   # refused at once, the executor not blocked
    assert answers[-1]['accepted'] is True, answers[-1]   # the node is alive and takes a good scan
    assert vibrometer.poll() is None


def test_generator_set_airspeed_refuses_outside_the_rigs_range(ros_env):
    gen = start(['-m', 'gust_generator.node', '--ros-args', '-p', 'config_file:=harmonic.yaml'], ros_env)
    try:
        answers = _call(ros_env, 'delta_wing_msgs/srv/SetAirspeed', '/gust_generator/set_airspeed',
                        [{'airspeed_mps': U} for U in AIRSPEED_BAD] + [{'airspeed_mps': 30.0}])
    finally:
        code, _, err = stop(gen)
    for U, a in zip(AIRSPEED_BAD, answers):
        assert a['accepted'] is False and 'airspeed must be finite and in (0, 60] m/s' in a['reason'], (U, a)
    assert answers[-1]['accepted'] is True and 'U = 30 m/s' in answers[-1]['reason']
    assert 'Traceback' not in err
