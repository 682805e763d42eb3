"""Live-mode figures from a recorded bag: loss, lag growth (queues), gust-to-vibrometer latency.

All times are the recorder's receive times (the bag's log times, one clock for every topic).
- lag of a message: its log time minus the wall time its first sample (for a vibrometer record:
  its last sample, the record is only complete then) "happened" in the tunnel,
  taken as log time of gust chunk 0 + the sample's simulation time. In live mode the generator
  paces to the wall clock, so a lag that grows over the run means a queue that grows.
- gust-to-vibrometer latency of a record: log time of the record minus log time of the gust
  chunk holding the gust sample the record's last velocity sample needs (plant step
  ceil(t_end / dt) - 1, t_end = time of the record's last 256 Hz sample): the time the rig took
  from the gust that completes a record to the finished record (plant, filter, instrument, DDS).
"""
import math
from pathlib import Path

import numpy as np
from rosbags.highlevel import AnyReader

TOPICS = ('/gust', '/wing_state', '/vibrometer/records')

SCENARIO = '''
name: live-{seconds:g}s
description: tunnel RSC sweep (18 periods of 3.4 s) at 20 m/s, live pacing, {seconds:g} s
pacing: live
stop_when: end_of_stream
nodes:
  gust_generator:
    parameters:
      config_yaml: "{{mode: rsc-sweep, periods: 18}}"   # rig brief schedule, repeated past 34 s
      airspeed_mps: 20.0
      chunk_size: 64
      window_samples: 4096
      duration_s: {seconds}
  delta_wing_sim:
    parameters: {{airspeed_mps: 20.0, form: rom, nonlinear: true, inplane_option: modes}}
  vibrometer:
    parameters: {{scan_mode: single}}
'''


def scenario(seconds):
    """The live test's scenario text (the test and bench/bench_live.py run the same one)."""
    return SCENARIO.format(seconds=float(seconds))


def _pct(x):
    x = np.asarray(x)
    return {'n': int(x.size), 'p50': float(np.percentile(x, 50)), 'p99': float(np.percentile(x, 99)),
            'max': float(x.max())} if x.size else {'n': 0}


def read(bag):
    """topic -> list of (log_time_s, message) in log-time order."""
    out = {t: [] for t in TOPICS}
    with AnyReader([Path(bag)]) as reader:
        conns = [c for c in reader.connections if c.topic in TOPICS]
        for c, t_ns, raw in reader.messages(connections=conns):
            out[c.topic].append((t_ns * 1e-9, reader.deserialize(raw, c.msgtype)))
    return out


def _gaps(seqs):
    return [(a, b) for a, b in zip(seqs, seqs[1:]) if b != a + 1]


WARMUP_S = 2.0   # simulation time: the plant's first chunks catch up with a stream that started without it


def _p99_after(t, lag, warmup_s=WARMUP_S):
    """p99 of the lag of messages after the warm-up (None if none): a queue, not the start-up."""
    late = np.asarray(lag)[np.asarray(t) >= warmup_s]
    return float(np.percentile(late, 99)) if late.size else None


def analyse(bag):
    m = read(bag)
    gust, wing, recs = m['/gust'], m['/wing_state'], m['/vibrometer/records']
    fs = gust[0][1].sample_rate_hz
    g_first = np.array([g.first_sample_index for _, g in gust])
    g_log = np.array([t for t, _ in gust])
    t0 = g_log[0] - g_first[0] / fs          # wall time of gust sample 0 (as the recorder saw it)

    def lag(items, t_of):
        t = np.array([t_of(x) for _, x in items])
        log = np.array([lt for lt, _ in items])
        return t, log - (t0 + t)

    wt, wlag = lag(wing, lambda w: w.first_step_index * w.dt_s)
    rt, rlag = lag(recs, lambda r: (r.first_sample_index + len(r.velocity_mps) - 1) / r.sample_rate_hz)
    lat = []
    dt = wing[0][1].dt_s
    for lt, r in recs:
        t_end = (r.first_sample_index + len(r.velocity_mps) - 1) / r.sample_rate_hz
        j = max(0, math.ceil(t_end / dt) - 1)
        k = int(np.searchsorted(g_first, j, side='right')) - 1
        if 0 <= k < len(gust):
            lat.append(lt - g_log[k])
    lat = np.array(lat)
    g_by_seq = {g.sequence: t for t, g in gust}
    plant_lat = [lt - g_by_seq[w.gust_sequence] for lt, w in wing if w.gust_sequence in g_by_seq]

    def growth(t, lg, span=10.0):
        """Mean lag over the last `span` s minus over the first `span` s after the warm-up, of
        simulation time (the start-up catch-up in the early window would hide a growing queue)."""
        if len(t) < 4:
            return float('nan')
        t0 = min(t[0] + WARMUP_S, t[-1] - span)
        early, late = lg[(t >= t0) & (t <= t0 + span)], lg[t >= t[-1] - span]
        return float(late.mean() - early.mean())

    return {
        'gust_to_wing_state_latency_s': _pct(plant_lat),
        'sim_seconds': float(g_first[-1] / fs + len(gust[-1][1].angle_rad) / fs),
        'wall_seconds': float(g_log[-1] - g_log[0]),
        'counts': {k: len(v) for k, v in m.items()},
        'sequence_gaps': {'/gust': _gaps([g.sequence for _, g in gust]),
                          '/wing_state': _gaps([w.sequence for _, w in wing]),
                          '/vibrometer/records': _gaps([r.sequence for _, r in recs])},
        'wing_gust_sequences_contiguous': [w.gust_sequence for _, w in wing] == [g.sequence for _, g in gust],
        'lag_s': {'wing_state': {'max': float(wlag.max()), 'at_sim_s': float(wt[wlag.argmax()]),
                                 'p99': float(np.percentile(wlag, 99)), 'growth': growth(wt, wlag),
                                 'p99_after_warmup': _p99_after(wt, wlag)},
                  'vibrometer': {'max': float(rlag.max()) if len(rlag) else None,
                                 'at_sim_s': float(rt[rlag.argmax()]) if len(rlag) else None,
                                 'p99': float(np.percentile(rlag, 99)) if len(rlag) else None,
                                 'growth': growth(rt, rlag), 'p99_after_warmup': _p99_after(rt, rlag)}},
        'latency_s': {'definition': 'record log time - log time of the gust chunk completing its last sample',
                      'n': int(lat.size),
                      'p50': float(np.percentile(lat, 50)) if lat.size else None,
                      'p99': float(np.percentile(lat, 99)) if lat.size else None,
                      'max': float(lat.max()) if lat.size else None},
    }
