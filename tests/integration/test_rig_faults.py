"""Faults of the rig with real processes on a private domain: a dead gust generator, a dead plant,
refused airspeeds."""
import json
import os
import signal
import textwrap
import threading
import time

import numpy as np
import pytest

from delta_wing_sim.plant import build_plant
from gust_generator.sources.factory import build_source
from delta_wing_msgs.msg import RigStatus

from rigtest.procs import start, stop
from rigtest.rig import rig

WATCHER = os.path.join(os.path.dirname(__file__), 'peers', 'wing_watcher.py')
HARMONIC = {'mode': 'harmonic', 'frequency_hz': 10.0, 'amplitude_deg': 0.75}
FS = 20.0 / (0.381 / 15)


def _plant(env, *extra):
    return start(['-m', 'delta_wing_sim.node', '--ros-args', '-p', 'airspeed_mps:=20.0',
                  '-p', 'stall_timeout_s:=1.0', *extra], env)


def _generator(env, duration_s, pacing='live'):
    return start(['-m', 'gust_generator.node', '--ros-args',
                  '-p', "config_yaml:='{mode: harmonic, frequency_hz: 10.0, amplitude_deg: 0.75}'",
                  '-p', 'airspeed_mps:=20.0', '-p', 'chunk_size:=64', '-p', 'window_samples:=1024',
                  '-p', f'pacing:={pacing}', '-p', f'duration_s:={duration_s}',
                  '-p', 'start_after_subscribers:=1'], env)


def _watcher(env, out_dir, max_s, speeds=(), call_after=0):
    p = start([WATCHER, str(out_dir), str(max_s), json.dumps(list(speeds)), str(call_after)], env)
    end = time.monotonic() + 60
    while not (out_dir / 'ready').exists():
        assert p.poll() is None and time.monotonic() < end, p.communicate()
        time.sleep(0.1)
    return p


def _events(out_dir):
    path = out_dir / 'events.jsonl'
    return [json.loads(line) for line in path.read_text().splitlines()] if path.exists() else []


def _wait_for(out_dir, pred, timeout, what, procs=()):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        for e in _events(out_dir):
            if pred(e):
                return e
        for p in procs:
            assert p.poll() is None, f'{what}: a process died: {p.communicate()[1][-2000:]}'
        time.sleep(0.1)
    raise AssertionError(f'timed out waiting for {what}; events: {_events(out_dir)[-5:]}')


def _library(duration_s):
    n = int(round(duration_s * FS))
    gust = build_source(HARMONIC, FS).samples(0, n, FS)
    return build_plant(20.0, form='rom', nonlinear=True, inplane_option='modes').run(gust)


def _rows_q(rows):
    rows = sorted(rows, key=lambda r: r['first'])
    return rows, np.concatenate([np.asarray(r['q']).reshape(r['n'], -1) for r in rows])


def test_killed_generator_plant_holds_reports_and_resumes_without_gap(tmp_path, ros_env):
    """Reference: the library plant run without interruption on the library gust (5 s, 10 Hz
    harmonic): the generator is SIGKILLed mid-run (live pacing); the plant holds (its sim time
    does not advance) and reports FAULT 'waiting for gust' after its stall timeout; a new
    generator reads the plant's latched /plant/progress and resumes at its next sample with
    sequence + 1: the wing states are contiguous (no gap, no duplicate), the gust sequence numbers
    continue by +1 across the restart, and every state equals the library's to 1e-12 relative."""
    duration = 5.0
    plant = _plant(ros_env)
    watcher = _watcher(ros_env, tmp_path, 120)
    gen = _generator(ros_env, duration)
    gen2 = None
    try:
        _wait_for(tmp_path, lambda e: e.get('sim_time_s', 0) >= 1.5 and 'chunks' in e and 'state' not in e,
                  40, 'the run to reach 1.5 s', (plant, watcher, gen))
        os.killpg(gen.pid, signal.SIGKILL)
        gen.wait(timeout=10)
        stall = _wait_for(tmp_path, lambda e: e.get('state') == RigStatus.STATE_FAULT
                          and 'waiting for gust' in e['reason'], 10, 'the stall report', (plant, watcher))
        time.sleep(1.5)   # holding: no new state, no new samples
        held = _events(tmp_path)
        assert stall['sim_time_s'] < duration - 1.0
        assert max(e['chunks'] for e in held) == stall['chunks'], held[-5:]   # no sample invented
        assert held[-1] == stall   # still holding, still reporting the stall
        gen2 = _generator(ros_env, duration)
        _wait_for(tmp_path, lambda e: e.get('reason') == 'stream ended', 40, 'the end of the stream',
                  (plant, watcher, gen2))
        watcher.wait(timeout=30)
    finally:
        logs = {name: stop(p)[2] for name, p in (('gen2', gen2), ('watcher', watcher), ('plant', plant))
                if p is not None}
    assert gen2 is not None
    gerr, perr = logs['gen2'], logs['plant']
    res = json.loads((tmp_path / 'result.json').read_text())
    rows, q = _rows_q(res['rows'])
    firsts = [r['first'] for r in rows]
    assert firsts[0] == 0 and all(b == a + r['n'] for a, b, r in zip(firsts, firsts[1:], rows))
    assert len(set(firsts)) == len(firsts)
    assert [r['gust_seq'] for r in rows] == list(range(len(rows)))
    ref = _library(duration)
    assert q.shape == ref.q.shape
    assert np.abs(q - ref.q).max() <= 1e-12 * np.abs(ref.q).max()
    states = [(s['state'], s['reason']) for s in res['statuses']]
    i = next(k for k, s in enumerate(states) if 'waiting for gust' in s[1])
    assert any(s[0] == RigStatus.STATE_RUNNING for s in states[i + 1:])   # resumed
    assert 'resumed at sample' in gerr
    assert 'already consumed' not in perr and 'missing' not in perr   # no duplicate, no gap offered


def test_refused_airspeed_leaves_the_run_unchanged(tmp_path, ros_env):
    """Reference: the library plant at 20 m/s without any airspeed change, and the service's own
    rule (finite, in (0, 60] m/s): NaN, -5, 0, +inf and 100 m/s, called from a peer process
    mid-run, are each refused with the reason; the wing states equal the undisturbed run to
    1e-12 relative and every chunk still says U = 20 m/s."""
    duration = 3.0
    bad = [float('nan'), -5.0, 0.0, float('inf'), 100.0]
    plant = _plant(ros_env)
    watcher = _watcher(ros_env, tmp_path, 90, bad, call_after=5)
    gen = _generator(ros_env, duration)
    try:
        watcher.wait(timeout=90)
    finally:
        for p in (gen, watcher, plant):
            code, out, err = stop(p)
    res = json.loads((tmp_path / 'result.json').read_text())
    assert res['done'], res['statuses']
    answers = res['answers']
    assert len(answers) == len(bad) and all(a is not None and not a[0] for a in answers), answers
    assert all('refused: airspeed must be finite and in (0, 60] m/s' in a[1] and a[2] == 20.0 for a in answers)
    rows, q = _rows_q(res['rows'])
    assert {r['U'] for r in rows} == {20.0}
    ref = _library(duration)
    assert q.shape == ref.q.shape
    assert np.abs(q - ref.q).max() <= 1e-12 * np.abs(ref.q).max()


def test_killed_plant_ends_the_live_run_within_10_s(tmp_path, ros_env):
    """Reference: the launcher's contract (issue 14, must-show): the plant SIGKILLed mid-run (live)
    ends the launcher within 10 s with exit 1 naming the plant, and no process of the graph is left."""
    path = tmp_path / 'scenario.yaml'
    path.write_text(textwrap.dedent("""
        name: plant-dies
        pacing: live
        nodes:
          gust_generator:
            parameters: {config_file: harmonic.yaml, airspeed_mps: 20.0, chunk_size: 64, duration_s: 60.0}
          delta_wing_sim:
            parameters: {airspeed_mps: 20.0}
          vibrometer:
            parameters: {scan_mode: single}
        """))
    p = rig(['launch', str(path), '--log-dir', str(tmp_path / 'logs')], ros_env)
    lines = []
    reader = threading.Thread(target=lambda: lines.extend(iter(p.stdout.readline, '')), daemon=True)
    reader.start()

    def wait_line(pred, timeout):
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            hit = next((ln for ln in list(lines) if pred(ln)), None)
            if hit:
                return hit
            assert p.poll() is None, ''.join(lines)
            time.sleep(0.1)
        raise AssertionError('timed out; launcher said:\n' + ''.join(lines))

    try:
        wait_line(lambda ln: 'delta_wing_sim: state 1' in ln, 60)
        pids = {ln.split('started ')[1].split(' ')[0]: int(ln.split('(pid ')[1].split(')')[0])
                for ln in list(lines) if '] started ' in ln}
        time.sleep(1.0)
        t_kill = time.monotonic()
        os.kill(pids['delta_wing_sim'], signal.SIGKILL)
        p.wait(timeout=30)
        t_end = time.monotonic() - t_kill
        reader.join(timeout=10)
    finally:
        if p.poll() is None:
            stop(p)
    out = ''.join(lines)
    assert t_end <= 10.0, f'{t_end:.1f} s\n{out}'
    assert p.returncode == 1, out
    assert 'FAILED: delta_wing_sim exited with code -9' in out and 'run failed: delta_wing_sim' in out
    for name in ('gust_generator', 'vibrometer'):
        with pytest.raises(ProcessLookupError):
            os.kill(pids[name], 0)
