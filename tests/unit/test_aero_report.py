"""``./rig aero`` CLI module (analyses.aero_report)."""
import argparse
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from delta_wing_sim.analyses import aero_report

PKG = Path(__file__).resolve().parents[2] / "ros_ws" / "src" / "delta_wing_sim"


@pytest.fixture(scope="module")
def cache_dir(tmp_path_factory):
    return tmp_path_factory.mktemp("aero-cache")


def test_json_report_cold_and_cached(cache_dir, capsys, monkeypatch):
    """Reference: issue 4 keys and sizes; the second run is served from the cache (its times,
    < 30 s cold and < 3 s cached, are measured in BENCHMARKS.md, not asserted here)."""
    monkeypatch.setenv("DELTAWING_CACHE_DIR", str(cache_dir))
    parser = argparse.ArgumentParser()
    aero_report.add_arguments(parser)
    assert aero_report.run(parser.parse_args(["--json"])) == 0
    r = json.loads(capsys.readouterr().out)
    assert r["n_wing"] == 120 and r["n_wake"] == 525
    assert 3.0 < r["lift_slope_per_rad"] < 4.0
    assert len(r["eigenvalues"]) == 9 and all(len(e) == 2 for e in r["eigenvalues"])
    assert set(r["rom_error"]["by_R_a"]) >= {"1", "9", "25"}
    assert aero_report.run(parser.parse_args(["--json"])) == 0
    assert json.loads(capsys.readouterr().out)["cache_hit"] is True


def test_module_entry_point(cache_dir):
    """Reference: ``python -m delta_wing_sim.analyses.aero_report`` prints the human report.

    Warm cache (from the test above).
    """
    path = os.pathsep.join([str(PKG), str(PKG.parent / "deltawing_contract")])
    env = {"DELTAWING_CACHE_DIR": str(cache_dir), "PYTHONPATH": path, "PATH": "/usr/bin:/bin"}
    out = subprocess.run([sys.executable, "-m", "delta_wing_sim.analyses.aero_report"],
                         capture_output=True, text=True, env=env, timeout=120, check=True).stdout
    assert "120 wing + 525 wake boxes" in out and "R_a =   9" in out and "cached" in out


def test_ra_default_is_plant_yaml_rom_modes(cache_dir, capsys, monkeypatch, tmp_path):
    """Reference: issue 13 item 3, one source per setting: the report's R_a is plant.yaml
    plant.rom_modes (what the plant runs with), also from a --config file."""
    from delta_wing_sim.plant.plant import load_config
    monkeypatch.setenv("DELTAWING_CACHE_DIR", str(cache_dir))
    parser = argparse.ArgumentParser()
    aero_report.add_arguments(parser)
    assert aero_report.run(parser.parse_args(["--json"])) == 0
    assert json.loads(capsys.readouterr().out)["R_a"] == load_config()["plant"]["rom_modes"]
    f = tmp_path / "plant.yaml"
    f.write_text("plant:\n  rom_modes: 5\n")
    assert aero_report.run(parser.parse_args(["--json", "--config", str(f)])) == 0
    r = json.loads(capsys.readouterr().out)
    assert r["R_a"] == 5 and len(r["eigenvalues"]) == 5
    f.write_text("plant:\n  rom_modes: 5\n  rom_mods: 4\n")
    assert aero_report.run(parser.parse_args(["--json", "--config", str(f)])) == 2
    assert f"{f}:3: plant.rom_mods: unknown key" in capsys.readouterr().err
