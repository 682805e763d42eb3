"""Soak: a long live run at 44 m/s (the limit cycle) with recorder and dashboard (issue 14).

`./rig launch` of a live scenario: the RSC sweep at 44 m/s repeated for SECONDS (default 600),
the nonlinear ROM plant starting from w/h = 0.1 so the LCO develops, the vibrometer near the tip,
the recorder, and the Rerun bridge serving the live dashboard on localhost. While it runs the RSS
of every process (node, recorder, launcher) is sampled from /proc every 10 s. Printed JSON: lost
chunks (sequence gaps of every stream), lag behind the wall clock and its growth (first vs last
60 s), gust-to-vibrometer latency, RSS of each process at start (after 20 s) and at the end, and
the machine; every_60s_mib is each process's RSS once a minute (a plateau is flat memory). Run:
source tools/env.sh && python bench/bench_soak.py [SECONDS]
"""
import json
import os
import subprocess
import sys
import tempfile
import threading
import time

HERE = os.path.dirname(os.path.abspath(__file__))
TOP = os.path.dirname(HERE)
sys.path.insert(0, HERE)
sys.path.insert(0, os.path.join(TOP, 'tests'))
from machine import machine_info  # noqa: E402
from rigtest import live  # noqa: E402

SCENARIO = '''
name: soak-44ms-{seconds:g}s
description: RSC sweep at 44 m/s (LCO), live, {seconds:g} s, recorder and dashboard
pacing: live
stop_when: end_of_stream
nodes:
  gust_generator:
    parameters:
      config_yaml: "{{mode: rsc-sweep, periods: {periods}}}"
      airspeed_mps: 44.0
      chunk_size: 128
      window_samples: 4096
      duration_s: {seconds}
  delta_wing_sim:
    parameters: {{airspeed_mps: 44.0, initial_w_over_h: 0.1}}
  vibrometer:
    parameters: {{scan_mode: single}}
'''


def rss_kib(pid):
    try:
        with open(f'/proc/{pid}/status') as f:
            return next(int(line.split()[1]) for line in f if line.startswith('VmRSS:'))
    except (FileNotFoundError, StopIteration, ProcessLookupError):
        return None


def main():
    seconds = float(sys.argv[1]) if len(sys.argv) > 1 else 600.0
    work = tempfile.mkdtemp(prefix='bench-soak-')
    path = os.path.join(work, 'soak.yaml')
    with open(path, 'w') as f:
        f.write(SCENARIO.format(seconds=seconds, periods=int(seconds / 3.4) + 2))
    bag = os.path.join(work, 'bag')
    p = subprocess.Popen([sys.executable, '-m', 'deltawing_bringup.cli', 'launch', path, '--record', bag,
                          '--dashboard', 'serve', '--log-dir', os.path.join(work, 'logs')],
                         stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    lines, pids, samples = [], {'launcher': p.pid}, {}

    def read():
        for line in iter(p.stdout.readline, ''):
            lines.append(line)
            if '] started ' in line:
                pids[line.split('started ')[1].split(' ')[0]] = int(line.split('(pid ')[1].split(')')[0])
            if 'recorder pid' in line:
                pids['recorder'] = int(line.split('recorder pid ')[1].split(')')[0])
    reader = threading.Thread(target=read, daemon=True)
    reader.start()
    t0 = time.monotonic()
    while p.poll() is None:
        time.sleep(10.0)
        for name, pid in list(pids.items()):
            kib = rss_kib(pid)
            if kib is not None:
                samples.setdefault(name, []).append((round(time.monotonic() - t0, 1), kib))
    reader.join(timeout=10)
    if p.returncode != 0:
        print(''.join(lines[-60:]), file=sys.stderr)
        return 1
    a = live.analyse(bag)
    rss = {n: {'start_mib': round(s[min(1, len(s) - 1)][1] / 1024, 1), 'end_mib': round(s[-1][1] / 1024, 1),
               'max_mib': round(max(k for _, k in s) / 1024, 1), 'samples': len(s),
               'every_60s_mib': [round(k / 1024, 1) for t, k in s if int(t) % 60 < 10]} for n, s in samples.items()}
    result = {'benchmark': 'soak: live 44 m/s LCO with recorder and dashboard', 'seconds': seconds,
              'machine': machine_info(), 'lost_chunks': {k: len(v) for k, v in a['sequence_gaps'].items()},
              'counts': a['counts'], 'sim_seconds': a['sim_seconds'], 'wall_seconds': a['wall_seconds'],
              'lag_s': a['lag_s'], 'latency_s': a['latency_s'], 'rss': rss, 'bag': bag}
    print(json.dumps(result, indent=2))
    return 0


if __name__ == '__main__':
    sys.exit(main())
