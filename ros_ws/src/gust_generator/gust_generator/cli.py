"""`./rig gust`: generate a gust record from the library, plot it and print its summary figures.

The dispatcher calls ``add_arguments(parser)`` and ``run(args)``; ``python -m gust_generator.cli``
does the same on its own. The record is produced chunk by chunk exactly as the node will
(``samples(start_index, n, rate)``), so what the CLI shows is what the rig publishes. Degrees
appear only here and in the YAML files; the library works in rad.
"""
from __future__ import annotations

import argparse
import json
import math
import sys

import numpy as np
import yaml
from deltawing_contract.limits import BOX_LENGTH_M

from deltawing_contract import cli_types as T

from gust_generator import analysis, config
from gust_generator.sources import factory

#: Plant grid step dx = c / 15 with c = 0.381 m (physics brief section 3): the plant runs at U/dx.
PLANT_DX_M = BOX_LENGTH_M
SWEEP_MODES = ('sweep', 'sweep-up', 'sweep-down', 'rsc-sweep')
TONAL_MODES = ('harmonic', 'rsc-constant')
TURBULENCE_MODES = ('dryden', 'von-karman')
#: Bytes the command holds per sample (the record, its chunks, degrees, time axis, frequency
#: track, ...): duration x rate x this must fit in the memory available, else the run is refused.
BYTES_PER_SAMPLE = 128
#: Fewest samples a record may have (a PSD needs a few).
MIN_SAMPLES = 16


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of `rig gust`."""
    parser.epilog = ('Options left out take the values of the --config file (default: the '
                     "mode's file in ros_ws/src/gust_generator/config/, read strictly: an unknown "
                     'key or a bad value stops with file:line: key). Gust sources: README.md '
                     '(gust) and the comments of those files.')
    parser.add_argument('--mode', choices=factory.MODES,
                        help='gust mode (default: the mode of --config, else rsc-sweep)')
    parser.add_argument('--config', metavar='YAML', type=T.existing_file,
                        help='parameter file (default: config/<mode>.yaml of the package)')
    parser.add_argument('--set', metavar='KEY=VALUE', action='append', default=[],
                        help='override one config value (a YAML value; repeatable), e.g. --set periods=3')
    parser.add_argument('--airspeed', type=T.airspeed, metavar='U', help="airspeed, m/s, in [0.1, 60] (default: the config file's airspeed_m_s)")
    parser.add_argument('--rate', type=T.hertz, metavar='HZ',
                        help='sample rate, Hz; rate x duration samples must fit in memory (default: the plant '
                             'rate U / dx, dx = c / 15)')
    parser.add_argument('--duration', type=T.seconds, metavar='S',
                        help='record length, s; at least 16 samples, and no more than fit in memory (default: one '
                             'schedule / a mode-specific length)')
    parser.add_argument('--seed', type=T.non_negative_int, metavar='N', help="seed of random sources (default: the config file's seed)")
    parser.add_argument('--amplitude-deg', type=T.amplitude_deg, metavar='DEG',
                        help="gust amplitude, deg (default: the config file's amplitude_deg)")
    parser.add_argument('--frequency-hz', type=T.hertz, metavar='HZ',
                        help="harmonic gust frequency, Hz, > 0 (default: the config file's frequency_hz)")
    parser.add_argument('--csv', metavar='PATH', type=T.existing_file, help='measured series (CSV) for --mode playback (default: none)')
    parser.add_argument('--chunk', type=T.positive_int, default=4096, metavar='N',
                        help='samples per chunk the record is generated in (the node generates '
                             'chunk by chunk the same way; the record does not depend on it)')
    parser.add_argument('--plot', metavar='PNG', type=T.output_file(), help='write time history and PSD to this PNG (default: no plot)')
    parser.add_argument('--json', action='store_true', help='print the summary as JSON')
    for action in parser._actions:
        # these helps say their default in words; '%(default).0s' (prints nothing) keeps
        # argparse.ArgumentDefaultsHelpFormatter from adding a misleading '(default: None)'
        if action.default is None and action.help and '(default:' in action.help:
            action.help += '%(default).0s'


def gust_config(args) -> dict:
    """The config the options describe: file, then named options, then --set overrides."""
    path = args.config
    if path is None:
        mode_path = config.mode_file(args.mode or 'rsc-sweep')
        path = mode_path if mode_path.is_file() else None
    cfg = config.load_yaml(path) if path else {}
    if args.mode:
        if cfg.get('mode') not in (None, args.mode):
            raise ValueError(f"--config {path} is for mode {cfg['mode']!r}, not {args.mode!r}")
        cfg['mode'] = args.mode
    cfg.setdefault('mode', 'rsc-sweep')
    named = {'airspeed_m_s': args.airspeed, 'seed': args.seed,
             'amplitude_deg': args.amplitude_deg, 'frequency_hz': args.frequency_hz,
             'csv_path': args.csv}
    flags = {'airspeed_m_s': '--airspeed', 'seed': '--seed', 'amplitude_deg': '--amplitude-deg',
             'frequency_hz': '--frequency-hz', 'csv_path': '--csv'}
    keys = config.mode_schema(cfg['mode']).fields if cfg['mode'] in factory.MODES else None
    for key, value in named.items():
        if value is not None:
            if keys is not None and key not in keys:   # was 'options (...): amplitude_deg: unknown key'
                raise ValueError(f"{flags[key]}: mode {cfg['mode']} has no {key} (its keys: "
                                 f"{', '.join(k for k in keys if k != 'mode')})")
            cfg.pop('amplitude_rad' if key == 'amplitude_deg' else None, None)
            cfg[key] = value
    for item in args.set:
        key, sep, text = item.partition('=')
        if not sep:
            raise ValueError(f'--set needs KEY=VALUE, got {item!r}')
        try:
            cfg[key.strip()] = yaml.safe_load(text)
        except yaml.YAMLError as exc:
            raise ValueError(f'--set {item!r}: value is not YAML: '
                             f'{getattr(exc, "problem", None) or exc}') from None
    # the options and --set overrides are held to the file's rules (keys of the mode, types, ranges)
    return config.check_config(cfg, 'options (--set, --airspeed, ...)')


def default_duration_s(description: dict) -> float:
    """A record length that shows the mode: one schedule, one pulse, or a long stationary record."""
    mode = description['mode']
    if mode == 'rsc-sweep':
        return description['periods'] * description['period_s']
    if mode == 'sweep':
        return description['repeats'] * description['period_s']
    if mode == 'one-cosine':
        return description['start_s'] + description['duration_s'] + 0.5
    if mode in TURBULENCE_MODES:
        return 600.0
    if mode == 'playback':
        return description['duration_s']
    return 10.0


def generate(source, n: int, sample_rate_hz: float, chunk: int) -> np.ndarray:
    """The record as the node produces it: consecutive chunks of `chunk` samples."""
    if chunk < 1:
        raise ValueError(f'--chunk must be >= 1, got {chunk}')
    chunk = min(chunk, max(n, 1))   # a chunk longer than the record is the record (--chunk 1e12 allocated 7 TiB)
    parts = [x for _, x in source.chunks(sample_rate_hz, chunk, count=-(-n // chunk))]
    return np.concatenate(parts)[:n] if parts else np.zeros(0)


def summarize(source, x, sample_rate_hz: float, requested_mode: str) -> tuple[dict, tuple]:
    """Summary figures (JSON-ready, degrees) and the PSD (f, p in deg^2/Hz) that was used."""
    fs = sample_rate_hz
    desc = source.describe()
    deg = np.rad2deg(x)
    out = {'mode': requested_mode, 'source': desc, 'sample_rate_hz': fs,
           'duration_s': x.size / fs, 'n_samples': int(x.size),
           'rms_deg': float(np.sqrt(np.mean(deg ** 2))) if x.size else 0.0,
           'mean_deg': float(np.mean(deg)) if x.size else 0.0,
           'peak_abs_deg': float(np.max(np.abs(deg))) if x.size else 0.0}
    period = desc.get('period_s')
    period_n = int(round(period * fs)) if requested_mode in SWEEP_MODES and period else None
    if period_n is not None and period_n <= x.size:
        whole = x[:period_n * (x.size // period_n)]
        f, p = analysis.psd(np.rad2deg(whole), fs, period_samples=period_n)
        method = f'Welch, boxcar, averaged over {x.size // period_n} sweep periods of {period} s'
    else:
        f, p = analysis.psd(deg, fs)
        method = 'Welch, Hann, 50% overlap'
    out['psd'] = {'method': method, 'resolution_hz': float(f[1] - f[0]) if f.size > 1 else None,
                  'peak_frequency_hz': analysis.peak_frequency_hz(f, p)}
    if requested_mode in TONAL_MODES and x.size > 2 * fs:
        steady = deg[int(fs):]                           # skip the motor spin-up
        f0 = float(np.median(source.instantaneous_frequency_hz(np.arange(x.size) / fs)))
        a1, a2 = analysis.tone_amplitudes(steady, fs, [f0, 2 * f0]) if 2 * f0 < fs / 2 \
            else (analysis.tone_amplitudes(steady, fs, [f0])[0], float('nan'))
        out['tones'] = {'fundamental_hz': f0, 'fundamental_deg': float(a1),
                        'second_harmonic_deg': float(a2),
                        'harmonic_ratio': float(a2 / a1) if a1 > 0 else None}   # no tone: no ratio
    if requested_mode in SWEEP_MODES and x.size > 2 * fs:
        t = np.arange(x.size) / fs
        f_set = source.instantaneous_frequency_hz(t)
        track = analysis.frequency_track_hz(x, fs)
        inside = np.isfinite(f_set) & (f_set > 5.0) & (f_set < 0.9 * np.nanmax(f_set))
        above = analysis.band_mean(f, p, 45.0, 80.0) / analysis.band_mean(f, p, 5.0, 38.0)
        # A linear sweep spreads the fundamental over 0-40 Hz and its second harmonic (ratio r)
        # over 0-80 Hz: the harmonic's density above 40 Hz is r^2 / 2 of the fundamental's.
        sweep = {'track_vs_set_rms_error_hz':
                 float(np.sqrt(np.mean((track[inside] - f_set[inside]) ** 2)))
                 if np.any(inside) else None,
                 'psd_45_80_over_5_38_hz': above,
                 'harmonic_ratio_from_psd': float(np.sqrt(2.0 * above))}
        if desc.get('periods', desc.get('repeats', 1)) > 1:
            sweep.update(analysis.sweep_periods(x, fs))
        out['sweep'] = sweep
    if requested_mode in TURBULENCE_MODES and x.size:
        target = (source.intensity_m_s / source.airspeed_m_s) ** 2
        edges = [0.5, 1, 1.5, 2, 3, 4, 6, 8, 12, 16, 24, 32, 40]
        f_rad, p_rad = f, np.deg2rad(np.deg2rad(p))
        expected = source.sampled_angle_psd(f_rad, fs)      # the analytic one, aliased by fs
        errors = [analysis.band_mean(f_rad, p_rad, lo, hi)
                  / analysis.band_mean(f_rad, expected, lo, hi) - 1.0
                  for lo, hi in zip(edges[:-1], edges[1:])]
        out['turbulence'] = {'variance_over_target': float(np.var(x) / target) if target else None,
                             'psd_band_edges_hz': edges,
                             'psd_band_errors': [float(e) for e in errors],
                             'psd_max_abs_band_error': float(np.nanmax(np.abs(errors)))}
    return out, (f, p)


def plot(path, source, x, sample_rate_hz: float, psd_fp, summary: dict) -> None:
    """Time history (with the instantaneous frequency) and PSD in one PNG."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    t = np.arange(x.size) / sample_rate_hz
    fig, (ax_t, ax_p) = plt.subplots(2, 1, figsize=(10, 7), constrained_layout=True)
    ax_t.plot(t, np.rad2deg(x), lw=0.5, color='tab:blue')
    ax_t.set(xlabel='time (s)', ylabel='gust angle (deg)',
             title=f"{summary['mode']}: rms {summary['rms_deg']:.3f} deg")
    f_inst = source.instantaneous_frequency_hz(t)
    if np.any(np.isfinite(f_inst)):
        ax_f = ax_t.twinx()
        ax_f.plot(t, f_inst, lw=1.0, color='tab:red')
        ax_f.set_ylabel('gust frequency (Hz)', color='tab:red')
    f, p = psd_fp
    band = f > 0
    if np.any(p[band] > 0):
        ax_p.set_yscale('log')
    ax_p.plot(f[band], p[band], lw=0.8, label='record')
    if summary['mode'] in TURBULENCE_MODES:
        expected = source.sampled_angle_psd(f[band], sample_rate_hz)
        ax_p.plot(f[band], np.rad2deg(np.rad2deg(expected)), 'k--', lw=0.8,
                  label=f'analytic {summary["mode"]}, sampled at {sample_rate_hz:.5g} Hz')
    ax_p.set(xlabel='frequency (Hz)', ylabel='PSD (deg$^2$/Hz)', title=summary['psd']['method'],
             xlim=(0, min(f[-1], 100.0) if f.size else 1))
    ax_p.legend()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def run(args) -> int:
    """Generate, plot, summarise. Returns a process exit code (2 for a refused config)."""
    try:
        cfg = gust_config(args)
        mode = cfg['mode']
        airspeed = float(cfg.get('airspeed_m_s', factory.COMMON['airspeed_m_s']))
        rate = args.rate if args.rate is not None else airspeed / PLANT_DX_M
        source = factory.build_source(cfg, rate)
        duration = args.duration if args.duration is not None else default_duration_s(
            source.describe())
        if not (math.isfinite(duration) and duration > 0):
            raise ValueError(f'--duration must be > 0, got {duration}')
        n = int(round(duration * rate)) if duration * rate < 2 ** 62 else 2 ** 62
        if n < MIN_SAMPLES:
            raise ValueError(f'--duration/--rate: {duration:g} s at {rate:g} Hz is {n} samples, at least '
                             f'{MIN_SAMPLES} needed')
        T.check_fits_memory('--duration/--rate', duration * rate, BYTES_PER_SAMPLE,
                            f'samples ({duration:g} s at {rate:g} Hz)')
        x = generate(source, n, rate, args.chunk)
    except (ValueError, FileNotFoundError) as exc:
        print(f'rig gust: {exc}', file=sys.stderr)
        return 2
    summary, psd_fp = summarize(source, x, rate, mode)
    if args.plot:
        plot(args.plot, source, x, rate, psd_fp, summary)
        summary['plot'] = str(args.plot)
    if args.json:
        print(json.dumps(summary, indent=2, default=float))
    else:
        print(f"{mode}: {summary['n_samples']} samples at {rate:.6g} Hz "
              f"({summary['duration_s']:.4g} s), rms {summary['rms_deg']:.4g} deg, "
              f"PSD peak {summary['psd']['peak_frequency_hz']:.4g} Hz")
        for key in ('tones', 'sweep', 'turbulence'):
            if key in summary:
                print(f'  {key}: ' + ', '.join(f'{k} {v:.4g}' for k, v in summary[key].items()
                                              if isinstance(v, (int, float)) and v is not None))
        if args.plot:
            print(f'  plot: {args.plot}')
    return 0


def main(argv=None) -> int:
    """Entry point of `python -m gust_generator.cli`."""
    parser = argparse.ArgumentParser(prog='gust', description=__doc__.splitlines()[0])
    add_arguments(parser)
    return run(parser.parse_args(argv))


if __name__ == '__main__':
    sys.exit(main())
