"""The follower plant of the digital twin (delta_wing_sim.follower), without ROS.

References: scipy's CubicSpline through the whole measured signal (offline), and plain library
runs (Plant.run) of the same plant on the same gust, split where the follower must split it
(gaps, airspeed switches)."""
import numpy as np
import pytest
from scipy.interpolate import CubicSpline

from delta_wing_sim.follower import MARGIN, REFERENCE_STATION_X_M, Follower, MeasuredGust
from delta_wing_sim.plant import build_plant

DAQ_HZ = 2560.0


@pytest.fixture(scope='module')
def base():
    return build_plant(20.0)


def fresh(base, U=20.0):
    return build_plant(U, model=base.model, system=base.system)


def gust_signal(t):
    """A gust of the band the plant answers (0.5 deg, modes near 7.5 and 30 Hz, a 45 Hz part)."""
    return np.radians(0.5) * (np.sin(2 * np.pi * 7.3 * t) + 0.5 * np.sin(2 * np.pi * 18.0 * t + 1.0)
                              + 0.2 * np.sin(2 * np.pi * 45.0 * t + 2.0))


def chunks_of(x, fs, sizes, U=20.0, first=0, u_of=None):
    out, k, seq = [], 0, 0
    sizes = iter(sizes)
    while k < x.size:
        n = min(next(sizes), x.size - k)
        i = first + k
        out.append(MeasuredGust(seq, i, fs, x[k:k + n], U if u_of is None else u_of(seq), i / fs))
        k, seq = k + n, seq + 1
    return out


def follow(plant, chunks, max_lag_s=0.0, **kw):
    f = Follower(plant, max_lag_s=max_lag_s, **kw)
    blocks = []
    for c in chunks:
        f.offer(c)
        blocks += f.process()
    blocks += f.finish()
    return f, blocks


def cat(blocks, name):
    return np.concatenate([np.asarray(getattr(b, name)) for b in blocks])


def steps(blocks):
    return np.concatenate([b.first_step_index + np.arange(b.n_steps) for b in blocks])


def times(blocks):
    """Stream time of the gust each step consumed (the state's time minus dt)."""
    return np.concatenate([b.t0_s - b.dt_s + b.dt_s * np.arange(b.n_steps) for b in blocks])


def test_resampling_is_chunking_independent_and_matches_an_offline_spline(base):
    """Gust used per step == scipy CubicSpline through the whole 2560 Hz signal at the step times
    m dt (to 1e-10 of the amplitude), for blocks of 256 samples and of random sizes 1..300."""
    t = np.arange(int(3.0 * DAQ_HZ)) / DAQ_HZ
    x = gust_signal(t)
    rng = np.random.default_rng(3)
    f1, b1 = follow(fresh(base), chunks_of(x, DAQ_HZ, iter(lambda: 256, None)))
    f2, b2 = follow(fresh(base), chunks_of(x, DAQ_HZ, iter(lambda: int(rng.integers(1, 300)), None)))
    g1, g2 = cat(b1, 'gust_angle_rad'), cat(b2, 'gust_angle_rad')
    assert np.array_equal(steps(b1), np.arange(g1.size)) and np.array_equal(steps(b2), steps(b1))
    dt = base.dt
    assert g1.size == int(np.floor(t[-1] / dt + 1e-9)) + 1      # every step time up to the last sample
    ref = CubicSpline(t, x)(np.arange(g1.size) * dt)
    amp = np.abs(x).max()
    assert np.abs(g1 - ref).max() < 1e-10 * amp
    assert np.abs(g2 - g1).max() < 1e-11 * amp
    assert np.abs(cat(b2, 'w_dot_mps') - cat(b1, 'w_dot_mps')).max() < 1e-9 * np.abs(cat(b1, 'w_dot_mps')).max()
    assert np.allclose(times(b1), np.arange(g1.size) * dt, rtol=0, atol=1e-12)
    assert f1.gaps == f2.gaps == 0


def test_follower_at_the_plant_rate_reproduces_a_library_run(base):
    """Fed the gust of a plain Plant.run at the plant rate U/dx, the follower's w_dot is that run's
    (relative 1e-9); fed the same gust resampled to 2560 Hz by a cubic spline (as daq_sim does),
    within 1e-4 of the w_dot peak (the two splines' error, ~(2 pi f dt)^4 / 384 per spline)."""
    dt = base.dt
    n = int(3.0 / dt)
    g = gust_signal(np.arange(n) * dt)
    ref = fresh(base).run(g)
    _, b = follow(fresh(base), chunks_of(g, 1.0 / dt, iter(lambda: 100, None)))
    wd = cat(b, 'w_dot_mps')
    assert wd.size == n and np.array_equal(steps(b), np.arange(n))
    peak = np.abs(ref.w_dot_m_s).max()
    assert np.abs(wd - ref.w_dot_m_s).max() < 1e-9 * peak
    assert b[0].t0_s == pytest.approx(dt) and b[0].dt_s == dt      # row 0: the state after step 0
    # the DAQ's 2560 Hz, as the emulator makes it from the bag (spline through the plant-rate gust)
    td = np.arange(int((n - 1) * dt * DAQ_HZ) + 1) / DAQ_HZ
    xd = CubicSpline(np.arange(n) * dt, g)(td)
    _, bd = follow(fresh(base), chunks_of(xd, DAQ_HZ, iter(lambda: 256, None)))
    wdd = cat(bd, 'w_dot_mps')
    m = wdd.size
    assert m >= n - 2
    err = np.abs(wdd - ref.w_dot_m_s[:m]).max() / peak
    assert err < 1e-4, err


def test_a_lost_chunk_is_a_gap_stepped_with_zero_gust_and_nothing_is_interpolated(base):
    """Chunk 10 (samples 1000..1099 at the plant rate) lost: the follower steps 0..999, steps
    the gap's 100 grid times with zero gust (unpublished), then 1100..: equal to one plant run over
    x[:1000], zeros(100), x[1100:] (reference). Then a NaN run inside a chunk is the same kind of gap."""
    dt = base.dt
    x = gust_signal(np.arange(3000) * dt)
    chunks = chunks_of(x, 1.0 / dt, iter(lambda: 100, None))
    f, b = follow(fresh(base), chunks[:10] + chunks[11:])
    ref = fresh(base)
    w_ref = np.concatenate([ref.run(x[:1000]).w_dot_m_s, ref.run(np.zeros(100)).w_dot_m_s[:0],
                            ref.run(x[1100:]).w_dot_m_s])
    assert f.zero_gust_steps == 100
    assert np.array_equal(steps(b), np.r_[0:1000, 1100:3000])
    assert np.abs(cat(b, 'w_dot_mps') - w_ref).max() < 1e-9 * np.abs(w_ref).max()
    assert f.gaps == 1 and f.gap_samples == 100
    gap = [e for e in f.events if e.kind == 'gap']
    assert len(gap) == 1 and '1000..1099 missing' in gap[0].reason and gap[0].samples == 100
    # a NaN run of 37 samples inside chunk 20
    y = x.copy()
    y[2010:2047] = np.nan
    f2, b2 = follow(fresh(base), chunks_of(y, 1.0 / dt, iter(lambda: 100, None)))
    ref = fresh(base)
    w_ref = np.concatenate([ref.run(x[:2010]).w_dot_m_s, ref.run(np.zeros(37)).w_dot_m_s[:0],
                            ref.run(x[2047:]).w_dot_m_s])
    assert np.array_equal(steps(b2), np.r_[0:2010, 2047:3000])
    assert np.abs(cat(b2, 'w_dot_mps') - w_ref).max() < 1e-9 * np.abs(w_ref).max()
    assert f2.gaps == 1 and f2.gap_samples == 37 and np.isfinite(cat(b2, 'gust_angle_rad')).all()


def test_a_gap_at_the_daq_rate_leaves_no_step_inside_it(base):
    """2560 Hz input, 0.3 s lost: no step time falls in the gap; the index jumps by the gap's steps;
    each side matches the offline spline through its own samples only."""
    t = np.arange(int(2.0 * DAQ_HZ)) / DAQ_HZ
    x = gust_signal(t)
    lo, hi = 1792, 2560     # chunks 7..9 of 256 samples
    chunks = [c for c in chunks_of(x, DAQ_HZ, iter(lambda: 256, None))
              if c.first_sample_index + len(c.angle_rad) <= lo or c.first_sample_index >= hi]
    f, b = follow(fresh(base), chunks)
    tau, g = times(b), cat(b, 'gust_angle_rad')
    assert not np.any((tau > t[lo - 1]) & (tau < t[hi]))
    s = steps(b)
    jump = np.flatnonzero(np.diff(s) > 1)
    assert jump.size == 1 and s[jump[0] + 1] == int(np.ceil(t[hi] / base.dt - 1e-9))
    before, after = tau <= t[lo - 1], tau >= t[hi]
    assert np.abs(g[before] - CubicSpline(t[:lo], x[:lo])(tau[before])).max() < 1e-10
    assert np.abs(g[after] - CubicSpline(t[hi:], x[hi:])(tau[after])).max() < 1e-10
    assert f.gaps == 1 and f.gap_samples == hi - lo


def test_lag_drops_the_backlog_and_resyncs_to_the_newest_chunk(base):
    """20 chunks of 0.1 s queued before the follower runs, max_lag_s 0.5: it reports the 2 s lag,
    drops the 17 oldest queued and resumes at the newest chunk (one resync, named)."""
    dt = base.dt
    x = gust_signal(np.arange(2000) * dt)
    chunks = chunks_of(x, 1.0 / dt, iter(lambda: 100, None))
    f = Follower(fresh(base), max_lag_s=0.5)
    for c in chunks[:2]:
        f.offer(c)
        f.process()
    for c in chunks[2:]:
        f.offer(c)
    held = f.next_step
    assert held == 200 - MARGIN - 1          # the spline's margin is part of the lag
    assert f.lag_s == pytest.approx((2000 - held) * dt)
    b = f.process() + f.finish()
    assert f.resyncs == 1 and f.dropped_samples == 1700 and f.lag_s == 0.0
    assert np.array_equal(steps(b), np.r_[held:200, 1900:2000])
    resync = [e for e in f.events if e.kind == 'resync']
    assert len(resync) == 1 and 'dropped 17 chunks (1700 samples)' in resync[0].reason


def test_airspeed_switches_only_beyond_the_tolerance(base):
    """Measured airspeed 20 +- 0.05 m/s (noise) with tolerance 0.1: no switch. A step to 21 m/s at
    chunk 8 (t = 0.8 s): one switch, at the first step at or after 0.8 s; reference: Plant.run at
    20 m/s over the steps before, set_airspeed(21), Plant.run after, on the offline spline of the
    whole signal at those step times."""
    t = np.arange(int(1.6 * DAQ_HZ)) / DAQ_HZ
    x = gust_signal(t)
    noise = np.random.default_rng(1).uniform(-0.05, 0.05, 100)
    chunk = 256
    f, b = follow(fresh(base), chunks_of(x, DAQ_HZ, iter(lambda: chunk, None),
                                         u_of=lambda s: (20.0 if s < 8 else 21.0) + noise[s]),
                  airspeed_tol_mps=0.1)
    assert f.airspeed_switches == 1 and f.plant.U == pytest.approx(21.0 + noise[8])
    dt20, U21 = base.dt, 21.0 + noise[8]
    t_switch = 8 * chunk / DAQ_HZ
    m_s = int(np.ceil(t_switch / dt20 - 1e-9))
    dt21 = base.system.dt(U21)
    tau = times(b)
    n_after = tau.size - m_s
    expect = np.r_[np.arange(m_s) * dt20, m_s * dt20 + np.arange(n_after) * dt21]
    assert np.allclose(tau, expect, rtol=0, atol=1e-12) and tau[-1] <= t[-1]
    assert {blk.dt_s for blk in b} == {dt20, dt21}
    spline = CubicSpline(t, x)
    ref = fresh(base)
    w1 = ref.run(spline(expect[:m_s])).w_dot_m_s
    ref.set_airspeed(U21)
    w2 = ref.run(spline(expect[m_s:])).w_dot_m_s
    w_ref = np.r_[w1, w2]
    assert np.abs(cat(b, 'w_dot_mps') - w_ref).max() < 1e-8 * np.abs(w_ref).max()
    assert [e.kind for e in f.events] == ['airspeed']


def test_a_probe_upstream_is_shifted_by_the_convection_delay(base):
    """The gust measured 0.3 m upstream of the plant's reference station (the apex) is the same
    gust 0.3 / U earlier: fed those samples with station_x_m = -0.3, the follower reproduces a
    plain Plant.run of the gust at the apex (reference), on the grid shifted by 0.3 / U."""
    dt, U = base.dt, 20.0
    delay = 0.3 / U
    n = int(2.0 / dt)
    g = gust_signal(np.arange(n) * dt)                      # apex gust at m dt
    ref = fresh(base).run(g)
    probe = [MeasuredGust(c.sequence, c.first_sample_index, c.sample_rate_hz, c.angle_rad, U,
                          c.t0_s - delay, station_x_m=REFERENCE_STATION_X_M - 0.3)
             for c in chunks_of(g, 1.0 / dt, iter(lambda: 100, None))]   # the probe sees g(k dt) at k dt - delay
    f, b = follow(fresh(base), probe)
    assert f.convection_delay_s(-0.3) == pytest.approx(-delay)
    assert np.array_equal(steps(b), np.arange(n))
    assert np.allclose(times(b), np.arange(n) * dt, rtol=0, atol=1e-12)   # the apex gust's own times
    assert np.abs(cat(b, 'w_dot_mps') - ref.w_dot_m_s).max() < 1e-9 * np.abs(ref.w_dot_m_s).max()


def test_duplicates_are_counted_and_a_restart_reanchors(base):
    """A chunk sent twice is counted and dropped (output unchanged); a source restart (first
    sample index back to 0 after 1500 samples, beyond the kept history) is an event, the grid
    re-anchors at the new first sample with a one-step jump, and the follower goes on: the steps
    after it equal a plant run from the kept state over the restarted stream (reference)."""
    dt = base.dt
    x = gust_signal(np.arange(1500) * dt)
    ch = chunks_of(x, 1.0 / dt, iter(lambda: 100, None))
    f, b = follow(fresh(base), ch[:5] + [ch[4]] + ch[5:] + chunks_of(x[:1000], 1.0 / dt, iter(lambda: 100, None)))
    assert f.duplicates == 1 and f.duplicate_samples == 100
    assert f.restarts == 1 and [e.kind for e in f.events] == ['restart']
    s = steps(b)
    assert np.array_equal(s, np.r_[0:1500, 1501:2501]) and f.lag_s == 0.0
    ref = fresh(base)
    w_ref = np.r_[ref.run(x).w_dot_m_s, ref.run(x[:1000]).w_dot_m_s]
    assert np.abs(cat(b, 'w_dot_mps') - w_ref).max() < 1e-9 * np.abs(w_ref).max()
    assert np.allclose(times(b)[1500:], np.arange(1000) * dt, atol=1e-12)


def test_settling_time_is_three_time_constants_of_the_slowest_aeroelastic_pole(base):
    """settle_s = 3 / min sigma over the plant's poles; reference: the continuous-time eigen
    analysis at 20 m/s (docs/twin.md flutter table: 8.35 Hz zeta 0.223, 27.45 Hz zeta 0.069, so
    sigma = zeta omega 11.7 and 11.9 1/s) bounds it: settle_s >= 3 / 11.7 s; and a free response
    from a disturbance (zero gust) has decayed by exp(-3) (w.r.t. its slowest part) by then."""
    ts = Follower(fresh(base)).settle_s
    assert 3.0 / 11.9 <= ts < 1.0
    p = fresh(base)
    p.disturb_w_over_h(1.0, mode=0)
    w = np.abs(p.run(np.zeros(int(3 * ts / base.dt))).w_over_h)
    n = int(ts / base.dt)
    assert w[n:].max() < np.exp(-3.0) * w[:n // 10].max() * 1.5
