"""Column, unit and calibration mapping of imported files: defaults, a YAML file, the command line.

A mapping (YAML, every key optional):

    columns:                       # CSV header names of each quantity (matched without the unit part,
      time: time_s                 #   case-insensitive; absent optional columns are skipped)
      velocity: velocity_mps       # vibrometer velocity; a list (or NAME1,NAME2 on the command
                                   #   line) is the wide layout: one column per point, id = name
      reference: reference_angle_rad   # reference channel (gust probe) on the vibrometer clock
      record: record               # record number (else records split by point / time restarts)
      point_index: point_index     # scan point number
      point: point                 # scan point id
      x: x_m                       # scan point position on the plate (tunnel frame)
      y: y_m
      gust: gust_angle_rad         # gust angle at the reference station
    units: {time: s, velocity: mm/s, reference: V, gust: deg, length: mm}   # only what the file lacks
    calibration: {reference: 2.0deg/V, velocity: 5mm/s/V}   # of channels recorded in volts
    sample_rate_hz: null           # the exact rate, when the file declares none
    record_samples: null           # split continuous single-point data every N samples (600)
    point: {x_m: 0.36195, y_m: 0.3429, id: P001}   # the point when the file names none
    points: {P001: [0.36, 0.34]}   # positions [m] of the wide layout's point columns
    direction: [0.0, 0.0, 1.0]     # measurement direction (unit vector)
    airspeed_mps: null             # airspeed of the gust record (unknown if null)
    uff: {reference_name: REFERENCE, gust_name: GUST}   # response-entity names of those channels

Units: the file's own (UFF dataset 164 and each dataset 58's axis units; CSV column headers
`velocity [mm/s]`, `t (s)`, a units line, or a name suffix `_mps`, `_mm_s`, `_ms`, `_deg`, `_m`)
come first. A unit given here (YAML or --unit) only fills what the file does not say: one that
contradicts the file is refused, and a quantity whose unit neither names is refused too. Everything
converts to SI (s, m, m/s, rad). resolve() does this and writes one provenance line per quantity.
"""
from __future__ import annotations

import copy
import math
import re

import yaml
from deltawing_contract.limits import ROOT_CHORD_M, SPAN_M

_DEG = math.pi / 180.0
#: canonical unit -> (kind, factor to SI)
UNIT_TABLE = {
    's': ('time', 1.0), 'ms': ('time', 1e-3), 'us': ('time', 1e-6),
    'm/s': ('velocity', 1.0), 'mm/s': ('velocity', 1e-3), 'um/s': ('velocity', 1e-6), 'cm/s': ('velocity', 1e-2),
    'in/s': ('velocity', 0.0254), 'ft/s': ('velocity', 0.3048),
    'rad': ('angle', 1.0), 'mrad': ('angle', 1e-3), 'deg': ('angle', _DEG),
    'm': ('length', 1.0), 'mm': ('length', 1e-3), 'cm': ('length', 1e-2), 'in': ('length', 0.0254),
    'ft': ('length', 0.3048),
    'V': ('volt', 1.0), 'mV': ('volt', 1e-3),
}
_ALIASES = {
    'sec': 's', 'second': 's', 'seconds': 's', 'msec': 'ms', 'µs': 'us', 'μs': 'us',
    'm/sec': 'm/s', 'mps': 'm/s', 'm_s': 'm/s', 'mm/sec': 'mm/s', 'mmps': 'mm/s', 'mm_s': 'mm/s',
    'µm/s': 'um/s', 'μm/s': 'um/s', 'um/sec': 'um/s', 'um_s': 'um/s', 'cm/sec': 'cm/s', 'cm_s': 'cm/s',
    'in/sec': 'in/s', 'ips': 'in/s', 'inch/s': 'in/s', 'in_s': 'in/s', 'ft/sec': 'ft/s',
    'radian': 'rad', 'radians': 'rad', 'degree': 'deg', 'degrees': 'deg', '°': 'deg',
    'meter': 'm', 'metre': 'm', 'meters': 'm', 'metres': 'm', 'inch': 'in', 'inches': 'in',
    'foot': 'ft', 'feet': 'ft', 'volt': 'V', 'volts': 'V',
}
_LOWER = {k.lower(): k for k in UNIT_TABLE} | {k.lower(): v for k, v in _ALIASES.items()}
#: quantity -> the unit kinds it may be in ('volt' needs a calibration)
KINDS = {'time': ('time',), 'velocity': ('velocity', 'volt'), 'reference': ('angle', 'volt'),
         'gust': ('angle', 'volt'), 'length': ('length',)}
SI = {'time': 's', 'velocity': 'm/s', 'reference': 'rad', 'gust': 'rad', 'length': 'm'}

DEFAULTS = {
    'columns': {'time': 'time_s', 'velocity': 'velocity_mps', 'reference': 'reference_angle_rad', 'record': 'record',
                'point_index': 'point_index', 'point': 'point', 'x': 'x_m', 'y': 'y_m', 'gust': 'gust_angle_rad'},
    'units': {'time': None, 'velocity': None, 'reference': None, 'gust': None, 'length': None},
    'calibration': {'velocity': None, 'reference': None, 'gust': None},
    'sample_rate_hz': None,
    'record_samples': None,
    # physics brief s.2: the measurement point near the tip, x/c = 0.95, y/L = 0.90 of c = L = 0.381 m
    'point': {'x_m': 0.95 * ROOT_CHORD_M, 'y_m': 0.90 * SPAN_M, 'id': 'P001'},
    'points': {},
    'direction': [0.0, 0.0, 1.0],
    'airspeed_mps': None,
    'uff': {'reference_name': 'REFERENCE', 'gust_name': 'GUST'},
}
#: further header names tried for a column the user did not name (vendor exports)
ALIASES = {'time': ('time', 't'), 'velocity': ('velocity', 'vel', 'v'), 'reference': ('reference', 'ref'),
           'point': ('point_id', 'point id'), 'x': ('x',), 'y': ('y',), 'gust': ('gust',)}
RECORD_SAMPLES = 600   # rig brief: 600-sample records (continuous single-point data)
_OPAQUE = ('point', 'points')   # mapping keys whose value is a free-form mapping


class MappingError(ValueError):
    """A bad mapping or an input the mapping cannot read: names the file/option and key."""


class UnitError(MappingError):
    """A unit the file does not determine (and the user did not name), or one that contradicts the
    file: a refusal of the command line's inputs (exit 2), like a bad option."""


def parse_unit(text):
    """Canonical unit of a unit text ('mm/sec', '[mm/s]', 'µm/s', 'Volts'), or None."""
    t = str(text or '').strip().strip('[]()').strip()
    if not t:
        return None
    return _LOWER.get(t.lower())


def _merge(base, over, where, given=None, section='', origin=None):
    for key, value in (over or {}).items():
        if key not in base:
            raise MappingError(f'{where}: unknown key {key!r} (known: {", ".join(base)})')
        if isinstance(base[key], dict) and key not in _OPAQUE:
            if not isinstance(value, dict):
                raise MappingError(f'{where}: {key} must be a mapping')
            _merge(base[key], value, f'{where}: {key}', given, key, origin or where)
        else:
            base[key] = value
            if given is not None and section:
                given[(section, key)] = origin or where


def _check_unit(key, unit, where):
    u = parse_unit(unit)
    if u is None or UNIT_TABLE[u][0] not in KINDS[key]:
        known = ', '.join(k for k, (kind, _) in UNIT_TABLE.items() if kind in KINDS[key])
        raise MappingError(f'{where}: unit of {key} {unit!r} unknown (known: {known})')
    return u


def parse_calibration(key, text, where):
    """'2.0deg/V', '5 mm/s/V', '0.5 rad/mV' -> SI per volt and the text; a unit of the key's kind."""
    s = str(text).strip()
    mt = re.fullmatch(r'([-+0-9.eE]+)\s*(\S+?)\s*/\s*(m?V)', s)
    unit = parse_unit(mt.group(2)) if mt else None
    kind = 'velocity' if key == 'velocity' else 'angle'
    try:
        value = float(mt.group(1)) if mt else math.nan
    except ValueError:
        value = math.nan
    if unit is None or UNIT_TABLE[unit][0] != kind or not math.isfinite(value) or value == 0:
        example = '5mm/s/V' if key == 'velocity' else '2.0deg/V'
        raise MappingError(f'{where}: calibration of {key} {text!r}: expected NUMBER UNIT/V, e.g. {key}={example}')
    per_volt = 1.0 if mt.group(3) == 'V' else 1e3
    return value * UNIT_TABLE[unit][1] * per_volt


def build(path=None, columns=(), units=(), calibrations=(), **scalars) -> dict:
    """Defaults, then the YAML file, then KEY=VALUE column/unit/calibration options and scalars.

    The result's 'given' maps ('units'|'columns'|'calibration', key) -> where it came from (the
    YAML path or the option), so readers tell the user's units from the file's."""
    m = copy.deepcopy(DEFAULTS)
    given = {}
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
        _merge(m, data, path, given)
    for opt, section, items in (('--column', 'columns', columns), ('--unit', 'units', units),
                                ('--calibration', 'calibration', calibrations)):
        seen = {}
        for item in items:
            key, sep, value = item.partition('=')
            if not sep or not value:
                raise MappingError(f'{opt} {item!r}: expected KEY=VALUE')
            if key in seen:
                raise MappingError(f'{opt} {key}= given twice ({seen[key]!r} and {value!r}); '
                                   + ('name several point columns as one list: --column velocity=P001,P002'
                                      if section == 'columns' and key == 'velocity' else 'give it once'))
            seen[key] = value
            if section == 'columns' and key == 'velocity' and ',' in value:
                value = [v.strip() for v in value.split(',') if v.strip()]
            _merge(m, {section: {key: value}}, opt, given, section)
    for key, value in scalars.items():
        if value is not None:
            m[key] = value
    for key, unit in m['units'].items():
        if unit is not None:
            m['units'][key] = _check_unit(key, unit, given.get(('units', key), 'mapping'))
    for key, text in m['calibration'].items():
        if text is not None:
            m['calibration'][key] = (parse_calibration(key, text, given.get(('calibration', key), 'mapping')), str(text))
    if not isinstance(m['points'], dict):
        raise MappingError(f'{path}: points must map point ids to [x_m, y_m]')
    m['given'] = given
    return m


def resolve(m, key, found, path, what, notes=None):
    """Factor to SI of quantity `key` of one channel.

    found: (unit, where) pairs the file says (its header cells, 164, 58 labels); all must agree. A
    unit the user gave must agree with the file; without one from either, the file is refused. A
    unit in volts needs the key's calibration. Appends a provenance line to notes."""
    file_units = {}
    for unit, where in found:
        if unit is not None:
            file_units.setdefault(unit, where)
    user = m['units'].get(key)
    src = m.get('given', {}).get(('units', key), 'mapping')
    if len(file_units) > 1:
        said = ', '.join(f'{u} ({w})' for u, w in file_units.items())
        if user is None or user not in file_units:
            raise UnitError(f'{path}: {what}: the file contradicts itself on the unit of {key}: {said}; '
                               f'name the right one with --unit {key}=UNIT' +
                               (f' ({src} says {user})' if user else ''))
        unit, origin = user, f'{src} (file contradicts itself: {said})'
    elif file_units:
        (unit, where), = file_units.items()
        if user is not None and user != unit:
            raise UnitError(f'{path}: {what}: {src} says {key} is in {user}, but the file says {unit} ({where})')
        origin = f'file: {where}' + (f', as {src} says' if user else '')
    elif user is not None:
        unit, origin = user, src
    else:
        raise UnitError(f'{path}: {what}: the unit of {key} is not in the file; name it with '
                           f'--unit {key}=UNIT (e.g. {"mm/s" if key == "velocity" else SI[key]})')
    if unit not in UNIT_TABLE or UNIT_TABLE[unit][0] not in KINDS[key]:
        raise MappingError(f'{path}: {what}: unit {unit!r} is not a unit of {key}')
    factor = UNIT_TABLE[unit][1]
    line = f'{key} {unit} ({origin})'
    if UNIT_TABLE[unit][0] == 'volt':
        cal = m['calibration'].get(key)
        if cal is None:
            example = '5mm/s/V' if key == 'velocity' else '2.0deg/V'
            raise UnitError(f'{path}: {what}: {key} is in {unit}; give its calibration, e.g. '
                               f'--calibration {key}={example}')
        factor *= cal[0]
        line += f' x {cal[1]} ({m["given"].get(("calibration", key), "mapping")})'
    if notes is not None and line not in notes:
        notes.append(line)
    return factor
