"""config/vibrometer.yaml and the package's independence of ROS.

References: the rig brief's numbers (256 Hz, 600 samples per record, tip point 0.95 / 0.90);
the dataclass defaults must equal the file (one source of truth); every value carries a source
comment or 'assumption'; importing the library loads no ROS module.
"""
import os
import re
import subprocess
import sys

import pytest
import yaml

from vibrometer.config import DEFAULT_PATH, build_schedule, load_config, settings_from_config
from vibrometer.instrument import InstrumentSettings
from vibrometer.spectra import SpectrumSettings

PKG = os.path.dirname(os.path.dirname(DEFAULT_PATH))


def test_defaults_are_the_rig_brief_numbers_and_match_the_dataclasses():
    inst, sched, spec = settings_from_config(load_config())
    assert inst.sample_rate_hz == 256.0 and inst.samples_per_record == 600
    assert inst == InstrumentSettings() and spec == SpectrumSettings()
    p = sched.points[0]
    assert len(sched.points) == 1 and (p.x_m, p.y_m) == (0.95 * 0.381, 0.90 * 0.381)
    assert sched.dwell_samples == 600 and sched.n_records is None


def test_every_value_has_a_source_comment():
    with open(DEFAULT_PATH) as f:
        for n, line in enumerate(f, 1):
            if re.match(r'^\s+\w+:\s*\S', line):
                assert re.search(r'#\s*(assumption|rig brief|physics brief|as |issue)', line), \
                    f"{DEFAULT_PATH}:{n} has no source comment: {line.strip()}"


def test_grid_mode_and_bad_keys(tmp_path):
    d = load_config()
    d['scan']['mode'] = 'grid'
    s = build_schedule(d['scan'], 256.0, 600)
    assert len(s.points) == 21 and s.move_samples == 26
    with pytest.raises(ValueError, match='unknown key'):
        build_schedule({'mode': 'grid', 'nxx': 3}, 256.0, 600)
    with pytest.raises(ValueError, match="scan mode"):
        build_schedule({'mode': 'spiral'}, 256.0, 600)
    bad = tmp_path / 'v.yaml'
    bad.write_text(yaml.safe_dump({'instrumnet': {}}))
    with pytest.raises(ValueError, match=r"v\.yaml:1: instrumnet: unknown key \(did you mean 'instrument'\?\)"):
        load_config(str(bad))


def test_sample_rate_and_bandwidth_given_once_in_instrument(tmp_path):
    """Reference: issue 13 item 3 (the sample rate was given twice, unchecked): the spectrum takes
    the instrument's rate and bandwidth; a spectrum section that repeats either is refused."""
    f = tmp_path / 'v.yaml'
    f.write_text('instrument:\n  sample_rate_hz: 512\n  bandwidth_hz: 200\n')
    inst, _, spec = settings_from_config(load_config(str(f)))
    assert inst.sample_rate_hz == spec.sample_rate_hz == 512.0    # integers taken as floats
    assert spec.bandwidth_hz == 200.0 and isinstance(spec.sample_rate_hz, float)
    for key in ('sample_rate_hz', 'bandwidth_hz'):
        f.write_text(f'instrument:\n  sample_rate_hz: 256.0\nspectrum:\n  fft_lines: 300\n  {key}: 256.0\n')
        with pytest.raises(ValueError, match=re.escape(f'{f}:5: spectrum.{key}: given once, in instrument.{key}')):
            load_config(str(f))


@pytest.mark.parametrize('text, where', [
    ('instrument:\n  samples_per_record: 600.5\n', ':2: instrument.samples_per_record: must be an integer'),
    ('instrument:\n  bandwidth_hz: 128\n', ':2: instrument.bandwidth_hz: must be below sample_rate_hz / 2 = 128 Hz'),
    ('scan:\n  mode: spiral\n', ":2: scan.mode: must be one of 'single', 'grid'"),
    ('scan:\n  nx: 6\n  nxx: 3\n', ":3: scan.nxx: unknown key (did you mean 'nx'?)"),
    ('scan:\n  direction: [0.0, 1.0]\n', ':2: scan.direction: must have 3 elements, got 2'),
    ('spectrum:\n  window: hann\n', ":2: spectrum.window: must be one of"),
    ('spectrum:\n  n_peaks: three\n', ":2: spectrum.n_peaks: must be an integer, got str 'three'"),
    ('instrument:\n  seed: 0\n  seed: 1\n', ':3: instrument.seed: duplicated key (first given on line 2)'),
])
def test_bad_files_name_file_line_and_key(tmp_path, text, where):
    """Reference: issue 13 item 3: refusals name file:line: key (deltawing_contract.settings)."""
    f = tmp_path / 'v.yaml'
    f.write_text(text)
    with pytest.raises(ValueError, match=re.escape(f'{f}{where}')):
        load_config(str(f))


def test_library_imports_no_ros():
    src = [os.path.join(PKG, 'vibrometer', f) for f in os.listdir(os.path.join(PKG, 'vibrometer'))
           if f.endswith('.py') and f != 'node.py']
    code = ("import sys, vibrometer.scan, vibrometer.antialias, vibrometer.instrument, "
            "vibrometer.spectra, vibrometer.config, vibrometer.shapes; "
            "print(sorted(m for m in sys.modules if m.split('.')[0] in "
            "('rclpy', 'rosidl_runtime_py', 'delta_wing_msgs', 'std_msgs')))")
    out = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == '[]'
    for path in src:
        with open(path) as f:
            assert not re.search(r'^\s*(import|from)\s+(rclpy|std_msgs|delta_wing_msgs)', f.read(),
                                 re.M), path
