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
    return [f'# Comparison: {labels[0]} vs {labels[1]}', '', f'- A: `{a["bag"]}`', f'- B: `{b["bag"]}`',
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
    lines = ['', '## Numbers', '', '| metric | A | B | B - A | resolution |', '|---|---|---|---|---|']
    for key, what in PEAK_ROWS:
        x = d[key]
        if x:
            lines.append(f'| {what} | {fmt(x["a"])} | {fmt(x["b"])} | {fmt(x["difference"])} | {fmt(x["resolution_hz"])} |')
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
        lines += ['', f'Vibration shape: {s["points_compared"]} points in both, max |rms B - rms A| = '
                  f'{fmt(s["max_abs_difference_mps"])} m/s; only in A: {s["only_in_a"] or "none"}, '
                  f'only in B: {s["only_in_b"] or "none"}']
    return lines


def figures_section(files) -> list[str]:
    lines = ['', '## Figures', '']
    for name, what in files:
        lines += [f'{what}:', '', f'![{what}]({name})', '']
    return lines


def markdown(m, files, labels) -> str:
    """report.md: header, data, numbers, figures."""
    lines = header(m, labels) + data_section(m) + numbers_section(m) + figures_section(files)
    return '\n'.join(lines) + '\n'
