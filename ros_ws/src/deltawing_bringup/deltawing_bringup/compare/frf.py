"""Frequency response functions as a modal tester computes them: H1, H2 and coherence per scan point,
peaks with damping (half-power bandwidth and circle fit), operating deflection shapes, and the
matching of two runs' scan points. No plotting, no ROS (figures.py draws from these results).

Estimators (x = reference, y = velocity; scipy.signal.csd / welch over the segments of a point):
    H1 = Gxy / Gxx  (unbiased by noise on y),   H2 = Gyy / Gyx  (unbiased by noise on x),
    gamma^2 = |Gxy|^2 / (Gxx Gyy) = H1 / H2.
The segments of a vibrometer point are its valid records (each record one segment, Hann window,
by default: the instrument's own 600-sample spectrum, 256/600 = 0.427 Hz lines; `segment`
shorter than a record splits it into 50 %-overlapping Hann segments). The reference of a record
is its reference_angle_rad (the gust probe sampled by the instrument's clock, through the same
anti-alias filter as the velocity, so the filter cancels in H); a record without a reference
(all NaN) takes the /gust stream interpolated at its sample times (then H includes the
instrument's filter; the point says which reference it used). The plant's own measurement point
(/wing_state velocity against the /gust stream, one clock) is the point `/wing_state`, with
boxcar segments of one sweep period for a periodic sweep (leakage-free in periodic steady
state) else Hann segments of about 4 s. A segment holding a NaN (a lost chunk or dropout) is left
out. With a single segment the coherence is 1 by construction: it is reported as None.

Damping of a peak (both given for every peak):
- half-power: the two frequencies f1 < f_peak < f2 where |H|^2 falls to half its peak (linear
  interpolation of |H|^2 between lines), f_n = sqrt(f1 f2), zeta = (f2 - f1) / (2 f_n). For the
  mobility (velocity per force) of a viscous single-degree-of-freedom system both are exact:
  k - m w^2 = +-c w at the half-power points, so w2 - w1 = c/m and w1 w2 = k/m.
- circle fit (Kennedy-Pancu): around a mode the mobility A / (c + i(m w - k/w)) + R traces a circle
  on the Nyquist plot. The lines around the peak with |H| >= CIRCLE_LEVEL |H|peak (at least 5) are
  fitted by the algebraic circle x^2 + y^2 + D x + E y + F = 0 (numpy least squares, linear in D,
  E, F). Each point's angle psi_i about the centre satisfies tan((psi_0 - psi_i) / 2) = u_i =
  (w_i^2 - w_n^2) / (2 zeta w_n w_i) (exact for the viscous mobility), psi_0 the angle of the
  resonance point; for a trial psi_0, u_i w_i = a w_i^2 - b is linear in a = 1/(2 zeta w_n),
  b = w_n/(2 zeta), solved by numpy least squares; psi_0 is the value whose residual is least
  (a grid over the arc, then a bounded scalar search). Then w_n = sqrt(b / a), zeta = 1 / (2 a w_n).
"""
from __future__ import annotations

import math

import numpy as np
from scipy import optimize, signal

from deltawing_contract.limits import ROOT_CHORD_M, SPAN_M

PLANT_POINT_ID = '/wing_state'      # the plant's measurement point (response stream of the plant)
MATCH_TOLERANCE_M = 0.005           # default: points of two runs within 5 mm are the same point
PEAK_MIN_HZ = 0.5                   # below this a peak is drift or the DC line
MAX_PEAKS = 3                       # peaks reported per point, strongest first
CIRCLE_LEVEL = 0.5                  # circle fit: lines with |H| >= this fraction of the peak
EXCITED_FRACTION = 1e-3             # ODS: a point whose Gxx at f is below this x its own max is not excited there
EXCITED_BAND = 0.98                 # peaks only inside the band holding this share of the reference's power
STREAM_SEGMENT_S = 4.0              # /wing_state segments without a sweep: about 4 s (0.25 Hz lines)


def planform_outline():
    """(x, y) [m] of the delta plate's outline, closed: apex (0, 0), tip (c, L), root chord y = 0
    from x = 0 to c (deltawing_contract.limits: c = L = 0.381 m)."""
    c, L = ROOT_CHORD_M, SPAN_M
    return np.array([0.0, c, c, 0.0]), np.array([0.0, 0.0, L, 0.0])


# --- estimation --------------------------------------------------------------------------------
def _finite_runs(x, y, n):
    """Pieces of (x, y) without a non-finite sample, each at least n long."""
    ok = np.isfinite(x) & np.isfinite(y)
    out, k, N = [], 0, ok.size
    while k < N:
        if not ok[k]:
            k += 1
            continue
        e = k
        while e < N and ok[e]:
            e += 1
        if e - k >= n:
            out.append((x[k:e], y[k:e]))
        k = e
    return out


def estimate(pairs, fs, nperseg, window='hann', noverlap=None) -> dict | None:
    """H1, H2, coherence from the (reference, response) pairs (scipy.signal.csd / welch per
    NaN-free piece, averaged weighted by segment count). None when no piece holds a segment."""
    nperseg = int(nperseg)
    noverlap = nperseg // 2 if noverlap is None else int(noverlap)
    step = nperseg - noverlap
    gxx = gyy = gxy = None
    n_seg = 0
    for x, y in pairs:
        x, y = np.asarray(x, float), np.asarray(y, float)
        for xs, ys in _finite_runs(x, y, nperseg):
            k = 1 + (xs.size - nperseg) // step
            kw = dict(fs=fs, window=window, nperseg=nperseg, noverlap=noverlap, detrend='constant')
            f, pxy = signal.csd(xs, ys, **kw)
            _, pxx = signal.welch(xs, **kw)
            _, pyy = signal.welch(ys, **kw)
            if gxx is None:
                gxx, gyy, gxy = k * pxx, k * pyy, k * pxy
            else:
                gxx, gyy, gxy = gxx + k * pxx, gyy + k * pyy, gxy + k * pxy
            n_seg += k
    if not n_seg:
        return None
    gxx, gyy, gxy = gxx / n_seg, gyy / n_seg, gxy / n_seg
    with np.errstate(divide='ignore', invalid='ignore'):
        h1 = gxy / gxx
        h2 = gyy / np.conj(gxy)
        coh = np.abs(gxy) ** 2 / (gxx * gyy)
    return {'f': f, 'H1': h1, 'H2': h2, 'coherence': coh if n_seg > 1 else None, 'Gxx': gxx, 'Gyy': gyy,
            'n_averages': n_seg, 'resolution_hz': float(f[1] - f[0]), 'segment_samples': nperseg,
            'window': window}


# --- damping -----------------------------------------------------------------------------------
def _crossing(f, p, k, level, direction):
    """Frequency where p (|H|^2) falls to level walking from line k in direction -1 / +1."""
    j = k
    while 0 <= j + direction < p.size:
        i = j + direction
        if p[i] <= level:
            return float(f[j] + (f[i] - f[j]) * (p[j] - level) / (p[j] - p[i]))
        j = i
    return None


def half_power(f, H, k) -> dict:
    """Half-power damping of the peak at line k (module docstring): f1, f2, f_n, zeta."""
    p = np.abs(H) ** 2
    level = p[k] / 2
    f1, f2 = _crossing(f, p, k, level, -1), _crossing(f, p, k, level, +1)
    if f1 is None or f2 is None or f1 <= 0:
        return {'f1_hz': f1, 'f2_hz': f2, 'natural_frequency_hz': None, 'damping_ratio': None,
                'lines_in_band': None}
    fn = math.sqrt(f1 * f2)
    return {'f1_hz': f1, 'f2_hz': f2, 'natural_frequency_hz': fn, 'damping_ratio': (f2 - f1) / (2 * fn),
            'lines_in_band': int(np.count_nonzero((f >= f1) & (f <= f2)))}


def fit_circle(z) -> tuple[complex, float]:
    """Algebraic least-squares circle through complex points z: (centre, radius)."""
    x, y = z.real, z.imag
    A = np.column_stack([x, y, np.ones_like(x)])
    (D, E, F), *_ = np.linalg.lstsq(A, -(x ** 2 + y ** 2), rcond=None)
    c = complex(-D / 2, -E / 2)
    return c, float(math.sqrt(max(abs(c) ** 2 - F, 0.0)))


def circle_fit(f, H, k, level=CIRCLE_LEVEL, min_points=5) -> dict:
    """Kennedy-Pancu circle fit of the peak at line k (module docstring): f_n, zeta, the circle."""
    mag = np.abs(H)
    lo, hi = k, k
    while lo - 1 >= 0 and mag[lo - 1] >= level * mag[k] and np.isfinite(H[lo - 1]):
        lo -= 1
    while hi + 1 < H.size and mag[hi + 1] >= level * mag[k] and np.isfinite(H[hi + 1]):
        hi += 1
    while hi - lo + 1 < min_points and (lo > 0 or hi < H.size - 1):
        lo, hi = max(0, lo - 1), min(H.size - 1, hi + 1)
    sel = slice(lo, hi + 1)
    z, w = H[sel], 2 * np.pi * f[sel]
    none = {'natural_frequency_hz': None, 'damping_ratio': None, 'points': int(z.size)}
    if z.size < 4 or not np.all(np.isfinite(z)) or np.any(w <= 0):
        return none
    centre, radius = fit_circle(z)
    psi = np.unwrap(np.angle(z - centre))
    if psi[-1] > psi[0]:                    # make the angle fall with frequency (viscous mobility)
        psi = -psi
    def solve(psi0):
        u = np.tan((psi0 - psi) / 2)
        A = np.column_stack([w ** 2, -np.ones_like(w)])
        coef, *_ = np.linalg.lstsq(A, u * w, rcond=None)
        return coef, float(np.sum((A @ coef - u * w) ** 2))
    # psi_0 lies within the fitted arc; the residual has several minima there: a grid over the
    # arc, then a bounded search between the grid neighbours of the best grid value
    grid = np.linspace(psi.min(), psi.max(), 721)
    j = int(np.argmin([solve(p)[1] for p in grid]))
    lo_p, hi_p = grid[max(j - 1, 0)], grid[min(j + 1, grid.size - 1)]
    res = optimize.minimize_scalar(lambda p: solve(p)[1], bounds=(lo_p, hi_p), method='bounded',
                                   options={'xatol': 1e-12})
    (a, b), _ = solve(res.x)
    if a <= 0 or b <= 0:
        return none
    wn = math.sqrt(b / a)
    return {'natural_frequency_hz': wn / (2 * np.pi), 'damping_ratio': 1 / (2 * a * wn), 'points': int(z.size),
            'centre': [centre.real, centre.imag], 'radius': radius, 'f_range_hz': [float(f[lo]), float(f[hi])]}


def excited_band(f, gxx, share=EXCITED_BAND):
    """Lines inside the band that holds `share` of the reference's power (from the (1 - share)/2
    to the (1 + share)/2 quantile of its cumulative auto-spectrum). Beyond the gust's band the
    reference carries only its harmonics and leakage: there H1 is a ratio of small numbers whose
    coherence can still be high for a deterministic gust (an RSC sweep at 30 m/s gave a 'peak' at
    42.9 Hz with zeta 0.004 where the plant has no mode)."""
    g = np.nan_to_num(np.asarray(gxx, float)).clip(min=0.0)
    g[0] = 0.0                                             # the DC line is no excitation
    c = np.cumsum(g)
    if c[-1] <= 0.0:
        return np.zeros(f.shape, bool)
    c /= c[-1]
    lo = f[np.searchsorted(c, (1.0 - share) / 2.0)]
    hi = f[min(np.searchsorted(c, (1.0 + share) / 2.0), f.size - 1)]
    return (f >= lo) & (f <= hi)


def peaks(fr, max_peaks=MAX_PEAKS, f_min_hz=PEAK_MIN_HZ, f_max_hz=None) -> list[dict]:
    """The strongest local maxima of |H1| (above f_min_hz, where the coherence, when known, is at
    least 0.5 and the reference's auto-spectrum is at least EXCITED_FRACTION of its maximum, inside
    ``excited_band``: out of the gust's band H1 is a ratio of two tiny numbers), each with its damping by half-power
    and by circle fit.""" 
    f, H = fr['f'], fr['H1']
    mag = np.where(np.isfinite(H), np.abs(H), 0.0)
    band = (f >= f_min_hz) & (f <= (f_max_hz if f_max_hz is not None else f[-1]))
    if fr['coherence'] is not None:
        band &= np.nan_to_num(fr['coherence']) >= 0.5
    if fr.get('Gxx') is not None and fr['Gxx'].size > 1:   # only where the reference has power
        band &= fr['Gxx'] >= EXCITED_FRACTION * np.max(fr['Gxx'][1:])
        band &= excited_band(f, fr['Gxx'])
    m = np.where(band, mag, 0.0)
    idx, props = signal.find_peaks(m, prominence=0.0)
    if not idx.size:
        return []
    idx = idx[np.argsort(-props['prominences'])][:max_peaks]
    out = []
    for k in sorted(idx, key=lambda i: -mag[i]):
        out.append({'frequency_hz': float(f[k]), 'magnitude': float(mag[k]), 'phase_deg': float(np.degrees(np.angle(H[k]))),
                    'coherence': None if fr['coherence'] is None else float(fr['coherence'][k]),
                    'half_power': half_power(f, H, k), 'circle_fit': circle_fit(f, H, k)})
    return out


# --- the points of a run -----------------------------------------------------------------------
def _gust_at(run, t):
    """The /gust stream [rad] at times t [s] (linear interpolation), None where it does not reach."""
    if 'gust_rad' not in run:
        return None
    fs, k0, g = run['fs'], run.get('gust_first_index', 0), run['gust_rad']
    tg = (k0 + np.arange(g.size)) / fs
    if t[0] < tg[0] or t[-1] > tg[-1]:
        return None
    return np.interp(t, tg, g)


def point_frfs(run, a, segment=None) -> list[dict]:
    """Per point of a run (read_run + analyse_run): reference used, position, the FRF arrays.
    segment: samples per segment of the vibrometer records (default: the record length)."""
    pts = []
    if 'w_dot_aligned' in a.get('arrays', {}):
        fs = a['sample_rate_hz']
        n_per = a.get('period_samples')
        x = a['arrays'].get('gust_nan', a['arrays']['gust_aligned'])     # NaN where a chunk was lost
        y = a['arrays'].get('w_dot_nan', a['arrays']['w_dot_aligned'])
        if n_per:
            fr = estimate([(x, y)], fs, n_per, window='boxcar', noverlap=0)
        else:
            n = int(min(x.size, 2 ** round(math.log2(fs * STREAM_SEGMENT_S))))
            fr = estimate([(x, y)], fs, n) if n >= 16 else None
        if fr is not None:
            pts.append({'id': PLANT_POINT_ID, 'index': None, 'x_m': None, 'y_m': None, 'records': None,
                        'reference': '/gust stream (the plant\'s input, one clock)', 'frf': fr})
    groups = {}
    for r in run.get('records', []):
        if int(r.status) != 0:
            continue
        groups.setdefault(int(r.scan_point_index), []).append(r)
    for i, recs in sorted(groups.items()):
        fsv = float(recs[0].sample_rate_hz)
        L = max({len(r.velocity_mps) for r in recs}, key=lambda n: sum(len(r.velocity_mps) == n for r in recs))
        nper = int(min(segment or L, L))
        pairs, refs = [], set()
        for r in recs:
            if float(r.sample_rate_hz) != fsv:
                continue
            v = np.asarray(r.velocity_mps, float)
            x = np.asarray(r.reference_angle_rad, float)
            if x.size == v.size and np.isfinite(x).any():
                refs.add('record reference (reference_angle_rad)')
            else:
                x = _gust_at(run, (int(r.first_sample_index) + np.arange(v.size)) / fsv)
                if x is None:
                    continue
                refs.add('/gust stream at the record times (includes the instrument filter)')
            pairs.append((x, v))
        fr = estimate(pairs, fsv, nper, noverlap=0 if nper == L else None) if pairs else None
        r0 = recs[0]
        pts.append({'id': r0.scan_point_id, 'index': i, 'x_m': float(r0.position.x), 'y_m': float(r0.position.y),
                    'records': len(recs), 'reference': ', '.join(sorted(refs)) or None, 'frf': fr})
    return pts


def response_peaks(pts, max_peaks=MAX_PEAKS) -> list[float]:
    """Peak frequencies of the point-averaged response auto-spectrum Gyy of the vibrometer points
    (the plant point when there are none): the default ODS frequencies."""
    use = [p for p in pts if p['frf'] is not None and p['id'] != PLANT_POINT_ID] or \
          [p for p in pts if p['frf'] is not None]
    if not use:
        return []
    f = use[0]['frf']['f']
    same = [p for p in use if p['frf']['f'].shape == f.shape and np.allclose(p['frf']['f'], f)]
    g = np.mean([p['frf']['Gyy'] for p in same], axis=0)
    g = np.where(f >= PEAK_MIN_HZ, g, 0.0)
    idx, props = signal.find_peaks(g, prominence=0.0)
    if not idx.size:
        return []
    idx = idx[np.argsort(-props['prominences'])][:max_peaks]
    return sorted(float(f[k]) for k in idx)


def ods(pts, freqs_hz) -> list[dict]:
    """Operating deflection shapes: per frequency, per point H1 at the nearest line (magnitude
    [m/s per rad], phase [deg] relative to the reference) and the response amplitude in that
    line (sqrt(2 Gyy df) [m/s]); a point whose reference had (almost) no power at f (Gxx below
    EXCITED_FRACTION of its own maximum: a sweep record taken at another gust frequency) has
    excited False and no value."""
    out = []
    for f0 in freqs_hz:
        rows = []
        for p in pts:
            fr = p['frf']
            if fr is None or p['x_m'] is None:
                continue
            k = int(np.argmin(np.abs(fr['f'] - f0)))
            gxx = fr['Gxx']
            excited = bool(gxx[k] > EXCITED_FRACTION * np.max(gxx[1:])) if gxx.size > 1 else False
            h = fr['H1'][k]
            rows.append({'id': p['id'], 'x_m': p['x_m'], 'y_m': p['y_m'], 'line_hz': float(fr['f'][k]),
                         'excited': excited,
                         'magnitude': float(abs(h)) if excited else None,
                         'phase_deg': float(np.degrees(np.angle(h))) if excited else None,
                         'amplitude_mps': float(math.sqrt(2 * fr['Gyy'][k] * fr['resolution_hz'])),
                         'coherence': None if fr['coherence'] is None or not excited else float(fr['coherence'][k])})
        out.append({'frequency_hz': float(f0), 'points': rows,
                    'not_excited': [r['id'] for r in rows if not r['excited']]})
    return out


def point_summary(p) -> dict:
    """JSON-ready part of a point (no arrays): id, position, reference, resolution, peaks."""
    fr = p['frf']
    d = {k: p[k] for k in ('id', 'index', 'x_m', 'y_m', 'records', 'reference')}
    if fr is None:
        d.update({'resolution_hz': None, 'n_averages': 0, 'peaks': []})
        return d
    d.update({'resolution_hz': fr['resolution_hz'], 'n_averages': fr['n_averages'],
              'segment_samples': fr['segment_samples'], 'window': fr['window'], 'peaks': peaks(fr)})
    return d


# --- two runs ----------------------------------------------------------------------------------
def match_points(pa, pb, tol_m=MATCH_TOLERANCE_M) -> dict:
    """Pairs of points of A and B: first equal scan_point_id, then (of the rest) the nearest
    position within tol_m (closest pairs first). Unmatched points of each run are named."""
    pairs, used_b = [], set()
    ib = {p['id']: j for j, p in enumerate(pb) if p['id']}
    rest_a = []
    for i, p in enumerate(pa):
        j = ib.get(p['id']) if p['id'] else None
        if j is not None and j not in used_b:
            pairs.append((i, j, 'id', 0.0 if p['x_m'] is None or pb[j]['x_m'] is None else
                          math.hypot(p['x_m'] - pb[j]['x_m'], p['y_m'] - pb[j]['y_m'])))
            used_b.add(j)
        else:
            rest_a.append(i)
    cand = []
    for i in rest_a:
        for j, q in enumerate(pb):
            if j in used_b or pa[i]['x_m'] is None or q['x_m'] is None:
                continue
            d = math.hypot(pa[i]['x_m'] - q['x_m'], pa[i]['y_m'] - q['y_m'])
            if d <= tol_m:
                cand.append((d, i, j))
    used_a = set()
    for d, i, j in sorted(cand):
        if i in used_a or j in used_b:
            continue
        pairs.append((i, j, 'position', d))
        used_a.add(i)
        used_b.add(j)
    matched_a = {i for i, *_ in pairs}
    return {'pairs': sorted(pairs), 'tolerance_m': tol_m,
            'unmatched_a': [pa[i]['id'] for i in range(len(pa)) if i not in matched_a],
            'unmatched_b': [pb[j]['id'] for j in range(len(pb)) if j not in used_b]}


def compare_points(pa, pb, match, sa=None, sb=None) -> list[dict]:
    """Per matched pair: ids, how matched, distance, both resolutions, the strongest peak of each
    with its damping, and |H1| B/A at A's peak. sa, sb: point_summary of pa, pb if already made."""
    sa = sa or [point_summary(p) for p in pa]
    sb = sb or [point_summary(p) for p in pb]
    rows = []
    for i, j, how, d in match['pairs']:
        a, b = sa[i], sb[j]
        row = {'a': a['id'], 'b': b['id'], 'matched_by': how, 'distance_m': d,
               'resolution_a_hz': a['resolution_hz'], 'resolution_b_hz': b['resolution_hz'],
               'peak_a': a['peaks'][0] if a['peaks'] else None, 'peak_b': b['peaks'][0] if b['peaks'] else None}
        fa, fb = pa[i]['frf'], pb[j]['frf']
        if row['peak_a'] and row['peak_b']:
            row['peak_shift_hz'] = row['peak_b']['frequency_hz'] - row['peak_a']['frequency_hz']
            row['peak_shift_resolved'] = bool(abs(row['peak_shift_hz']) > max(a['resolution_hz'], b['resolution_hz']))
        if row['peak_a'] and fb is not None:
            k = int(np.argmin(np.abs(fb['f'] - row['peak_a']['frequency_hz'])))
            row['h1_ratio_b_over_a_at_peak_a'] = float(abs(fb['H1'][k]) / row['peak_a']['magnitude']) \
                if row['peak_a']['magnitude'] else None
        rows.append(row)
    return rows
