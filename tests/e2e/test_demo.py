"""End to end: the tunnel experiment of `make demo` through the whole node graph and the report."""
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from rosbags.highlevel import AnyReader

from rigtest.rig import TOP, rig

SCENARIO = os.path.join(TOP, 'ros_ws', 'src', 'deltawing_bringup', 'scenarios', 'tunnel_20ms_rsc_sweep.yaml')


@pytest.fixture(scope='module')
def demo_bag(tmp_path_factory, ros_domain_id):
    """The bag of `make demo`'s scenario, recorded once for this module."""
    from deltawing_bringup.ros_env import private_env
    bag = str(tmp_path_factory.mktemp('demo') / 'bag')
    p = rig(['launch', SCENARIO, '--record', bag], private_env(ros_domain_id))
    p.wait(timeout=600)
    assert p.returncode == 0, p.stdout.read() + p.stderr.read()
    return bag


def test_tunnel_experiment_records_report_and_vibrometer_truth(demo_bag, tmp_path, ros_env):
    """The 34 s RSC sweep at 20 m/s: 10 sweep periods found in the recorded gust, every plant
    step recorded, 600-sample vibrometer records whose rms equals the plant's own velocity rms at
    the measurement point over the same window (reference: the plant truth in /wing_state,
    shifted by the anti-alias filter's delay found by correlation; the sweep stays below 40 Hz,
    inside the 100 Hz pass band, so the filter must not change the rms by more than 1%)."""
    bag = demo_bag
    out = subprocess.run([sys.executable, '-m', 'deltawing_bringup.cli', 'report', bag, '--out',
                          str(tmp_path / 'report')], env=ros_env, capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    summary = json.loads((tmp_path / 'report' / 'summary.json').read_text())
    assert summary['sweep']['periods_found'] == 10 and abs(summary['sweep']['period_s'] - 3.4) < 0.01
    assert abs(summary['duration_s'] - 34.0) < 0.01
    assert (tmp_path / 'report' / 'spectra.png').stat().st_size > 10_000
    t_plant, w_dot, records = [], [], []
    with AnyReader([Path(bag)]) as reader:
        for c, _, raw in reader.messages():
            if c.topic == '/wing_state':
                m = reader.deserialize(raw, c.msgtype)
                t_plant.append((m.first_step_index + 1 + np.arange(len(m.w_dot_mps))) * m.dt_s)
                w_dot.append(np.asarray(m.w_dot_mps))
            elif c.topic == '/vibrometer/records':
                records.append(reader.deserialize(raw, c.msgtype))
    t_plant, w_dot = np.concatenate(t_plant), np.concatenate(w_dot)
    assert len(records) >= 12
    delays = []
    for r in records:
        v = np.asarray(r.velocity_mps)
        assert v.size == 600 and r.sample_rate_hz == 256.0 and r.status == 0
        t = r.first_sample_index / 256.0 + np.arange(600) / 256.0
        # the instrument's filter delays the signal: find the delay (0-50 ms) by correlation
        lags = np.arange(0.0, 0.05, 0.0005)
        corr = [np.dot(v, np.interp(t - lag, t_plant, w_dot)) for lag in lags]
        lag = lags[int(np.argmax(corr))]
        delays.append(lag)
        truth = np.interp(t - lag, t_plant, w_dot)
        assert abs(np.sqrt(np.mean(v ** 2)) / np.sqrt(np.mean(truth ** 2)) - 1) < 0.01, (r.sequence, lag)
    assert np.ptp(delays) <= 0.002  # one group delay for the whole run



def _count(bag):
    with AnyReader([Path(bag)]) as reader:
        return sum(1 for _ in reader.messages())


def test_the_demo_bag_flipped_mid_file_is_repaired_keeping_90_percent(demo_bag, tmp_path, ros_env):
    """Issue 14 must-show on a bag the graph recorded (not a synthetic one): 16 bytes inverted in
    the middle of the file cost one chunk only; bag info exits 1 naming it, bag repair keeps
    >= 90 % of the messages (reference count: rosbags reading the undamaged bag)."""
    bag = demo_bag
    total = _count(bag)
    flipped = str(tmp_path / 'flipped')
    shutil.copytree(bag, flipped)
    f = Path(flipped) / 'bag_0.mcap'
    data = bytearray(f.read_bytes())
    for k in range(16):
        data[len(data) // 2 + 97 * k] ^= 0xFF
    f.write_bytes(bytes(data))
    cli = [sys.executable, '-m', 'deltawing_bringup.cli', 'bag']
    info = subprocess.run(cli + ['info', flipped], env=ros_env, capture_output=True, text=True, timeout=60)
    assert info.returncode == 1 and 'DAMAGED' in info.stdout and 'Traceback' not in info.stderr, info
    fix = subprocess.run(cli + ['repair', flipped], env=ros_env, capture_output=True, text=True, timeout=120)
    assert fix.returncode == 0 and 'NOT complete' in fix.stdout, fix
    kept = _count(flipped)
    assert 0.9 * total <= kept < total, (kept, total)
