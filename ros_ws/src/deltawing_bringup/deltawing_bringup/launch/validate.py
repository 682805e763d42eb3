"""Everything about a scenario that can be checked before any process starts (no ROS).

Every node's module (found, not imported), every node parameter against that node's table
(deltawing_contract/parameters.py: name, type, range; the values the file gives are checked on
their own too, so a --set over a bad one does not hide it, and every --set against its own node
first, so its error names the --set), every config file and channel map a node will read (loaded
by the same library code the node uses), every bag (its files' MCAP magic bytes), the airspeed the
generator and the plant must share, the timeline's values and the output paths (probed by writing).
The first problem is raised as a ScenarioError naming the file and line (or the --set option) and
the key, so the launcher refuses the scenario and starts nothing.
"""
from __future__ import annotations

import os
import sys

from deltawing_contract import parameters
from deltawing_contract.limits import airspeed_error
from deltawing_contract.parameters import ParameterError

from .scenario import NODE_MODULES, ScenarioError


def _where(spec, key):
    return spec.where.get(key) or spec.where.get('') or spec.name


def _fail(spec, key, reason):
    return ScenarioError(f'{_where(spec, key)}: nodes.{spec.name}.parameters.{key}: {reason}')


def _loads(what, spec, key, build):
    """Run build() (the node's own loading code); any failure becomes one line naming the key."""
    try:
        return build()
    except ScenarioError:
        raise
    except (ValueError, KeyError, TypeError, OSError, ArithmeticError) as exc:
        text = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise _fail(spec, key, f'{what}: {text}') from None


def _gust(spec, p):
    from gust_generator.config import load_text, load_yaml, resolve
    from gust_generator.stream import GustStream

    def build():
        if p['config_yaml']:
            config = load_text(p['config_yaml'])
        else:
            path = resolve(p['config_file'])
            if not os.path.isfile(path):
                raise OSError(f'no such gust config file {path}')
            config = load_yaml(path)
        if not isinstance(config, dict):
            raise ValueError('a gust config must be a YAML mapping')
        return GustStream(config, p['airspeed_mps'] / p['box_length_m'], p['chunk_size'], p['duration_s'] or None)
    _loads('gust config', spec, 'config_yaml' if p['config_yaml'] else 'config_file', build)


#: Parameters that mean nothing in a follow mode (the twin, docs/twin.md): given, they are refused.
NOT_IN_FOLLOW = {'delta_wing_sim': ('follow', ('initial_w_over_h', 'stall_timeout_s')),
                 'vibrometer': ('follow_records', ('scan_mode', 'grid_nx', 'grid_ny', 'noise_std_mps', 'seed'))}


def _follow_mode(spec, p):
    flag, keys = NOT_IN_FOLLOW[spec.name]
    if p[flag]:
        for key in keys:
            if key in spec.parameters:
                raise _fail(spec, key, f'does not apply with {flag}: true (the twin takes its times, points and '
                                       f'airspeed from the measured stream: docs/twin.md)')


def _plant(spec, p):
    from delta_wing_sim.plant import PlantConfig
    _follow_mode(spec, p)
    overrides = {k: p[k] for k in ('form', 'nonlinear', 'inplane_option') if p[k] is not None}
    if p['config_file'] and not os.path.isfile(p['config_file']):
        raise _fail(spec, 'config_file', f'no such plant config file {p["config_file"]}')
    _loads('plant config', spec, 'config_file', lambda: PlantConfig.from_yaml(p['config_file'] or None, **overrides))


def _vibrometer(spec, p):
    from vibrometer.config import load_config, settings_from_config
    _follow_mode(spec, p)

    def build():
        if p['config_file'] and not os.path.isfile(p['config_file']):
            raise OSError(f'no such vibrometer config file {p["config_file"]}')
        config = load_config(p['config_file'] or None)
        for section, key, name in (('scan', 'mode', 'scan_mode'), ('scan', 'nx', 'grid_nx'), ('scan', 'ny', 'grid_ny'),
                                   ('instrument', 'noise_std_mps', 'noise_std_mps'), ('instrument', 'seed', 'seed')):
            if p[name] is not None:
                config[section][key] = p[name]
        return settings_from_config(config)
    _loads('vibrometer config', spec, 'config_file', build)


def _bag(spec, p):
    """A bag parameter names a bag: .mcap files with the MCAP magic bytes (the node's own reader
    would refuse it only once started)."""
    from ..bag.reader import BagError, check_is_bag
    bag = p['bag']
    if not os.path.exists(bag):
        raise _fail(spec, 'bag', f'no such bag {bag}')
    try:
        check_is_bag(bag)
    except BagError as exc:
        raise _fail(spec, 'bag', f'not a bag: {exc}') from None


def _replay(spec, p):
    if not p['bag']:
        raise _fail(spec, 'bag', 'the bag to replay is not given (e.g. --set replay.bag=out/demo/bag)')
    _bag(spec, p)


def _bridge(spec, p):
    if not (p['save'] or p['serve'] or p['spawn']):
        raise _fail(spec, 'save', "no output: set save (an .rrd path), serve or spawn")
    if p['save']:
        if not p['save'].endswith('.rrd'):
            raise _fail(spec, 'save', f'must name an .rrd file, got {p["save"]!r}')
        from deltawing_contract.cli_types import output_file
        try:   # probed by writing there (root passes os.access on /proc)
            output_file('.rrd')(p['save'])
        except ValueError as exc:
            raise _fail(spec, 'save', f'cannot write the dashboard file: {exc}') from None


def _channel_map(spec, p):
    from ..tunnel import channel_map
    if not p['map']:
        raise _fail(spec, 'map', 'the channel map is not given (docs/tunnel.md)')
    return _loads('channel map', spec, 'map', lambda: channel_map.load(p['map']))


def _ingest(spec, p):
    _channel_map(spec, p)
    csv = p['csv_path']
    if csv:   # the ingest tails the file (it may appear after the start): a file in an existing directory
        if os.path.isdir(csv):
            raise _fail(spec, 'csv_path', f'{csv} is a directory, a CSV file expected')
        parent = os.path.dirname(os.path.abspath(csv))
        if not os.path.isdir(parent):
            raise _fail(spec, 'csv_path', f'no such directory {parent} (the CSV file is followed there)')


def _daq_sim(spec, p):
    cmap = _channel_map(spec, p)
    if bool(p['bag']) == bool(p['synthetic']):
        raise _fail(spec, 'bag', 'give the bag to play (e.g. --set daq_sim.bag=out/demo/bag) or synthetic signals')
    if p['bag']:
        _bag(spec, p)
    if p['synthetic']:
        from ..tunnel.emulator import synthetic_signals
        _loads('synthetic signals', spec, 'synthetic', lambda: synthetic_signals(p['synthetic'], cmap))
        if not p['duration_s']:
            raise _fail(spec, 'duration_s', 'synthetic signals need a duration')


def _flutter_monitor(spec, p):
    band = list(p['band_hz'])
    if len(band) != 2 or not band[0] < band[1]:
        raise _fail(spec, 'band_hz', f'must be [low, high] with low < high, got {band}')


def _table_only(spec, p):
    """A node whose parameters name no files: the parameter table's check is the whole check."""


CHECKS = {'twin_residuals': _table_only, 'ingest': _ingest, 'daq_sim': _daq_sim, 'gust_generator': _gust, 'delta_wing_sim': _plant, 'vibrometer': _vibrometer, 'replay': _replay,
          'rerun_bridge': _bridge, 'flutter_monitor': _flutter_monitor}


def check_record_path(record) -> None:
    """A recording must go to a new bag directory in a writable place."""
    if record is None:
        return
    if os.path.exists(record):
        raise ScenarioError(f'--record {record}: already exists; give a new bag path (the recorder never '
                            'overwrites a bag)')
    parent = os.path.dirname(os.path.abspath(record))
    existing = parent
    while not os.path.exists(existing):   # missing directories are made (as ros2 bag record -o does)
        existing = os.path.dirname(existing)
    if not os.path.isdir(existing):
        raise ScenarioError(f'--record {record}: {existing} is a file, not a directory')
    from deltawing_contract.cli_types import output_dir
    try:   # probed by writing a file there (root passes os.access on /proc)
        output_dir(existing)
    except ValueError:
        raise ScenarioError(f'--record {record}: cannot write into {existing}') from None


def _module_found(module) -> bool:
    """Whether `python -m MODULE` finds MODULE, without importing it or its packages (no ROS)."""
    import importlib.machinery
    import importlib.util
    parts = module.split('.')
    if not all(part.isidentifier() for part in parts):
        return False
    if module in sys.modules:
        return True
    try:
        spec = importlib.util.find_spec(parts[0])   # a top-level name: found, not imported
        for i in range(1, len(parts)):
            if spec is None or spec.submodule_search_locations is None:
                return False
            spec = importlib.machinery.PathFinder.find_spec('.'.join(parts[:i + 1]),
                                                            list(spec.submodule_search_locations))
    except (ImportError, ValueError):
        return False
    return spec is not None


def check_modules(scenario) -> None:
    """Every node's module can be run (python -m MODULE): refused with the line of module: otherwise."""
    for spec in scenario.nodes:
        if not _module_found(spec.module):
            raise ScenarioError(f'{spec.module_where or _where(spec, "")}: nodes.{spec.name}.module: no Python '
                                f'module {spec.module!r} can be found (it is run as python -m {spec.module})')


def _table_value(spec, key, value):
    """One parameter value checked against the node's table: the reason it is bad, or ''."""
    table = parameters.table(spec.name)
    if key not in table:
        if key in parameters.ROS_BUILTIN:
            return ''
        return f'unknown parameter {key!r} of {spec.name} (known: {", ".join(sorted(table))})'
    try:
        table[key].convert(spec.name, value)
    except ParameterError as exc:
        return exc.reason
    return ''


def check_file_values(scenario) -> None:
    """Every parameter value the file itself gives, valid on its own (a --set over it does not excuse
    it: a reader of the file must be able to trust it); refused with the file's line."""
    for spec in scenario.nodes:
        if spec.name not in parameters.NODES or spec.module != NODE_MODULES.get(spec.name):
            continue
        for key, value in spec.file_parameters.items():
            reason = _table_value(spec, key, value)
            if reason:
                where = spec.file_where.get(key) or spec.file_where.get('') or scenario.path
                raise ScenarioError(f'{where}: nodes.{spec.name}.parameters.{key}: {reason}')


def check_overrides(scenario) -> None:
    """Every --set value checked on its own node first: the error names the --set the user gave."""
    nodes = {n.name: n for n in scenario.nodes}
    for given, node, key, value in scenario.overrides:
        spec = nodes[node]
        if spec.name not in parameters.NODES or spec.module != NODE_MODULES.get(spec.name):
            continue
        reason = _table_value(spec, key, value)
        if reason:
            raise ScenarioError(f'--set {given}: {reason}')


def validate(scenario, record=None) -> dict:
    """Check the whole scenario; node name -> its checked parameters (ScenarioError on the first problem)."""
    check_modules(scenario)
    check_file_values(scenario)
    check_overrides(scenario)
    checked = {}
    for spec in scenario.nodes:
        if spec.name not in parameters.NODES or spec.module != NODE_MODULES.get(spec.name):
            continue   # a node of another module: its parameters are its own business
        for key, value in spec.parameters.items():   # a null where the table has a default
            reason = _table_value(spec, key, value) if value is None else ''
            if reason:
                raise _fail(spec, key, reason)
        try:
            checked[spec.name] = p = parameters.check(spec.name, spec.parameters)
        except ParameterError as exc:
            raise _fail(spec, exc.key, exc.reason) from None
        CHECKS[spec.name](spec, p)
    gen, plant = checked.get('gust_generator'), checked.get('delta_wing_sim')
    if gen and plant and gen['airspeed_mps'] != plant['airspeed_mps']:
        spec = next(s for s in scenario.nodes if s.name == 'gust_generator')
        raise _fail(spec, 'airspeed_mps', f'the gust generator runs at {gen["airspeed_mps"]:g} m/s but the plant at '
                                          f'{plant["airspeed_mps"]:g} m/s; one tunnel has one airspeed (change it '
                                          'during the run with a set_airspeed timeline action)')
    for action in scenario.timeline:
        if action.action == 'set_airspeed' and airspeed_error(action.args['airspeed_mps']):
            raise ScenarioError(f'{action.where}: timeline set_airspeed: {airspeed_error(action.args["airspeed_mps"])}')
        if action.action == 'set_gust' and not isinstance(action.args['config'], dict):
            raise ScenarioError(f'{action.where}: timeline set_gust: config must be a mapping with a mode')
        if action.action == 'set_scan' and not isinstance(action.args['scan'], dict):
            raise ScenarioError(f'{action.where}: timeline set_scan: scan must be a mapping')
    check_record_path(record)
    return checked
