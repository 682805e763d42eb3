"""./rig launch: nodes as processes on a private domain, recording, failures, signals, bad files."""
import os
import signal
import subprocess
import sys
import textwrap
import threading
import time

import yaml

from rigtest.procs import stop
from rigtest.rig import TOP, rig

GUST_SCENARIO = os.path.join(TOP, 'ros_ws', 'src', 'deltawing_bringup', 'scenarios', 'gust_rsc_sweep.yaml')


def _info(bag, env):
    out = subprocess.run([sys.executable, '-m', 'deltawing_bringup.cli', 'bag', 'info', bag, '--json'],
                         env=env, capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    return yaml.safe_load(out.stdout)


def test_shipped_gust_scenario_records_the_whole_stream(tmp_path, ros_env):
    """Reference: the scenario's own numbers: 34 s at U/dx = 787.4 samples/s in 64-sample chunks
    is ceil(26772 / 64) = 419 chunks, all in the bag, no sequence gap, scenario in the metadata."""
    bag = str(tmp_path / 'gust')
    p = rig(['launch', GUST_SCENARIO, '--record', bag], ros_env)
    code, out, err = stop(p, timeout=180) if p.wait(timeout=180) is None else (p.returncode, *p.communicate())
    assert code == 0, out + err
    info = _info(bag, ros_env)
    gust = info['topics']['/gust']
    assert gust['count'] == 419 and gust['sequence_gaps'] == [] and gust['sequence_first_last'] == [0, 418]
    assert info['custom_data']['scenario'] == 'gust-rsc-sweep'
    assert 'run complete' in out


def _scenario(tmp_path, text):
    path = tmp_path / 'scenario.yaml'
    path.write_text(textwrap.dedent(text))
    return str(path)


def test_failed_node_ends_the_run_with_its_reason(tmp_path, ros_env):
    """A node that dies at start (a module the contract has no table for, given a bad value it
    refuses itself) ends the whole run within seconds: named with its one-line reason and its log,
    the healthy node stopped, exit 1 (issue 14: a run that cannot finish does not wait)."""
    path = _scenario(tmp_path, """
        name: one-broken
        nodes:
          gust_generator:
            parameters: {config_file: harmonic.yaml, duration_s: 30.0, window_samples: 0, pacing: live}
          broken:
            module: gust_generator.node
            parameters: {pacing: warp}
        """)
    t0 = time.monotonic()
    p = rig(['launch', path], ros_env)
    p.wait(timeout=120)
    out = p.stdout.read()
    assert p.returncode == 1, out
    assert "FAILED: broken exited with code 2: gust_generator: cannot start: gust_generator.pacing: must be one of " \
           "'batch', 'live', got 'warp'" in out, out
    assert 'stopping: broken exited with code 2' in out and 'run failed: broken' in out
    assert time.monotonic() - t0 < 25   # not the 30 s stream of the healthy node


def test_sigterm_stops_everything_and_finalises_the_bag(tmp_path, ros_env):
    """SIGTERM mid-run: every node stopped, the recorder last, the bag whole; exit 0."""
    path = _scenario(tmp_path, """
        name: long-live
        pacing: live
        nodes:
          gust_generator:
            parameters: {config_file: rsc.yaml, duration_s: 300.0}
        """)
    bag = str(tmp_path / 'bag')
    p = rig(['launch', path, '--record', bag], ros_env)
    lines = []
    reader = threading.Thread(target=lambda: lines.extend(iter(p.stdout.readline, '')), daemon=True)
    reader.start()
    end = time.monotonic() + 90
    # streaming: RUNNING (1) or SWEEPING (2), the RSC sweep here
    while not any('gust_generator: state 1' in ln or 'gust_generator: state 2' in ln for ln in list(lines)):
        assert p.poll() is None and time.monotonic() < end, ''.join(lines)
        time.sleep(0.1)
    time.sleep(4.0)          # the 1.5 s start gate, then ~2.5 s of live gust: ~30 chunks of 64 samples
    p.send_signal(signal.SIGTERM)
    p.wait(timeout=90)
    reader.join(timeout=10)
    out = ''.join(lines)
    assert p.returncode == 0, out
    assert 'stopping: SIGTERM received' in out and 'bag finalised' in out
    info = _info(bag, ros_env)
    assert info['files'][0]['complete'] and info['topics']['/gust']['sequence_gaps'] == []
    assert info['topics']['/gust']['count'] >= 10
    assert subprocess.run(['pgrep', '-f', '--', f'--params-file {tmp_path}'], capture_output=True).stdout == b''


def test_bad_scenario_names_key_and_line(tmp_path, ros_env):
    """One clear message with file, line and key; exit 2; no traceback."""
    path = _scenario(tmp_path, """
        name: typo
        nodes:
          gust_generator:
            parameters: {airspeed_mps: 20.0}
        timeline:
          - {at_s: 1.0, action: set_gust, config: {mode: harmonic}}
          - {at_s: 2.0, action: explode}
        """)
    out = subprocess.run([sys.executable, '-m', 'deltawing_bringup.cli', 'launch', path], env=ros_env,
                         capture_output=True, text=True, timeout=60)
    assert out.returncode == 2
    assert f"{path}:8: unknown action 'explode'" in out.stderr and 'Traceback' not in out.stderr
    path = _scenario(tmp_path, "name: x\nnodez: {}\n")
    out = subprocess.run([sys.executable, '-m', 'deltawing_bringup.cli', 'launch', path], env=ros_env,
                         capture_output=True, text=True, timeout=60)
    assert out.returncode == 2 and f"{path}:2: unknown key 'nodez'" in out.stderr


def test_diverged_plant_ends_the_run_with_its_reason(tmp_path, ros_env):
    """Reference: the plant's own divergence check (linear ROM at 44 m/s, above the 38.7 m/s flutter
    speed, grows without bound): the launcher ends the run naming the divergence instead of waiting
    for a stream the back-pressured generator can never finish, and exits 1 (not completed)."""
    path = _scenario(tmp_path, """
        name: diverges
        pacing: batch
        nodes:
          gust_generator:
            parameters: {config_file: harmonic.yaml, airspeed_mps: 44.0, duration_s: 30.0}
          delta_wing_sim:
            parameters: {airspeed_mps: 44.0, nonlinear: false}
        """)
    p = rig(['launch', path], ros_env)
    p.wait(timeout=120)
    out = p.stdout.read()
    assert 'stopping: delta_wing_sim diverged: |w/h| exceeded the divergence bound' in out, out
    assert p.returncode == 1, out + p.stderr.read()   # the run did not complete its stream


def test_timeline_action_without_its_node_is_skipped_and_the_stream_released(tmp_path, ros_env):
    """A set_scan with no vibrometer in the graph: after the service wait it is skipped with a
    message, the batch stream's hold at that time is released, and the stream runs to its end
    (the scenario's own sample count: 3 s at 787.4 Hz in 64-sample chunks plus the chunk cut at
    the hold = ceil(2362 / 64) + 1 = 38 chunks, no gap)."""
    path = _scenario(tmp_path, """
        name: no-vibrometer
        pacing: batch
        nodes:
          gust_generator:
            parameters: {config_file: harmonic.yaml, airspeed_mps: 20.0, duration_s: 3.0, window_samples: 0}
        timeline:
          - {at_s: 1.0, action: set_scan, scan: {pattern: points, x_m: [0.3], y_m: [0.1]}}
        """)
    bag = str(tmp_path / 'bag')
    p = rig(['launch', path, '--record', bag], ros_env)
    p.wait(timeout=120)
    out = p.stdout.read()
    assert p.returncode == 0, out + p.stderr.read()
    assert 'set_scan: service /vibrometer/set_scan not available; skipped' in out
    assert 'every node finished its stream' in out   # released: the stream went on past 1 s
    gust = _info(bag, ros_env)['topics']['/gust']
    assert gust['count'] == 38 and gust['sequence_gaps'] == [], gust
