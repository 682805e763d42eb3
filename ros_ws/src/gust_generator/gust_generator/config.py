"""Where the parameter files live, and how to read one strictly (YAML -> dict, degrees kept as given).

The source tree has ros_ws/src/gust_generator/config/; an installed package has
<prefix>/share/gust_generator/config/ (setup.py data_files). GUST_GENERATOR_CONFIG_DIR overrides.
"""
from __future__ import annotations

import os
from pathlib import Path


def config_dir() -> Path:
    """Directory of the gust generator's YAML parameter files."""
    env = os.environ.get('GUST_GENERATOR_CONFIG_DIR')
    if env:
        return Path(env)
    here = Path(__file__).resolve()
    for parent in here.parents:
        for candidate in (parent / 'config', parent / 'share' / 'gust_generator' / 'config'):
            if (candidate / 'rsc.yaml').is_file():
                return candidate
    raise FileNotFoundError('gust_generator config directory not found; set '
                            'GUST_GENERATOR_CONFIG_DIR')


def resolve(name) -> str:
    """A gust config path, or the bare name of a file in the config directory (rsc.yaml)."""
    name = os.fspath(name)
    return name if os.path.sep in name else str(config_dir() / name)


def mode_file(mode: str) -> Path:
    """Parameter file of a mode: config/<mode with '-' as '_'>.yaml (rsc-sweep -> rsc.yaml)."""
    name = 'rsc' if mode == 'rsc-sweep' else mode.replace('-', '_')
    return config_dir() / f'{name}.yaml'


def _field(key: str, default):
    """The settings Field of one gust key, from its name (unit suffix) and the factory default."""
    from deltawing_contract.limits import MAX_AIRSPEED_MPS
    from deltawing_contract.settings import Choice, Field, Float, FloatList, Int, Str

    from gust_generator.sources.playback import AFTER_END
    from gust_generator.sources.turbulence import COMPONENTS
    ints = {'seed': 0, 'repeats': 1, 'periods': 1}
    if key in ints:
        return Int(min=ints[key])
    if key == 'airspeed_m_s':
        return Float(min=0.0, min_exclusive=True, max=MAX_AIRSPEED_MPS, unit='m/s')
    if key == 'component':
        return Choice(COMPONENTS)
    if key == 'after_end':
        return Choice(AFTER_END)
    if key in ('csv_path', 'bag_path', 'topic'):
        return Str(optional=True)
    if key == 'column':
        return Field('any', optional=True)     # a column name or index (checked by the source)
    if key.startswith('harmonic_phases'):
        return FloatList(optional=True)
    if key == 'harmonic_ratios':
        return FloatList(min=0.0)
    if key.startswith('phase'):
        return Float(unit=_unit(key))
    if key in ('amplitude_deg', 'amplitude_rad'):
        return Float(min=0.0, optional=default is None, unit=_unit(key), check=_small_angle(key))
    positive = ('duration_s', 'period_s', 'scale_length_m', 'source_rate_hz', 'gradient_length_m')
    return Float(min=0.0, min_exclusive=key in positive, optional=default is None, unit=_unit(key))


def _small_angle(key: str):
    """Field check of a gust angle amplitude (a number or a list, in the key's unit): within the
    small-angle validity of the gust model (validation.SMALL_ANGLE_LIMIT_RAD), so a file's range
    error names its file, line and key like every other setting."""
    import math

    from gust_generator.validation import SMALL_ANGLE_LIMIT_RAD
    to_deg = (lambda v: v) if key.endswith('_deg') else math.degrees
    limit = math.degrees(SMALL_ANGLE_LIMIT_RAD)

    def check(value):
        for i, v in enumerate(value if isinstance(value, list) else [value]):
            if to_deg(v) > limit * (1 + 1e-12):
                at = f'[{i}] = ' if isinstance(value, list) else ''
                return (f'{at}{v:g} {_unit(key)} is beyond small-angle validity '
                        f'(limit {limit:g} deg)')
        return None
    return check


def _unit(key: str) -> str:
    """The unit a key's suffix names (frequency_hz -> Hz, intensity_m_s -> m/s)."""
    for suffix, unit in (('_m_s', 'm/s'), ('_hz', 'Hz'), ('_deg', 'deg'), ('_rad', 'rad'),
                         ('_s', 's'), ('_m', 'm')):
        if key.endswith(suffix):
            return unit
    return ''


def mode_schema(mode: str):
    """The keys a gust config of ``mode`` may hold (factory.COMMON + factory.DEFAULTS[mode]);
    an angle key ``x_rad`` may be given as ``x_deg`` (the YAML files do), not both."""
    from deltawing_contract.settings import Choice, FloatList, Schema

    from gust_generator.sources import factory
    fields = {'mode': Choice(factory.MODES)}
    for key, default in {**factory.COMMON, **factory.DEFAULTS[mode]}.items():
        if key == 'amplitude_table':
            table = {'frequency_hz': FloatList(min=0.0, min_length=1, unit='Hz'),
                     'amplitude_deg': FloatList(min=0.0, min_length=1, default=None, unit='deg',
                                                check=_small_angle('amplitude_deg')),
                     'amplitude_rad': FloatList(min=0.0, min_length=1, default=None, unit='rad',
                                                check=_small_angle('amplitude_rad'))}
            fields[key] = Schema(table, checks=(_one_of('amplitude_deg', 'amplitude_rad'),
                                                _same_length), optional=True)
            continue
        f = _field(key, default)
        fields[key] = _optional(f)
        if key.endswith('_rad'):
            deg = _field(key[:-4] + '_deg', default)
            fields[key[:-4] + '_deg'] = _optional(deg)
    checks = tuple(_not_both(k[:-4] + '_deg', k) for k in fields if k.endswith('_rad'))
    return Schema(fields, checks=checks)


def _optional(f):
    """Every key of a gust file may be left out (the factory's default applies; None stands for
    'not given' and is dropped by _strip)."""
    from dataclasses import replace
    return replace(f, default=None) if f.required else f


def _one_of(a: str, b: str):
    def check(v):
        if (v[a] is None) == (v[b] is None):
            return a, f'give exactly one of {a} and {b}'
        return None
    return check


def _same_length(v):
    amp = v['amplitude_deg'] if v['amplitude_deg'] is not None else v['amplitude_rad']
    if amp is not None and len(amp) != len(v['frequency_hz']):
        return 'frequency_hz', (f'must have one frequency per amplitude ({len(amp)}), '
                                f'got {len(v["frequency_hz"])}')
    return None


def _not_both(deg: str, rad: str):
    def check(v):
        if v.get(deg) is not None and v.get(rad) is not None:
            return rad, f'give either {deg} or {rad}, not both'
        return None
    return check


def _strip(given: dict, checked: dict) -> dict:
    """The checked values of the keys the file gave (left-out keys keep the factory defaults)."""
    out = {}
    for key in given:
        v = checked[key]
        out[key] = _strip(given[key], v) if isinstance(given[key], dict) else v
    return out


def _mode_of(data: dict, source: str, line=None) -> str:
    from deltawing_contract.settings import SettingsError

    from gust_generator.sources import factory
    mode = data.get('mode')
    if isinstance(mode, bool):
        raise SettingsError(source, line, 'mode', f'is the boolean {str(mode).lower()}: quote it in '
                            'YAML ("off" is false in YAML 1.1)')
    if mode is None:
        raise SettingsError(source, line, 'mode', f'missing; one of {", ".join(factory.MODES)}')
    if mode not in factory.MODES:
        raise SettingsError(source, line, 'mode', f'unknown gust mode {mode!r}; known modes: '
                            f'{", ".join(factory.MODES)}')
    return mode


def load_text(text: str, source: str = '<config_yaml>') -> dict:
    """A gust config from YAML text, checked as strictly as a file (``load_yaml``)."""
    import yaml
    from deltawing_contract.settings import SettingsError, load_text_strict

    try:
        raw = yaml.safe_load(text)
    except yaml.YAMLError:
        from deltawing_contract.settings import Schema
        load_text_strict(text, Schema({}), source)   # raises, naming the line of the bad YAML
        raise
    if raw is not None and not isinstance(raw, dict):
        raise SettingsError(source, 1, None, 'a gust config must be a YAML mapping')
    mode = _mode_of(raw or {}, source, _mode_line(text))
    return _strip(raw, load_text_strict(text, mode_schema(mode), source))


def _mode_line(text: str):
    for n, line in enumerate(text.splitlines(), 1):
        if line.startswith('mode:'):
            return n
    return None


def load_yaml(path) -> dict:
    """Read a gust config strictly: it must be a mapping whose keys are those of its mode, each of
    the right type and range, else SettingsError (a ValueError) naming file, line and key.

    Returns the keys the file gives (degrees kept as given); the factory fills in the rest."""
    from deltawing_contract.settings import SettingsError

    try:
        with open(path, encoding='utf-8') as fh:
            text = fh.read()
    except OSError as exc:
        raise SettingsError(path, None, None, f'cannot read: {exc.strerror or exc}') from None
    return load_text(text, str(path))


def check_config(cfg: dict, source: str = 'gust config') -> dict:
    """A gust config dict (e.g. a file's keys with --set overrides) checked like a file's keys."""
    from deltawing_contract.settings import check_mapping
    mode = _mode_of(cfg, source)
    return _strip(cfg, check_mapping(cfg, mode_schema(mode), source))
