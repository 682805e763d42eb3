"""Ingest throughput: 16 channels at 51.2 kHz over UDP on localhost (issue 15 benchmark).

A sender process (this script's child: the documented frame, tunnel/frame.py, float32, blocks of
128 samples = 400 datagrams/s, paced to wall time, each datagram's send time logged) feeds the
ingest node of a 16-channel map (gust probe, LDV, 14 other channels) run by `rig launch` with the
recorder. Printed JSON: datagrams sent / received / lost, datagram-to-publish latency p50/p99/max
(recorder log time of a GustChunk minus the send time of the datagram completing it), the ingest
process's CPU share of one core, and the machine. Run:
    source tools/env.sh && [BENCH_CHUNK_S=0.05] python bench/bench_ingest.py [SECONDS]
SECONDS: how long the sender streams [s] (default 600); BENCH_CHUNK_S: the map's records.chunk_s [s]
(default 0.05).
"""
import json
import os
import subprocess
import sys
import tempfile
import threading
import time

import numpy as np
import yaml

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
from machine import machine_info  # noqa: E402

FS, CHANNELS, BLOCK, PORT = 51200.0, 16, 128, 56900
#: records.chunk_s of the map [s] (env BENCH_CHUNK_S, default 0.05): one chunk of every stream (gust
#: probe x2 arrays + 14 channels) is 8 * 2560 * 16 = 320 KiB, inside Fast DDS's 512 KiB shared-memory
#: segment (deltawing_contract.limits.SHM_SEGMENT_BYTES); at 0.1 s (640 KiB) a tail in 100 ms steps
CHUNK_S = float(os.environ.get('BENCH_CHUNK_S', '0.05'))


def channel_map(path):
    channels = {'probe': {'role': 'gust_angle', 'index': 0, 'unit': 'deg', 'scale': 1.0},
                'ldv': {'role': 'ldv_velocity', 'index': 1, 'unit': 'mm/s', 'scale': 125.0,
                        'point': {'id': 'P001', 'x_m': 0.36195, 'y_m': 0.3429}}}
    for k in range(2, CHANNELS):
        channels[f'ai{k}'] = {'role': 'other', 'index': k, 'unit': 'V', 'scale': 1.0}
    with open(path, 'w') as f:
        yaml.safe_dump({'name': 'bench-16ch', 'airspeed_mps': 20.0, 'channels': channels, 'records': {'chunk_s': CHUNK_S},
                        'daq': {'sample_rate_hz': FS, 'n_channels': CHANNELS, 'source': 'udp', 'port': PORT,
                                'block_samples': BLOCK}}, f)


def sender(seconds, log_path):
    """Send the stream paced to wall time; write 'sequence first_index send_time' per datagram."""
    import socket

    from deltawing_bringup.tunnel.frame import encode
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_SNDBUF, 8 << 20)
    n_blocks = int(seconds * FS / BLOCK)
    t = np.arange(BLOCK) / FS
    f_ch = 5.0 + np.arange(CHANNELS)
    log = np.zeros((n_blocks, 2))
    t0 = time.monotonic() + 0.5
    for b in range(n_blocks):
        due = t0 + b * BLOCK / FS
        while time.monotonic() < due:
            time.sleep(max(0.0, min(0.002, due - time.monotonic())))
        v = 0.5 * np.sin(2 * np.pi * np.outer(b * BLOCK / FS + t, f_ch))
        sock.sendto(encode(b, b * BLOCK, FS, v), ('127.0.0.1', PORT))
        log[b] = (b * BLOCK, time.time())
    np.save(log_path, log)


def cpu_seconds(pid):
    with open(f'/proc/{pid}/stat') as f:
        fields = f.read().rsplit(')', 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf('SC_CLK_TCK')


def main():
    seconds = float(sys.argv[1]) if len(sys.argv) > 1 else 600.0
    work = tempfile.mkdtemp(prefix='bench-ingest-')
    mp, sc, bag = os.path.join(work, 'map.yaml'), os.path.join(work, 'sc.yaml'), os.path.join(work, 'bag')
    channel_map(mp)
    with open(sc, 'w') as f:
        f.write(f'name: bench-ingest\npacing: live\nnodes:\n  ingest:\n    parameters: {{map: {mp}, idle_end_s: 2.0}}\n')
    p = subprocess.Popen([sys.executable, '-m', 'deltawing_bringup.cli', 'launch', sc, '--record', bag,
                          '--log-dir', os.path.join(work, 'logs')], stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                         text=True)
    lines, pid = [], {}

    def read():
        for line in iter(p.stdout.readline, ''):
            lines.append(line)
            if '] started ingest' in line:
                pid['ingest'] = int(line.split('(pid ')[1].split(')')[0])
    threading.Thread(target=read, daemon=True).start()
    while not any('ingest: state 0' in ln for ln in lines):
        if p.poll() is not None:
            print(''.join(lines), file=sys.stderr)
            return 1
        time.sleep(0.1)
    time.sleep(2.0)   # the recorder matches the ingest's topics
    c0, w0 = cpu_seconds(pid['ingest']), time.monotonic()
    log = os.path.join(work, 'sent.npy')
    sender(seconds, log)
    c1, w1 = cpu_seconds(pid['ingest']), time.monotonic()
    p.wait(timeout=300)
    sent = np.load(log)
    from deltawing_bringup.bag.contents import load
    c = load(bag)
    gust = c.decoded('/gust')
    stats = [m for _, m in c.decoded('/ingest/stats')][-1]
    lat = []
    for t_log, m in gust:
        last = m.first_sample_index + len(m.angle_rad) - 1
        b = int(last // BLOCK)
        if b < len(sent):
            lat.append(t_log * 1e-9 - sent[b, 1])
    lat = np.array(lat)
    print(json.dumps({
        'benchmark': 'ingest: 16 channels x 51.2 kHz over UDP on localhost', 'seconds': seconds,
        'machine': machine_info(), 'datagrams_sent': int(len(sent)), 'received': int(stats.received),
        'lost': int(stats.lost), 'duplicated': int(stats.duplicated), 'reordered': int(stats.reordered),
        'samples_lost': int(stats.samples_lost),
        'latency_s': {'definition': 'recorder log time of a GustChunk - send time of the datagram completing it',
                      'n': int(lat.size), 'p50': float(np.percentile(lat, 50)), 'p99': float(np.percentile(lat, 99)),
                      'max': float(lat.max())},
        'ingest_cpu_share_of_one_core': round((c1 - c0) / (w1 - w0), 3), 'chunk_s': CHUNK_S,
        'launch_exit': p.returncode, 'bag': bag}, indent=2))
    return 0


if __name__ == '__main__':
    sys.exit(main())
