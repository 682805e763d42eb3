"""The text of `rig compare`'s report.md, from the JSON-ready metrics (metrics.compare_runs + jsonable)."""
from __future__ import annotations

PEAK_ROWS = (('response_psd_peak_hz', 'response PSD peak [Hz]'),
             ('resonance_frequency_hz', 'resonance (max rms vs frequency) [Hz]'),
             ('gust_psd_peak_hz', 'gust PSD peak [Hz]'), ('vibrometer_psd_peak_hz', 'vibrometer PSD peak [Hz]'))
RMS_ROWS = (('gust_rms_deg', 'gust rms [deg]'), ('response_rms_w_over_h', 'response rms w/h'),
            ('vibrometer_rms_mps', 'vibrometer rms [m/s]'))
NOT_COMPARED_CUSTOM_DATA = ('ros_domain_id', 'project_version')   # differ between any two runs


def fmt(v, spec='.4g'):
    return '-' if v is None else (format(v, spec) if isinstance(v, float) else str(v))


def _gaps(s) -> str:
    return '; '.join(f'{t}: {len(g["gaps"])} gaps {g["gaps"][:3]}, {g["duplicates"]} duplicates'
                     for t, g in s['sequence_gaps'].items() if g['gaps'] or g['duplicates']) or 'none'


def _sweep(s) -> str:
    return f'{s["sweep"]["periods_found"]} of {fmt(s["sweep"]["period_s"], ".3f")} s' if 'sweep' in s else '-'


def header(m, labels) -> list[str]:
    a, b = m['a'], m['b']
    lines = [f'# Comparison: {labels[0]} vs {labels[1]}', '', f'- A: `{a["bag"]}`', f'- B: `{b["bag"]}`']
    if not m.get('comparable'):
        return lines + ['- **nothing comparable**: the bags hold no common data (gust, plant response, or a scan '
                        'point matched by id or by position); `rig compare` exits 3', '']
    return lines + [f'- compared: {", ".join(m["comparable"])}',
                    f'- identical (every metric both bags allow): **{m["identical"]}**', '']


def data_section(m) -> list[str]:
    """What each bag holds: missing topics, damaged files, sequence gaps, skipped, recording settings."""
    a, b = m['a'], m['b']
    lines = ['## Data', '', '| | A | B |', '|---|---|---|']
    for key, what in (('missing_topics', 'missing topics'), ('problems', 'damaged files')):
        lines.append(f'| {what} | {", ".join(a[key]) or "none"} | {", ".join(b[key]) or "none"} |')
    lines.append(f'| sequence gaps | {_gaps(a)} | {_gaps(b)} |')
    lines.append(f'| skipped | {"; ".join(a["skipped"]) or "-"} | {"; ".join(b["skipped"]) or "-"} |')
    ca, cb = m['recorded_with']['a'], m['recorded_with']['b']
    differ = [k for k in sorted(set(ca) | set(cb)) if ca.get(k) != cb.get(k) and k not in NOT_COMPARED_CUSTOM_DATA]
    if differ:
        lines += ['', 'Recorded with (the bags\' custom data where they differ):', '', '| key | A | B |', '|---|---|---|']
        lines += [f'| {k} | {ca.get(k, "-")} | {cb.get(k, "-")} |' for k in differ]
    return lines


def numbers_section(m) -> list[str]:
    """The table of peaks, rms, sweep periods, records and PSD differences; coherence; shapes."""
    a, b, d = m['a'], m['b'], m['differences']
    lines = ['', '## Numbers', '', '| metric | A | B | B - A | resolution A / B [Hz] |', '|---|---|---|---|---|']
    for key, what in PEAK_ROWS:
        x = d[key]
        if x:
            lines.append(f'| {what} | {fmt(x["a"])} | {fmt(x["b"])} | {fmt(x["difference"])} | '
                         f'{fmt(x.get("resolution_a_hz"))} / {fmt(x.get("resolution_b_hz"))} |')
    for key, what in RMS_ROWS:
        if key in d['rms_ratio_b_over_a']:
            lines.append(f'| {what} | {fmt(a[key])} | {fmt(b[key])} | ratio {fmt(d["rms_ratio_b_over_a"][key], ".8g")} | |')
    lines.append(f'| sweep periods found | {_sweep(a)} | {_sweep(b)} | | |')
    lines.append(f'| vibrometer records | {fmt(a.get("vibrometer_records"))} | {fmt(b.get("vibrometer_records"))} | | |')
    for k, v in d['psd_max_relative_difference'].items():
        lines.append(f'| max PSD difference / PSD peak, {k} | | | {fmt(v)} | |')
    c = d['coherence']
    lines += ['', f'Coherence (mean over {c["band_hz"][0]:g}-{c["band_hz"][1]:g} Hz): gust -> response A '
              f'{fmt(c.get("gust_to_response_a_mean"))}, B {fmt(c.get("gust_to_response_b_mean"))}; same gust: '
              f'{c["same_gust"]} (rms difference {fmt(c.get("gust_rms_relative_difference"))})'
              + (f'; response A -> B {fmt(c.get("response_a_to_b_mean"))}' if 'response_a_to_b_mean' in c else '')]
    if d.get('vibration_shape'):
        s = d['vibration_shape']
        lines += ['', f'Vibration shape (rms per point): {s["points_compared"]} points matched (by scan_point_id, '
                  f'then position within {fmt(s["tolerance_m"] * 1e3)} mm), max |rms B - rms A| = '
                  f'{fmt(s["max_abs_difference_mps"])} m/s; unmatched in A: {", ".join(s["only_in_a"]) or "none"}, '
                  f'unmatched in B: {", ".join(s["only_in_b"]) or "none"}']
    for side in ('a', 'b'):
        k = m[side].get('vibration_shape_kind')
        if k:
            lines += ['', f'{side.upper()}: {k["note"]}']
    return lines


def _pk(p):
    if not p:
        return '- | - | - | -'
    hp, cf = p['half_power'], p['circle_fit']
    return (f'{fmt(p["frequency_hz"])} | {fmt(p["magnitude"])} | {fmt(hp["natural_frequency_hz"])}, '
            f'{fmt(hp["damping_ratio"])} | {fmt(cf["natural_frequency_hz"])}, {fmt(cf["damping_ratio"])}')


def holds_section(m) -> list[str]:
    """What each bag holds (topics, types, message counts) and its scan points."""
    lines = ['', '## What each bag holds', '', '| bag | topic | type | messages |', '|---|---|---|---|']
    for side in ('a', 'b'):
        for t, h in m['holds'][side].items():
            lines.append(f'| {side.upper()} | {t} | {h["type"]} | {h["messages"]} |')
        pts = [p['id'] for p in m['frf']['points'][side] if p['id'] != '/wing_state']
        if pts:
            lines += [f'| {side.upper()} | scan points | {", ".join(pts)} | |']
    return lines


def frf_section(m) -> list[str]:
    """H1/H2/coherence per point: resolutions, matched pairs with peaks and damping, unmatched
    points, operating deflection shapes."""
    s = m['frf']
    lines = ['', '## Frequency response (reference -> velocity)', '',
             'H1 = Gxy/Gxx, H2 = Gyy/Gyx and coherence per point (scipy.signal csd/welch over the segments of '
             'the point); damping of the strongest peak by half-power bandwidth (f_n = sqrt(f1 f2), zeta = '
             '(f2 - f1)/(2 f_n)) and by circle fit (Kennedy-Pancu, least squares on the Nyquist plot around the peak).', '',
             f'Resolution [Hz]: A {", ".join(fmt(r) for r in s["resolution_hz"]["a"]) or "-"}; '
             f'B {", ".join(fmt(r) for r in s["resolution_hz"]["b"]) or "-"}.', '']
    ia = {p['id']: p for p in s['points']['a']}
    ib = {p['id']: p for p in s['points']['b']}
    if s['matched']:
        lines += ['| A point | B point | matched by | distance [mm] | reference A | averages A / B | resolution A / B [Hz] | '
                  'peak A [Hz] | abs(H1) A | half-power A: f_n, zeta | circle A: f_n, zeta | peak B [Hz] | abs(H1) B | '
                  'half-power B: f_n, zeta | circle B: f_n, zeta |', '|' + '---|' * 15]
        for r in s['matched']:
            a, b = ia[r['a']], ib[r['b']]
            lines.append(f'| {r["a"]} | {r["b"]} | {r["matched_by"]} | {fmt(r["distance_m"] * 1e3)} | {a["reference"]} | '
                         f'{a["n_averages"]} / {b["n_averages"]} | {fmt(r["resolution_a_hz"])} / {fmt(r["resolution_b_hz"])} | '
                         f'{_pk(r["peak_a"])} | {_pk(r["peak_b"])} |')
    lines += ['', f'Points matched by scan_point_id, then by nearest position within {fmt(s["tolerance_m"] * 1e3)} mm; '
              f'unmatched in A: {", ".join(s["unmatched"]["a"]) or "none"}; unmatched in B: '
              f'{", ".join(s["unmatched"]["b"]) or "none"}.']
    o = s['ods']
    if o['frequencies_hz'] and any(len(x['points']) for x in o['a'] + o['b']):
        lines += ['', f'Operating deflection shapes at {", ".join(fmt(f) for f in o["frequencies_hz"])} Hz ({o["source"]}): '
                  'H1 per point at the nearest line, magnitude [m/s per rad] and phase [deg] relative to the reference; '
                  'a point whose reference had no power at that frequency (a sweep record taken at another gust '
                  'frequency) is "not excited".', '', '| f [Hz] | run | point | x [m] | y [m] | abs(H1) | phase [deg] | coherence |',
                  '|---|---|---|---|---|---|---|---|']
        for side in ('a', 'b'):
            for x in o[side]:
                for p in x['points']:
                    val = (f'{fmt(p["magnitude"])} | {fmt(p["phase_deg"], ".1f")} | {fmt(p["coherence"])}'
                           if p['excited'] else 'not excited | | ')
                    lines.append(f'| {fmt(x["frequency_hz"])} | {side.upper()} | {p["id"]} | {fmt(p["x_m"], ".4f")} | '
                                 f'{fmt(p["y_m"], ".4f")} | {val} |')
    return lines


def figures_section(files) -> list[str]:
    lines = ['', '## Figures', '']
    for name, what in files:
        lines += [f'{what}:', '', f'![{what}]({name})', '']
    return lines


def markdown(m, files, labels) -> str:
    """report.md: header, data, numbers, figures."""
    if not m.get('comparable'):
        lines = header(m, labels) + data_section(m) + holds_section(m) + frf_section(m)
    else:
        lines = header(m, labels) + data_section(m) + numbers_section(m) + frf_section(m) + figures_section(files)
    return '\n'.join(lines) + '\n'
