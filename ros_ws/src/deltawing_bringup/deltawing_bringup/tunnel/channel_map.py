"""The channel map: what each DAQ channel is, where it comes from and how its volts become SI.

A YAML file (documented in docs/tunnel.md; the emulated rig's is config/channel_map_emulated.yaml),
read strictly by deltawing_contract.settings: every refusal names file, line and key. A channel
without a unit, or in a unit its role does not have (units.py), is refused: units are never
assumed. Calibration is part of the measurement: value = scale * volts + offset in the channel's
unit (e.g. 'mm/s per V' of the LDV decoder, 'deg per V' of the gust probe), then to SI.
"""
from __future__ import annotations

import os
from dataclasses import dataclass, field

import numpy as np
from deltawing_contract.settings import (Bool, Choice, Float, Int, Schema, SettingsError, Str, load_yaml_strict)

from . import units

ROLES = tuple(units.UNITS)
SOURCES = ('udp', 'topics', 'csv')
TOPIC_TYPES = ('std_msgs/msg/Float64', 'std_msgs/msg/Float32', 'std_msgs/msg/Float64MultiArray',
               'std_msgs/msg/Float32MultiArray')


def _unit_for_role(v):
    if v['unit'] not in units.UNITS[v['role']]:
        return 'unit', (f"{v['unit']!r} is not a unit of a {v['role']} channel (known: "
                        f"{', '.join(units.UNITS[v['role']])}); units are never assumed")
    if v['scale'] == 0:
        return 'scale', 'must not be 0 (the calibration would lose the signal)'
    if v['role'] == 'ldv_velocity' and not (v['point'] or v['schedule']):
        return 'role', 'an ldv_velocity channel needs its scan point (point:) or the scan schedule (schedule:)'
    if v['point'] and v['schedule']:
        return 'point', 'give point (a fixed beam) or schedule (a scanning head), not both'
    return None


POINT = Schema({'id': Str(), 'x_m': Float(min=0.0, max=1.0), 'y_m': Float(min=0.0, max=1.0)}, optional=True)
SCHEDULE = Schema({
    'points': Str(help='scan points as "ID:x_m:y_m ID:x_m:y_m ..."'),
    'dwell_samples': Int(600, min=16, max=2 ** 20),
    'move_time_s': Float(0.0, min=0.0, unit='s'),
    'start_time_s': Float(0.0, min=0.0, unit='s'),
}, optional=True)

CHANNEL = Schema({
    'role': Choice(ROLES),
    'unit': Str(help='the calibrated unit of scale and offset (units.py lists them per role)'),
    'scale': Float(help='unit per volt'),
    'offset': Float(0.0, help='unit at 0 V'),
    'index': Int(None, optional=True, min=0, max=1023, help='position in the UDP frame / block array'),
    'topic': Str(None, optional=True, help='ROS topic of this channel (source: topics)'),
    'type': Choice(TOPIC_TYPES, 'std_msgs/msg/Float64MultiArray'),
    'column': Str(None, optional=True, help='CSV column of this channel (source: csv)'),
    'full_scale_v': Float(10.0, min=0.0, min_exclusive=True, unit='V', help='DAQ input range (overrange beyond)'),
    'station_x_m': Float(0.0, unit='m', help='gust probe: station x of the measured angle'),
    'point': POINT,
    'schedule': SCHEDULE,
}, checks=(_unit_for_role,))


def _one_gust(v):
    roles = [c['role'] for c in v['channels'].values()]
    if not roles:
        return 'channels', 'the map names no channel'
    if roles.count('gust_angle') > 1:
        return 'channels', 'at most one gust_angle channel (the rig has one gust)'
    if roles.count('airspeed') > 1:
        return 'channels', 'at most one airspeed channel'
    src = v['daq']['source']
    for name, c in v['channels'].items():
        need = {'udp': 'index', 'csv': 'column', 'topics': 'topic'}[src]
        if c[need] is None and not (src == 'topics' and c['index'] is not None and v['daq']['block_topic']):
            return 'channels', f'channel {name}: source {src} needs {need}:'
        if src == 'udp' and c['index'] >= v['daq']['n_channels']:
            return 'channels', f"channel {name}: index {c['index']} >= daq.n_channels = {v['daq']['n_channels']}"
    idx = [c['index'] for c in v['channels'].values() if c['index'] is not None]
    if len(idx) != len(set(idx)):
        return 'channels', f'two channels share an index ({sorted(idx)})'
    if 'airspeed' not in roles and v['airspeed_mps'] is None:
        return 'airspeed_mps', 'no airspeed channel: give the run\'s nominal airspeed_mps (GustChunk carries U)'
    if v['daq']['n_channels'] != len(roles):   # a frame column nobody reads is a map that forgot a channel
        return 'daq', (f"n_channels is {v['daq']['n_channels']} but channels lists {len(roles)}: every channel of "
                       f"the frame needs an entry (give an unused one role: other, unit: V, scale: 1.0)")
    return None


SCHEMA = Schema({
    'name': Str(),
    'description': Str(''),
    'daq': Schema({
        'sample_rate_hz': Float(min=0.0, max=1e6, min_exclusive=True, unit='Hz', help='declared rate per channel'),
        'n_channels': Int(min=1, max=1024, help='channels in one frame / block'),
        'source': Choice(SOURCES),
        'bind': Str('127.0.0.1', help='UDP: the address to listen on (localhost unless told otherwise)'),
        'port': Int(56000, min=1, max=65535),
        'block_topic': Str(None, optional=True, help='topics: one MultiArray topic holding every channel'),
        'csv_path': Str(None, optional=True),
        'time_column': Str('t_s'),
        'block_samples': Int(256, min=1, max=65536, help='samples per datagram (the DAQ program\'s block)'),
        'reorder_window_s': Float(0.1, min=0.0, max=10.0, unit='s', help='how long a late datagram is waited for'),
        'rate_tolerance': Float(1e-3, min=0.0, max=0.5, help='relative rate difference that is named'),
        'wait_timeout_s': Float(0.0, min=0.0, unit='s', help='no data for this long: FAULT (0 = only say waiting)'),
    }),
    'air_density_kg_m3': Float(1.225, min=0.0, min_exclusive=True, unit='kg/m^3', help='pitot: U = sqrt(2 dp / rho)'),
    'airspeed_mps': Float(None, optional=True, min=0.0, max=60.0, min_exclusive=True, unit='m/s'),
    'records': Schema({
        'sample_rate_hz': Float(256.0, min=0.0, min_exclusive=True, unit='Hz'),
        'samples_per_record': Int(600, min=16, max=2 ** 20),
        'chunk_s': Float(0.1, min=0.001, max=10.0, unit='s', help='GustChunk / ChannelChunk length'),
    }, optional=True),
    'channels': Schema({}, each=CHANNEL),
    'emulated': Bool(False, help='true for a map of the emulated rig (daq_sim): the data are not measured'),
}, checks=(_one_gust,))


@dataclass
class Channel:
    name: str
    role: str
    unit: str
    scale: float
    offset: float
    index: int | None
    topic: str | None
    type: str
    column: str | None
    full_scale_v: float
    station_x_m: float
    point: dict | None
    schedule: dict | None
    si_factor: float = 1.0
    si_unit: str = ''

    def to_si(self, volts, air_density_kg_m3=1.225):
        """Calibrated values in SI: scale * volts + offset in the map's unit, times the SI factor
        (an airspeed given as a pitot pressure: U = sqrt(2 dp / rho))."""
        value = (self.scale * np.asarray(volts, float) + self.offset) * self.si_factor
        if self.role == 'airspeed' and self.unit in units.PRESSURE_UNITS:
            return units.airspeed_from_pitot(value, air_density_kg_m3)
        return value

    def to_volts(self, si, air_density_kg_m3=1.225):
        """The inverse of to_si (what a DAQ would have read): for the DAQ emulator."""
        si = np.asarray(si, float)
        if self.role == 'airspeed' and self.unit in units.PRESSURE_UNITS:
            si = 0.5 * air_density_kg_m3 * si * si
        return (si / self.si_factor - self.offset) / self.scale

    @property
    def calibration(self) -> str:
        return f'{self.scale:g} {self.unit} per V, offset {self.offset:g} {self.unit}'

    def scan_points(self):
        """[(id, x_m, y_m)] of the points this LDV channel measures."""
        if self.point:
            return [(self.point['id'], self.point['x_m'], self.point['y_m'])]
        if self.schedule:
            return parse_points(self.schedule['points'])
        return []


def parse_points(text):
    """'ID:x:y ID:x:y' -> [(id, x, y)]; ValueError naming a bad item."""
    out = []
    for item in text.split():
        parts = item.split(':')
        if len(parts) != 3:
            raise ValueError(f'scan point {item!r}: expected ID:x_m:y_m')
        try:
            out.append((parts[0], float(parts[1]), float(parts[2])))
        except ValueError:
            raise ValueError(f'scan point {item!r}: x_m and y_m must be numbers') from None
    if not out:
        raise ValueError('schedule.points names no point')
    return out


@dataclass
class ChannelMap:
    path: str
    name: str
    daq: dict
    channels: list
    air_density_kg_m3: float
    airspeed_mps: float | None
    records: dict
    emulated: bool = False
    description: str = ''
    raw: dict = field(default_factory=dict)

    def by_role(self, role):
        return [c for c in self.channels if c.role == role]

    def channel(self, name):
        return next(c for c in self.channels if c.name == name)

    @property
    def gust(self):
        return next(iter(self.by_role('gust_angle')), None)


CONFIG_DIR = os.path.join(os.path.dirname(os.path.realpath(__file__)), os.pardir, os.pardir, 'config')


def resolve(name) -> str:
    """A map path, or the bare name of a shipped map (deltawing_bringup/config/)."""
    name = os.fspath(name)
    if os.sep in name or os.path.exists(name):
        return name
    return os.path.normpath(os.path.join(CONFIG_DIR, name))


def option(text) -> str:
    """argparse type= of a --map: the file exists and is a valid channel map, whatever else the
    command reads (a rig bag needs no map, but a map given is never ignored unchecked)."""
    from deltawing_contract.cli_types import OptionError
    try:
        load(text)
    except (ValueError, OSError) as exc:
        raise OptionError(' '.join(str(exc).split())) from None
    return text


def load(path) -> ChannelMap:
    """Read a channel map; SettingsError (a ValueError, one line: file:line: key: reason) if bad."""
    path = resolve(path)
    v = load_yaml_strict(path, SCHEMA)
    channels = []
    for name, c in v['channels'].items():
        ch = Channel(name=name, **c)
        ch.si_factor = units.factor(ch.role, ch.unit)
        ch.si_unit = units.si_unit(ch.role, ch.unit)
        if ch.schedule:
            try:
                ch.scan_points()
            except ValueError as exc:
                raise SettingsError(path, None, f'channels.{name}.schedule.points', str(exc)) from None
        channels.append(ch)
    channels.sort(key=lambda c: (c.index is None, c.index if c.index is not None else 0, c.name))
    if v['daq']['source'] != 'udp':   # topics / csv: a channel's column in the block is its place here
        used = {c.index for c in channels if c.index is not None}
        free = (k for k in range(10_000) if k not in used)
        for c in channels:
            if c.index is None:
                c.index = next(free)
        v['daq']['n_channels'] = max(v['daq']['n_channels'], max(c.index for c in channels) + 1)
    for c in channels:
        if c.role == 'ldv_velocity':
            try:
                from .ldv import scan_points
                scan_points(c)
            except ValueError as exc:
                raise SettingsError(path, None, f'channels.{c.name}.point', str(exc)) from None
    return ChannelMap(path, v['name'], v['daq'], channels, v['air_density_kg_m3'], v['airspeed_mps'],
                      v['records'], v['emulated'], v['description'], v)
