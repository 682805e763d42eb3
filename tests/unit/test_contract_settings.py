"""Tests of deltawing_contract.settings: the strict settings loader every config file goes through.

Reference for every test: issue 13 item 3 (unknown keys, wrong types and out-of-range values refused
naming file, line and key; integers accepted where floats are expected) and the module's own
documented rules (duplicated keys, bad YAML, overlays, nested sections).
"""
import re
import sys

import pytest

from deltawing_contract.settings import (Bool, Choice, Float, FloatList, Int, Schema, SettingsError,
                                         Str, check_mapping, defaults_of, grid_triple,
                                         load_text_strict, load_yaml_strict)

SCHEMA = Schema({
    'plant': Schema({
        'air_density_kg_m3': Float(min=0.0, min_exclusive=True, unit='kg/m^3'),
        'form': Choice(('rom', 'full')),
        'rom_modes': Int(min=1),
        'nonlinear': Bool(),
        'label': Str(default='x'),
        'target_hz': Float(default=7.47, optional=True, unit='Hz'),
    }),
    'grid': FloatList(length=3, min=0.0, check=grid_triple, unit='m/s'),
    'window_s': Float(default=1.0, max=10.0, max_exclusive=True),
    'duration_s': Float(default=2.0),
}, checks=(lambda v: ('window_s', 'must be <= duration_s')
           if v['window_s'] > v['duration_s'] else None,))

GOOD = """\
plant:
  air_density_kg_m3: 1.225
  form: rom
  rom_modes: 9
  nonlinear: true
grid: [5.0, 60.0, 1.0]
"""


def write(tmp_path, text, name='s.yaml'):
    p = tmp_path / name
    p.write_text(text)
    return p


def test_good_file_and_defaults(tmp_path):
    """A complete file loads; keys with defaults are filled in; the result is plain dicts."""
    d = load_yaml_strict(write(tmp_path, GOOD), SCHEMA)
    assert d == {'plant': {'air_density_kg_m3': 1.225, 'form': 'rom', 'rom_modes': 9,
                           'nonlinear': True, 'label': 'x', 'target_hz': 7.47},
                 'grid': [5.0, 60.0, 1.0], 'window_s': 1.0, 'duration_s': 2.0}


def test_integers_accepted_for_floats(tmp_path):
    """Integers where floats are expected become floats (also in lists)."""
    d = load_yaml_strict(write(tmp_path, GOOD.replace('1.225', '1').replace('[5.0, 60.0, 1.0]',
                                                                           '[5, 60, 1]')), SCHEMA)
    assert d['plant']['air_density_kg_m3'] == 1.0 and type(d['plant']['air_density_kg_m3']) is float
    assert all(type(v) is float for v in d['grid'])


def test_yaml12_exponents_are_numbers_but_quoted_strings_are_not(tmp_path):
    """PyYAML (YAML 1.1) reads an unquoted 1e-3 as a string: taken as the number it means."""
    d = load_yaml_strict(write(tmp_path, GOOD.replace('1.225', '1.225e0')), SCHEMA)
    assert d['plant']['air_density_kg_m3'] == 1.225
    with pytest.raises(SettingsError, match=r's\.yaml:2: plant\.air_density_kg_m3: must be a number, '
                                            r"got str '1.225'"):
        load_yaml_strict(write(tmp_path, GOOD.replace('1.225', '"1.225"')), SCHEMA)


# (file text, expected "line: key: reason" regex): each bad file refused at the right place.
BAD = [
    (GOOD + 'windw_s: 1.0\n', r":7: windw_s: unknown key \(did you mean 'window_s'\?\); known: "
                               r"duration_s, grid, plant, window_s"),
    (GOOD.replace('  rom_modes: 9\n', '  rom_modes: 9\n  rom_mode: 9\n'),
     r":5: plant\.rom_mode: unknown key \(did you mean 'rom_modes'\?\)"),
    (GOOD.replace('  form: rom\n', '  form: rom\n  form: full\n'),
     r":4: plant\.form: duplicated key \(first given on line 3\)"),
    (GOOD + 'grid: [1.0, 2.0, 3.0]\n', r":7: grid: duplicated key \(first given on line 6\)"),
    (GOOD.replace('rom_modes: 9', 'rom_modes: 2.5'), r":4: plant\.rom_modes: must be an integer, got float 2\.5"),
    (GOOD.replace('rom_modes: 9', 'rom_modes: true'), r":4: plant\.rom_modes: must be an integer, got bool true"),
    (GOOD.replace('nonlinear: true', 'nonlinear: 1'), r":5: plant\.nonlinear: must be a boolean \(true or false\), got int 1"),
    (GOOD.replace('nonlinear: true', 'nonlinear: "true"'), r":5: plant\.nonlinear: must be a boolean"),
    (GOOD.replace('1.225', 'true'), r":2: plant\.air_density_kg_m3: must be a number, got bool true"),
    (GOOD.replace('1.225', 'dense'), r":2: plant\.air_density_kg_m3: must be a number, got str 'dense'"),
    (GOOD.replace('1.225', '.nan'), r":2: plant\.air_density_kg_m3: must be finite"),
    (GOOD.replace('1.225', '0'), r":2: plant\.air_density_kg_m3: must be > 0 kg/m\^3, got 0\.0"),
    (GOOD.replace('1.225', 'null'), r":2: plant\.air_density_kg_m3: must be a number, got null"),
    (GOOD.replace('rom_modes: 9', 'rom_modes: 0'), r":4: plant\.rom_modes: must be >= 1, got 0"),
    (GOOD.replace('form: rom', 'form: fulll'), r":3: plant\.form: must be one of 'rom', 'full'; got 'fulll' \(did you mean 'full'\?\)"),
    (GOOD.replace('form: rom', 'form: 3'), r":3: plant\.form: must be a string, got int 3"),
    (GOOD.replace('[5.0, 60.0, 1.0]', '[5.0, 60.0]'), r":6: grid: must have 3 elements, got 2"),
    (GOOD.replace('[5.0, 60.0, 1.0]', '[5.0, 60.0, -1.0]'), r":6: grid\[2\]: must be >= 0 m/s, got -1\.0"),
    (GOOD.replace('[5.0, 60.0, 1.0]', '[60.0, 5.0, 1.0]'), r":6: grid: \[start, stop, step\]: stop must be >= start"),
    (GOOD.replace('[5.0, 60.0, 1.0]', '\n  - 5.0\n  - fast\n  - 1.0'), r":8: grid\[1\]: must be a number, got str 'fast'"),
    (GOOD.replace('[5.0, 60.0, 1.0]', '5.0'), r":6: grid: must be a list of numbers, got float 5\.0"),
    (GOOD + 'window_s: 10\n', r":7: window_s: must be < 10, got 10\.0"),
    (GOOD + 'window_s: 3\n', r":7: window_s: must be <= duration_s"),
    (GOOD.replace('  rom_modes: 9\n', ''), r":1: plant\.rom_modes: missing key \(an integer\)"),
    ('grid: [5.0, 60.0, 1.0]\n', r": plant: missing section"),
    (GOOD.replace('plant:\n', 'plant: 3\n', 1).replace('  ', '#'), r":1: plant: must be a mapping of keys"),
    ('- a\n- b\n', r":1: must be a mapping of keys \(section\), got a list"),
    (GOOD + 'on: 1\n', r":7: True: a key must be a string, got bool true \(YAML 1\.1 reads on/off"),
    (GOOD + 'grid: [1.0, 2.0\n', r":8: not valid YAML: while parsing a flow sequence"),
    (GOOD + '  bad indent: 1\n', r":7: not valid YAML"),
    (GOOD + 'x: &a 1\ny: *b\n', r":8: not valid YAML: found undefined alias"),
    ('plant:\n  <<: {form: rom}\n', r":2: plant: YAML merge keys \(<<\) are not supported"),
]


@pytest.mark.parametrize('text, where', BAD, ids=[f'bad{i}' for i in range(len(BAD))])
def test_bad_files_refused_with_file_line_key(tmp_path, text, where):
    """Each file of the corpus is refused; the one-line message names file, line and key."""
    f = write(tmp_path, text)
    with pytest.raises(SettingsError) as info:
        load_yaml_strict(f, SCHEMA)
    msg = str(info.value)
    assert '\n' not in msg
    assert re.match(re.escape(str(f)) + where, msg), msg
    assert isinstance(info.value, ValueError)


def test_error_attributes(tmp_path):
    """SettingsError carries source, line, key and reason separately (for callers that reformat)."""
    f = write(tmp_path, GOOD.replace('rom_modes: 9', 'rom_modes: -1'))
    with pytest.raises(SettingsError) as info:
        load_yaml_strict(f, SCHEMA)
    e = info.value
    assert (e.source, e.line, e.key, e.reason) == (str(f), 4, 'plant.rom_modes', 'must be >= 1, got -1')


def test_missing_and_empty_files(tmp_path):
    """A missing file names itself; an empty file is a file with no keys (required ones missing)."""
    with pytest.raises(SettingsError, match=r'nope\.yaml: no such file'):
        load_yaml_strict(tmp_path / 'nope.yaml', SCHEMA)
    with pytest.raises(SettingsError, match=r'empty\.yaml: plant: missing section'):
        load_yaml_strict(write(tmp_path, '', 'empty.yaml'), SCHEMA)


def test_overlay_replaces_only_the_keys_it_names(tmp_path):
    """An overlay (partial file) merges over the shipped file, sections key by key."""
    base = write(tmp_path, GOOD, 'base.yaml')
    over = write(tmp_path, 'plant:\n  rom_modes: 5\nwindow_s: 1.5\n', 'over.yaml')
    d = load_yaml_strict(base, SCHEMA, overlay=over)
    assert d['plant']['rom_modes'] == 5 and d['window_s'] == 1.5
    assert d['plant']['form'] == 'rom' and d['grid'] == [5.0, 60.0, 1.0]
    # two overlays apply in order
    over2 = write(tmp_path, 'plant:\n  form: full\n', 'over2.yaml')
    d = load_yaml_strict(base, SCHEMA, overlay=[over, over2])
    assert (d['plant']['rom_modes'], d['plant']['form']) == (5, 'full')


def test_overlay_errors_name_the_overlay_file(tmp_path):
    """A bad key or a failed cross-field check in the overlay is reported at the overlay's line."""
    base = write(tmp_path, GOOD, 'base.yaml')
    over = write(tmp_path, 'plant:\n  rom_modez: 5\n', 'over.yaml')
    with pytest.raises(SettingsError, match=re.escape(str(over)) + r":2: plant\.rom_modez: unknown key"):
        load_yaml_strict(base, SCHEMA, overlay=over)
    over = write(tmp_path, '\nwindow_s: 5\n', 'over.yaml')
    with pytest.raises(SettingsError, match=re.escape(str(over)) + r":2: window_s: must be <= duration_s"):
        load_yaml_strict(base, SCHEMA, overlay=over)


def test_partial_file_and_optional_null(tmp_path):
    """partial=True reads what is there (no defaults, no required keys); optional fields take null."""
    f = write(tmp_path, 'plant:\n  target_hz: null\n')
    assert load_yaml_strict(f, SCHEMA, partial=True) == {'plant': {'target_hz': None}}


def test_text_and_mapping_sources():
    """YAML text (a node parameter) and parsed mappings follow the same rules; base = what they overlay."""
    with pytest.raises(SettingsError, match=r"<param>:1: windowz: unknown key"):
        load_text_strict('windowz: 1\n', SCHEMA, '<param>', partial=True)
    base = load_text_strict(GOOD, SCHEMA)
    d = check_mapping({'plant': {'rom_modes': 3}}, SCHEMA, 'overrides', base=base)
    assert d['plant']['rom_modes'] == 3 and d['plant']['form'] == 'rom'
    with pytest.raises(SettingsError, match=r"^overrides: plant\.rom_modes: must be an integer"):
        check_mapping({'plant': {'rom_modes': 'three'}}, SCHEMA, 'overrides', base=base)


def test_defaults_of():
    d = defaults_of(SCHEMA)
    assert d['window_s'] == 1.0 and d['plant']['label'] == 'x'


def test_settings_module_imports_no_ros():
    """The loader is for ROS-free libraries: importing it must not pull rclpy in."""
    import subprocess
    code = ('import sys, deltawing_contract.settings; '
            'sys.exit(1 if any(m.startswith("rclpy") for m in sys.modules) else 0)')
    assert subprocess.run([sys.executable, '-c', code]).returncode == 0
