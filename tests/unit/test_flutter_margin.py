"""Flutter-margin monitor (twin/flutter_margin.py): the Zimmerman-Weissenburger margin, the modal
identification of the flutter pair and the extrapolated flutter speed, each against an
independent reference (closed-form polynomial algebra, scipy.signal, the plant's linear
eigen-analysis)."""
import numpy as np
import pytest
from scipy import signal

from deltawing_bringup.twin import flutter_margin as fm


# --- (a) the margin on an analytic 2-DOF system -------------------------------------------------

def _typical_section(q):
    """M x'' + C x' + (K + q Ka) x = 0: a plunge-pitch section with quasi-steady (static) aero
    stiffness q Ka and a q-independent damping C. Returns (quartic coefficients, roots)."""
    M = np.array([[1.0, 0.25], [0.25, 0.5]])
    C = np.array([[2.0, 0.0], [0.0, 1.5]])
    K = np.array([[4000.0, 0.0], [0.0, 9000.0]])
    Ka = np.array([[0.0, 6.0], [0.0, -3.0]])          # lift and moment from pitch only
    Kq = K + q * Ka
    Mi = np.linalg.inv(M)
    A = np.block([[np.zeros((2, 2)), np.eye(2)], [-Mi @ Kq, -Mi @ C]])
    return np.poly(A).real, np.linalg.eigvals(A)


def _routh_margin(c):
    """Routh's determinant over A3^2 of s^4 + A3 s^3 + A2 s^2 + A1 s + A0 (Zimmerman &
    Weissenburger 1964): A2 A1 / A3 - (A1 / A3)^2 - A0."""
    _, a3, a2, a1, a0 = c / c[0]
    return a2 * a1 / a3 - (a1 / a3) ** 2 - a0


def _margin_of_roots(roots):
    up = sorted((r for r in roots if r.imag > 0), key=lambda r: r.imag)
    return fm.zw_margin(up[0].imag, -up[0].real, up[1].imag, -up[1].real)


def test_zw_margin_is_routh_exactly_quadratic_and_zero_at_flutter():
    """The margin from the eigenvalues (numpy.linalg.eigvals) equals the closed-form Routh
    expression of the characteristic polynomial's coefficients, is exactly quadratic in q (damping
    independent of q: A3, A1 constant, A2 linear, A0 quadratic), and its zero is where the largest
    real part of the roots crosses zero (found by brentq on the eigenvalues, independently)."""
    from scipy.optimize import brentq
    qs = np.linspace(0.0, 400.0, 9)
    F = np.array([_margin_of_roots(_typical_section(q)[1]) for q in qs])
    R = np.array([_routh_margin(_typical_section(q)[0]) for q in qs])
    np.testing.assert_allclose(F, R, rtol=1e-7, atol=1e-6 * np.abs(R).max())
    c = np.polyfit(qs, F, 2)
    assert np.max(np.abs(np.polyval(c, qs) - F)) < 1e-7 * np.abs(F).max()
    q_flutter = brentq(lambda q: np.max(_typical_section(q)[1].real), 0.0, 2000.0, xtol=1e-10)
    roots = np.roots(c).real
    q_zero = roots[(roots > 0)].min()
    assert F[0] > 0 and abs(q_zero - q_flutter) < 1e-6 * q_flutter


def test_extrapolate_recovers_the_zero_of_a_known_quadratic():
    """A margin exactly quadratic in q = rho U^2 / 2 with a known zero at U = 39 m/s: the predicted
    speed is that zero, and the 1-sigma interval brackets it."""
    rho, Uf = 1.225, 39.0
    U = np.array([20.0, 24.0, 28.0, 31.0, 34.0])
    q, qf = 0.5 * rho * U ** 2, 0.5 * rho * Uf ** 2
    F = 1e8 * (qf - q) * (1.0 + 2e-4 * q)
    u, lo, hi, _ = fm.extrapolate(U, F, 0.01 * np.abs(F), rho)
    assert abs(u - Uf) < 1e-6 * Uf and lo < Uf < hi and hi - lo < 0.1 * Uf
    u2, _, _, _ = fm.extrapolate(U[:2], F[:2], 0.01 * np.abs(F[:2]), rho)   # a line through two points
    assert np.isfinite(u2)
    assert np.isnan(fm.extrapolate(U[:1], F[:1], F[:1], rho)[0])


# --- (b) identification on a known 2-mode FRF --------------------------------------------------

def test_identification_recovers_two_known_modes():
    """H1 of white noise through a known 2-mode velocity system (scipy.signal.lti ->
    cont2discrete at 256 Hz, lsim) gives the poles back: damped frequency within 0.5 %, damping
    within 5 % (the known values: the system's own poles)."""
    fs = 256.0
    modes = [(9.0, 0.25), (26.0, 0.07)]
    num, den = np.zeros(1), np.ones(1)
    for k, (f, z) in enumerate(modes):
        wn = 2 * np.pi * f / np.sqrt(1 - z * z)        # f: damped frequency
        d = np.array([1.0, 2 * z * wn, wn ** 2])
        n_k = np.array([1.0 + k, 0.0])                  # velocity: s / (s^2 + ...)
        num = np.polyadd(np.polymul(num, d), np.polymul(n_k, den))
        den = np.polymul(den, d)
    bd, ad, _ = signal.cont2discrete((num, den), 1 / fs, method='bilinear')
    rng = np.random.default_rng(1)
    x = rng.standard_normal(int(60 * fs))
    y = signal.lfilter(bd.ravel(), ad, x)
    freq, sxy, sxx, syy = fm.segment_spectra([(x, y)], 1024)
    est, why = fm.identify_pair(freq * fs, sxy, sxx, syy, (2.0, 60.0))
    assert est is not None, why
    # the bilinear map warps frequencies: the reference is the discrete system's own poles
    p = np.log(np.roots(ad).astype(complex)) * fs
    p = sorted((s for s in p if s.imag > 0), key=lambda s: s.imag)
    for k, s in enumerate(p):
        assert est.frequency_hz[k] == pytest.approx(s.imag / (2 * np.pi), rel=5e-3)
        assert est.damping_ratio[k] == pytest.approx(-s.real / abs(s), rel=0.05)
        assert est.frequency_std_hz[k] > 0 and est.damping_ratio_std[k] > 0


# --- (c) the linear plant of the project --------------------------------------------------------

@pytest.fixture(scope='module')
def plant_run():
    """The linear ROM plant driven by Dryden turbulence (gust_generator's TurbulenceSource) at five
    airspeeds, 40 s each, sampled at 256 Hz by the vibrometer's AntiAliasSampler, fed as 600-sample
    records through the FlutterMonitor; and the eigen-analysis branches at those speeds."""
    from delta_wing_sim.analyses.flutter import _eig_s, track_modes
    from delta_wing_sim.plant import build_plant
    from gust_generator.sources import TurbulenceSource
    from vibrometer.antialias import AntiAliasSampler
    plant = build_plant(20.0, nonlinear=False)
    dx = plant.dt * 20.0
    speeds = [20.0, 24.0, 28.0, 31.0, 34.0]
    mon = fm.FlutterMonitor(window_s=40.0, settle_s=0.0)
    t, first = 0.0, 0
    for U in speeds:
        plant.set_airspeed(U)
        plant.reset()
        rate = U / dx
        g = TurbulenceSource('dryden', 0.01 * U, 0.1, U, seed=int(U)).samples(0, int(41 * rate), rate)
        r = plant.run(g, record_modes=False)
        sampler = AntiAliasSampler(2, 256.0)
        _, vals = sampler.push(0, plant.dt, plant.dt, np.column_stack([r.w_dot_m_s, g]))
        vals = vals[256:]            # the filter's start transient
        mon.add_airspeed(t, U)
        for i in range(0, vals.shape[0] - 599, 600):
            mon.add_record(t + i / 256.0, first + i, 256.0, vals[i:i + 600, 0], vals[i:i + 600, 1])
        t += vals.shape[0] / 256.0
        first += vals.shape[0] + 1000
        last = mon.estimate(t)
    fine = np.arange(1.0, max(speeds) + 1e-9, 0.5)
    branches = track_modes(plant.model, [_eig_s(plant, U) for U in fine])
    ref = {U: branches[int(np.argmin(abs(fine - U))), :2] for U in speeds}
    return mon, last, ref


def test_plant_modes_match_the_eigen_analysis(plant_run):
    """At each airspeed the identified pair matches the linear eigen-analysis (analyses.flutter:
    _eig_s, track_modes): frequency Im s / 2 pi within 2 %, damping ratio within 20 % (issue 17)."""
    mon, _, ref = plant_run
    rows = mon.per_speed()
    assert [r['airspeed_mps'] for r in rows] == list(ref)
    for r in rows:
        s = ref[r['airspeed_mps']]
        np.testing.assert_allclose(r['frequency_hz'], s.imag / (2 * np.pi), rtol=0.02)
        np.testing.assert_allclose(r['damping_ratio'], -s.real / np.abs(s), rtol=0.20)


def test_plant_predicted_flutter_speed(plant_run):
    """The extrapolated flutter speed from 20-34 m/s is within 5 % of the plant's flutter speed
    (analyses.flutter.flutter_point on the same linear plant: 39.16 m/s)."""
    from delta_wing_sim.analyses.flutter import flutter_point
    from delta_wing_sim.plant import build_plant
    _, last, _ = plant_run
    uf = flutter_point(build_plant(20.0, nonlinear=False), np.arange(36.0, 42.01, 1.0))['flutter_speed_mps']
    assert last.valid and last.speeds_used_mps == [20.0, 24.0, 28.0, 31.0, 34.0]
    assert last.predicted_flutter_speed_mps == pytest.approx(uf, rel=0.05)
    assert last.predicted_flutter_speed_low_mps <= last.predicted_flutter_speed_mps <= \
        last.predicted_flutter_speed_high_mps
    assert last.margin_normalised < 1.0


# --- (d) review fixes: noisy airspeed, run parameters, interval, tracking, data loss ------------

def test_noisy_airspeed_is_one_airspeed_until_a_sustained_step():
    """400 chunks of 0.1 s at 20 +- 0.02 m/s (the pitot's block mean) are one airspeed whose value is
    their mean (numpy); a one-chunk excursion of 1 m/s is not a step; a real step to 24 m/s is one,
    starting at the step's first chunk. The report's count (count_airspeeds) says the same."""
    rng = np.random.default_rng(3)
    U = np.r_[20 + 0.02 * rng.standard_normal(400), 24 + 0.02 * rng.standard_normal(100)]
    U[200] = 21.0
    t = 0.1 * np.arange(U.size)
    seg = fm.AirspeedSegmenter(fm.AIRSPEED_STEP_MPS, settle_s=2.0)
    for ti, ui in zip(t, U):
        seg.add(ti, ui, ti + 0.1)
    assert [round(s.t_start, 6) for s in seg.segments] == [0.0, 40.0]
    late = t[:400] >= 2.0
    assert seg.segments[0].airspeed == pytest.approx(np.mean(U[:400][late]), abs=1e-12)
    assert seg.segments[1].airspeed == pytest.approx(np.mean(U[420:]), abs=1e-12)
    assert fm.count_airspeeds(list(zip(t, U, t + 0.1))) == 2
    assert fm.count_airspeeds(list(zip(t[:400], U[:400], t[:400] + 0.1))) == 1


def test_report_reads_the_run_parameters_from_the_bags_custom_data(tmp_path):
    """A bag written by BagWriter with the launcher's `parameters.flutter_monitor` custom data (a
    YAML flow mapping) gives the recomputation the recorded window and nperseg; a malformed entry
    gives the defaults and one warning."""
    import yaml
    from deltawing_bringup.bag.contents import load
    from deltawing_bringup.bag.writer import BagWriter
    from deltawing_bringup.twin.flutter_report import _run_parameters
    text = yaml.safe_dump({'window_s': 30.0, 'nperseg': 1024, 'update_period_s': 2.0}, default_flow_style=True).strip()
    for name, value in (('good', text), ('bad', '{window_s: [1, 2')):
        with BagWriter(str(tmp_path / name), custom_data={'parameters.flutter_monitor': value}) as w:
            w.add_topic('/x', 'std_msgs/msg/Empty')
            w.write('/x', b'\x00\x01\x00\x00', 1)
        params, warnings = _run_parameters(load(str(tmp_path / name), require_messages=False))
        if name == 'good':
            assert params == {'window_s': 30.0, 'nperseg': 1024} and warnings == []
            mon = fm.FlutterMonitor(**params)
            assert (mon.window_s, mon.nperseg) == (30.0, 1024)
        else:
            assert params == {} and len(warnings) == 1 and 'not YAML' in warnings[0]


def test_interval_upper_bound_inf_and_already_past_flutter():
    """A margin flat in q (no zero ahead in most Monte Carlo draws) gives high = inf with the
    fraction in the reason; _zero_beyond returns the earliest root beyond q_last of a quadratic with
    two there (numpy.roots of the known factors); F < 0 at the last speed: 'already past flutter'."""
    rho = 1.225
    U = np.array([20.0, 24.0, 28.0, 31.0, 34.0])
    F = np.full(U.size, 1e8) * (1 - 1e-3 * np.arange(U.size))
    u, lo, hi, why = fm.extrapolate(U, F, 0.05 * F, rho)
    assert hi == float('inf') and '% of the Monte Carlo draws have no zero ahead' in why
    q = np.array([100.0, 200.0, 300.0])
    F2 = (q - 400.0) * (q - 500.0)                         # roots 400 and 500, both beyond 300
    assert fm._zero_beyond(q, F2, np.ones(3), 300.0) == pytest.approx(400.0)
    assert np.isnan(fm._zero_beyond(q, -F2, np.ones(3), 300.0))  # negative at q_last: not a later root
    u, lo, hi, why = fm.extrapolate(U, np.r_[F[:-1], -1e6], 0.01 * F, rho)
    assert np.isnan(u) and why.startswith('already past flutter')


def _mode(f, w=1.0):
    return {'frequency_hz': f, 'damping_ratio': 0.1, 'weight': w}


def test_pick_pair_refuses_a_lost_mode():
    """Mode 1 lost at 34 m/s (modes 2 and 3 of the eigen-analysis left, 22.66 and 33.31 Hz): no
    pair from the previous 10.73 / 24.34 Hz, with the reason; the real pair (12.06 / 22.66 Hz,
    within the 12.5 % step) is taken."""
    pair, why = fm.pick_pair([_mode(22.66), _mode(33.31)], previous=[10.73, 24.34])
    assert pair is None and 'lost' in why
    pair, why = fm.pick_pair([_mode(12.06), _mode(22.66), _mode(33.31)], previous=[10.73, 24.34])
    assert [m['frequency_hz'] for m in pair] == [12.06, 22.66] and why == ''


def test_bad_records_are_refused_and_nan_samples_only_drop_their_segments():
    """Malformed records and chunks return a reason (no exception); a record with one NaN is kept
    and only the Welch segments over it are dropped (count against residuals.segment_starts' grid
    by hand: 2048-sample segments, step 1024, over 10 x 1024 samples, NaN at 5000: starts 3072 and
    4096 hit it, 7 of 9 remain); records of a second scan point are counted as not used."""
    mon = fm.FlutterMonitor(window_s=100.0, settle_s=0.0)
    v = np.ones(1024)
    assert mon.add_record(0.0, 0, 256.0, v, v[:10])
    assert mon.add_record(0.0, 0, 0.0, v, v)
    assert mon.add_record(0.0, 0, float('nan'), v, v)
    assert mon.add_record(0.0, 0, float('inf'), v, v)
    assert mon.add_record(0.0, 0, 256.0, v, np.full(1024, np.nan))
    assert mon.add_gust_chunk(0.0, 20.0, 256, 0.0)
    assert mon.records == [] and mon.segments == []
    rng = np.random.default_rng(0)
    x = rng.standard_normal(10240)
    x[5000] = np.nan
    assert mon.add_gust_chunk(0.0, 20.0, 10240, 256.0) == ''
    for k in range(10):
        assert mon.add_record(k * 4.0, k * 1024, 256.0, x[k * 1024:(k + 1) * 1024], x[k * 1024:(k + 1) * 1024], 'p1') == ''
        if k < 3:
            mon.add_record(k * 4.0, 50000 + k * 1024, 256.0, x[:1024], x[:1024], 'p2')
    runs, n_rec, _ = mon._runs(mon.segments[0], 40.0)
    assert n_rec == 10 and mon.unused_records == 3 and len(runs) == 1
    _, sxy, _, _ = fm.segment_spectra(runs, 2048)
    assert sxy.shape[0] == 7
