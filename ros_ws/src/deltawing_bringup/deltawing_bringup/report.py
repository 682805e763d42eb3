"""`./rig report BAG --out DIR`: what one run of the rig measured, as numbers and PNGs.

From a recorded (or imported) bag, through run_analysis (the library `rig compare` uses too):
the gust record (/gust), the plant's response at the measurement point (/wing_state) and the
vibrometer records (/vibrometer/records). Writes summary.json and PNGs: gust PSD and response PSD
averaged over the sweep periods (rig brief: sweep records, PSD averaged over the 10 periods), rms
of the response versus the gust's instantaneous frequency (averaged over all periods; its maximum
is the resonance), and the vibration shape (rms velocity per scan point) when more than one point
was scanned. A damaged bag (torn, damaged chunks, metadata.yaml missing or inconsistent, a split
file missing, holes recorded by `bag repair`: bag.reader.bag_damage) is analysed as far as it goes,
with one `warning: ...` line per damage problem and the list under "damage" in summary.json.

Whatever part the bag holds is reported (a theory bag: gust and plant, no vibrometer; an imported
bag: vibrometer records, maybe a gust; a gust-generator bag: the gust); only a bag with none of
the three topics is an error (exit 1, naming what it holds). Also per point the FRF (H1, H2,
coherence, peaks with half-power and circle-fit damping: compare/frf.py, frf.png, nyquist.png)
and the operating deflection shapes at the response peaks or --ods-hz (ods.png). The rms shape
of a run whose gust had many frequencies (a sweep) is labelled as not an operating shape.
"""
import json
import os
import sys

from .run_analysis import analyse_run, read_run, rms_vs_frequency  # noqa: F401 (rms_vs_frequency: the old API)

PLANT_KEYS = ('duration_s', 'sample_rate_hz', 'response_rms_w_over_h', 'response_peak_w_over_h',
              'resonance_frequency_hz', 'resonance_rms_w_over_h', 'response_psd_peak_hz',
              'response_psd_resolution_hz')
GUST_KEYS = ('sample_rate_hz', 'gust_duration_s', 'sweep', 'gust_rms_deg', 'gust_psd_peak_hz', 'gust_frequency_span_hz')
VIB_KEYS = ('vibrometer_records', 'vibrometer_valid_records', 'vibrometer_rms_mps', 'vibrometer_psd_peak_hz',
            'vibrometer_psd_resolution_hz', 'vibrometer_sample_rate_hz', 'vibrometer_record_samples',
            'vibration_shape_kind')


def _spectra_png(a, out_dir):
    """spectra.png: one panel per PSD the run has (gust, plant response, vibrometer) and rms w/h
    versus the instantaneous gust frequency when the plant response is there."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    arr = a['arrays']
    sp = a.get('sweep') or {}
    panels = []
    if 'gust_psd' in arr:
        n = sp.get('periods_found')
        panels.append(('gust_psd', f'gust PSD, averaged over {n} sweep periods' if a.get('period_samples')
                       else 'gust PSD (Welch, Hann)', 'deg$^2$/Hz', 100))
    if 'response_psd' in arr:
        panels.append(('response_psd', 'response PSD at the measurement point (plate velocity)', '(m/s)$^2$/Hz', 100))
    if 'vib_psd' in arr:
        panels.append(('vib_psd', 'vibrometer velocity PSD, averaged over the records', '(m/s)$^2$/Hz',
                       a.get('vibrometer_sample_rate_hz', 256) / 2))
    rms = 'rms_f' in arr and arr['rms_f'].size
    n = len(panels) + (1 if rms else 0)
    if not n:
        return None
    fig, ax = plt.subplots(n, 1, figsize=(9, 3.3 * n), squeeze=False)
    ax = ax[:, 0]
    for k, (key, title, unit, fmax) in enumerate(panels):
        f, p = arr[f'{key}_f'], arr[key]
        ax[k].semilogy(f, p)
        top = p[1:].max() if p.size > 1 else p.max()
        if top > 0:
            ax[k].set_ylim(bottom=top * 1e-8)
        ax[k].set(title=title, xlabel='frequency [Hz]', ylabel=unit, xlim=(0, fmax))
    if rms:
        x = ax[-1]
        x.plot(arr['rms_f'], arr['rms_w_over_h'], 'o-')
        if a.get('resonance_frequency_hz') is not None:
            x.axvline(a['resonance_frequency_hz'], color='r', ls='--', label=f'resonance {a["resonance_frequency_hz"]:.1f} Hz')
            x.legend()
        x.set(title='rms w/h versus instantaneous gust frequency (all periods)', xlabel='gust frequency [Hz]',
              ylabel='rms w/h')
    fig.tight_layout()
    fig.savefig(os.path.join(out_dir, 'spectra.png'), dpi=110)
    plt.close(fig)
    return 'spectra.png'


def _model_sections(bag, out_dir, summary, held) -> list:
    """The digital twin's and the flutter-margin monitor's parts of summary.json (docs/twin.md): only
    for bags that hold them (model records beside measured ones; a stepped-airspeed run with records).
    held: the bag's topics (read_run's), so a bag without them is not read again."""
    from deltawing_contract import topics
    from .twin.flutter_report import flutter_margin_summary, write_flutter_margin_png
    from .twin.report import twin_report
    figs = []
    twin = twin_report(bag, out_dir) if topics.MODEL_RECORDS.name in held else None
    if twin is not None:
        summary['twin'] = twin
        figs += [os.path.basename(twin['figure'])] if twin.get('figure') else []
    records_and_gust = {topics.VIBROMETER_RECORDS.name, topics.GUST.name} <= set(held)
    fm = flutter_margin_summary(bag) if records_and_gust else None
    if fm is not None:
        summary['flutter_margin'] = fm
        png = write_flutter_margin_png(fm, out_dir)
        figs += [os.path.basename(png)] if png else []
    return figs


def make_report(bag, out_dir, ods_hz=None):
    """summary.json and PNGs of one bag: whatever of gust, plant response and vibrometer records it
    holds (a theory bag has no records, an imported bag may hold only records, a gust-generator
    bag only /gust). summary['error'] only when it holds none of the three."""
    from .bag.reader import bag_damage
    from . import theory
    from .compare import figures, frf
    os.makedirs(out_dir, exist_ok=True)
    run = read_run(bag)
    summary = {'bag': str(bag), 'missing_topics': run['missing_topics'], 'damage': bag_damage(bag),
               'holds': run['holds']}
    summary['complete'] = not summary['damage']
    if run['problems']:
        summary['problems'] = run['problems']
    if 'gust_rad' not in run and not run['records']:
        held = ', '.join(run['holds']) or 'no topics'
        summary['error'] = (f'the bag holds none of /gust, /wing_state, /vibrometer/records with data '
                            f'(it holds: {held}): nothing to analyse')
        return summary
    a = analyse_run(run)
    if ods_hz:   # a shape above every stream's Nyquist frequency is a refused option, not a plot of nothing
        rates = [float(r.sample_rate_hz) for r in run['records']] + ([a['sample_rate_hz']] if a.get('sample_rate_hz') else [])
        nyquist = max(rates, default=0.0) / 2
        if max(ods_hz) >= nyquist:
            raise ValueError(f'--ods-hz {max(ods_hz):g} Hz: at or above the Nyquist frequency of the data '
                             f'({nyquist:g} Hz: half the highest sample rate in the bag)')
    summary['skipped'] = a['skipped']
    for keys in (GUST_KEYS, PLANT_KEYS, VIB_KEYS):
        summary.update({k: a[k] for k in keys if k in a})
    summary['vibrometer_records'] = a.get('vibrometer_records', 0)   # absent: a bag without the topic
    if run['records']:
        summary['vibrometer_record_rms_mps'] = a['vibrometer_record_rms_mps']
    figs = [f for f in [_spectra_png(a, out_dir)] if f]
    pts = frf.point_frfs(run, a)
    summary['frf_points'] = [frf.point_summary(p) for p in pts]
    summary['frf_resolution_hz'] = sorted({p['resolution_hz'] for p in summary['frf_points'] if p['resolution_hz']})
    freqs = list(ods_hz) if ods_hz else frf.response_peaks(pts)
    shapes = frf.ods(pts, freqs)
    summary['ods'] = {'frequencies_hz': freqs, 'source': 'given' if ods_hz else 'response peaks', 'shapes': shapes}
    made = [figures.frf_figure([('', '-', pts)], out_dir),
            figures.nyquist_figure([('', '-', *figures._first_peak(pts, summary['frf_points']))], out_dir),
            figures.ods_figure([('run', shapes)], out_dir)]
    shape = a.get('vibration_shape', [])
    if len(shape) > 1:
        made.append(figures.rms_shape_figure([('run', shape, a.get('vibration_shape_kind'))], out_dir,
                                             'vibration_shape.png'))
        summary['scan_points'] = len(shape)
        summary['vibration_shape'] = shape
    f_gust = theory.is_harmonic(run['gust_freq_hz']) if 'gust_rad' in run else None
    if len(shape) >= 3 and f_gust:   # a grid scan under a harmonic gust: the paper's vibration-shape figure
        from .bag.contents import load
        U = float(load(bag, ['/gust']).decoded('/gust')[0][1].airspeed_mps)
        th = theory.ods_theory(run['gust_rad'], run['fs'], U, run['records'])
        th['gust_frequency_hz'] = f_gust
        summary['ods_theory'] = th
        figs.append(theory.figure(th, out_dir).name)
    figs += _model_sections(bag, out_dir, summary, run['holds'])
    summary['figures'] = figs + [m[0] for m in made if m]
    from .compare.metrics import jsonable
    summary = jsonable(summary)
    with open(os.path.join(out_dir, 'summary.json'), 'w') as f:
        json.dump(summary, f, indent=2)
    return summary


def add_arguments(parser):
    from deltawing_contract import cli_types as T
    parser.add_argument('bag', type=T.existing_path, help='bag directory (or one .mcap file)')
    parser.add_argument('--out', required=True, type=T.output_dir, help='directory for summary.json and PNGs')
    from .tunnel.channel_map import option as channel_map_option
    parser.add_argument('--map', metavar='MAP.yaml', type=channel_map_option,
                        help='channel map to read a foreign bag (std_msgs DAQ topics, no rig topics) through '
                             '(docs/tunnel.md); rig bags are read as they are, but a map given is checked (default: none)')
    from .compare.cli import _frequencies
    parser.add_argument('--ods-hz', type=_frequencies, default=None, metavar='F1,F2,...',
                        help='frequencies of the operating deflection shapes [Hz], comma separated, each > 0 '
                             'and below the Nyquist frequency of the data (default: the response peaks)')


def _f(v, spec):
    return '-' if v is None else format(v, spec)


def run(args) -> int:
    from .bag.reader import BagError, exit_status
    import tempfile

    from .tunnel.foreign import rig_bag
    work = tempfile.TemporaryDirectory(prefix='rig-report-')
    try:
        s = make_report(rig_bag(args.bag, args.map, work.name), args.out, getattr(args, 'ods_hz', None))
    except (BagError, FileNotFoundError) as exc:
        print(f'rig report: {exc}', file=sys.stderr)
        return exit_status(exc)
    finally:
        work.cleanup()
    for d in s.get('damage', []):
        print(f'rig report: warning: damaged bag: {d}', file=sys.stderr)
    if 'error' in s:
        print(f'rig report: {s["error"]}', file=sys.stderr)
        return 1
    sw = s.get('sweep')
    if sw is not None:
        kind = (f'{sw["periods_found"]} sweep periods of {_f(sw["period_s"], ".2f")} s, restart delay '
                f'{_f(sw["restart_delay_s"], ".2f")} s' if sw.get('periods_found', 0) >= 2 else 'no periodic sweep')
        print(f'gust of {s["gust_duration_s"]:.1f} s at {s["sample_rate_hz"]:.1f} Hz; {kind}; gust rms '
              f'{s["gust_rms_deg"]:.3f} deg, PSD peak {_f(s.get("gust_psd_peak_hz"), ".2f")} Hz')
    if 'response_rms_w_over_h' in s:
        print(f'response rms w/h {s["response_rms_w_over_h"]:.4f}, peak {s["response_peak_w_over_h"]:.4f}; '
              f'resonance (max rms w/h vs instantaneous gust frequency): {_f(s["resonance_frequency_hz"], ".1f")} Hz; '
              f'response PSD peak {_f(s["response_psd_peak_hz"], ".2f")} Hz')
    print(f'{s["vibrometer_records"]} vibrometer records' + (
        f', rms {s["vibrometer_rms_mps"]:.4g} m/s, PSD peak {_f(s.get("vibrometer_psd_peak_hz"), ".2f")} Hz '
        f'(lines {_f(s.get("vibrometer_psd_resolution_hz"), ".3f")} Hz)' if 'vibrometer_rms_mps' in s else ''))
    for p in s['frf_points'][:6]:
        if p['peaks']:
            k = p['peaks'][0]
            print(f'FRF {p["id"]} ({p["reference"]}; {p["n_averages"]} averages, {p["resolution_hz"]:.3f} Hz lines): '
                  f'peak {k["frequency_hz"]:.3f} Hz, zeta half-power {_f(k["half_power"]["damping_ratio"], ".4f")}, '
                  f'circle fit {_f(k["circle_fit"]["damping_ratio"], ".4f")}')
    if 'vibration_shape_kind' in s:
        print(f'vibration shape: {s["vibration_shape_kind"]["note"]}')
    if s['ods']['frequencies_hz']:
        print(f'operating deflection shapes at {", ".join(f"{f:.2f}" for f in s["ods"]["frequencies_hz"])} Hz')
    th = s.get('ods_theory')
    if th:
        print(f'theory vs measured, rms v/(h omega_F) at {len(th["points"])} points (gust {th["gust_frequency_hz"]:g} Hz, '
              f'f_F {th["flutter_frequency_hz"]:.2f} Hz): correlation r = {th["correlation_r"]:.3f}, '
              f'mean ratio measured/model {th["mean_ratio_measured_over_model"]:.3f}')
    tw = s.get('twin')
    if tw:
        r = tw['measured_over_model_rms']
        print(f'twin: measured/model rms {_f(r["overall"], ".4f")} over {tw["pairs"]} record pairs ('
              + ', '.join(f'{k} {_f(v, ".4f")}' for k, v in list(r['per_point'].items())[:4])
              + f'); {tw["warnings"]} above the bound {tw["bound"]:g}, {tw["lost"]} without a prediction')
    fm = s.get('flutter_margin')
    if fm:
        lo, hi = fm.get('interval_mps') or (None, None)
        print(f'flutter margin: predicted flutter speed {_f(fm.get("predicted_flutter_speed_mps"), ".2f")} m/s '
              f'(1-sigma {_f(lo, ".2f")}..{_f(hi, ".2f")}) from '
              + ', '.join(f'{u:g}' for u in fm.get('speeds_used_mps', [])) + ' m/s')
    for k in s.get('skipped', []):
        print(f'skipped: {k}')
    if s['damage']:
        print(f'the bag is damaged ({len(s["damage"])} problems, listed under "damage" in summary.json): '
              f'the numbers cover what could be read')
    print(f'plots ({", ".join(s["figures"])}) and summary.json in {args.out}')
    return 0
