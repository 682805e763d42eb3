"""The numbers of `rig compare`: peak shifts against resolution, rms ratios, PSD differences, shapes,
coherence, and the JSON form of them. No plotting here (figures.py draws from the curves returned).
"""
from __future__ import annotations

import numpy as np
from scipy import signal

from ..run_analysis import scalars
from . import frf

SAME_GUST_RTOL = 0.01   # the two gust records agree to 1% rms: "the same gust" (coherence of responses)
COHERENCE_BAND_HZ = (1.0, 40.0)   # the RSC sweep's gust band (rig brief: 0 -> 40 Hz)
PEAK_KEYS = ('response_psd_peak_hz', 'resonance_frequency_hz', 'gust_psd_peak_hz', 'vibrometer_psd_peak_hz')
RMS_KEYS = ('gust_rms_deg', 'response_rms_w_over_h', 'response_rms_mps', 'vibrometer_rms_mps')
PSD_KEYS = (('gust', 'gust_psd'), ('response', 'response_psd'), ('vibrometer', 'vib_psd'))


def _ratio(a, b):
    return None if a is None or b is None or a == 0 else float(b / a)


def _peak_diff(sa, sb, key, res_key=None, res=None):
    a, b = sa.get(key), sb.get(key)
    if a is None or b is None:
        return None
    ra, rb = (res, res) if res is not None else (sa.get(res_key), sb.get(res_key))
    r = res if res is not None else max(ra or 0.0, rb or 0.0)
    d = float(b - a)
    return {'a': a, 'b': b, 'difference': d, 'resolution_hz': r, 'resolution_a_hz': ra, 'resolution_b_hz': rb,
            'shift_lines': d / r if r else None,
            'resolved': bool(abs(d) > r) if r else None}


def _psd_diff(fa, pa, fb, pb):
    """max |P_B - P_A| / max P_A on A's lines (B interpolated when the grids differ)."""
    if fa is None or fb is None:
        return None
    if fa.shape == fb.shape and np.array_equal(fa, fb):
        pbi = pb
    else:
        pbi = np.interp(fa, fb, pb, left=np.nan, right=np.nan)
    ok = np.isfinite(pbi)
    return float(np.max(np.abs(pbi[ok] - pa[ok])) / np.max(pa[ok])) if ok.any() and np.max(pa[ok]) > 0 else None


def _coherence(x, y, fs, nperseg):
    f, c = signal.coherence(x, y, fs, nperseg=nperseg)
    band = (f >= COHERENCE_BAND_HZ[0]) & (f <= COHERENCE_BAND_HZ[1])
    return f, c, float(np.mean(c[band])) if band.any() else None


def _gust_resolution(x) -> float | None:
    """The gust-PSD line spacing of a run (None without a gust PSD)."""
    return float(np.diff(x['gust_psd_f'][:2])[0]) if 'gust_psd_f' in x else None


def peak_differences(sa, sb, xa, xb) -> dict:
    """Every peak frequency of A and B, B - A and the resolution it is judged against."""
    return {
        'response_psd_peak_hz': _peak_diff(sa, sb, 'response_psd_peak_hz', 'response_psd_resolution_hz'),
        'resonance_frequency_hz': _peak_diff(sa, sb, 'resonance_frequency_hz', 'rms_bin_hz'),
        'gust_psd_peak_hz': _peak_diff({**sa, 'gust_res': _gust_resolution(xa)}, {**sb, 'gust_res': _gust_resolution(xb)},
                                       'gust_psd_peak_hz', 'gust_res'),
        'vibrometer_psd_peak_hz': _peak_diff(sa, sb, 'vibrometer_psd_peak_hz', 'vibrometer_psd_resolution_hz'),
    }


def shape_difference(sa, sb, tolerance_m=frf.MATCH_TOLERANCE_M) -> dict | None:
    """The rms shapes point by point, points matched as frf.match_points does (scan_point_id, then
    nearest position within tolerance_m); None when a run has no shape."""
    pa, pb = sa.get('vibration_shape', []), sb.get('vibration_shape', [])
    if not pa or not pb:
        return None
    m = frf.match_points(pa, pb, tolerance_m)
    ra = np.array([pa[i]['rms_velocity_mps'] for i, *_ in m['pairs']])
    rb = np.array([pb[j]['rms_velocity_mps'] for _, j, *_ in m['pairs']])
    return {'points_compared': len(m['pairs']), 'tolerance_m': tolerance_m,
            'pairs': [{'a': pa[i]['id'], 'b': pb[j]['id'], 'matched_by': how, 'distance_m': dist}
                      for i, j, how, dist in m['pairs']],
            'only_in_a': m['unmatched_a'], 'only_in_b': m['unmatched_b'],
            'rms_ratio_b_over_a': (rb / ra).tolist() if ra.size else [],
            'max_abs_difference_mps': float(np.max(np.abs(rb - ra))) if ra.size else None}


def coherences(A, B, sa, sb) -> tuple[dict, dict]:
    """Coherence of each response with its gust and, with the same gust, of the two responses:
    (numbers, curves {name: (f, gamma^2)})."""
    xa, xb = A['arrays'], B['arrays']
    curves = {}
    coh = {}
    for name, x, s in (('a', xa, sa), ('b', xb, sb)):
        if 'w_dot_aligned' in x:
            n = x['w_dot_aligned'].size
            nper = A.get('period_samples') if name == 'a' else B.get('period_samples')
            f, c, m = _coherence(x['gust_aligned'], x['w_dot_aligned'], s['sample_rate_hz'], nper or min(n, 4096))
            curves[f'gust_to_response_{name}'] = (f, c)
            coh[f'gust_to_response_{name}_mean'] = m
    if 'gust' in xa and 'gust' in xb and abs(sa['sample_rate_hz'] - sb['sample_rate_hz']) <= 1e-9 * sa['sample_rate_hz']:
        n = min(xa['gust'].size, xb['gust'].size)
        ga, gb = xa['gust'][:n], xb['gust'][:n]
        rel = float(np.sqrt(np.mean((gb - ga) ** 2)) / max(np.sqrt(np.mean(ga ** 2)), 1e-300))
        coh['gust_rms_relative_difference'] = rel
        coh['same_gust'] = bool(rel <= SAME_GUST_RTOL)
        if coh['same_gust'] and 'w_dot_aligned' in xa and 'w_dot_aligned' in xb:
            n = min(n, xa['w_dot_aligned'].size, xb['w_dot_aligned'].size)
            nper = A.get('period_samples') or min(n, 4096)
            f, c, m = _coherence(xa['w_dot_aligned'][:n], xb['w_dot_aligned'][:n], sa['sample_rate_hz'], nper)
            curves['response_a_to_b'] = (f, c)
            coh['response_a_to_b_mean'] = m
    else:
        coh['same_gust'] = False
    coh['band_hz'] = list(COHERENCE_BAND_HZ)
    return coh, curves


def frf_section(pa, pb, tolerance_m=frf.MATCH_TOLERANCE_M, ods_hz=None) -> dict:
    """Per point H1/H2/coherence summaries (peaks, damping, resolution) of both runs, the
    matched pairs, the unmatched points, and the operating deflection shapes at ods_hz (default:
    the response peaks of A, else of B; the same frequencies for both runs)."""
    sa = [frf.point_summary(p) for p in pa]
    sb = [frf.point_summary(p) for p in pb]
    match = frf.match_points(pa, pb, tolerance_m)
    if ods_hz:
        freqs, source = [float(f) for f in ods_hz], 'given (--ods-hz)'
    else:
        freqs, source = frf.response_peaks(pa), 'response peaks of A (point-averaged velocity auto-spectrum)'
        if not freqs:
            freqs, source = frf.response_peaks(pb), 'response peaks of B (point-averaged velocity auto-spectrum)'
    return {'tolerance_m': tolerance_m,
            'points': {'a': sa, 'b': sb},
            'resolution_hz': {'a': sorted({p['resolution_hz'] for p in sa if p['resolution_hz']}),
                              'b': sorted({p['resolution_hz'] for p in sb if p['resolution_hz']})},
            'matched': frf.compare_points(pa, pb, match, sa, sb),
            'unmatched': {'a': match['unmatched_a'], 'b': match['unmatched_b']},
            'ods': {'frequencies_hz': freqs, 'source': source, 'a': frf.ods(pa, freqs), 'b': frf.ods(pb, freqs)}}


def comparable(A, B, shape) -> list[str]:
    """What the two runs both hold with data: gust, plant response, vibrometer points matched."""
    out = []
    if 'gust' in A['arrays'] and 'gust' in B['arrays']:
        out.append('gust (/gust)')
    if 'w_dot_aligned' in A['arrays'] and 'w_dot_aligned' in B['arrays']:
        out.append('plant response (/wing_state)')
    if shape and shape['points_compared']:
        out.append(f'vibrometer records ({shape["points_compared"]} matched points)')
    return out


def compare_runs(A, B, pa=None, pb=None, tolerance_m=frf.MATCH_TOLERANCE_M, ods_hz=None) -> tuple[dict, dict]:
    """Metrics of two analyse_run results (JSON-ready) and the curves for the plots; pa, pb:
    frf.point_frfs of the two runs (the FRF section and point matching)."""
    sa, sb = scalars(A), scalars(B)
    xa, xb = A['arrays'], B['arrays']
    d = peak_differences(sa, sb, xa, xb)
    d['rms_ratio_b_over_a'] = {k: _ratio(sa.get(k), sb.get(k)) for k in RMS_KEYS
                               if sa.get(k) is not None and sb.get(k) is not None}
    d['psd_max_relative_difference'] = {
        name: _psd_diff(xa.get(f'{key}_f'), xa.get(key), xb.get(f'{key}_f'), xb.get(key))
        for name, key in PSD_KEYS if f'{key}_f' in xa and f'{key}_f' in xb}
    shape = shape_difference(sa, sb, tolerance_m)
    if shape is not None:
        d['vibration_shape'] = shape
    d['coherence'], curves = coherences(A, B, sa, sb)
    metrics = {'a': sa, 'b': sb,
               'missing_topics': {'a': sa['missing_topics'], 'b': sb['missing_topics']},
               'sequence_gaps': {'a': sa['sequence_gaps'], 'b': sb['sequence_gaps']},
               'problems': {'a': sa['problems'], 'b': sb['problems']},
               'recorded_with': {'a': A.get('custom_data', {}), 'b': B.get('custom_data', {})},
               'differences': d}
    section = frf_section(pa or [], pb or [], tolerance_m, ods_hz)
    metrics['frf'] = section
    metrics['comparable'] = comparable(A, B, d.get('vibration_shape'))
    metrics['identical'] = bool(metrics['comparable']) and identical(d) and not any(section['unmatched'].values())
    return metrics, curves


def identical(d) -> bool:
    """True when every difference is zero (peaks equal, ratios 1, PSDs equal, shapes equal)."""
    for key in PEAK_KEYS:
        if d[key] is not None and d[key]['difference'] != 0:
            return False
    if any(r != 1.0 for r in d['rms_ratio_b_over_a'].values()):
        return False
    if any(v not in (0.0, None) for v in d['psd_max_relative_difference'].values()):
        return False
    shape = d.get('vibration_shape')
    return not (shape and (shape['max_abs_difference_mps'] != 0 or shape['only_in_a'] or shape['only_in_b']))


def jsonable(x):
    """x with numpy scalars as Python numbers and non-finite floats as None (for metrics.json)."""
    if isinstance(x, dict):
        return {str(k): jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [jsonable(v) for v in x]
    if isinstance(x, (np.floating, float)):
        return None if not np.isfinite(x) else float(x)
    if isinstance(x, (np.integer,)):
        return int(x)
    if isinstance(x, np.bool_):
        return bool(x)
    return x
