"""Tunnel ingest, ROS-free: datagram assembly under loss, duplication and reordering; LDV records;
the CSV tail. References: the emulator's own record of what it dropped/duplicated/reordered (the
same seeded decisions, counted on the sending side), float32 rounding of the sent volts, and the
rms of a sine A / sqrt(2) (analytic) through the vibrometer's anti-alias filter (gain 1 +- its
0.001 dB pass-band ripple at 10.24 Hz, 24 whole periods per 600-sample record)."""
import numpy as np
import pytest

from deltawing_bringup.tunnel import channel_map, frame
from deltawing_bringup.tunnel.assembler import Assembler
from deltawing_bringup.tunnel.emulator import Datagrams, synthetic_signals, volts
from deltawing_bringup.tunnel.ingest import Ingest
from deltawing_bringup.tunnel.sources import CsvTail

FS = 2560.0
BLOCK = 128


def _stream(n_blocks, drop=0.0, duplicate=0.0, reorder=0.0, seed=3):
    """(sent volts (n, 2), datagrams in order, the emulator) of a two-channel ramp."""
    rng = np.random.default_rng(0)
    v = rng.normal(size=(n_blocks * BLOCK, 2))
    net = Datagrams(FS, drop, duplicate, reorder, seed=seed)
    out = []
    for b in range(n_blocks):
        out += net.datagrams(b * BLOCK, v[b * BLOCK:(b + 1) * BLOCK])
    out += net.flush()
    return v, out, net


def _assemble(datagrams, window=0.05):
    a = Assembler(2, FS, reorder_window_s=window)
    blocks = []
    for i, d in enumerate(datagrams):
        a.add(frame.decode(d), arrival_s=i * 0.001)
        blocks += a.release(now_s=i * 0.001)
    blocks += a.release(now_s=1e9, flush=True)
    first = blocks[0][0]
    data = np.concatenate([b for _, b in blocks])
    assert [k for k, _ in blocks] == list(np.cumsum([0] + [b.shape[0] for _, b in blocks[:-1]]) + first)
    return a, first, data


def test_clean_stream_is_the_sent_volts_to_float32():
    v, dgrams, _ = _stream(200)
    a, first, data = _assemble(dgrams)
    assert first == 0 and np.array_equal(data, v.astype(np.float32).astype(float))
    assert (a.received, a.lost, a.duplicated, a.reordered, a.samples_lost) == (200, 0, 0, 0, 0)


def test_five_percent_dropped_duplicated_reordered_counted_and_nan_at_their_index():
    v, dgrams, net = _stream(2000, drop=0.05, duplicate=0.05, reorder=0.05)
    assert net.dropped > 50 and net.duplicated > 50 and net.reordered > 50   # the faults happened
    a, first, data = _assemble(dgrams)
    assert a.lost == net.dropped and a.duplicated == net.duplicated and a.reordered == net.reordered
    got = {frame.decode(d).first_sample_index for d in dgrams}
    lost_blocks = sorted(set(range(0, 2000 * BLOCK, BLOCK)) - got)
    assert len(lost_blocks) == net.dropped
    expected = v.astype(np.float32).astype(float)
    for k in lost_blocks:
        expected[k:k + BLOCK] = np.nan
    n = min(expected.shape[0], data.shape[0] + first)
    assert first == 0 and np.array_equal(data[:n], expected[:n], equal_nan=True)
    assert a.samples_lost == net.dropped * BLOCK - (expected.shape[0] - n)


def test_clock_jump_and_wrong_rate_are_named():
    a = Assembler(1, FS)
    for seq, first in ((0, 0), (1, 128), (2, 1280)):   # contiguous sequence, index jumps by 1024
        a.add(frame.Frame(seq, first, FS * 1.01 if seq == 2 else FS, np.ones((128, 1))), seq * 0.01)
    blocks = a.release(10.0, flush=True)
    assert [k for k, _ in blocks] == [0, 128, 256, 1280] and np.isnan(blocks[2][1]).all()
    assert a.lost == 0 and any('clock jump' in p for p in a.problems)
    assert any('runs at 2585.6 Hz, the map declares 2560 Hz' in p for p in a.problems)


def test_ldv_records_of_a_sine_have_rms_a_over_sqrt2():
    cmap = channel_map.load('channel_map_emulated.yaml')
    sig = synthetic_signals('ldv_velocity=sine:10.24:0.05 gust_angle=sine:10.24:0.01')   # 24 periods a record
    core = Ingest(cmap)
    records, chunks = [], []
    for b in range(0, int(12 * FS), 256):
        c, r = core.feed(b, volts(cmap, sig, b, 256).astype(np.float32).astype(float))
        records += r
        chunks += c
    assert len(records) == int(12 * 256) // 600
    for r in records[1:]:   # the first holds the filter's start
        rms = np.sqrt(np.mean(r.velocity_mps ** 2))
        assert rms == pytest.approx(0.05 / np.sqrt(2), rel=2e-4), rms
        assert r.point.id == 'P001' and r.sample_rate_hz == 256.0
    gust = np.concatenate([c.values for c in chunks if c.kind == 'gust'])
    t = np.arange(gust.size) / FS
    assert np.abs(gust - 0.01 * np.sin(2 * np.pi * 10.24 * t)).max() < 1e-7   # to float32 volts


def test_csv_tail_follows_a_growing_file(tmp_path):
    path = tmp_path / 'daq.csv'
    t = np.arange(1000) / FS
    rows = [f'{ti:.17g},{np.sin(ti):.17g},{np.cos(ti):.17g}\n' for ti in t]
    del rows[500:510]   # ten rows the DAQ program never wrote
    tail = CsvTail(path, {0: 'ai0', 1: 'ai1'}, 't_s', FS, 2)
    path.write_text('# Polytec-style export, vendor header\n# units: V\nt_s,ai0,ai1\n')
    assert tail.poll() == []
    out = []
    text = ''.join(rows)
    for piece in (text[:3001], text[3001:20000], text[20000:]):   # cut mid-line
        with open(path, 'a') as f:
            f.write(piece)
        out += tail.poll()
    data = np.concatenate([b for _, b in out])
    expected = np.column_stack([np.sin(t), np.cos(t)])
    expected[500:510] = np.nan
    assert out[0][0] == 0 and np.array_equal(data, expected, equal_nan=True)
    assert tail.rows == 990 and tail.lost == 10 and tail.problems == []


def test_a_daq_restart_and_a_corrupt_index_resynchronise_instead_of_dropping_or_exhausting_memory():
    """A far jump of the DAQ's sample index (restart, corrupt header) is named and the stream goes on
    right after what is known: no 75 GB of NaN for a jump of 1e10 samples, no silent drop of a
    restarted stream as 'late' (found in review)."""
    a = Assembler(1, 1000.0)
    for seq, first in ((0, 0), (1, 10), (2, 10_000_000_000), (3, 10_000_000_010)):
        a.add(frame.Frame(seq, first, 1000.0, np.full((10, 1), float(seq))), seq * 0.01)
    blocks = a.release(10.0, flush=True)
    assert [k for k, _ in blocks] == [0, 10, 20, 30] and a.restarts == 1 and a.samples_lost == 0
    assert any('jumps by 9999999980 samples' in p for p in a.problems)
    b = Assembler(1, 1000.0)
    for seq, first in ((0, 0), (1, 10)):
        b.add(frame.Frame(seq, first, 1000.0, np.ones((10, 1))), 0.0)
    b.release(1.0)
    b.next_index, b.last_sequence = 1_000_000, 99_999   # a long run ...
    for seq, first in ((0, 0), (1, 10)):                # ... then the DAQ restarts at 0, sequence 0
        b.add(frame.Frame(seq, first, 1000.0, 2 * np.ones((10, 1))), 20.0 + seq)
    assert [k for k, _ in b.release(30.0, flush=True)] == [1_000_000, 1_000_010]
    assert (b.restarts, b.duplicated, b.late) == (1, 0, 0)


def test_a_csv_row_without_time_is_dropped_and_named(tmp_path):
    path = tmp_path / 'x.csv'
    path.write_text('t,a\n,1.0\n0.001,2\n0.002,3\n')
    tail = CsvTail(path, {0: 'a'}, 't', 1000.0, 1)
    (first, block), = tail.poll()
    assert first == 1 and block[:, 0].tolist() == [2.0, 3.0]
    assert tail.problems == [f'{path}: 1 row(s) without a time; dropped']


def test_flush_before_any_block_holds_nothing():
    assert Ingest(channel_map.load('channel_map_emulated.yaml')).flush() == []


def test_burst_bytes_is_the_payload_of_one_chunk_of_every_channel(tmp_path):
    """Reference: the chunks a feed of one chunk's samples really returns (16 channels at 51.2 kHz,
    chunk_s 0.1 and 0.05, the benchmark's map): their float64 arrays, the gust's counted twice
    (GustChunk also carries instantaneous_frequency_hz); over the 512 KiB SHM segment at 0.1 s, not at 0.05 s."""
    import yaml
    from deltawing_contract.limits import SHM_SEGMENT_BYTES
    for chunk_s, over in ((0.1, True), (0.05, False)):
        channels = {'probe': {'role': 'gust_angle', 'index': 0, 'unit': 'deg', 'scale': 1.0}}
        channels.update({f'ai{k}': {'role': 'other', 'index': k, 'unit': 'V', 'scale': 1.0} for k in range(1, 16)})
        path = tmp_path / f'map_{chunk_s}.yaml'
        path.write_text(yaml.safe_dump({'name': 'burst', 'airspeed_mps': 20.0, 'channels': channels,
                                        'records': {'chunk_s': chunk_s},
                                        'daq': {'sample_rate_hz': 51200.0, 'n_channels': 16, 'source': 'udp'}}))
        core = Ingest(channel_map.load(str(path)))
        n = int(round(chunk_s * 51200))
        chunks, _ = core.feed(0, np.zeros((n, 16)))
        payload = 8 * sum(c.values.size * (2 if c.kind == 'gust' else 1) for c in chunks)
        assert len(chunks) == 16 and core.burst_bytes == payload == 8 * n * 17
        assert (core.burst_bytes > SHM_SEGMENT_BYTES) == over   # 696 KiB over, 348 KiB within
