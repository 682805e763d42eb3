"""The twin_residuals node as a process over DDS (issue #17): a publisher process sends the record
pairs of rigtest/twin_records.py, a watcher process takes /twin/residuals and /twin/status.
References: numpy rms of the sent velocities, scipy.signal.welch of the sent record, the Welch
frequency grid (numpy.fft.rfftfreq), exact algebra for the record scaled by 1.5 (ratio and |H1|
ratio 1.5, disagreement ln 1.5), and the pairs' design (third above the bound in a row: WARNING;
an invalidated prediction: not compared; a measurement without prediction: lost)."""
import json
import math
import os

import numpy as np
import pytest
from scipy import signal

from rigtest.procs import start, stop
from rigtest.twin_records import FS, pairs
from deltawing_contract.parameters import table

BOUND = table('twin_residuals')['bound'].default   # the node runs with its defaults

PEER = os.path.join(os.path.dirname(__file__), 'peers', 'twin_peer.py')
WARNING, IDLE, FAULT = 6, 0, 4


def _wait(proc, timeout=30.0):
    """(code, stdout, stderr) once the process has exited by itself (SIGINT after timeout)."""
    try:
        out, err = proc.communicate(timeout=timeout)
        return proc.returncode, out, err
    except Exception:   # noqa: BLE001 (TimeoutExpired): stop it, the assertions say what is missing
        return stop(proc)


def _rms(x):
    return float(np.sqrt(np.mean(np.square(x))))


@pytest.fixture(scope='module')
def run(tmp_path_factory, ros_domain_id):
    from deltawing_bringup.ros_env import private_env
    env = private_env(ros_domain_id)
    out = tmp_path_factory.mktemp('twin') / 'watch.json'
    watcher = start([PEER, 'watch', str(out), '25'], env)
    node = start(['-m', 'deltawing_bringup.twin_residuals_node', '--ros-args', '-p', 'pair_timeout_s:=1.0'], env)
    pub = start([PEER, 'pub', '20'], env)
    try:
        _, wout, werr = _wait(watcher)
        _, pout, perr = stop(pub)
    finally:
        code, nout, nerr = stop(node)
    assert out.exists(), wout + werr + nout + nerr
    assert 'Traceback' not in nerr + nout, nerr
    return json.loads(out.read_text()), nout + nerr


def test_residuals_are_the_records_numbers(run):
    got, log = run
    res = got['residuals']
    sent = pairs()
    assert [r['measured_sequence'] for r in res] == [0, 1, 2, 3], log
    assert [r['sequence'] for r in res] == [0, 1, 2, 3]
    f_ref = np.fft.rfftfreq(256, 1 / FS)
    for r, (m, p) in zip(res[:3], sent):
        assert r['scan_point_id'] == 'P0' and r['first_sample_index'] == m['first_sample_index']
        assert r['n_samples'] == 600
        assert r['measured_rms_mps'] == pytest.approx(_rms(m['velocity_mps']), rel=1e-12)
        assert r['model_rms_mps'] == pytest.approx(_rms(p['velocity_mps']), rel=1e-12)
        assert r['rms_ratio'] == pytest.approx(_rms(m['velocity_mps']) / _rms(p['velocity_mps']), rel=1e-12)
        assert r['residual_rms_mps'] == pytest.approx(_rms(m['velocity_mps'] - p['velocity_mps']), rel=1e-12)
        np.testing.assert_array_equal(r['frequency_hz'], f_ref)
        _, psd = signal.welch(m['velocity_mps'], fs=FS, window='hann', nperseg=256)
        np.testing.assert_allclose(r['measured_psd'], psd, rtol=1e-12)
        assert r['warning'] and r['disagreement'] > r['bound'] == BOUND
    r0 = res[0]
    assert r0['rms_ratio'] == pytest.approx(1.5, rel=1e-12)
    np.testing.assert_allclose(np.divide(r0['h1_measured_mag'], r0['h1_model_mag']), 1.5, rtol=1e-9)
    np.testing.assert_allclose(r0['h1_measured_phase_rad'], r0['h1_model_phase_rad'], rtol=0, atol=1e-9)
    assert r0['disagreement'] == pytest.approx(math.log(1.5), rel=1e-9)
    assert 0.75 < res[1]['rms_ratio'] < 0.95      # zeta 0.06 against 0.04: about sqrt(0.04 / 0.06)
    r3 = res[3]   # the invalidated prediction: reported, not compared
    assert r3['n_samples'] == 0 and math.isnan(r3['rms_ratio']) and len(r3['frequency_hz']) == 1 and math.isnan(r3['frequency_hz'][0]) and not r3['warning']


def test_status_warns_at_the_third_above_the_bound_then_idles_with_the_lost_record(run):
    got, log = run
    states = got['statuses']
    assert all(s['state'] != FAULT for s in states), states
    warn = [s for s in states if s['state'] == WARNING]
    assert warn, states
    assert warn[0]['reason'].startswith('point P0: disagreement ')
    assert f'> bound {BOUND:g} for 3 records in a row' in warn[0]['reason']
    last = states[-1]
    assert last['state'] == IDLE, states
    assert '4 pairs (1 not compared), 1 warnings, 1 lost, 0 waiting' in last['reason']
    assert last['sim_time_s'] == pytest.approx(6 * 600 / FS)    # the end of the lost (last) record
    assert 'lost: no model record within 1 s' in log
