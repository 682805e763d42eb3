"""Tunnel ingest with real processes (issue 15): a real sender (the daq_sim process over UDP or
std_msgs topics, a CSV writer process) -> the ingest node -> the recorder, through `rig launch`.
References: the sent signals recomputed here from their definition and the channel map (volts
rounded to float32 as the frame carries them), the emulator's seeded fault decisions replayed
here, and the records of the other transports (the same samples must make the same records)."""
import os
import subprocess
import sys
import textwrap
import time

import numpy as np
import pytest
import yaml

from deltawing_bringup.bag.contents import load
from deltawing_bringup.tunnel import channel_map
from deltawing_bringup.tunnel.emulator import Datagrams, synthetic_signals, volts
from deltawing_contract.chunks import gust_arrays

from rigtest.procs import start, stop
from rigtest.rig import rig

SPEC = 'gust_angle=sine:10.24:0.0131 ldv_velocity=sine:10.24:0.05 other=sine:0.1:0.5'   # roles of the map's channels (pitot is 'other' here)
DURATION = 6.0
EMULATED = channel_map.load('channel_map_emulated.yaml')
WRITER = os.path.join(os.path.dirname(__file__), 'peers', 'csv_daq_writer.py')


def _map(tmp_path, **daq):
    raw = yaml.safe_load(open(EMULATED.path))
    raw['daq'].update(daq)
    raw['daq']['port'] = 56100 + os.getpid() % 500
    raw['airspeed_mps'] = 20.0
    raw['channels']['pitot'] = {'role': 'other', 'index': 2, 'unit': 'V', 'scale': 1.0}   # a plain volts channel
    for c in raw['channels'].values():
        c['column'] = f'ai{c["index"]}'
        if daq.get('source') == 'topics':
            c['topic'] = f'/daq/ai{c["index"]}'
    path = tmp_path / 'map.yaml'
    path.write_text(yaml.safe_dump(raw))
    return str(path)


def _launch(tmp_path, nodes, timeout=120):
    sc = tmp_path / 'scenario.yaml'
    sc.write_text(textwrap.dedent('name: ingest-test\npacing: live\nnodes:\n') + nodes)
    bag = str(tmp_path / 'bag')
    p = rig(['launch', str(sc), '--record', bag], dict(os.environ))
    out, err = p.communicate(timeout=timeout)
    return p.returncode, out, err, bag


def _read(bag):
    c = load(bag)
    gust = [m for _, m in c.decoded('/gust')]
    records = sorted((m for _, m in c.decoded('/vibrometer/records')), key=lambda r: r.sequence)
    stats = [m for _, m in c.decoded('/ingest/stats')]
    chans = [m for _, m in c.decoded('/tunnel/channels')]
    return gust, records, stats, chans


def _expected(cmap, n, float32=True):
    """What the ingest must publish: the sent volts (float32 on the wire) calibrated back."""
    v = volts(cmap, synthetic_signals(SPEC), 0, n)
    if float32:
        v = v.astype(np.float32).astype(float)
    return {c.role: c.to_si(v[:, c.index], cmap.air_density_kg_m3) for c in cmap.channels}


def _sim(map_path, **extra):
    params = {'map': map_path, 'synthetic': SPEC, 'duration_s': DURATION, 'rate': 4.0, **extra}
    return f'  daq_sim:\n    parameters: {yaml.safe_dump(params, default_flow_style=True).strip()}\n'


def _ingest(map_path, **extra):
    params = {'map': map_path, 'wait_timeout_s': 30.0, **extra}
    return f'  ingest:\n    parameters: {yaml.safe_dump(params, default_flow_style=True).strip()}\n'


@pytest.fixture(scope='module')
def udp_clean(tmp_path_factory):
    tmp = tmp_path_factory.mktemp('udp')
    m = _map(tmp, source='udp')
    code, out, err, bag = _launch(tmp, _ingest(m) + _sim(m))
    assert code == 0, out + err
    return channel_map.load(m), _read(bag)


def test_udp_samples_equal_the_sent_ones_after_calibration(udp_clean):
    cmap, (gust, records, stats, chans) = udp_clean
    n = int(DURATION * cmap.daq['sample_rate_hz'])
    ref = _expected(cmap, n)
    k0, angle, _ = gust_arrays(gust)
    assert k0 == 0 and angle.size == n and np.array_equal(angle, ref['gust_angle'])
    other = np.concatenate([m.values for m in sorted(chans, key=lambda m: m.sequence) if m.channel == 'pitot'])
    assert np.array_equal(other, ref['other'])
    assert all(g.airspeed_mps == 20.0 and g.mode == 'measured' for g in gust)
    assert len(records) == int(n / cmap.daq['sample_rate_hz'] * 256) // 600
    for r in records[1:]:
        assert np.sqrt(np.mean(np.square(r.velocity_mps))) == pytest.approx(0.05 / np.sqrt(2), rel=2e-4)
    s = stats[-1]
    assert (s.lost, s.duplicated, s.reordered, s.samples_lost) == (0, 0, 0, 0) and s.received == -(-n // 128)
    assert s.clock_drift_ppm == pytest.approx(3e6, rel=0.05)   # played at 4 x real time: DAQ time runs 4 x faster


def test_five_percent_faults_are_counted_and_nan_at_their_index(tmp_path):
    m = _map(tmp_path, source='udp')
    cmap = channel_map.load(m)
    code, out, err, bag = _launch(tmp_path, _ingest(m) + _sim(m, drop=0.05, duplicate=0.05, reorder=0.05, seed=7))
    assert code == 0, out + err
    gust, records, stats, _ = _read(bag)
    # the emulator's decisions, replayed: which blocks it dropped, duplicated, reordered
    n, block = int(DURATION * cmap.daq['sample_rate_hz']), cmap.daq['block_samples']
    net, sent = Datagrams(cmap.daq['sample_rate_hz'], 0.05, 0.05, 0.05, seed=7), set()
    for k in range(0, n, block):
        sent |= {int.from_bytes(d[16:24], 'little') for d in net.datagrams(k, np.zeros((min(block, n - k), 4)))}
    sent |= {int.from_bytes(d[16:24], 'little') for d in net.flush()}
    assert net.dropped > 0 and net.duplicated > 0 and net.reordered > 0
    s = stats[-1]
    assert (s.lost, s.duplicated, s.reordered) == (net.dropped, net.duplicated, net.reordered), s
    k0, angle, _ = gust_arrays(gust)
    ref = _expected(cmap, n)['gust_angle']
    lost = np.zeros(n, bool)
    for k in sorted(set(range(0, n, block)) - sent):
        lost[k:k + block] = True
    end = k0 + angle.size
    assert k0 == 0 and np.array_equal(np.isnan(angle), lost[:end])
    assert np.array_equal(angle[~lost[:end]], ref[:end][~lost[:end]])
    assert s.samples_lost == lost[:end].sum()
    assert any(r.status == 2 and 'gap' in r.status_reason for r in records)   # a record a loss touched


def test_topics_and_a_growing_csv_feed_the_same_records(tmp_path):
    (tmp_path / 't').mkdir()
    mt = _map(tmp_path / 't', source='topics')
    code, out, err, bag_t = _launch(tmp_path / 't', _ingest(mt) + _sim(mt))
    assert code == 0, out + err
    csv = tmp_path / 'daq.csv'
    (tmp_path / 'c').mkdir()
    mc = _map(tmp_path / 'c', source='csv', csv_path=str(csv))
    writer = start([WRITER, str(csv), mc, SPEC, str(DURATION), '256', '0.02'], dict(os.environ))
    try:
        code, out, err, bag_c = _launch(tmp_path / 'c', _ingest(mc))
    finally:
        stop(writer)
    assert code == 0, out + err
    rt, rc = _read(bag_t)[1], _read(bag_c)[1]
    assert len(rt) == len(rc) == int(DURATION * 256) // 600
    for a, b in zip(rt, rc):
        assert a.first_sample_index == b.first_sample_index and a.scan_point_id == b.scan_point_id
        np.testing.assert_allclose(a.velocity_mps, b.velocity_mps, rtol=0, atol=1e-12)
    cmap = channel_map.load(mc)
    k0, angle, _ = gust_arrays(_read(bag_c)[0])
    assert np.allclose(angle, _expected(cmap, angle.size, float32=False)['gust_angle'], rtol=0, atol=1e-15)


def test_ingest_without_a_sender_says_waiting_and_ends_the_run(tmp_path):
    m = _map(tmp_path, source='udp')
    t0 = time.monotonic()
    code, out, err, _ = _launch(tmp_path, _ingest(m, wait_timeout_s=3.0), timeout=60)
    assert code == 1, out + err
    assert 'ingest: state 0 (waiting for data on udp://127.0.0.1:' in out
    assert 'ingest reports FAULT: no data on udp://127.0.0.1:' in out
    assert time.monotonic() - t0 < 30
