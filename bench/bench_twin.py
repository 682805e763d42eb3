"""The digital twin at 44 m/s, live (issue 17 benchmark): follower compute speed and latency.

1. A 44 m/s rig run (scenarios/tunnel_44ms_rsc_sweep.yaml, batch, the LCO with the RSC sweep) is
   recorded: the "tunnel" this benchmark plays.
2. A sender (this script, the documented UDP frame through tunnel/emulator.py, paced to wall time at
   real speed, each datagram's send time logged) plays it as the emulated rig's DAQ would, into a
   live graph started by `rig launch`: ingest -> follower plant (/model) -> model vibrometer ->
   twin_residuals, with the Rerun dashboard saving an .rrd and the recorder.
3. Printed JSON: the follower's compute speed (seconds of stream per CPU second of its worker
   thread's resampling and plant steps, as the node reports it at the end; goal >= 20), the same per
   CPU second of the whole plant process (message building and DDS included), the tunnel sample -> predicted
   record latency (recorder log time of a /model/vibrometer/records message minus the send time of
   the datagram holding that record's last sample; goal p99 < 100 ms) for the shipped channel map
   (0.1 s gust chunks) and for 0.05 and 0.02 s chunks, CPU shares, and the machine. Run:
    source tools/env.sh && python bench/bench_twin.py [SECONDS]
"""
import json
import math
import os
import subprocess
import sys
import tempfile
import threading
import time

import numpy as np
import yaml

HERE = os.path.dirname(os.path.abspath(__file__))
TOP = os.path.dirname(HERE)
sys.path.insert(0, HERE)
from machine import machine_info  # noqa: E402

SCENARIOS = os.path.join(TOP, 'ros_ws', 'src', 'deltawing_bringup', 'scenarios')
MAP = os.path.join(TOP, 'ros_ws', 'src', 'deltawing_bringup', 'config', 'channel_map_emulated.yaml')
PORT = 56950


def cpu_seconds(pid):
    with open(f'/proc/{pid}/stat') as f:
        fields = f.read().rsplit(')', 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf('SC_CLK_TCK')


def rig(*args, **kw):
    return subprocess.run([sys.executable, '-m', 'deltawing_bringup.cli', *args], text=True, capture_output=True,
                          **kw)


def make_source_bag(work, seconds):
    bag = os.path.join(work, 'tunnel44')
    r = rig('launch', os.path.join(SCENARIOS, 'tunnel_44ms_rsc_sweep.yaml'), '--set',
            f'gust_generator.duration_s={seconds}', '--record', bag, '--log-dir', os.path.join(work, 'logs44'))
    if r.returncode != 0:
        raise SystemExit(f'the 44 m/s run failed:\n{r.stdout}\n{r.stderr}')
    return bag


def write_map(work, chunk_s):
    cmap = yaml.safe_load(open(MAP))
    cmap['daq']['port'] = PORT
    cmap['records']['chunk_s'] = chunk_s
    path = os.path.join(work, f'map_{chunk_s:g}.yaml')
    with open(path, 'w') as f:
        yaml.safe_dump(cmap, f)
    return path


def scenario(work, map_path, rrd):
    path = os.path.join(work, f'twin_{os.path.basename(map_path)}')
    sc = {'name': 'bench-twin', 'pacing': 'live', 'stop_when': 'end_of_stream', 'nodes': {
        'ingest': {'parameters': {'map': map_path, 'wait_timeout_s': 60.0, 'idle_end_s': 1.0}},
        'delta_wing_sim': {'parameters': {'follow': True, 'namespace': '/model', 'form': 'rom', 'nonlinear': True,
                                          'airspeed_mps': 44.0}},
        'vibrometer': {'parameters': {'follow_records': True, 'namespace': '/model'}},
        'twin_residuals': {'parameters': {}},
        'rerun_bridge': {'parameters': {'save': rrd}}}}
    with open(path, 'w') as f:
        yaml.safe_dump(sc, f)
    return path


def send(cmap, signals, seconds, log):
    """Play the signals as DAQ datagrams paced to wall time; log (first_index, n, send time)."""
    import socket

    from deltawing_bringup.tunnel.emulator import Datagrams, volts
    fs, block = cmap.daq['sample_rate_hz'], cmap.daq['block_samples']
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_SNDBUF, 8 << 20)
    dg = Datagrams(fs)
    t0 = time.monotonic() + 0.2
    for b in range(int(seconds * fs / block)):
        due = t0 + (b + 1) * block / fs   # a block leaves once its last sample was taken
        while time.monotonic() < due:
            time.sleep(max(0.0, min(0.002, due - time.monotonic())))
        for d in dg.datagrams(b * block, volts(cmap, signals, b * block, block)):
            sock.sendto(d, ('127.0.0.1', PORT))
        log.append((b * block, block, time.time()))


def run_twin(work, source_bag, chunk_s, seconds):
    from deltawing_bringup.tunnel.channel_map import load as load_map
    from deltawing_bringup.tunnel.emulator import signals_from_bag
    map_path = write_map(work, chunk_s)
    cmap = load_map(map_path)
    duration, signals = signals_from_bag(source_bag, cmap)
    seconds = min(seconds, duration)
    rrd = os.path.join(work, f'twin_{chunk_s:g}.rrd')
    bag = os.path.join(work, f'twin_{chunk_s:g}')
    p = subprocess.Popen([sys.executable, '-m', 'deltawing_bringup.cli', 'launch', scenario(work, map_path, rrd),
                          '--record', bag, '--log-dir', os.path.join(work, f'logs_{chunk_s:g}')],
                         stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    lines, pid = [], {}

    def read():
        for line in iter(p.stdout.readline, ''):
            lines.append(line)
            for name in ('delta_wing_sim', 'ingest', 'vibrometer', 'twin_residuals', 'rerun_bridge'):
                if f'] started {name} (pid ' in line:
                    pid[name] = int(line.split('(pid ')[1].split(')')[0])
    threading.Thread(target=read, daemon=True).start()
    t_wait = time.monotonic() + 120
    while len(pid) < 5:   # every node started
        if p.poll() is not None or time.monotonic() > t_wait:
            raise SystemExit(''.join(lines))
        time.sleep(0.1)
    time.sleep(8.0)   # the plant loads its model, recorder, model vibrometer and bridge match the topics
    cpu0 = {k: cpu_seconds(v) for k, v in pid.items()}
    w0 = time.monotonic()
    log = []
    send(cmap, signals, seconds, log)
    w1 = time.monotonic()
    time.sleep(1.0)
    cpu1 = {k: cpu_seconds(v) for k, v in pid.items() if os.path.exists(f'/proc/{v}')}
    try:
        p.wait(timeout=120)
    except subprocess.TimeoutExpired:
        p.kill()
        raise SystemExit('the twin run did not end:\n' + ''.join(lines))
    from deltawing_bringup.bag.contents import load
    c = load(bag)
    fs, block = cmap.daq['sample_rate_hz'], cmap.daq['block_samples']
    sent = {first // block: t for first, _, t in log}
    lat = []
    for t_log, m in c.decoded('/model/vibrometer/records'):
        if m.status != 0:
            continue
        t_last = m.header.stamp.sec + m.header.stamp.nanosec * 1e-9 + (len(m.velocity_mps) - 1) / m.sample_rate_hz
        b = int(math.ceil(t_last * fs - 1e-6)) // block
        if b in sent:
            lat.append(t_log * 1e-9 - sent[b])
    lat = np.array(lat)
    share = {k: round((cpu1[k] - cpu0[k]) / (w1 - w0), 3) for k in cpu1}
    plant_cpu = cpu1.get('delta_wing_sim', math.nan) - cpu0.get('delta_wing_sim', math.nan)
    from deltawing_bringup.twin.report import read_twin, twin_summary
    t = read_twin(bag)
    s = twin_summary(t['measured'], t['model'], t['residuals']) or {}
    import re
    said = [m for ln in lines for m in re.findall(r'delta_wing_sim: state 0 \(stream ended: .*?([0-9.]+) s of stream in '
                                                  r'([0-9.]+) s of follower compute .*?\+ ([0-9.]+) s publishing', ln)]
    span, compute, publishing = (float(v) for v in said[-1]) if said else (math.nan,) * 3
    return {'gust_chunk_s': chunk_s, 'stream_s': round(seconds, 2), 'launch_exit': p.returncode,
            'follower_compute_x_real_time': round(span / compute, 1) if compute > 0 else None,
            'follower_thread_cpu_s': {'stepping': compute, 'publishing': publishing, 'stream_s': span},
            'plant_process_stream_s_per_cpu_s': round(seconds / plant_cpu, 1) if plant_cpu > 0 else None,
            'cpu_share_of_one_core': share,
            'latency_s': {'definition': 'recorder log time of a predicted record - send time of the datagram '
                                        'holding its last sample', 'n': int(lat.size),
                          'p50': float(np.percentile(lat, 50)) if lat.size else None,
                          'p99': float(np.percentile(lat, 99)) if lat.size else None,
                          'max': float(lat.max()) if lat.size else None},
            'measured_over_model_rms': (s.get('measured_over_model_rms') or {}).get('overall'),
            'record_pairs': s.get('pairs')}


def main():
    seconds = float(sys.argv[1]) if len(sys.argv) > 1 else 60.0
    work = tempfile.mkdtemp(prefix='bench-twin-')
    source = make_source_bag(work, seconds + 2.0)
    runs = [run_twin(work, source, chunk, seconds) for chunk in (0.1, 0.05, 0.02)]
    print(json.dumps({'benchmark': 'digital twin at 44 m/s, live: follower speed and sample -> prediction latency',
                      'machine': machine_info(), 'runs': runs, 'work_dir': work}, indent=2))
    return 0


if __name__ == '__main__':
    sys.exit(main())
