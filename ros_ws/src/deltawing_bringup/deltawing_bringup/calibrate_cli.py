"""``rig calibrate BAG --params damping_ratio,stiffening_scale,gust_gain``: fit the plant's calibration
knobs to a measured bag (docs/plant.md "Calibration").

The fit is delta_wing_sim.analyses.calibrate (no ROS, no bags); this module is the bag side: it reads
the bag with run_analysis.read_run (a rig bag, an imported one, an ingested tunnel one), takes the
measured gust (/gust: angle, rate, instantaneous frequency, airspeed) and the response (the valid
/vibrometer/records at their scan points, else the plant's /wing_state w_dot at the measurement
point), and writes the fitted values as a plant.yaml overlay that ``--config`` of the analyses and
the plant node's config_file read.

Vibrometer records are compared through the instrument that made them, as a model handed to the
fit (Measurement.instrument; the fit itself, in delta_wing_sim, does not import the vibrometer
package: delta_wing_sim does not depend on it, deltawing_bringup depends on both). Modelled:

* rig records (the emulated vibrometer node, instrument.Vibrometer): the model's modal
  velocities and gust go through the model vibrometer of the twin (vibrometer.follow
  RecordPredictor: the instrument's own anti-alias sampler, AntiAliasSampler, fed the plant steps
  exactly as the node feeds them, row k at its stamp t0 + (k + 1) dt; the 256 Hz clock; the mode
  values at the record's point interpolated on the plant's published mode-shape mesh, the bag's
  /mode_shapes, else the model's own mesh, which is what the plant publishes; the beam's d_z),
  predicted at each measured record's own first_sample_index and length. Instrument settings
  (clock, filter band, ripple, attenuation): vibrometer.yaml (--vibrometer-config, default the
  shipped file: the bag does not record them). Not modelled: the noise (taken off as a floor, see
  the fit), dropouts (NaN samples are not compared), the overrange clip (overrange records are
  not valid, not used);
* ingested tunnel records (the bag holds /ingest/stats; tunnel/ldv.py LdvRecords): the LDV's
  velocity sampled by the DAQ at its rate (the /gust rate) and cut into records by the same
  library sampler at the DAQ rate: the model's plate-normal velocity at each record's point
  through the library's DAQ-rate chain, vibrometer.antialias.DaqRateSampler, the one the twin's
  model vibrometer uses (a cubic spline through the plant's steps at the DAQ instants k / fs_daq, low-passed at the DAQ rate with the band ldv.py uses, antialias.daq_bandwidth_hz:
  min(vibrometer.yaml bandwidth, 0.45 x record rate), sampled on the record clock), times d_z: the component along the beam, which the LDV measures and ldv.py
  passes through unscaled. One filter
  per scan point, run over the whole stream: a multi-point schedule's filter transients at the
  head's moves are not modelled (the instrument's own assumption, instrument.py), nor the
  restarts after lost DAQ samples (the records they touch are invalidated and not used).
"""
from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
from deltawing_contract import cli_types as T
from deltawing_contract.stamps import seconds

from .run_analysis import read_run


def measurement_from_bag(bag, airspeed_mps=None, vibrometer_config=None):
    """The calibration's Measurement of a bag; CalibrationError (one line) when it cannot be used.
    vibrometer_config: the vibrometer.yaml the records were made with (None: the shipped one)."""
    from delta_wing_sim.analyses.calibrate import CalibrationError, Measurement
    from gust_generator.analysis import frequency_track_hz
    try:
        run = read_run(bag)
    except (OSError, ValueError) as exc:
        raise CalibrationError(f'{bag}: cannot read the bag: {exc}') from None
    if 'gust_rad' not in run or not np.isfinite(run['gust_rad']).any():
        raise CalibrationError(f'{bag}: no /gust in the bag: the calibration drives the plant with the measured gust')
    fs, g = run['fs'], run['gust_rad']
    t0 = run.get('gust_first_index', 0) / fs
    fi = np.asarray(run.get('gust_freq_hz', np.full(g.size, np.nan)), float)
    notes = list(run['problems'])
    if not np.isfinite(fi).any():
        fi = np.asarray(frequency_track_hz(np.where(np.isfinite(g), g, 0.0), fs), float)
        notes.append('gust frequency tracked from the gust record (the chunks carry none)')
    U = airspeed_mps if airspeed_mps is not None else _airspeed(bag)
    if U is None:
        raise CalibrationError(f'{bag}: no airspeed in /gust or /wing_state; give --airspeed')
    valid = [r for r in run['records'] if int(r.status) == 0]
    common = dict(airspeed_mps=float(U), gust_rad=g, gust_fs_hz=fs, gust_freq_hz=fi, gust_t0_s=t0, notes=notes)
    if valid:
        t, v, x, y, dz = [], [], [], [], []
        for r in valid:
            vel = np.asarray(r.velocity_mps, float)
            t.append(seconds(r.header.stamp) + np.arange(vel.size) / float(r.sample_rate_hz))
            v.append(vel)
            x.append(np.full(vel.size, float(r.position.x)))
            y.append(np.full(vel.size, float(r.position.y)))
            dz.append(np.full(vel.size, float(r.direction.z)))
        cat = np.concatenate
        ingested = '/ingest/stats' in run['topics']
        settings = _instrument_settings(vibrometer_config, valid, ldv=ingested)
        extra = {}
        if ingested:
            instrument = ldv_instrument(valid, settings, fs)
            extra = ldv_noise(settings, fs)
            what = 'ingested LDV records (DAQ-rate anti-alias filter modelled)'
        else:
            instrument = vibrometer_instrument(valid, settings, _mode_shapes(bag) if '/mode_shapes' in run['topics']
                                               else None)
            what = 'vibrometer records (anti-alias filter and clock modelled)'
        return Measurement(t_s=cat(t), velocity_mps=cat(v), x_m=cat(x), y_m=cat(y), direction_z=cat(dz),
                           source=f'{len(valid)} {what}', instrument=instrument, **extra, **common)
    if 'w_dot' in run and np.isfinite(run['w_dot']).any():
        from delta_wing_sim.analyses.calibrate import plant_rows_t
        wd = np.asarray(run['w_dot'], float)
        dt = run['dt']
        t = plant_rows_t(run.get('wing_first_index', 0) * dt, 1.0 / dt, wd.size)
        same_rate = abs(1.0 / dt - fs) <= 1e-9 * fs
        pt = _measurement_point()
        return Measurement(t_s=t, velocity_mps=wd, x_m=np.full(wd.size, pt[0]), y_m=np.full(wd.size, pt[1]),
                           direction_z=np.ones(wd.size), source='/wing_state w_dot', on_plant_rows=same_rate,
                           **common)
    raise CalibrationError(f'{bag}: no response in the bag (no valid /vibrometer/records, no /wing_state)')


def _instrument_settings(path, records, ldv=False):
    """InstrumentSettings of the vibrometer.yaml the records were made with, without noise and
    dropouts; the records' rate must be its. ldv: the ingest's LDV records, whose rate is the
    channel map's and whose band is min(bandwidth, 0.45 x rate) (tunnel/ldv.py)."""
    from delta_wing_sim.analyses.calibrate import CalibrationError
    from vibrometer.antialias import daq_bandwidth_hz
    from vibrometer.config import load_config
    from vibrometer.instrument import InstrumentSettings
    try:
        inst = load_config(path)['instrument']
    except (OSError, ValueError) as exc:
        raise CalibrationError(f'--vibrometer-config: {exc}') from None
    rates = sorted({float(r.sample_rate_hz) for r in records})
    if len(rates) != 1:
        raise CalibrationError(f'the records come at several sample rates ({rates} Hz)')
    inst = dict(inst, noise_std_mps=0.0, dropout_probability=0.0)
    if ldv:
        inst.update(sample_rate_hz=rates[0], bandwidth_hz=daq_bandwidth_hz(inst['bandwidth_hz'], rates[0]))
    s = InstrumentSettings.from_dict(inst)
    if rates[0] != s.sample_rate_hz:
        raise CalibrationError(f"the records are sampled at {rates[0]:g} Hz, {path or 'the shipped vibrometer.yaml'} "
                               f'says {s.sample_rate_hz:g} Hz: give the --vibrometer-config they were made with')
    return s


def _mode_shapes(bag):
    """(x, y, triangles, shapes) of the bag's /mode_shapes: the mesh the vibrometer interpolated on."""
    from .bag.contents import load
    c = load(bag, require_messages=True)
    for _, m in c.decoded('/mode_shapes'):
        return (np.asarray(m.x_m, float), np.asarray(m.y_m, float), np.asarray(m.triangles).reshape(-1, 3),
                np.asarray(m.shapes, float).reshape(m.n_modes, m.n_points))
    return None


def _model_mesh(model):
    x, y = model.mesh_points
    return x, y, model.mesh_triangles.T, model.mode_values(x, y)


def _scan_point(r):
    from vibrometer.scan import ScanPoint
    return ScanPoint(int(r.scan_point_index), str(r.scan_point_id), float(r.position.x), float(r.position.y),
                     (float(r.direction.x), float(r.direction.y), float(r.direction.z)))


def vibrometer_instrument(records, settings, mesh=None):
    """Measurement.instrument of rig vibrometer records: the model vibrometer of the twin
    (vibrometer.follow.RecordPredictor) predicting each record at its point and samples."""
    from vibrometer.follow import MeasuredRecord, RecordPredictor
    wanted = [MeasuredRecord(int(r.sequence), _scan_point(r), settings.sample_rate_hz, int(r.first_sample_index),
                             len(r.velocity_mps)) for r in records]
    keep_s = max(m.end for m in wanted) / settings.sample_rate_hz + 1.0
    cache = {}

    def predict(model, t_first_s, dt_s, q_dot, gust_rad):
        if 'mesh' not in cache:
            cache['mesh'] = mesh if mesh is not None else _model_mesh(model)
        pred = RecordPredictor(settings, *cache['mesh'], keep_s=keep_s)
        pred.feed_state(0, t_first_s, dt_s, q_dot, gust_rad)
        out = []
        for m in wanted:
            out += pred.add(m)
        out += pred.end()
        by_seq = {o.schedule_number: o.velocity_mps for o in out}     # the measured record's sequence
        return np.concatenate([np.asarray(by_seq[m.sequence], float) for m in wanted])
    return predict


def ldv_instrument(records, settings, daq_rate_hz):
    """Measurement.instrument of ingested LDV records (tunnel/ldv.py): the model's beam velocity at
    each record's point at the DAQ rate, through the library's DAQ-rate chain (DaqRateSampler)."""
    from vibrometer.antialias import DaqRateSampler
    fs, bandwidth = settings.sample_rate_hz, settings.bandwidth_hz    # tunnel/ldv.py's (_instrument_settings)
    pts = [_scan_point(r) for r in records]
    keys = sorted({(p.x_m, p.y_m, p.direction) for p in pts})
    col = [keys.index((p.x_m, p.y_m, p.direction)) for p in pts]
    cache = {}

    def predict(model, t_first_s, dt_s, q_dot, gust_rad):
        if 'W' not in cache:
            x = np.array([k[0] for k in keys])
            y = np.array([k[1] for k in keys])
            cache['W'] = np.asarray(model.mode_values(x, y)) * np.array([k[2][2] for k in keys])[None, :]
        rows = q_dot @ cache['W']                                  # beam velocity per point, per step
        ok = np.isfinite(rows).all(axis=1)
        n_ok = int(np.argmin(ok)) if not ok.all() else rows.shape[0]
        sampler = DaqRateSampler(len(keys), daq_rate_hz, fs, bandwidth, settings.ripple_db, settings.attenuation_db)
        pieces = [sampler.push(0, t_first_s, dt_s, rows[:n_ok]), sampler.flush()]
        idx, vals = np.concatenate([p[0] for p in pieces]), np.concatenate([p[1] for p in pieces])
        out = []
        for r, c, p in zip(records, col, pts):
            j = int(r.first_sample_index) + np.arange(len(r.velocity_mps))
            v = np.full(j.size, np.nan)
            if idx.size:
                inside = (j >= idx[0]) & (j <= idx[-1])
                v[inside] = vals[j[inside] - idx[0], c] * p.normal_gain
            out.append(v)
        return np.concatenate(out)
    return predict


def ldv_noise(settings, daq_rate_hz):
    """The noise of ingested LDV records entered before the DAQ-rate filter (the decoder's, the
    DAQ's): its PSD is read in the pass band, 0.5-0.75 of the record Nyquist frequency (above the
    gust band, below the filter's edge), and its variance is that PSD times the filter's equivalent
    noise bandwidth int_0^{fs_daq / 2} |H|^2 df (scipy.signal.sosfreqz)."""
    from scipy import signal
    from scipy.integrate import trapezoid
    from vibrometer.antialias import design_lowpass
    nyq = 0.5 * settings.sample_rate_hz
    sos = design_lowpass(daq_rate_hz, settings.bandwidth_hz, nyq, settings.ripple_db, settings.attenuation_db)
    f, h = signal.sosfreqz(sos, worN=8192, fs=daq_rate_hz)
    return {'noise_band_hz': (0.5 * nyq, 0.75 * nyq), 'noise_bandwidth_hz': float(trapezoid(np.abs(h) ** 2, f))}


def _measurement_point():
    from delta_wing_sim.structure.params import load_structure_params
    p = load_structure_params()
    return p.measurement_x_frac * p.root_chord_m, p.measurement_y_frac * p.span_m


def _airspeed(bag):
    from .bag.contents import load
    c = load(bag, require_messages=True)
    for topic in ('/gust', '/wing_state'):
        if topic in c.topics:
            for _, m in c.decoded(topic):
                if float(m.airspeed_mps) > 0:
                    return float(m.airspeed_mps)
    return None


def add_arguments(parser) -> None:
    from delta_wing_sim.analyses import common
    from delta_wing_sim.analyses.calibrate import PARAMETERS
    parser.add_argument('bag', type=T.existing_path, help='a rig bag directory (rig launch --record, rig import, '
                                                          'rig ingest): /gust and /vibrometer/records or /wing_state')
    parser.add_argument('--params', default='damping_ratio,stiffening_scale,gust_gain',
                        help='comma-separated plant.yaml keys to fit, of ' + ', '.join(PARAMETERS) + '')
    common.add_config_arguments(parser)
    parser.add_argument('--vibrometer-config', default=None, metavar='FILE', type=T.existing_file,
                        help='the vibrometer.yaml the records were made with: clock and anti-alias filter of '
                             'the instrument model (default: the shipped vibrometer/config/vibrometer.yaml)')
    parser.add_argument('--airspeed', type=T.float_in('m/s', minimum=0.0, exclusive=True, maximum=60.0, name='--airspeed'),
                        default=None, metavar='M_S',
                        help='airspeed U [m/s] (default: the bag\'s /gust airspeed_mps)')
    parser.add_argument('--bin-hz', type=T.float_in('Hz', minimum=0.0, exclusive=True, name='--bin-hz'), default=0.5,
                        metavar='HZ', help='width of the gust-frequency bins of the rms feature [Hz]')
    parser.add_argument('--band', default='1,', metavar='LO,HI',
                        help='gust-frequency band fitted [Hz] (from LO to HI; empty HI: the highest gust frequency)')
    parser.add_argument('--min-level', type=float, default=0.05, metavar='FRACTION',
                        help='bins whose measured rms is below this fraction of the largest are not fitted [1]')
    parser.add_argument('--confidence', type=float, default=0.95, metavar='P',
                        help='level of the confidence intervals [1]')
    parser.add_argument('--out', default=None, metavar='FILE', type=T.output_file('.yaml', name='--out'),
                        help='plant.yaml overlay written with the fitted values (default: DIR/calibrated_plant.yaml '
                             'with --plot DIR, else ./calibrated_plant.yaml)')
    parser.add_argument('--json', action='store_true', help='print one JSON object on stdout (no progress bar)')
    parser.add_argument('--plot', metavar='DIR', default=None, type=T.output_dir,
                        help='write calibration.png (measured vs fitted rms per gust frequency) into DIR')


def _band(text):
    parts = [p.strip() for p in str(text).split(',')]
    if len(parts) != 2:
        raise ValueError(f"--band: give LO,HI in Hz, got '{text}'")
    lo = float(parts[0]) if parts[0] else 0.0
    hi = float(parts[1]) if parts[1] else None
    if lo < 0 or (hi is not None and hi <= lo):
        raise ValueError(f"--band: need 0 <= LO < HI, got '{text}'")
    return lo, hi


def run(args) -> int:
    from delta_wing_sim.analyses import common
    from delta_wing_sim.analyses.calibrate import CalibrationError, Calibrator, overlay_yaml, parse_params, plot
    from deltawing_contract.settings import SettingsError

    from .bag.reader import BagError
    try:
        names = parse_params(args.params)
        band = _band(args.band)
        if not (args.bin_hz > 0 and 0 <= args.min_level < 1 and 0 < args.confidence < 1):
            raise CalibrationError('--bin-hz must be > 0, --min-level in [0, 1), --confidence in (0, 1)')
        cfg = common.plant_config(args)
        meas = measurement_from_bag(args.bag, args.airspeed, args.vibrometer_config)
        cal = Calibrator(meas, config=cfg, structure=args.structure, bin_hz=args.bin_hz, band_hz=band,
                         min_level=args.min_level)
        with common.progress(args, 'calibrate (plant runs)', 60) as tick:
            result = cal.fit(names, progress=tick, confidence=args.confidence)
    except (CalibrationError, SettingsError, BagError) as exc:   # a bag that is not one: one line too
        print(f'rig calibrate: {exc}', file=sys.stderr)
        return 2
    out = Path(args.out) if args.out else (Path(args.plot) if args.plot else Path('.')) / 'calibrated_plant.yaml'
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(overlay_yaml(result, cal.config, f'{args.bag} ({meas.source})'))
    pngs = [str(p) for p in plot(cal, result, common.plot_dir(args))] if args.plot else []
    doc = {n: {'value': p['value'], 'ci': p['ci']} for n, p in result['parameters'].items()}
    doc.update({'residual': result['residual']['rms_log'], 'residual_detail': result['residual'],
                'confidence': result['confidence'], 'correlation': result['correlation'],
                'evaluations': result['evaluations'], 'converged': result['converged'],
                'noise_floor_mps': result['noise_floor_mps'], 'instrument_modelled': result['instrument'],
                'airspeed_mps': meas.airspeed_mps, 'response': meas.source, 'notes': meas.notes,
                'overlay': str(out), 'plots': pngs})
    if args.json:
        print(json.dumps(doc))
    else:
        for n, p in result['parameters'].items():
            print(f"{n:17s} {p['value']:.6g}  [{p['ci'][0]:.6g}, {p['ci'][1]:.6g}] "
                  f"({100 * result['confidence']:g} %)")
        print(f"residual: rms log misfit {result['residual']['rms_log']:.4g} over {result['residual']['bins']} "
              f"bins ({meas.source}, U = {meas.airspeed_mps:g} m/s, {result['evaluations']} fit evaluations)")
        for note in meas.notes:
            print(f'note: {note}')
        print(f'overlay: {out}' + (f"; plots: {', '.join(pngs)}" if pngs else ''))
    return 0
