"""Load config/vibrometer.yaml into the instrument, scan and spectrum settings (no ROS)."""
from __future__ import annotations

import os
from typing import Optional, Tuple

import yaml

from .instrument import InstrumentSettings
from .scan import CHORD_M, SPAN_M, ScanSchedule, grid, single_point
from .spectra import SpectrumSettings

_HERE = os.path.dirname(os.path.realpath(__file__))
#: The package's default parameter file: source tree (src/vibrometer/config), else the colcon
#: install layout (lib/pythonX.Y/site-packages/vibrometer -> share/vibrometer/config).
_CANDIDATES = [os.path.join(os.path.dirname(_HERE), 'config', 'vibrometer.yaml'),
               os.path.join(_HERE, *[os.pardir] * 4, 'share', 'vibrometer', 'config',
                            'vibrometer.yaml')]
DEFAULT_PATH = os.path.normpath(next((c for c in _CANDIDATES if os.path.exists(c)), _CANDIDATES[0]))
_SCAN_KEYS = {'mode', 'x_frac', 'y_frac', 'nx', 'ny', 'margin_frac', 'direction', 'move_time_s',
              'start_time_s', 'cycles', 'chord_m', 'span_m'}


def load_config(path: Optional[str] = None) -> dict:
    """The parsed YAML with its three sections; ValueError naming an unknown section."""
    path = path or DEFAULT_PATH
    with open(path) as f:
        d = yaml.safe_load(f) or {}
    unknown = sorted(set(d) - {'instrument', 'scan', 'spectrum'})
    if unknown:
        raise ValueError(f"{path}: unknown section(s) {unknown}; known: instrument, scan, spectrum")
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
    spec = SpectrumSettings.from_dict(d.get('spectrum', {}))
    return inst, sched, spec
