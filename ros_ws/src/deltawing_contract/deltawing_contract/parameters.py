"""Every node's parameters, written once: name, type, default, range, unit, help (no ROS).

The nodes declare exactly these (node.declare_parameters) and the launcher checks a scenario
against them before it starts anything, so a misspelt name, a string airspeed or a negative chunk
size is refused with the key and the reason instead of crashing a node mid-run. A float parameter
takes an integer (``airspeed_mps: 30``). A default of None means "not set here": the node takes the
value from its config file (plant.yaml, vibrometer.yaml, the gust config), the one source of truth.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from .limits import BOX_LENGTH_M, MAX_AIRSPEED_MPS, MAX_GRID_SIDE

TYPES = ('float', 'int', 'bool', 'str', 'float[]', 'str[]')


class ParameterError(ValueError):
    """A parameter value the node cannot run with; str() is one line naming node and key."""

    def __init__(self, node: str, key: str, reason: str):
        super().__init__(f'{node}.{key}: {reason}')
        self.node, self.key, self.reason = node, key, reason


@dataclass(frozen=True)
class Param:
    name: str
    type: str
    default: object = None
    help: str = ''
    unit: str = ''
    min: float | None = None
    max: float | None = None
    min_exclusive: bool = False
    choices: tuple = ()
    max_items: int | None = None

    def convert(self, node: str, value):
        """The value as this parameter's type, checked; ParameterError otherwise. None only for a
        parameter whose default is None (meaning 'from its config file')."""
        if value is None:
            if self.default is not None:
                raise ParameterError(node, self.name, f'must not be null: give a value ({self.describe()})')
            return None
        kind = self.type
        if kind.endswith('[]'):
            if not isinstance(value, (list, tuple)):
                raise ParameterError(node, self.name, f'must be a list of {kind[:-2]}, got {value!r}')
            if self.max_items is not None and len(value) > self.max_items:
                raise ParameterError(node, self.name, f'at most {self.max_items} items, got {len(value)}')
            item = Param(self.name, kind[:-2], min=self.min, max=self.max, min_exclusive=self.min_exclusive,
                         choices=self.choices, unit=self.unit)
            if kind == 'str[]' and any(v == '' for v in value):   # a topic or node name that names nothing
                raise ParameterError(node, self.name, f'an empty name in {list(value)!r}')
            return [item.convert(node, v) for v in value]
        if kind == 'bool':
            if not isinstance(value, bool):
                raise ParameterError(node, self.name, f'must be true or false, got {value!r}')
            return value
        if kind == 'str':
            if not isinstance(value, str):
                raise ParameterError(node, self.name, f'must be a string, got {value!r}')
            if self.choices and value not in self.choices:
                raise ParameterError(node, self.name, f'must be one of {", ".join(map(repr, self.choices))}, '
                                                      f'got {value!r}')
            return value
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ParameterError(node, self.name, f'must be a number{self._unit()}, got {value!r}')
        if kind == 'int':
            if isinstance(value, float):
                if not value.is_integer():
                    raise ParameterError(node, self.name, f'must be a whole number, got {value!r}')
                value = int(value)
        else:
            value = float(value)
            if not math.isfinite(value):
                raise ParameterError(node, self.name, f'must be finite, got {value!r}')
        self._check_range(node, value)
        return value

    def _unit(self):
        return f' [{self.unit}]' if self.unit else ''

    def _check_range(self, node, value):
        low_bad = self.min is not None and (value <= self.min if self.min_exclusive else value < self.min)
        high_bad = self.max is not None and value > self.max
        if low_bad or high_bad:
            lo = '-inf' if self.min is None else f'{self.min:g}'
            hi = 'inf' if self.max is None else f'{self.max:g}'
            bracket = '(' if self.min_exclusive or self.min is None else '['
            end = ')' if self.max is None else ']'
            raise ParameterError(node, self.name, f'must be in {bracket}{lo}, {hi}{end}{self._unit()}, got {value:g}')

    def describe(self) -> str:
        unit = f' [{self.unit}]' if self.unit else ''
        return f'{self.help}{unit} (default: {"from the config file" if self.default is None else self.default})'


def _speed(name, default, help):
    return Param(name, 'float', default, help, 'm/s', min=0.0, max=MAX_AIRSPEED_MPS, min_exclusive=True)


def _count(name, default, help, max=None):
    return Param(name, 'int', default, help, min=0, max=max)


def _time(name, default, help):
    return Param(name, 'float', default, help, 's', min=0.0)


_GATE = (
    _count('start_after_subscribers', 0, 'start gate: publish nothing before this many readers listen', 64),
    _time('start_delay_s', 0.0, 'start gate: wait this long after the readers matched'),
)

#: Sources of several streams: the recorder must be matched on each, not only on the gate's topic.
_READERS_PER_TOPIC = _count('readers_per_topic', 0, 'start gate: also wait until every topic this node publishes '
                                                    'has this many readers (the launcher: 1 with the recorder)', 64)

#: Sources of streams: the nodes (by name) that must read each of them before anything goes out.
_READERS_NAMED = Param('wait_for_readers', 'str[]', None, "start gate: also wait until these nodes (by node name) "
                                                        "read every stream this node publishes (the launcher: "
                                                        "['recorder'] when it records; default: none)", max_items=64)

NODES = {
    'delta_wing_sim': (
        _speed('airspeed_mps', 20.0, 'tunnel airspeed U'),
        Param('form', 'str', None, 'aerodynamics: ROM or full order (plant.yaml plant.form)', choices=('rom', 'full')),
        Param('nonlinear', 'bool', None, 'von Karman cubic force on (plant.yaml plant.nonlinear)'),
        Param('inplane_option', 'str', None, 'in-plane model (plant.yaml plant.inplane_option)',
              choices=('modes', 'exact')),
        Param('config_file', 'str', '', "a plant.yaml in place of the shipped one ('' = shipped)"),
        Param('flutter_frequency_hz', 'float', 0.0, 'flutter frequency for v/(h omega_F) downstream; 0 = unknown',
              'Hz', min=0.0),
        Param('initial_w_over_h', 'float', 0.0, 'start from q = q_1 e_1 with this w/h at the measurement point',
              min=-1.0, max=1.0),
        _time('stall_timeout_s', 2.0, "no gust chunk for this long while running: FAULT 'waiting for gust'; 0 = never"),
        _GATE[0],
        _READERS_NAMED,
        Param('damping_ratio', 'float', None, 'modal damping ratio of every mode (plant.yaml plant.damping_ratio, '
                                              'else structure.yaml damping_ratio)',
              min=0.0, max=1.0),
        Param('stiffening_scale', 'float', None, 'multiplier of the von Karman force F_N, a calibration knob '
                                                 '(plant.yaml plant.stiffening_scale)', min=0.0),
        Param('gust_gain', 'float', None, 'multiplier of the gust angle driving the plant, a calibration knob '
                                          '(plant.yaml plant.gust_gain)', min=0.0),
        # the digital twin (docs/twin.md)
        Param('follow', 'bool', False, 'follower: driven by a measured gust stream at its own rate (resampled to '
                                       'U/dx), at its measured airspeed, no back-pressure on the source'),
        Param('namespace', 'str', '', "publish wing state, mode shapes, progress under this namespace ('/model')"),
        _time('max_lag_s', 1.0, 'follower: further behind the newest measured sample than this (stream seconds): '
                                'drop the backlog and resync to the newest (0 = never)'),
        Param('airspeed_tolerance_mps', 'float', 0.1, 'follower: switch the plant to the measured airspeed when it '
                                                      'differs by more than this', 'm/s', min=0.0),
    ),
    'gust_generator': (
        Param('config_file', 'str', 'rsc.yaml', 'gust config: a file of gust_generator/config or a path'),
        Param('config_yaml', 'str', '', 'inline gust config YAML (overrides config_file)'),
        _speed('airspeed_mps', 20.0, 'tunnel airspeed U: the stream is sampled at U / box_length_m'),
        Param('box_length_m', 'float', BOX_LENGTH_M, 'lattice box length dx (one gust sample per aero step)', 'm',
              min=0.0, max=1.0, min_exclusive=True),
        Param('chunk_size', 'int', 64, 'samples per GustChunk', min=1, max=65536),
        _count('window_samples', 1024, 'batch back-pressure: samples published beyond the plant (0 = none)', 10_000_000),
        Param('pacing', 'str', 'batch', 'batch (as fast as the plant) or live (wall clock)', choices=('batch', 'live')),
        _time('duration_s', 0.0, 'length of the stream; 0 = endless'),
        *_GATE,
        _READERS_NAMED,
        Param('hold_at_s', 'float[]', None, 'batch timeline: stream times where the stream holds', 's', min=0.0,
              max_items=10_000),
        _speed('max_airspeed_mps', MAX_AIRSPEED_MPS, 'largest airspeed a run-time change may set'),
        Param('resume_from_progress', 'bool', True, "resume the plant's stream from its /plant/progress"),
        _time('resume_wait_s', 1.5, 'how long to wait for that progress message'),
    ),
    'vibrometer': (
        Param('config_file', 'str', '', "vibrometer.yaml in place of the shipped one ('' = shipped)"),
        Param('scan_mode', 'str', None, 'scan: single point near the tip or grid (vibrometer.yaml scan.mode)',
              choices=('single', 'grid')),
        Param('grid_nx', 'int', None, 'grid columns over x/c (vibrometer.yaml scan.nx)', min=1, max=MAX_GRID_SIDE),
        Param('grid_ny', 'int', None, 'grid rows over y/L (vibrometer.yaml scan.ny)', min=1, max=MAX_GRID_SIDE),
        Param('noise_std_mps', 'float', None, 'measurement noise (vibrometer.yaml instrument.noise_std_mps)', 'm/s',
              min=0.0, max=10.0),
        Param('seed', 'int', None, 'seed of noise and dropouts (vibrometer.yaml instrument.seed)', min=0,
              max=2**63 - 1),
        Param('flutter_frequency_hz', 'float', 0.0, 'omega_F for v/(h omega_F); 0 = from ModeShapes', 'Hz', min=0.0),
        # the digital twin's model vibrometer (docs/twin.md)
        Param('namespace', 'str', '', "read wing state and mode shapes, publish records under this namespace ('/model')"),
        Param('follow_records', 'bool', False, 'model vibrometer: sample at the points and times of the measured '
                                               '/vibrometer/records instead of its own scan'),
        _count('records_after_subscribers', 0, 'records gate: hold the records until this many readers listen '
                                               'on /vibrometer/records (the launcher counts recorder, dashboard, twin)', 64),
        _READERS_NAMED,
    ),
    'replay': (
        Param('bag', 'str', '', 'bag directory or .mcap file to replay'),
        Param('rate', 'float', 1.0, 'playback speed factor', min=0.0, max=1000.0, min_exclusive=True),
        Param('topics', 'str[]', None, 'replay only these topics (default: all)'),
        Param('loop', 'bool', False, 'start again at the end'),
        _time('start_offset_s', 0.0, 'start this far into the bag'),
        Param('clock', 'bool', False, 'publish the bag time on /clock'),
        Param('clock_rate_hz', 'float', 40.0, '/clock rate', 'Hz', min=0.0, max=1000.0, min_exclusive=True),
        *_GATE,
        Param('gate_topic', 'str', '/wing_state', 'the topic whose readers the start gate counts'),
        _READERS_PER_TOPIC,
        _READERS_NAMED,
        Param('exit_at_end', 'bool', False, 'exit when the bag has been played'),
    ),
    'ingest': (
        Param('map', 'str', '', 'the channel map (docs/tunnel.md); required'),
        Param('port', 'int', None, 'UDP port (channel map daq.port)', min=1, max=65535),
        Param('bind', 'str', None, 'UDP address to listen on (channel map daq.bind: localhost)'),
        Param('csv_path', 'str', None, 'CSV file to follow (channel map daq.csv_path)'),
        _time('wait_timeout_s', 0.0, 'no data at all for this long: FAULT (0 = keep waiting)'),
        _time('idle_end_s', 1.0, 'no new data for this long after data: the stream ended (flush, IDLE)'),
        *_GATE,
        _READERS_PER_TOPIC,
        _READERS_NAMED,
    ),
    'daq_sim': (
        Param('map', 'str', '', 'the channel map of the channels to emulate (docs/tunnel.md); required'),
        Param('bag', 'str', '', 'a rig bag to play (its gust and the response at the measurement point)'),
        Param('synthetic', 'str', '', "synthetic signals instead of a bag: 'sine:F_HZ:AMPLITUDE' per channel role"),
        Param('duration_s', 'float', 0.0, 'synthetic: length of the stream (0 = the bag\'s length)', 's', min=0.0),
        Param('rate', 'float', 1.0, 'play this many times faster than real time', min=0.0, max=1000.0,
              min_exclusive=True),
        Param('transport', 'str', None, 'udp or topics (channel map daq.source)', choices=('udp', 'topics')),
        Param('port', 'int', None, 'UDP port to send to (channel map daq.port)', min=1, max=65535),
        Param('host', 'str', '127.0.0.1', 'UDP host to send to'),
        Param('drop', 'float', 0.0, 'fraction of datagrams dropped', min=0.0, max=0.9),
        Param('duplicate', 'float', 0.0, 'fraction of datagrams sent twice', min=0.0, max=0.9),
        Param('reorder', 'float', 0.0, 'fraction of datagrams swapped with the next one', min=0.0, max=0.9),
        Param('drift_ppm', 'float', 0.0, 'DAQ clock runs this much fast (ppm) against the PC', min=-1e5, max=1e5),
        Param('noise_v', 'float', 0.0, 'Gaussian noise on every channel', 'V', min=0.0, max=10.0),
        Param('seed', 'int', 0, 'seed of drops, duplicates, reordering and noise', min=0, max=2**31 - 1),
        Param('float64', 'bool', False, 'send float64 samples (default float32, as most DAQ cards)'),
        *_GATE,
        Param('gate_node', 'str', '', "the start gate counts only this node's readers (e.g. 'ingest'); '' = any"),
    ),
    'twin_residuals': (
        Param('bound', 'float', 0.05, 'disagreement above this is a WARNING (docs/twin.md: the larger of |ln(rms '
                                      'ratio)| and the coherence-weighted |ln| H1 magnitude error where the response '
                                      'has its energy; measured: 0.002-0.004 for the same model, 0.066-0.23 with '
                                      'its damping 50 % up)', min=0.0, min_exclusive=True),
        Param('nperseg', 'int', 256, 'Welch segment length of the PSD and H1', 'samples', min=16, max=65536),
        _time('pair_timeout_s', 10.0, 'a measured record without its model record for this long is reported lost'),
        Param('warn_after', 'int', 3, 'this many records in a row above the bound raise the WARNING', min=1,
              max=1000),
        _READERS_NAMED,
    ),
    'flutter_monitor': (
        _time('window_s', 40.0, 'sliding identification window at one airspeed (twin/flutter_margin.py)'),
        _time('settle_s', 2.0, 'after an airspeed change, skip this long before the window starts'),
        Param('band_hz', 'float[]', [3.0, 60.0], 'frequency band of the identification (below mode 4, 67 Hz)', 'Hz',
              min=0.0, max_items=2),
        Param('air_density_kg_m3', 'float', 1.225, 'air density for the dynamic pressure', 'kg/m^3', min=0.0,
              min_exclusive=True, max=10.0),
        _time('update_period_s', 2.0, 'how often (stream time) the estimate is redone'),
        Param('nperseg', 'int', 2048, 'Welch segment length of H1 (2048 = 8 s at 256 Hz)', 'samples', min=64,
              max=65536),
        Param('airspeed_step_mps', 'float', 0.25, 'a new airspeed only on a step beyond this held for settle_s '
              '(>10x the pitot noise of a /gust block, 0.02 m/s; twin/flutter_margin.py)', 'm/s', min=0.0,
              min_exclusive=True, max=100.0),
        Param('scan_point_id', 'str', '', "identify on this scan point's records ('': the point with the most "
              'records in the window)'),
    ),
    'rerun_bridge': (
        Param('save', 'str', '', 'save the dashboard to this .rrd file'),
        Param('serve', 'bool', False, 'serve gRPC + the web viewer on localhost'),
        Param('spawn', 'bool', False, 'spawn the native viewer'),
        Param('grpc_port', 'int', 9876, 'gRPC port of the Rerun server', min=1, max=65535),
        Param('web_port', 'int', 9090, 'port of the web viewer', min=1, max=65535),
        Param('bind', 'str', '127.0.0.1', 'address the dashboard servers bind (an explicit lab-network address)'),
        Param('server_memory_mib', 'int', 256, 'data the served recording keeps for viewers that connect late; '
              'beyond it rerun drops the oldest (bounds the bridge memory of a long live run)', 'MiB',
              min=16, max=65536),
        Param('mesh_fps', 'float', None, 'plate mesh frames per second (dashboard/logger.py)', 'Hz', min=0.0,
              max=1000.0, min_exclusive=True),
        Param('exaggeration', 'float', None, 'deflection exaggeration of the mesh', min=0.0, min_exclusive=True),
        Param('w_over_h_limit', 'float', None, 'colour range of w/h', min=0.0, min_exclusive=True),
        Param('spectra_period_s', 'float', 2.0, 'how often the spectra are redrawn', 's', min=0.0, min_exclusive=True),
    ),
}

#: The parameters rclpy itself declares on every node.
ROS_BUILTIN = frozenset({'use_sim_time', 'start_type_description_service'})


def table(node: str) -> dict:
    """name -> Param of a node; KeyError for a node without a table."""
    return {p.name: p for p in NODES[node]}


def check(node: str, values: dict) -> dict:
    """The node's parameters with these values, converted; ParameterError on the first bad one.

    Unknown names are refused (naming the known ones); missing ones take their defaults."""
    params = table(node)
    for key in values:
        if key not in params and key not in ROS_BUILTIN:
            raise ParameterError(node, key, f'unknown parameter (known: {", ".join(sorted(params))})')
    return {name: p.convert(node, values.get(name, p.default)) for name, p in params.items()}
