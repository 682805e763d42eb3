"""Supervision with real processes (issue 14): kill -9 of each node type, of the recorder and of the
launcher; two launches on one domain. Reference: the launcher's contract in launch/launcher.py
(a run that cannot finish ends within seconds, non-zero, every child gone, nothing recorded lost)."""
import os
import signal
import subprocess
import sys
import textwrap
import threading
import time

import pytest
import yaml

from rigtest.procs import stop
from rigtest.rig import rig

LIVE = """
    name: supervised
    pacing: live
    nodes:
      gust_generator:
        parameters: {config_file: harmonic.yaml, airspeed_mps: 20.0, duration_s: 60.0}
      delta_wing_sim:
        parameters: {airspeed_mps: 20.0}
      vibrometer:
        parameters: {scan_mode: single}
    """
END_WITHIN_S = 10.0


class Launch:
    """A `rig launch` process whose output is read as it comes."""

    def __init__(self, args, env):
        self.p = rig(['launch', *args], env)
        self.lines = []
        self.reader = threading.Thread(target=lambda: self.lines.extend(iter(self.p.stdout.readline, '')),
                                       daemon=True)
        self.reader.start()

    @property
    def out(self):
        return ''.join(self.lines)

    def wait_line(self, pred, timeout):
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            hit = next((ln for ln in list(self.lines) if pred(ln)), None)
            if hit:
                return hit
            assert self.p.poll() is None, self.out + self.p.stderr.read()
            time.sleep(0.1)
        raise AssertionError('timed out; launcher said:\n' + self.out)

    def pids(self):
        pids = {ln.split('started ')[1].split(' ')[0]: int(ln.split('(pid ')[1].split(')')[0])
                for ln in list(self.lines) if '] started ' in ln}
        rec = next((ln for ln in list(self.lines) if 'recorder pid' in ln), None)
        if rec:
            pids['recorder'] = int(rec.split('recorder pid ')[1].split(')')[0])
        return pids


def _alive(pid):
    """Running (a zombie waiting for a reaper counts as gone)."""
    try:
        with open(f'/proc/{pid}/status') as f:
            return not any(line.startswith('State:') and 'Z' in line.split()[1] for line in f)
    except FileNotFoundError:
        return False


def _wait_gone(pids, timeout):
    end = time.monotonic() + timeout
    while time.monotonic() < end and any(_alive(p) for p in pids):
        time.sleep(0.1)
    return [p for p in pids if _alive(p)]


def _bag_info(bag, env):
    return subprocess.run([sys.executable, '-m', 'deltawing_bringup.cli', 'bag', 'info', bag, '--json'], env=env,
                          capture_output=True, text=True, timeout=120)


@pytest.mark.parametrize('victim', ['delta_wing_sim', 'gust_generator', 'vibrometer', 'recorder', 'launcher'])
def test_kill_9_ends_the_run_within_seconds_with_no_orphans(victim, tmp_path, ros_env):
    path = tmp_path / 'scenario.yaml'
    path.write_text(textwrap.dedent(LIVE))
    bag = str(tmp_path / 'bag')
    run = Launch([str(path), '--record', bag], ros_env)
    try:
        run.wait_line(lambda ln: 'vibrometer: state 1' in ln, 90)
        time.sleep(1.0)
        pids = run.pids()
        assert set(pids) == {'gust_generator', 'delta_wing_sim', 'vibrometer', 'recorder'}, run.out
        t_kill = time.monotonic()
        if victim == 'launcher':
            os.kill(run.p.pid, signal.SIGKILL)
        else:
            os.kill(pids[victim], signal.SIGKILL)
        run.p.wait(timeout=60)
        t_end = time.monotonic() - t_kill
        left = _wait_gone(list(pids.values()), END_WITHIN_S)
    finally:
        stop(run.p)
        for pid in run.pids().values():
            if _alive(pid):
                os.kill(pid, signal.SIGKILL)
    run.reader.join(timeout=10)
    assert left == [], f'orphans {left} after {victim} was killed:\n{run.out}'
    assert t_end <= END_WITHIN_S, f'{t_end:.1f} s:\n{run.out}'
    info = _bag_info(bag, ros_env)
    if victim == 'launcher':
        assert run.p.returncode == -signal.SIGKILL
        assert info.returncode == 0, info.stderr   # the recorder got SIGTERM and finalised the bag
    else:
        assert run.p.returncode == 1, run.out
        name = 'recorder' if victim == 'recorder' else victim
        assert f'FAILED: {"the recorder" if victim == "recorder" else name} exited with code -9' in run.out \
            or f'FAILED: {name} exited with code -9' in run.out, run.out
        assert f'run failed: {name}' in run.out, run.out
    if victim == 'recorder':   # torn: what was recorded is read, the loss named
        assert info.returncode != 0 and ('incomplete' in info.stderr + info.stdout), info.stdout + info.stderr
    elif victim != 'launcher':
        assert info.returncode == 0, info.stderr
        topics = yaml.safe_load(info.stdout)['topics']
        assert topics['/gust']['count'] > 0 and topics['/wing_state']['count'] > 0


def test_second_launch_on_a_used_domain_is_refused(tmp_path, ros_env):
    """Two runs on one domain would mix their bags: the second (same --domain-id) is refused before
    it starts anything (exit 2, one line naming the domain and the nodes on it); the first goes on."""
    path = tmp_path / 'scenario.yaml'
    path.write_text(textwrap.dedent(LIVE))
    from deltawing_bringup.ros_env import pick_domain_id
    domain = str(next(d for d in iter(pick_domain_id, None) if d != int(ros_env['ROS_DOMAIN_ID'])))
    first = Launch([str(path), '--domain-id', domain], ros_env)
    try:
        first.wait_line(lambda ln: 'delta_wing_sim: state 1' in ln, 90)
        second = subprocess.run([sys.executable, '-m', 'deltawing_bringup.cli', 'launch', str(path),
                                 '--domain-id', domain], env=ros_env, capture_output=True, text=True, timeout=60)
        assert second.returncode == 2, second.stdout + second.stderr
        assert second.stderr.count('\n') == 1 and f'ROS_DOMAIN_ID {domain} is in use' in second.stderr
        assert 'another rig run (launcher pid ' in second.stderr and 'Traceback' not in second.stderr
        assert 'started' not in second.stdout
        assert first.p.poll() is None
    finally:
        stop(first.p, timeout=60)
