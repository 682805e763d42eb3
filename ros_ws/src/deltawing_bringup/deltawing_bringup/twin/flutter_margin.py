"""Flutter margin from measured data alone (issue 17, part 3): no model, only the gust probe and
the vibrometer's response, as a test engineer steps the tunnel's airspeed towards flutter.

0. Airspeeds. The /gust chunks carry the pitot's mean per block, noisy (+-0.02 m/s at 20 m/s): a
   new airspeed starts only on a sustained step, every chunk beyond airspeed_step_mps of the
   current airspeed's mean for settle_s (AirspeedSegmenter; `rig report` counts airspeeds by the
   same rule). An airspeed's value, and so q, is the mean of its chunks after settle_s. Only one
   scan point per window: scan_point_id, or ('') the point with the most records in the window.
1. FRF. Over a sliding window at one airspeed (records of the current airspeed only, the first
   settle_s after a change skipped), the H1 estimator of the velocity per gust-probe angle:
   H1 = sum_k conj(X_k) Y_k / sum_k |X_k|^2 over Hann-windowed, mean-removed segments of nperseg
   samples (50 % overlap) cut from the window's contiguous runs of records (a segment never spans
   a gap in first_sample_index, nor a non-finite sample: residuals.segment_starts), with the
   coherence.
2. Modes. sdypy-EMA's LSCF on H1 (deltawing_bringup.modal.identify: automatic stabilisation
   diagram, LSFD residues), frf_form 'mobility'. The flutter pair is the two lowest modes with a
   significant peak contribution |A_k| / |Re p_k| (>= SIGNIFICANT of the largest), tracked from
   the previous airspeed by nearest frequency within PAIR_TOLERANCE (relative; none within it:
   no valid estimate, the reason says which). Defaults measured on the linear plant (4 seeds,
   20-36 m/s): band 3-60 Hz, 2048-sample segments (8 s, 0.125 Hz lines) over a 40 s window keep
   the frequency within 1.6 % and the damping within 7 %; 3-45 Hz (mode 4 at 67 Hz outside
   either) or 1024-sample segments let the heavily damped mode 1 (zeta 0.35 at 34 m/s) drift by
   2-6 % in frequency (H1 leakage bias and LSCF sensitivity). Reported frequency: the damped one, Im p / 2 pi (as `rig flutter`'s
   branches and as the margin needs); damping ratio zeta = -Re p / |p|.
   Standard uncertainty: the spread over N_SUB contiguous sub-windows, std / sqrt(N_SUB).
3. Margin. Zimmerman & Weissenburger (1964, "Prediction of flutter onset speed based on flight
   testing at subcritical speeds", J. Aircraft 1(4) 190-202) define the margin of a binary system
   from Routh's criterion on the quartic of its two modes, s^4 + A3 s^3 + A2 s^2 + A1 s + A0 =
   (s^2 + 2 b1 s + P1)(s^2 + 2 b2 s + P2), P_i = b_i^2 + w_i^2 (b_i = -Re p_i decay rates, w_i =
   Im p_i rad/s):  F = A2 A1 / A3 - (A1 / A3)^2 - A0 (Routh's determinant over A3^2), which is
   zero when a root pair reaches the imaginary axis and, for a two-degree-of-freedom system with
   q-independent damping, exactly quadratic in the dynamic pressure q. In the roots it expands to
     F = 4 b1 b2 [ S - r D + (D / (b1 + b2))^2 ],  S = (P1 + P2)/2, D = (P2 - P1)/2,
     r = (b2 - b1)/(b2 + b1)
   (the unit test checks it against the polynomial coefficients). The often-quoted form
   [D^2 + 4 b1 b2 (W + 2 B^2) - (r D + 2 B^2)^2], W = (w1^2 + w2^2)/2, B = (b1 + b2)/2, equals it
   only when b1 = b2 and does not vanish when one mode is undamped, so it is not used here.
   Its uncertainty: F of each sub-window, the spread std / sqrt(n) times Student's t (68.27 %,
   n - 1 degrees of freedom), since the four modal parameters come from one fit and are not
   independent (first-order propagation only as a fallback with fewer than two sub-windows).
4. Extrapolation. F against q = rho U^2 / 2 over the airspeeds so far: a weighted quadratic
   (>= 3 airspeeds) or a line (2), solved for the earliest zero beyond the last airspeed; the
   predicted flutter speed U_F = sqrt(2 q_F / rho), its 1-sigma interval the 16th and 84th
   percentiles of a Monte Carlo over the margins' uncertainties (seeded, deterministic; a draw
   with no zero ahead counts as +inf, so more than 16 % of them make the upper bound inf). F < 0
   at the last measured airspeed: 'already past flutter', no speed predicted.

Plain numpy/scipy/sdypy; no ROS. The node (flutter_monitor_node.py) is a thin adapter.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

#: Identification defaults (the node's parameters override band and nperseg).
BAND_HZ = (3.0, 60.0)
NPERSEG = 2048
MAX_ORDER = 30          # LSCF orders 2 .. 60
SIGNIFICANT = 0.05      # peak contribution relative to the largest mode's
N_SUB = 3               # sub-windows for the standard uncertainty
MIN_SEGMENTS = 5        # fewer Welch segments in the window: no identification
N_MONTE_CARLO = 400
KEEP_S = 5.0            # records kept beyond window + settle [s]
#: Airspeed step tolerance [m/s]: 0.25 m/s is >10x the pitot noise of a /gust block (+-0.02 m/s at
#: 20 m/s) and under a tenth of the smallest step of the shipped scenario (3 m/s); q changes by
#: 2.5 % for 0.25 m/s at 20 m/s (the node's parameter airspeed_step_mps).
AIRSPEED_STEP_MPS = 0.25
#: Relative frequency tolerance of the pair tracking: on the linear plant the pair moves at most
#: 12.5 % (mode 1, 31 -> 34 m/s; mode 2 6.9 %) between the scenario's steps, and the nearest other
#: mode (mode 3, 33 Hz) is 47 % above mode 2 at 34 m/s (analyses.flutter eigen-analysis).
PAIR_TOLERANCE = 0.25


# ---------------------------------------------------------------------------------------------
# the Zimmerman-Weissenburger margin
# ---------------------------------------------------------------------------------------------

def zw_margin(w1, b1, w2, b2):
    """Zimmerman-Weissenburger flutter margin F [rad^4/s^4] of the roots -b_i +/- i w_i (w rad/s,
    b decay rates 1/s): A2 A1 / A3 - (A1 / A3)^2 - A0 of their quartic, in closed form (module doc)."""
    w1, b1, w2, b2 = (np.asarray(x, float) for x in (w1, b1, w2, b2))
    p1, p2 = b1 ** 2 + w1 ** 2, b2 ** 2 + w2 ** 2
    S, D, bs = (p1 + p2) / 2, (p2 - p1) / 2, b1 + b2
    return 4 * b1 * b2 * (S - (b2 - b1) / bs * D + (D / bs) ** 2)


def pole_of(frequency_hz, damping_ratio) -> complex:
    """The pole p = -b + i w of a mode given its damped frequency [Hz] and damping ratio."""
    w = 2 * np.pi * float(frequency_hz)
    z = float(damping_ratio)
    return complex(-z * w / math.sqrt(max(1e-12, 1 - z * z)), w)


def margin_of(frequency_hz, damping_ratio) -> float:
    """F of two modes given as damped frequencies [Hz] and damping ratios."""
    p1, p2 = pole_of(frequency_hz[0], damping_ratio[0]), pole_of(frequency_hz[1], damping_ratio[1])
    return float(zw_margin(p1.imag, -p1.real, p2.imag, -p2.real))


def margin_std(frequency_hz, damping_ratio, frequency_std_hz, damping_ratio_std) -> float:
    """First-order (central-difference) propagation of the modes' standard uncertainties into F,
    treating the four as independent (they are not: one fit); only the fallback of identify_pair
    when fewer than two sub-windows give a pair."""
    x = np.array([*frequency_hz, *damping_ratio], float)
    sd = np.array([*frequency_std_hz, *damping_ratio_std], float)
    var = 0.0
    for i in range(4):
        h = 1e-6 * max(abs(x[i]), 1e-3)
        up, dn = x.copy(), x.copy()
        up[i] += h
        dn[i] -= h
        d = (margin_of(up[:2], up[2:]) - margin_of(dn[:2], dn[2:])) / (2 * h)
        var += (d * sd[i]) ** 2
    return float(math.sqrt(var))


# ---------------------------------------------------------------------------------------------
# H1 and the modes
# ---------------------------------------------------------------------------------------------

def segment_spectra(runs, nperseg: int):
    """Per-segment cross and auto spectra of contiguous (reference, velocity) runs: (freq, Sxy,
    Sxx, Syy), each (n_segments, n_freq), Hann, mean removed, 50 % overlap (scale arbitrary: H1
    and coherence are ratios). Only segments wholly finite in both (residuals.segment_starts)."""
    from .residuals import segment_starts
    nperseg = int(nperseg)
    win = np.hanning(nperseg + 1)[:-1] if nperseg > 1 else np.ones(1)   # periodic Hann (scipy's)
    X, Y = [], []
    for ref, vel in runs:
        ref, vel = np.asarray(ref, float), np.asarray(vel, float)
        for i0 in segment_starts(np.isfinite(ref) & np.isfinite(vel), nperseg):
            r, v = ref[i0:i0 + nperseg], vel[i0:i0 + nperseg]
            X.append(np.fft.rfft((r - r.mean()) * win))
            Y.append(np.fft.rfft((v - v.mean()) * win))
    if not X:
        return None
    X, Y = np.array(X), np.array(Y)
    return np.fft.rfftfreq(nperseg), np.conj(X) * Y, np.abs(X) ** 2, np.abs(Y) ** 2


def h1_of(sxy, sxx, syy):
    """H1 and coherence from (segment-summed or per-segment) spectra summed over axis 0."""
    sxy, sxx, syy = np.sum(sxy, axis=0), np.sum(sxx, axis=0), np.sum(syy, axis=0)
    with np.errstate(divide='ignore', invalid='ignore'):
        h1 = np.where(sxx > 0, sxy / sxx, 0.0)
        coh = np.where(sxx * syy > 0, np.abs(sxy) ** 2 / (sxx * syy), 0.0)
    return h1, coh


def identify_modes(freq_hz, h1, band_hz=BAND_HZ, max_order: int = MAX_ORDER) -> list:
    """Modes of one FRF by sdypy-EMA's LSCF (modal.identify): dicts with frequency_hz (damped),
    natural_frequency_hz, damping_ratio, pole, weight (peak contribution |A| / |Re p|)."""
    from ..modal import identify
    res = identify(np.asarray(freq_hz, float), np.asarray(h1)[None, :], f_min=float(band_hz[0]),
                   f_max=float(band_hz[1]), max_order=int(max_order))
    out = []
    shapes = np.asarray(res['shapes'])
    for k, m in enumerate(res['modes']):
        fn, z = m['frequency_hz'], m['damping_ratio']
        p = complex(-z * 2 * np.pi * fn, 2 * np.pi * fn * math.sqrt(max(0.0, 1 - z * z)))
        a = abs(shapes[0, k]) if shapes.size else 1.0
        out.append({'frequency_hz': p.imag / (2 * np.pi), 'natural_frequency_hz': fn, 'damping_ratio': z,
                    'pole': p, 'weight': float(a / max(-p.real, 1e-12))})
    return sorted(out, key=lambda m: m['frequency_hz'])


def pick_pair(modes, previous=None, significant: float = SIGNIFICANT, tolerance: float = PAIR_TOLERANCE):
    """(pair, reason): the flutter pair among identified modes, the two lowest significant ones, or
    (previous given: the pair's frequencies at the last airspeed) the significant modes nearest to
    them, each within the relative frequency tolerance; (None, why) otherwise."""
    if not modes:
        return None, 'no mode identified in the band'
    wmax = max(m['weight'] for m in modes)
    sig = [m for m in modes if m['weight'] >= significant * wmax]
    if len(sig) < 2:
        return None, 'fewer than two significant modes identified in the band'
    if previous is None:
        return (sig[0], sig[1]), ''
    taken, pair = set(), []
    for f_prev in previous:
        cands = [(abs(m['frequency_hz'] - f_prev) / f_prev, i) for i, m in enumerate(sig) if i not in taken]
        if not cands:
            return None, 'fewer than two significant modes identified in the band'
        d, i = min(cands)
        if d > tolerance:
            return None, (f'no significant mode within {100 * tolerance:g} % of {f_prev:.2f} Hz (nearest '
                          f'{sig[i]["frequency_hz"]:.2f} Hz): a mode of the pair is lost')
        taken.add(i)
        pair.append(sig[i])
    return tuple(sorted(pair, key=lambda m: m['frequency_hz'])), ''


@dataclass
class PairEstimate:
    """The flutter pair at one airspeed: damped frequency [Hz], damping ratio, standard uncertainties."""
    frequency_hz: list
    damping_ratio: list
    frequency_std_hz: list
    damping_ratio_std: list
    n_segments: int
    coherence: float                      # mean coherence in the band
    margin: float = float('nan')
    margin_std: float = float('nan')


def identify_pair(freq_hz, sxy, sxx, syy, band_hz=BAND_HZ, previous=None, max_order: int = MAX_ORDER,
                  n_sub: int = N_SUB, tolerance: float = PAIR_TOLERANCE):
    """The flutter pair from per-segment spectra (segment_spectra): the whole window's estimate,
    its standard uncertainty from the spread over n_sub contiguous sub-windows (each sub-window's
    pair tracked from the window's within the same tolerance), F's from F per sub-window.
    (estimate, reason)."""
    n = sxy.shape[0]
    if n < MIN_SEGMENTS:
        return None, f'{n} Welch segments in the window (at least {MIN_SEGMENTS} needed)'
    h1, coh = h1_of(sxy, sxx, syy)
    band = (freq_hz >= band_hz[0]) & (freq_hz <= band_hz[1])
    pair, why = pick_pair(identify_modes(freq_hz, h1, band_hz, max_order), previous, tolerance=tolerance)
    if pair is None:
        return None, why
    f = [m['frequency_hz'] for m in pair]
    z = [m['damping_ratio'] for m in pair]
    subs = []
    for idx in np.array_split(np.arange(n), n_sub):
        h, _ = h1_of(sxy[idx], sxx[idx], syy[idx])
        sp, _ = pick_pair(identify_modes(freq_hz, h, band_hz, max_order), f, tolerance=tolerance)
        if sp is not None:
            subs.append([sp[0]['frequency_hz'], sp[1]['frequency_hz'], sp[0]['damping_ratio'], sp[1]['damping_ratio']])
    if len(subs) >= 2:
        sd = np.std(np.array(subs), axis=0, ddof=1) / math.sqrt(len(subs))
    else:   # no spread available: a conservative 2 % / 20 % (the tolerances)
        sd = np.array([0.02 * f[0], 0.02 * f[1], 0.2 * z[0], 0.2 * z[1]])
    est = PairEstimate(f, z, sd[:2].tolist(), sd[2:].tolist(), int(n), float(np.mean(coh[band])))
    est.margin = margin_of(f, z)
    if len(subs) >= 2:   # F per sub-window: the parameters of one fit are correlated
        from scipy.stats import t as student_t
        Fs = [margin_of(s[:2], s[2:]) for s in subs]
        est.margin_std = float(np.std(Fs, ddof=1) / math.sqrt(len(Fs)) * student_t.ppf(0.841345, len(Fs) - 1))
    else:
        est.margin_std = margin_std(f, z, est.frequency_std_hz, est.damping_ratio_std)
    lost = n_sub - len(subs)
    return est, f'{n} segments, mean coherence {est.coherence:.3f}' + \
        (f'; {lost} of {n_sub} sub-windows without the pair' if lost else '')


# ---------------------------------------------------------------------------------------------
# extrapolation against dynamic pressure
# ---------------------------------------------------------------------------------------------

def dynamic_pressure(airspeed_mps, rho):
    return 0.5 * float(rho) * np.asarray(airspeed_mps, float) ** 2


def _zero_beyond(q, F, w, q_last):
    """The earliest zero of the weighted fit of F(q) (quadratic with >= 3 points, else a line) at
    q > q_last; +inf when it has none there; NaN when the fit is not positive at q_last (it puts
    flutter at or below the last airspeed: a later root would be a re-stabilisation)."""
    deg = 2 if len(q) >= 3 else 1
    c = np.polyfit(q, F, deg, w=w)
    if not np.polyval(c, q_last) > 0:
        return float('nan')
    roots = np.roots(c)
    roots = roots[np.isreal(roots)].real
    ahead = roots[roots > q_last]
    return float(ahead.min()) if ahead.size else float('inf')


class Extrapolation(NamedTuple):
    """The predicted flutter speed and its 1-sigma interval [m/s] (inf: no zero ahead, NaN: none
    predicted), and why when not plain."""
    speed_mps: float
    low_mps: float
    high_mps: float
    reason: str = ''


def extrapolate(airspeeds_mps, margins, margins_std, rho, n_mc: int = N_MONTE_CARLO, seed: int = 0) -> Extrapolation:
    """F(q) fitted and solved for F = 0 beyond the last airspeed; the interval from a Monte Carlo
    over the margins' standard uncertainties (draws with no zero ahead: +inf, those whose fit is
    negative at the last airspeed: flutter at it). NaNs with < 2 points or when F < 0 is measured
    at the last airspeed (reason 'already past flutter')."""
    U = np.asarray(airspeeds_mps, float)
    F = np.asarray(margins, float)
    sd = np.asarray(margins_std, float)
    nan = float('nan')
    if U.size < 2:
        return Extrapolation(nan, nan, nan, 'fewer than two airspeeds')
    q = dynamic_pressure(U, rho)
    i_last = int(np.argmax(q))
    q_last = float(q[i_last])
    if F[i_last] < 0:
        return Extrapolation(nan, nan, nan, f'already past flutter: F < 0 at {U[i_last]:.2f} m/s')
    scale = max(np.max(np.abs(F)), 1e-300)
    sd = np.where(np.isfinite(sd) & (sd > 0), sd, 0.05 * np.abs(F) + 1e-12 * scale)
    w = 1.0 / np.maximum(sd / scale, 1e-6)
    qf = _zero_beyond(q, F / scale, w, q_last)

    def speed(x):
        return float(math.sqrt(2 * x / rho)) if x > 0 else nan
    if np.isnan(qf):
        return Extrapolation(nan, nan, nan, 'the fit is negative at the last airspeed: flutter at or below it')
    rng = np.random.default_rng(seed)
    qs = np.array([_zero_beyond(q, (F + sd * rng.standard_normal(F.size)) / scale, w, q_last) for _ in range(n_mc)])
    qs = np.where(np.isnan(qs), q_last, qs)
    none = float(np.mean(np.isinf(qs)))
    lo, hi = np.percentile(np.where(np.isinf(qs), np.finfo(float).max, qs), [15.865, 84.135])
    lo = float('inf') if lo >= np.finfo(float).max else lo
    hi = float('inf') if none > 1 - 0.84135 else hi
    why = '; '.join(w for w in ('the fit has no zero beyond the last airspeed' if np.isinf(qf) else '',
                                f'{100 * none:.0f} % of the Monte Carlo draws have no zero ahead' if none else '') if w)
    return Extrapolation(speed(qf), speed(lo), speed(hi), why)


# ---------------------------------------------------------------------------------------------
# the monitor: records and airspeeds in, FlutterMargin fields out
# ---------------------------------------------------------------------------------------------

@dataclass
class FlutterMarginEstimate:
    """The fields of FlutterMargin.msg (ros_ws/src/msgs/msg/FlutterMargin.msg), SI units."""
    stamp_s: float
    sequence: int
    airspeed_mps: float
    dynamic_pressure_pa: float
    window_s: float
    n_records: int
    frequency_hz: list
    damping_ratio: list
    frequency_std_hz: list
    damping_ratio_std: list
    margin: float
    margin_std: float
    margin_normalised: float
    predicted_flutter_speed_mps: float
    predicted_flutter_speed_low_mps: float
    predicted_flutter_speed_high_mps: float
    speeds_used_mps: list
    margins_used: list
    valid: bool
    reason: str


@dataclass
class _Record:
    t0: float
    first: int
    fs: float
    velocity: np.ndarray
    reference: np.ndarray
    point: str = ''

    @property
    def t_end(self):
        return self.t0 + self.velocity.size / self.fs


@dataclass
class _Segment:
    """One airspeed: from t_start [s] on; its latest valid pair estimate."""
    airspeed: float
    t_start: float
    estimate: PairEstimate | None = None
    final: bool = False                     # its estimate over its last whole window is made
    chunks: list = None                     # (t, U) of its /gust chunks

    def add(self, t, U, settle_s):
        self.chunks.append((t, U))
        late = [u for tc, u in self.chunks if tc >= self.t_start + settle_s]
        self.airspeed = float(np.mean(late or [u for _, u in self.chunks]))


class AirspeedSegmenter:
    """Airspeeds from noisy per-chunk values: a new one only when every chunk for settle_s differs
    from the current airspeed's mean by more than step_mps (and from the candidate's first chunk by
    at most step_mps); a brief excursion is noise. Used by the monitor and by `rig report`."""

    def __init__(self, step_mps=AIRSPEED_STEP_MPS, settle_s=2.0):
        self.step, self.settle_s = float(step_mps), float(settle_s)
        self.segments: list[_Segment] = []
        self.pending: list = []               # (t, U, t_end) of a candidate step

    def add(self, t_s, U, t_end_s):
        cur = self.segments[-1] if self.segments else None
        if cur is None:
            self.segments.append(_Segment(U, t_s, chunks=[]))
            self.segments[-1].add(t_s, U, self.settle_s)
            return
        if abs(U - cur.airspeed) <= self.step:
            for tp, up, _ in self.pending:     # an excursion: noise of the current airspeed
                cur.add(tp, up, self.settle_s)
            self.pending = []
            cur.add(t_s, U, self.settle_s)
            return
        if self.pending and abs(U - self.pending[0][1]) > self.step:
            self.pending = []                  # still moving: the candidate starts again
        self.pending.append((t_s, U, t_end_s))
        if t_end_s - self.pending[0][0] >= self.settle_s - 1e-9:
            seg = _Segment(U, self.pending[0][0], chunks=[])
            for tp, up, _ in self.pending:
                seg.add(tp, up, self.settle_s)
            self.segments.append(seg)
            self.pending = []

    @property
    def undecided_from(self):
        """Stream time from which the airspeed is not decided yet (a candidate step), else inf."""
        return self.pending[0][0] if self.pending else float('inf')


def count_airspeeds(chunks, step_mps=AIRSPEED_STEP_MPS, settle_s=2.0) -> int:
    """How many airspeeds a sequence of (t, U, t_end) /gust chunks holds, by the monitor's rule."""
    seg = AirspeedSegmenter(step_mps, settle_s)
    for t, U, t_end in sorted(chunks):
        if math.isfinite(U) and U > 0:
            seg.add(float(t), float(U), float(t_end))
    return len(seg.segments)


def _rate_problem(n, sample_rate_hz):
    fs = float(sample_rate_hz)
    if not (math.isfinite(fs) and fs > 0):
        return f'sample rate {fs:g} Hz'
    return ''


class FlutterMonitor:
    """Sliding-window identification per airspeed and the extrapolated flutter speed.

    add_gust_chunk(...) with the /gust chunks (stream time of their first sample, airspeed, their
    sample count and rate); add_record(...) with every valid vibrometer record; estimate(t_now)
    when an update is due. Both add_* return '' when taken, else why not (nothing raised)."""

    def __init__(self, window_s=40.0, settle_s=2.0, band_hz=BAND_HZ, air_density_kg_m3=1.225,
                 nperseg=NPERSEG, max_order=MAX_ORDER, airspeed_step_mps=AIRSPEED_STEP_MPS, scan_point_id=''):
        self.window_s, self.settle_s = float(window_s), float(settle_s)
        self.band_hz = (float(band_hz[0]), float(band_hz[1]))
        self.rho, self.nperseg, self.max_order = float(air_density_kg_m3), int(nperseg), int(max_order)
        self.airspeeds = AirspeedSegmenter(airspeed_step_mps, self.settle_s)
        self.scan_point_id = str(scan_point_id)
        self.points_seen: list = []
        self.unused_records, self.point_used = 0, ''
        self.records: list[_Record] = []
        self.t_known = -float('inf')      # the airspeed is known up to this stream time
        self.sequence = 0

    @property
    def segments(self):
        return self.airspeeds.segments

    # --- in ------------------------------------------------------------------------------------
    def add_airspeed(self, t_s: float, airspeed_mps: float, known_until_s: float | None = None) -> None:
        """The airspeed from stream time t_s on (a /gust chunk: its first sample's time, and the time
        its last sample ends as known_until_s; None: valid until told otherwise)."""
        U = float(airspeed_mps)
        t_end = float('inf') if known_until_s is None else float(known_until_s)
        self.t_known = max(self.t_known, t_end)
        if not (np.isfinite(U) and U > 0):
            return
        self.airspeeds.add(float(t_s), U, t_end if math.isfinite(t_end) else float(t_s) + self.settle_s)

    def add_gust_chunk(self, t_s, airspeed_mps, n_samples, sample_rate_hz) -> str:
        """A /gust chunk of n_samples at sample_rate_hz from t_s; '' when taken, else why not."""
        why = _rate_problem(n_samples, sample_rate_hz)
        if why or not math.isfinite(float(t_s)):
            return f'gust chunk refused: {why or "non-finite stamp"}'
        self.add_airspeed(t_s, airspeed_mps, float(t_s) + int(n_samples) / float(sample_rate_hz))
        return ''

    def add_record(self, t_first_s, first_sample_index, sample_rate_hz, velocity_mps, reference_angle_rad,
                   scan_point='') -> str:
        """'' when taken, else why not (short, lengths differ, bad rate, no finite sample). Records are
        sorted into airspeeds when an estimate is made, so they may come before the /gust chunk of
        their time; non-finite samples stay (the Welch segments over them are skipped)."""
        v, r = np.asarray(velocity_mps, float), np.asarray(reference_angle_rad, float)
        if v.size < 16 or r.size != v.size:
            return f'{v.size} velocity and {r.size} reference samples (at least 16, equal)'
        why = _rate_problem(v.size, sample_rate_hz)
        if why or not math.isfinite(float(t_first_s)):
            return why or 'non-finite stamp'
        if not np.any(np.isfinite(v) & np.isfinite(r)):
            return 'no sample finite in both velocity and reference (dropouts or no reference channel)'
        point = str(scan_point)
        if point not in self.points_seen:
            self.points_seen.append(point)
        rec = _Record(float(t_first_s), int(first_sample_index), float(sample_rate_hz), v, r, point)
        self.records.append(rec)
        # pruned against the airspeed known so far, not the newest record: records that arrive ahead
        # of their /gust (a busy node takes a queue of records first) may still belong to an airspeed
        # that is about to be left behind and needs its last window (seen: a batch run lost 20 m/s)
        t_ref = min(max(x.t_end for x in self.records[-4:]), self.t_known)
        t_cut = t_ref - self.window_s - self.settle_s - KEEP_S
        open_ = [sg.t_start for sg in self.segments[:-1] if not sg.final]   # kept until their last window is done
        t_cut = min([t_cut] + open_)
        while self.records and self.records[0].t_end < t_cut:
            self.records.pop(0)
        return ''

    def _segment_at(self, t):
        for seg in reversed(self.segments):
            if t >= seg.t_start - 1e-9:
                return seg
        return None

    # --- the estimate ----------------------------------------------------------------------------
    def _runs(self, seg, t_end):
        i = self.segments.index(seg)
        t_next = self.segments[i + 1].t_start if i + 1 < len(self.segments) else float('inf')
        t_lo = max(seg.t_start + self.settle_s, t_end - self.window_s) - 1e-9
        t_hi = min(t_end, t_next) + 1e-9
        recs = [r for r in self.records if r.t0 >= t_lo and r.t_end <= t_hi]
        n_all = len(recs)
        if self.scan_point_id:
            point = self.scan_point_id
        else:   # the point with the most samples in the window (ties: the first seen)
            n_of = {}
            for r in recs:
                n_of[r.point] = n_of.get(r.point, 0) + r.velocity.size
            point = max(n_of, key=lambda k: (n_of[k], -self.points_seen.index(k))) if n_of else ''
        recs = [r for r in recs if r.point == point]
        self.unused_records = n_all - len(recs)
        self.point_used = point
        runs, cur, nxt = [], None, None
        for r in sorted(recs, key=lambda r: r.first):
            if cur is not None and r.first == nxt and r.fs == cur[2]:
                cur[0].append(r.reference)
                cur[1].append(r.velocity)
            else:
                cur = ([r.reference], [r.velocity], r.fs)
                runs.append(cur)
            nxt = r.first + r.velocity.size
        return [(np.concatenate(a), np.concatenate(b)) for a, b, _ in runs], len(recs), \
            (runs[0][2] if runs else float('nan'))

    def _previous_pair(self, seg):
        i = self.segments.index(seg)
        for s in reversed(self.segments[:i]):
            if s.estimate is not None:
                return s.estimate.frequency_hz
        return None

    def _identify(self, seg, t_end):
        """(PairEstimate or None, reason, records used) of the window of seg ending at t_end."""
        runs, n_rec, fs = self._runs(seg, t_end)
        reason, est = '', None
        spectra = segment_spectra(runs, self.nperseg) if runs else None
        if spectra is None:
            reason = (f'{n_rec} records at {seg.airspeed:g} m/s after the settle time: not one Welch segment '
                      f'of {self.nperseg} samples yet')
        else:
            fr, sxy, sxx, syy = spectra
            freq = fr * fs
            if self.band_hz[1] > freq[-1]:
                reason = f'band up to {self.band_hz[1]:g} Hz above the records\' Nyquist frequency {freq[-1]:g} Hz'
            else:
                try:
                    est, reason = identify_pair(freq, sxy, sxx, syy, self.band_hz, self._previous_pair(seg),
                                                self.max_order)
                except Exception as exc:   # an ill-conditioned fit is a bad window, not a crash
                    est, reason = None, f'identification failed: {type(exc).__name__}: {exc}'
        if est is not None:
            seg.estimate = est
        return est, reason, n_rec

    def estimate(self, t_now: float) -> FlutterMarginEstimate | None:
        """The estimate at stream time t_now (the current airspeed's window ends there); None while
        the airspeed at t_now is not known yet (ask again when more /gust has come). While a step of
        the airspeed is not decided yet (AirspeedSegmenter) the window ends where it began."""
        t_now = min(float(t_now), self.airspeeds.undecided_from)
        seg = self._segment_at(float(t_now) - 1e-6)   # the airspeed of the window (the /gust stream may run ahead)
        if seg is None or t_now > self.t_known + 1e-6:
            return None
        i = self.segments.index(seg)
        for old in self.segments[:i]:   # an airspeed left behind: its estimate over its last whole window
            if not old.final:
                t_next = self.segments[self.segments.index(old) + 1].t_start
                ends = [r.t_end for r in self.records if old.t_start <= r.t0 and r.t_end <= t_next + 1e-9]
                if ends:
                    e_old, _, _ = self._identify(old, max(ends))
                    old.estimate = e_old or old.estimate
                old.final = True
        est, reason, n_rec = self._identify(seg, t_now)
        used = [s for s in self.segments[:self.segments.index(seg) + 1] if s.estimate is not None]
        speeds = [s.airspeed for s in used]
        margins = [s.estimate.margin for s in used]
        sds = [s.estimate.margin_std for s in used]
        uf, lo, hi, why_x = extrapolate(speeds, margins, sds, self.rho)
        if est is not None and len(speeds) >= 2 and why_x:
            reason += f'; prediction: {why_x}'
        if self.unused_records:
            reason += (f'; {self.unused_records} records of other scan points not used (point '
                       f'{self.point_used!r})')
        cur = est or PairEstimate([], [], [], [], 0, float('nan'))
        first = used[0].estimate.margin if used else float('nan')
        self.sequence += 1
        return FlutterMarginEstimate(
            stamp_s=float(t_now), sequence=self.sequence, airspeed_mps=seg.airspeed,
            dynamic_pressure_pa=float(dynamic_pressure(seg.airspeed, self.rho)),
            window_s=float(min(self.window_s, max(0.0, t_now - seg.t_start - self.settle_s))), n_records=n_rec,
            frequency_hz=list(cur.frequency_hz), damping_ratio=list(cur.damping_ratio),
            frequency_std_hz=list(cur.frequency_std_hz), damping_ratio_std=list(cur.damping_ratio_std),
            margin=float(cur.margin), margin_std=float(cur.margin_std),
            margin_normalised=float(cur.margin / first) if est is not None and first else float('nan'),
            predicted_flutter_speed_mps=uf, predicted_flutter_speed_low_mps=lo, predicted_flutter_speed_high_mps=hi,
            speeds_used_mps=speeds, margins_used=margins, valid=est is not None, reason=reason)

    def per_speed(self) -> list:
        """[{airspeed_mps, frequency_hz, damping_ratio, ... margin}] of every airspeed with an estimate."""
        return [{'airspeed_mps': s.airspeed, 'frequency_hz': list(s.estimate.frequency_hz),
                 'damping_ratio': list(s.estimate.damping_ratio),
                 'frequency_std_hz': list(s.estimate.frequency_std_hz),
                 'damping_ratio_std': list(s.estimate.damping_ratio_std),
                 'margin': s.estimate.margin, 'margin_std': s.estimate.margin_std}
                for s in self.segments if s.estimate is not None]
