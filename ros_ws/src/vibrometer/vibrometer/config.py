"""Load config/vibrometer.yaml into the instrument, scan and spectrum settings (no ROS), strictly."""
from __future__ import annotations

import os
from typing import Optional, Tuple

from deltawing_contract.settings import (Choice, Field, Float, FloatList, Int, Schema,
                                         load_yaml_strict)

from .instrument import InstrumentSettings
from .scan import CHORD_M, SPAN_M, ScanSchedule, grid, single_point
from .spectra import AVERAGING, WINDOWS, SpectrumSettings

_HERE = os.path.dirname(os.path.realpath(__file__))
#: The package's default parameter file: source tree (src/vibrometer/config), else the colcon
#: install layout (lib/pythonX.Y/site-packages/vibrometer -> share/vibrometer/config).
_CANDIDATES = [os.path.join(os.path.dirname(_HERE), 'config', 'vibrometer.yaml'),
               os.path.join(_HERE, *[os.pardir] * 4, 'share', 'vibrometer', 'config',
                            'vibrometer.yaml')]
DEFAULT_PATH = os.path.normpath(next((c for c in _CANDIDATES if os.path.exists(c)), _CANDIDATES[0]))
_SCAN_KEYS = {'mode', 'x_frac', 'y_frac', 'nx', 'ny', 'margin_frac', 'direction', 'move_time_s',
              'start_time_s', 'cycles', 'chord_m', 'span_m'}


def _once_in_instrument(key: str):
    """spectrum.<key> is the instrument's: a spectrum section that gives it again is refused."""
    def check(value):
        return (f'given once, in instrument.{key}: the spectrum takes the instrument\'s '
                f'(remove it here)')
    return Field('any', None, optional=True, check=check)


def _schema() -> Schema:
    """The keys of vibrometer.yaml; defaults = the dataclasses' (= the shipped file, a test checks)."""
    i, sp = InstrumentSettings(), SpectrumSettings()
    pos = dict(min=0.0, min_exclusive=True)
    frac = dict(min=0.0, max=1.0)
    instrument = Schema({
        'sample_rate_hz': Float(i.sample_rate_hz, unit='Hz', **pos),
        'samples_per_record': Int(i.samples_per_record, min=1),
        'bandwidth_hz': Float(i.bandwidth_hz, unit='Hz', **pos),
        'ripple_db': Float(i.ripple_db, unit='dB', **pos),
        'attenuation_db': Float(i.attenuation_db, unit='dB', **pos),
        'velocity_range_mps': Float(i.velocity_range_mps, unit='m/s', **pos),
        'noise_std_mps': Float(i.noise_std_mps, unit='m/s', min=0.0),
        'dropout_probability': Float(i.dropout_probability, **frac),
        'invalid_dropout_fraction': Float(i.invalid_dropout_fraction, **frac),
        'seed': Int(i.seed, min=0),
    }, checks=(_bandwidth_below_nyquist,), optional=True)
    scan = Schema({
        'mode': Choice(('single', 'grid'), 'single'),
        'x_frac': Float(0.95, **frac),
        'y_frac': Float(0.90, **frac),
        'nx': Int(6, min=1),
        'ny': Int(6, min=1),
        'margin_frac': Float(0.05, min=0.0, max=0.5, max_exclusive=True),
        'direction': FloatList((0.0, 0.0, 1.0), length=3),
        'move_time_s': Float(0.0, unit='s', min=0.0),
        'start_time_s': Float(0.0, unit='s', min=0.0),
        'cycles': Int(None, optional=True, min=1),
        'chord_m': Float(CHORD_M, unit='m', **pos),
        'span_m': Float(SPAN_M, unit='m', **pos),
    }, optional=True)
    assert set(scan.fields) == _SCAN_KEYS
    spectrum = Schema({
        'sample_rate_hz': _once_in_instrument('sample_rate_hz'),
        'bandwidth_hz': _once_in_instrument('bandwidth_hz'),
        'fft_lines': Int(sp.fft_lines, min=2),
        'window': Choice(tuple(WINDOWS), sp.window),
        'averaging': Choice(AVERAGING, sp.averaging),
        'n_averages': Int(sp.n_averages, min=1),
        'overlap': Float(sp.overlap, min=0.0, max=1.0, max_exclusive=True),
        'n_peaks': Int(sp.n_peaks, min=0),
    }, optional=True)
    return Schema({'instrument': instrument, 'scan': scan, 'spectrum': spectrum})


def _bandwidth_below_nyquist(section: dict):
    if not section['bandwidth_hz'] < 0.5 * section['sample_rate_hz']:
        return 'bandwidth_hz', (f"must be below sample_rate_hz / 2 = {0.5 * section['sample_rate_hz']:g}"
                                f" Hz, got {section['bandwidth_hz']:g} Hz")
    return None


def load_config(path: Optional[str] = None) -> dict:
    """vibrometer.yaml read strictly: the three sections, every key checked, defaults filled in.

    An unknown section or key, a wrong type or an out-of-range value raises SettingsError (a
    ValueError) naming the file, the line and the key. sample_rate_hz and bandwidth_hz are given
    once, in instrument; the spectrum takes them from there (a spectrum section that repeats them
    is refused). Keys a file leaves out take the dataclass defaults (= the shipped file).
    """
    d = load_yaml_strict(path or DEFAULT_PATH, _schema())
    for key in ('sample_rate_hz', 'bandwidth_hz'):
        d['spectrum'].pop(key, None)
    return d


def build_schedule(scan: dict, sample_rate_hz: float, samples_per_record: int) -> ScanSchedule:
    """The scan schedule of a 'scan' section (mode 'single' near the tip, or 'grid')."""
    unknown = sorted(set(scan) - _SCAN_KEYS)
    if unknown:
        raise ValueError(f"scan settings: unknown key(s) {unknown}; known: {sorted(_SCAN_KEYS)}")
    geo = dict(direction=tuple(scan.get('direction', (0.0, 0.0, 1.0))),
               chord_m=scan.get('chord_m', CHORD_M), span_m=scan.get('span_m', SPAN_M))
    mode = scan.get('mode', 'single')
    if mode == 'single':
        pts = single_point(scan.get('x_frac', 0.95), scan.get('y_frac', 0.90), **geo)
    elif mode == 'grid':
        pts = grid(scan.get('nx', 6), scan.get('ny', 6), scan.get('margin_frac', 0.05), **geo)
    else:
        raise ValueError(f"scan mode {mode!r} unknown; choose 'single' or 'grid'")
    return ScanSchedule.from_seconds(pts, sample_rate_hz, samples_per_record,
                                     scan.get('move_time_s', 0.0), scan.get('start_time_s', 0.0),
                                     scan.get('cycles', 1))


def settings_from_config(d: dict) -> Tuple[InstrumentSettings, ScanSchedule, SpectrumSettings]:
    """(instrument settings, scan schedule, spectrum settings) of a loaded config."""
    inst = InstrumentSettings.from_dict(d.get('instrument', {}))
    sched = build_schedule(d.get('scan', {}), inst.sample_rate_hz, inst.samples_per_record)
    spectrum = {k: v for k, v in d.get('spectrum', {}).items()
                if k not in ('sample_rate_hz', 'bandwidth_hz')}
    # the instrument's clock and anti-alias bandwidth, given once (instrument section)
    spec = SpectrumSettings.from_dict(dict(spectrum, sample_rate_hz=inst.sample_rate_hz,
                                           bandwidth_hz=inst.bandwidth_hz))
    return inst, sched, spec
