"""Unit tests of gust_generator.cli: `rig gust` options, summary JSON and plot."""
import argparse
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from gust_generator import cli, config

PKG = Path(__file__).resolve().parents[2] / 'ros_ws' / 'src' / 'gust_generator'


def run_cli(argv, capsys):
    parser = argparse.ArgumentParser()
    cli.add_arguments(parser)
    code = cli.run(parser.parse_args(argv))
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def test_rsc_sweep_summary_and_plot(tmp_path, capsys):
    """Reference: rig brief: 10 sweep periods in 34 s, 0.7 s restart delay, gust up to 40 Hz,
    0.75 deg-class amplitude; the PNG exists."""
    png = tmp_path / 'out.png'
    code, out, _ = run_cli(['--mode', 'rsc-sweep', '--plot', str(png), '--json'], capsys)
    assert code == 0
    summary = json.loads(out)
    sweep = summary['sweep']
    assert summary['duration_s'] == pytest.approx(34.0, abs=1e-3)
    assert sweep['periods_found'] == 10
    assert sweep['period_s'] == pytest.approx(3.4, abs=0.01)
    assert sweep['restart_delay_s'] == pytest.approx(0.7, abs=0.1)
    assert sweep['psd_45_80_over_5_38_hz'] < 0.05
    assert 0.3 < summary['rms_deg'] < 0.75
    assert png.stat().st_size > 10_000


def test_harmonic_ratio_of_the_constant_rate_rsc(capsys):
    """Reference: rig brief: 0.75 deg at 10 Hz with 0.1 deg at 20 Hz for f_s = 5 Hz."""
    code, out, _ = run_cli(['--mode', 'rsc-constant', '--duration', '6', '--json'], capsys)
    tones = json.loads(out)['tones']
    assert code == 0 and tones['fundamental_hz'] == pytest.approx(10.0)
    assert tones['harmonic_ratio'] == pytest.approx(0.1 / 0.75, rel=0.02)


def test_overrides_and_refusals(capsys):
    """Reference: issue 6's refusal list: a frequency the rate cannot carry exits with code 2
    and the reason on stderr; --set and named options reach the config."""
    code, _, err = run_cli(['--mode', 'harmonic', '--frequency-hz', '500'], capsys)
    assert code == 2 and 'Nyquist' in err
    code, _, err = run_cli(['--mode', 'harmonic', '--set', 'frequency_hz=-1'], capsys)
    assert code == 2 and 'frequency_hz: must be >= 0 Hz, got -1.0' in err
    code, out, _ = run_cli(['--mode', 'dryden', '--duration', '20', '--seed', '4',
                            '--set', 'intensity_m_s=0.4', '--rate', '500', '--json'], capsys)
    summary = json.loads(out)
    assert code == 0 and summary['source']['seed'] == 4
    assert summary['rms_deg'] == pytest.approx(0.4 / 20 * 57.29578, rel=0.1)


def test_runs_as_a_module():
    """Reference: `python -m gust_generator.cli --help` works without the ./rig dispatcher."""
    env = {'PYTHONPATH': os.pathsep.join([str(PKG), str(PKG.parent / 'deltawing_contract')]),
           'PATH': '/usr/bin:/bin'}
    res = subprocess.run([sys.executable, '-m', 'gust_generator.cli', '--help'], env=env,
                         capture_output=True, text=True, timeout=60)
    assert res.returncode == 0 and '--mode' in res.stdout


@pytest.mark.parametrize('text, where', [
    ('mode: harmonic\nfrequncy_hz: 3.0\n', ":2: frequncy_hz: unknown key (did you mean 'frequency_hz'?)"),
    ('mode: harmonic\nfrequency_hz: fast\n', ":2: frequency_hz: must be a number, got str 'fast'"),
    ('mode: sweep\nrepeats: 1.5\n', ':2: repeats: must be an integer, got float 1.5'),
    ('mode: sweep\nduration_s: 0\n', ':2: duration_s: must be > 0 s, got 0.0'),
    ('mode: harmonic\nairspeed_m_s: 20\nairspeed_m_s: 30\n', ':3: airspeed_m_s: duplicated key'),
    ('mode: off\n', ':1: mode: is the boolean false: quote it'),
    ('mode: dryden\ncomponent: sideways\n', ":2: component: must be one of"),
    ('mode: rsc-sweep\namplitude_table:\n  frequency_hz: [0.0, 10.0]\n  amplitude_deg: [0.8]\n',
     ':3: amplitude_table.frequency_hz: must have one frequency per amplitude (1), got 2'),
    ('mode: harmonic\namplitude_deg: 0.5\namplitude_rad: 0.01\n', ':3: amplitude_rad: give either'),
    ('mode: harmonic\nphase_deg: [0.0\n', ':3: not valid YAML'),
    # the small-angle range of the gust model (validation.SMALL_ANGLE_LIMIT_RAD) as a range of the file
    ('mode: harmonic\nfrequency_hz: 10.0\namplitude_deg: 45\n',
     ':3: amplitude_deg: 45 deg is beyond small-angle validity (limit 10 deg)'),
    ('mode: one-cosine\namplitude_rad: 0.5\n', ':2: amplitude_rad: 0.5 rad is beyond small-angle validity'),
    ('mode: rsc-sweep\namplitude_table:\n  frequency_hz: [1.0, 2.0]\n  amplitude_deg: [0.8, 12]\n',
     ':4: amplitude_table.amplitude_deg: [1] = 12 deg is beyond small-angle validity'),
])
def test_bad_gust_files_name_file_line_and_key(tmp_path, capsys, text, where):
    """Reference: issue 13 item 3: a gust config with an unknown key, a wrong type or a bad value
    is refused naming file, line and key (config.load_yaml, strict), and rig gust exits 2."""
    f = tmp_path / 'g.yaml'
    f.write_text(text)
    with pytest.raises(ValueError) as info:
        config.load_yaml(f)
    assert str(info.value).startswith(f'{f}{where}'), str(info.value)
    code, _, err = run_cli(['--config', str(f), '--json'], capsys)
    assert code == 2 and where in err


def test_gust_files_accept_integers_and_keep_what_they_give(tmp_path):
    """Reference: issue 13 item 3 (integers where floats are expected); the shipped files load
    strictly to what YAML reads from them (the factory fills the keys they leave out)."""
    import yaml
    f = tmp_path / 'g.yaml'
    f.write_text('mode: harmonic\nairspeed_m_s: 30\nfrequency_hz: 12\n')
    assert config.load_yaml(f) == {'mode': 'harmonic', 'airspeed_m_s': 30.0, 'frequency_hz': 12.0}
    for path in sorted(config.config_dir().glob('*.yaml')):
        assert config.load_yaml(path) == yaml.safe_load(path.read_text()), path
