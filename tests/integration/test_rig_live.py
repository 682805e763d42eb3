"""Live mode: 24 s at real time through the whole graph, recorded: no loss, no growing queue.
(10 minutes at 44 m/s with recorder and dashboard: bench/bench_soak.py, numbers in BENCHMARKS.md.)"""
from rigtest.live import analyse, scenario
from rigtest.rig import rig

LIVE_S = 24.0   # the growth check's windows: 2-12 s (after the warm-up) and 14-24 s


def test_live_24s_no_lost_chunk_no_growing_queue(tmp_path, ros_env):
    """Reference: the wall clock and the sequence numbers. 24 s of gust at U/dx = 787.4 Hz in
    64-sample chunks is ceil(18898 / 64) = 296 chunks: all of them in the bag, each turned into one
    wing-state chunk (gust sequence for gust sequence), no sequence gap on /gust, /wing_state,
    /vibrometer/records, 600-sample records at 256 Hz (24 s / 2.34 s is at most 10 records; the
    open last record leaves 9 or 10; at least 8 asserted), and the lag of every wing state (first sample) and record (last sample) behind the wall clock stays
    bounded after a 2 s warm-up (p99 < 1 s; one scheduling hiccup of a loaded CI machine is not a queue) and does not grow from the first 10 s to the last 10 s (< 0.25 s): no queue
    grows. The latency figures are reported by bench/bench_live.py, not asserted here."""
    path = tmp_path / 'live.yaml'
    path.write_text(scenario(LIVE_S))
    bag = str(tmp_path / 'bag')
    p = rig(['launch', str(path), '--record', bag], ros_env)
    p.wait(timeout=LIVE_S + 120)
    out = p.stdout.read()
    assert p.returncode == 0, out + p.stderr.read()
    r = analyse(bag)
    n = -(-int(round(LIVE_S * 20.0 / (0.381 / 15))) // 64)
    assert r['counts']['/gust'] == n and r['counts']['/wing_state'] == n, r['counts']
    assert r['sequence_gaps'] == {'/gust': [], '/wing_state': [], '/vibrometer/records': []}, r['sequence_gaps']
    assert r['wing_gust_sequences_contiguous']
    assert r['counts']['/vibrometer/records'] >= 8
    assert r['wall_seconds'] >= LIVE_S - 1.0      # it really ran at real time
    for name in ('wing_state', 'vibrometer'):
        lag = r['lag_s'][name]
        # after the first 2 s of stream (the plant's start-up catch-up: seen 1.35 s at t = 0 under a loaded
        # make test); max and the whole-run p99 are reported
        assert lag['p99_after_warmup'] < 1.0 and lag['growth'] < 0.25, (name, r['lag_s'])
    print(r)
