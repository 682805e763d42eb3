"""Flutter: ROM vs full order (brief s.4), eigenvalues vs time simulation, range of brief s.6."""
import numpy as np
import pytest

from delta_wing_sim.analyses.flutter import flutter_point, growth
from delta_wing_sim.plant import build_plant


@pytest.fixture(scope="module")
def rom():
    return build_plant(U=38.0, nonlinear=False)


@pytest.fixture(scope="module")
def uf(rom):
    return flutter_point(rom, [35.0, 45.0])


def test_flutter_speed_in_brief_range(uf):
    """Reference: brief s.6, linear flutter speed between 35 and 45 m/s."""
    assert 35.0 < uf["flutter_speed_mps"] < 45.0
    assert 5.0 < uf["flutter_frequency_hz"] < 40.0


def test_rom_flutter_speed_converges_to_full_order(rom, uf):
    """Reference: the full-order (645 vortices) plant's eigenvalues.

    Finding (docs/plant.md): R_a = 9 is 1.2% above the full order, R_a = 21 within 0.3%;
    the issue's 1% is met from R_a = 21, so R_a = 9 is held to 1.5% and R_a = 21 to 1%.
    """
    full = build_plant(U=38.0, nonlinear=False, form="full", model=rom.model, system=rom.system)
    ff = flutter_point(full, [36.0, 41.0])
    r21 = flutter_point(build_plant(U=38.0, nonlinear=False, rom_modes=21, model=rom.model,
                                    system=rom.system), [36.0, 41.0])
    uff = ff["flutter_speed_mps"]
    assert abs(uf["flutter_speed_mps"] / uff - 1) < 0.015
    assert abs(r21["flutter_speed_mps"] / uff - 1) < 0.01
    assert abs(r21["flutter_frequency_hz"] / ff["flutter_frequency_hz"] - 1) < 0.01


def _envelope_growth(plant, U):
    """Growth rate (1/s) of the free linear response from log of successive |w/h| peaks."""
    plant.set_airspeed(U)
    plant.disturb_w_over_h(0.1)
    w = plant.run(np.zeros(int(3.0 / plant.dt)), record_modes=False).w_over_h
    i = np.flatnonzero((w[1:-1] > w[:-2]) & (w[1:-1] >= w[2:])) + 1
    i = i[plant.dt * i > 1.5]            # faster modes have died out
    return np.polyfit(plant.dt * i, np.log(w[i]), 1)[0]


def test_eigenvalue_flutter_speed_equals_time_simulation_switch(rom, uf):
    """Reference: time simulation of the linear plant (decay below, growth above);
    the zero of the measured growth rate, interpolated, equals the eigenvalue flutter speed."""
    U = uf["flutter_speed_mps"]
    lo, hi = U - 0.5, U + 0.5
    s_lo, s_hi = _envelope_growth(rom, lo), _envelope_growth(rom, hi)
    assert s_lo < 0 < s_hi
    u0 = lo - s_lo * (hi - lo) / (s_hi - s_lo)
    assert abs(u0 - U) < 0.05
    assert abs(s_hi - growth(rom, hi)[0]) < 0.05 * abs(growth(rom, hi)[0])


# -- the command line: settings from plant.yaml, strict --config, help, progress ------------------

ANALYSES = ("modes", "aero", "flutter", "lco", "harmonic", "sweep", "rms-vs-speed")


def _rig(*argv, **kw):
    """The ./rig dispatcher (deltawing_bringup.cli) in a subprocess, without the set-up check."""
    import subprocess
    import sys
    return subprocess.run([sys.executable, "-m", "deltawing_bringup.cli", *argv],
                          capture_output=True, text=True, timeout=300, **kw)


def test_flutter_config_with_unknown_key_exits_2_naming_it(tmp_path):
    """Reference: issue 13 'must show': ./rig flutter --config F --json, F = plant.yaml plus one
    unknown key, exits 2 with one line naming the file, line and key (no traceback)."""
    from pathlib import Path
    shipped = Path(__file__).resolve().parents[2] / "ros_ws/src/delta_wing_sim/config/plant.yaml"
    lines = shipped.read_text().splitlines()
    at = lines.index("analyses:") + 1
    lines.insert(at, "  lco_sped_m_s: 44.0")
    f = tmp_path / "plant.yaml"
    f.write_text("\n".join(lines) + "\n")
    r = _rig("flutter", "--config", str(f), "--json")
    assert r.returncode == 2, r.stderr
    assert r.stdout == ""
    assert r.stderr.splitlines() == [
        f"rig flutter: {f}:{at + 1}: analyses.lco_sped_m_s: unknown key (did you mean "
        f"'lco_speed_m_s'?); known: " + r.stderr.split("known: ", 1)[1].strip()]
    assert "Traceback" not in r.stderr


def test_flutter_config_values_are_used(tmp_path, capsys):
    """Reference: the shipped run's flutter point (docs/plant.md 39.16 m/s): a --config grid that
    does not bracket it finds none; an integer grid [35, 45, 5] is taken as floats and brackets it."""
    import argparse
    import json

    from delta_wing_sim.analyses import flutter
    parser = argparse.ArgumentParser()
    flutter.add_arguments(parser)
    f = tmp_path / "plant.yaml"
    f.write_text("analyses:\n  flutter_speeds_m_s: [10, 30, 10]\n")
    assert flutter.run(parser.parse_args(["--config", str(f), "--json", "--no-full"])) == 0
    assert json.loads(capsys.readouterr().out)["flutter_speed_mps"] is None
    f.write_text("analyses:\n  flutter_speeds_m_s: [35, 45, 5]\n")
    assert flutter.run(parser.parse_args(["--config", str(f), "--json", "--no-full"])) == 0
    assert 38.0 < json.loads(capsys.readouterr().out)["flutter_speed_mps"] < 40.5


@pytest.mark.parametrize("name", ANALYSES)
def test_analysis_help_units_defaults_and_docs(name):
    """Reference: issue 13 item 5: every option has help text; defaults are shown
    (ArgumentDefaultsHelpFormatter) and the plant values come from plant.yaml (FromConfig, not
    argparse literals); help names docs/ pages, not the brief; every command takes --config."""
    import argparse
    import importlib

    from deltawing_bringup.cli import COMMANDS

    from delta_wing_sim.analyses.common import FromConfig
    module = importlib.import_module(COMMANDS[name][0])
    parser = argparse.ArgumentParser(formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    module.add_arguments(parser)
    opts = [a for a in parser._actions if a.option_strings and a.dest != "help"]
    assert "--config" in [s for a in opts for s in a.option_strings]
    for a in opts:
        assert a.help, f"{name} {a.option_strings} has no help"
        if isinstance(a.default, (int, float)) and not isinstance(a.default, bool):
            assert a.dest in ("workers",), f"{name} {a.option_strings}: literal default {a.default}"
    text = parser.format_help()
    assert "docs/" in text and "brief" not in text.lower()
    if name not in ("modes",):
        assert any(isinstance(a.default, FromConfig) for a in opts)
        assert "(plant.yaml " in text


def test_progress_on_a_terminal_only_and_never_with_json():
    """Reference: issue 13 item 5: long analyses show progress on a terminal (stderr a pty here)
    and stay quiet with --json (stdout is the JSON object alone)."""
    import json
    import os
    import subprocess
    import sys
    master, slave = os.openpty()
    try:
        argv = ("lco", "--duration", "0.6", "--window", "0.2")
        p = subprocess.run([sys.executable, "-m", "deltawing_bringup.cli", *argv],
                           stdout=subprocess.PIPE, stderr=slave, text=True, timeout=300)
        os.close(slave)
        slave = None
        seen = b""
        while True:
            try:
                chunk = os.read(master, 65536)
            except OSError:
                break
            if not chunk:
                break
            seen += chunk
        assert p.returncode == 0 and "U = 44.0 m/s" in p.stdout
        assert b"lco at 44 m/s" in seen
    finally:
        os.close(master)
        if slave is not None:
            os.close(slave)
    r = _rig("lco", "--duration", "0.6", "--window", "0.2", "--json")
    assert r.returncode == 0 and r.stderr == ""
    assert json.loads(r.stdout)["speed_mps"] == 44.0
