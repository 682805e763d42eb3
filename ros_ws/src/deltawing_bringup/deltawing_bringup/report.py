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
"""
import json
import os
import sys

from .run_analysis import analyse_run, read_run, rms_vs_frequency  # noqa: F401 (rms_vs_frequency: the old API)


def make_report(bag, out_dir):
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    os.makedirs(out_dir, exist_ok=True)
    from .bag.reader import bag_damage
    run = read_run(bag)
    summary = {'bag': str(bag), 'missing_topics': run['missing_topics'], 'damage': bag_damage(bag),
               'complete': True}
    summary['complete'] = not summary['damage']
    if 'gust_rad' not in run or 'w_over_h' not in run:
        summary['error'] = 'the bag lacks /gust or /wing_state: nothing to analyse'
        return summary
    a = analyse_run(run)
    arr, sp = a['arrays'], a['sweep']
    summary.update({k: a[k] for k in ('duration_s', 'sample_rate_hz', 'sweep', 'gust_rms_deg',
                                      'response_rms_w_over_h', 'response_peak_w_over_h',
                                      'resonance_frequency_hz', 'resonance_rms_w_over_h',
                                      'response_psd_peak_hz')})
    summary['vibrometer_records'] = a.get('vibrometer_records', 0)   # absent: a bag without the topic
    if run['records']:
        summary['vibrometer_record_rms_mps'] = a['vibrometer_record_rms_mps']
    if run['problems']:
        summary['problems'] = run['problems']
    fg, pg, fr, pr = arr['gust_psd_f'], arr['gust_psd'], arr['response_psd_f'], arr['response_psd']
    fc, rms_wh = arr['rms_f'], arr['rms_w_over_h']
    fig, ax = plt.subplots(3, 1, figsize=(9, 10))
    ax[0].semilogy(fg, pg)
    ax[0].set(title=f'gust PSD, averaged over {sp["periods_found"]} sweep periods', xlabel='frequency [Hz]',
              ylabel='deg$^2$/Hz', xlim=(0, 100))
    ax[1].semilogy(fr, pr)
    ax[0].set_ylim(bottom=pg[1:].max() * 1e-8)
    ax[1].set_ylim(bottom=pr[1:].max() * 1e-8)
    ax[1].set(title='response PSD at the measurement point (plate velocity), averaged over the periods',
              xlabel='frequency [Hz]', ylabel='(m/s)$^2$/Hz', xlim=(0, 100))
    if rms_wh.size:
        ax[2].plot(fc, rms_wh, 'o-')
        ax[2].axvline(a['resonance_frequency_hz'], color='r', ls='--',
                      label=f'resonance {a["resonance_frequency_hz"]:.1f} Hz')
        ax[2].legend()
    ax[2].set(title='rms w/h versus instantaneous gust frequency (all periods)',
              xlabel='gust frequency [Hz]', ylabel='rms w/h')
    fig.tight_layout()
    fig.savefig(os.path.join(out_dir, 'spectra.png'), dpi=110)
    plt.close(fig)
    pts = a.get('vibration_shape', [])
    if len(pts) > 1:
        fig, axs = plt.subplots(figsize=(6, 5))
        sc = axs.scatter([p['x_m'] for p in pts], [p['y_m'] for p in pts],
                         c=[p['rms_velocity_mps'] for p in pts], s=120, cmap='viridis')
        fig.colorbar(sc, label='rms velocity [m/s]')
        axs.set(title='vibration shape (rms per scan point)', xlabel='x [m]', ylabel='y [m]', aspect='equal')
        fig.savefig(os.path.join(out_dir, 'vibration_shape.png'), dpi=110)
        plt.close(fig)
        summary['scan_points'] = len(pts)
    with open(os.path.join(out_dir, 'summary.json'), 'w') as f:
        json.dump(summary, f, indent=2)
    return summary


def add_arguments(parser):
    from deltawing_contract import cli_types as T
    parser.add_argument('bag', type=T.existing_path, help='bag directory (or one .mcap file)')
    parser.add_argument('--out', required=True, type=T.output_dir, help='directory for summary.json and PNGs')


def run(args) -> int:
    from .bag.reader import BagError
    try:
        s = make_report(args.bag, args.out)
    except (BagError, FileNotFoundError) as exc:
        print(f'rig report: {exc}', file=sys.stderr)
        return 1
    for d in s.get('damage', []):
        print(f'rig report: warning: damaged bag: {d}', file=sys.stderr)
    if 'error' in s:
        print(f'rig report: {s["error"]}', file=sys.stderr)
        return 1
    sw = s['sweep']
    print(f'run of {s["duration_s"]:.1f} s at {s["sample_rate_hz"]:.1f} Hz; {sw["periods_found"]} sweep periods '
          f'of {sw["period_s"]:.2f} s, restart delay {sw["restart_delay_s"]:.2f} s')
    print(f'gust rms {s["gust_rms_deg"]:.3f} deg; response rms w/h {s["response_rms_w_over_h"]:.4f}, '
          f'peak {s["response_peak_w_over_h"]:.4f}; {s["vibrometer_records"]} vibrometer records')
    print(f'resonance (max rms w/h vs instantaneous gust frequency): {s["resonance_frequency_hz"]:.1f} Hz; '
          f'response PSD peak {s["response_psd_peak_hz"]:.2f} Hz')
    if s['damage']:
        print(f'the bag is damaged ({len(s["damage"])} problems, listed under "damage" in summary.json): '
              f'the numbers cover what could be read')
    print(f'plots and summary.json in {args.out}')
    return 0
