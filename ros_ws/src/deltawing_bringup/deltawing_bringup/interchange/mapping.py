"""Column and unit mapping of imported files: defaults, a YAML file, command-line overrides.

A mapping (YAML, every key optional):

    columns:                       # CSV header names of each quantity (absent columns are skipped)
      time: time_s                 # sample time; or give sample_rate_hz and no time column
      velocity: velocity_mps       # vibrometer velocity along the beam
      reference: reference_angle_rad   # reference channel (gust probe) on the vibrometer clock
      record: record               # record number (else records are split at time gaps / record_samples)
      point_index: point_index     # scan point number
      point: point                 # scan point id
      x: x_m                       # scan point position on the plate (tunnel frame)
      y: y_m
      gust: gust_angle_rad         # gust angle at the reference station
    units: {time: s, velocity: m/s, reference: rad, gust: rad, length: m}
    sample_rate_hz: null           # needed when there is no time column
    record_samples: 600            # rig brief: 600-sample records
    point: {x_m: 0.36195, y_m: 0.3429, id: P001}   # the point when the file names none
    direction: [0.0, 0.0, 1.0]     # measurement direction (unit vector)
    airspeed_mps: null             # airspeed of the gust record (unknown if null)
    uff: {reference_name: REFERENCE, gust_name: GUST}   # response-entity names of those channels

Units convert to SI on import; an unknown unit or key is an error naming it.
"""
from __future__ import annotations

import copy

import yaml
from deltawing_contract.limits import ROOT_CHORD_M, SPAN_M

UNITS = {
    'time': {'s': 1.0, 'ms': 1e-3},
    'velocity': {'m/s': 1.0, 'mm/s': 1e-3, 'um/s': 1e-6, 'in/s': 0.0254},
    'reference': {'rad': 1.0, 'deg': 3.141592653589793 / 180.0},
    'gust': {'rad': 1.0, 'deg': 3.141592653589793 / 180.0},
    'length': {'m': 1.0, 'mm': 1e-3, 'in': 0.0254},
}
DEFAULTS = {
    'columns': {'time': 'time_s', 'velocity': 'velocity_mps', 'reference': 'reference_angle_rad', 'record': 'record',
                'point_index': 'point_index', 'point': 'point', 'x': 'x_m', 'y': 'y_m', 'gust': 'gust_angle_rad'},
    'units': {'time': 's', 'velocity': 'm/s', 'reference': 'rad', 'gust': 'rad', 'length': 'm'},
    'sample_rate_hz': None,
    'record_samples': 600,
    # physics brief s.2: the measurement point near the tip, x/c = 0.95, y/L = 0.90 of c = L = 0.381 m
    'point': {'x_m': 0.95 * ROOT_CHORD_M, 'y_m': 0.90 * SPAN_M, 'id': 'P001'},
    'direction': [0.0, 0.0, 1.0],
    'airspeed_mps': None,
    'uff': {'reference_name': 'REFERENCE', 'gust_name': 'GUST'},
}


class MappingError(ValueError):
    """A bad mapping: names the file/option and key."""


def _merge(base, over, where):
    for key, value in (over or {}).items():
        if key not in base:
            raise MappingError(f'{where}: unknown key {key!r} (known: {", ".join(base)})')
        if isinstance(base[key], dict) and key != 'point':
            if not isinstance(value, dict):
                raise MappingError(f'{where}: {key} must be a mapping')
            _merge(base[key], value, f'{where}: {key}')
        else:
            base[key] = value


def build(path=None, columns=(), units=(), **scalars) -> dict:
    """Defaults, then the YAML file, then KEY=VALUE column/unit overrides and scalar options."""
    m = copy.deepcopy(DEFAULTS)
    if path:
        try:
            with open(path) as f:
                data = yaml.safe_load(f) or {}
        except OSError as exc:
            raise MappingError(f'{path}: cannot read: {exc.strerror}') from None
        except yaml.YAMLError as exc:
            raise MappingError(f'{path}: not valid YAML: {exc}') from None
        if not isinstance(data, dict):
            raise MappingError(f'{path}: a mapping must be a YAML mapping')
        _merge(m, data, path)
    for opt, items in (('--column', columns), ('--unit', units)):
        for item in items:
            key, sep, value = item.partition('=')
            if not sep:
                raise MappingError(f'{opt} {item!r}: expected KEY=VALUE')
            _merge(m, {'columns' if opt == '--column' else 'units': {key: value}}, opt)
    for key, value in scalars.items():
        if value is not None:
            m[key] = value
    for key, unit in m['units'].items():
        if unit not in UNITS[key]:
            raise MappingError(f'unit of {key} {unit!r} unknown (known: {", ".join(UNITS[key])})')
    return m


def scale(m, key) -> float:
    """Factor from the file's unit of `key` to SI."""
    return UNITS[key][m['units'][key]]
