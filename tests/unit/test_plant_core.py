"""Plant core: compiled loop vs plain reference, cubic-force form, U rescaling, divergence stop,
ROM vs full order gust response (brief s.4); plant.yaml / structure.yaml read strictly."""
import re

import numpy as np
import pytest

from delta_wing_sim.aero.analysis import sweep_inputs
from delta_wing_sim.plant import build_plant
from delta_wing_sim.plant.aero_form import rom_form
from delta_wing_sim.plant.structure_form import hessian_form


@pytest.fixture(scope="module")
def rom44():
    return build_plant(U=44.0)


def test_hessian_form_matches_model_low_rank_force(rom44):
    """Reference: the structural model's own low-rank F_N and Jacobian (structure.vonkarman)."""
    m = rom44.model
    hf = hessian_form(m)
    rng = np.random.default_rng(1)
    for _ in range(3):
        q = rng.normal(size=m.n_modes) * 1e-3
        F, J = m.cubic_force_and_jacobian(q)
        F2, J2 = hf.force_and_jacobian(q)
        assert np.allclose(F2, F, rtol=1e-10, atol=1e-12 * np.abs(F).max())
        assert np.allclose(J2, J, rtol=1e-10, atol=1e-12 * np.abs(J).max())


def test_numba_loop_equals_numpy_reference(rom44):
    """Reference: the plain numpy step (model's F_N, np.linalg.solve) on the same nonlinear run."""
    ref = build_plant(U=44.0, backend="numpy", model=rom44.model, system=rom44.system)
    g = np.radians(0.75) * np.sin(2 * np.pi * 12.0 * rom44.dt * np.arange(600))
    outs = []
    for p in (rom44, ref):
        p.disturb_w_over_h(0.5)
        outs.append(p.run(g))
    a, b = outs
    assert a.status == b.status == 0
    assert np.max(np.abs(a.w_over_h - b.w_over_h)) <= 1e-9 * np.max(np.abs(b.w_over_h))
    assert np.allclose(a.q, b.q, rtol=0, atol=1e-9 * np.abs(b.q).max())


def test_warm_up_leaves_the_run_unchanged(rom44):
    """Reference: the same disturbed run without warm_up; warm_up must not touch the state."""
    g = np.radians(0.75) * np.sin(2 * np.pi * 12.0 * rom44.dt * np.arange(200))
    outs = []
    for warm in (False, True):
        rom44.disturb_w_over_h(0.3)
        before = rom44.get_state()
        if warm:
            rom44.warm_up()
            after = rom44.get_state()
            assert all(np.array_equal(getattr(before, k), getattr(after, k)) for k in ("a", "q", "v", "s"))
        outs.append(rom44.run(g).w_over_h)
    assert np.array_equal(outs[0], outs[1])


def test_set_airspeed_rescaling_equals_fresh_rom(rom44):
    """Reference: AeroSystem.rom built directly at the new speed."""
    fresh = rom_form(rom44.system, 30.0, 9)
    scaled = rom44._base.at_speed(30.0)
    for k in ("Phi", "M1", "M0", "Ca", "D1", "D0"):
        x, y = getattr(scaled, k), getattr(fresh, k)
        assert np.allclose(x, y, rtol=1e-9, atol=1e-9 * np.abs(y).max()), k


def test_divergence_stops_cleanly_with_reason(rom44):
    """Linear plant above flutter grows without bound: the run must stop at the bound, finite."""
    p = build_plant(U=50.0, nonlinear=False, divergence_bound_w_over_h=5.0,
                    model=rom44.model, system=rom44.system)
    p.disturb_w_over_h(0.1)
    r = p.run(np.zeros(200000))
    assert r.status == 2 and "bound" in r.reason
    assert r.n_steps < 200000 and np.all(np.isfinite(r.w_over_h))
    assert abs(r.w_over_h[-1]) > 5.0 and np.all(np.abs(r.w_over_h[:-1]) <= 5.0)


def test_linear_rom_gust_response_matches_full_order(rom44):
    """Reference: the full-order (645-vortex) plant, same step; error within the aero issue's
    ROM error (10.5% on the moment, 5.1% on the lift, sweep gust at 20 m/s)."""
    kw = dict(nonlinear=False, model=rom44.model, system=rom44.system)
    rom = build_plant(U=20.0, **kw)
    full = build_plant(U=20.0, form="full", **kw)
    lat = rom.system.lattice
    g = sweep_inputs(lat, 20.0, 0.0, 40.0, 1.0, 0.75, tail=0.0)[:, 0]
    y = [p.run(g).w_over_h for p in (rom, full)]
    err = np.linalg.norm(y[0] - y[1]) / np.linalg.norm(y[1])
    assert err < 0.105, err


# -- settings: plant.yaml read strictly, structure.yaml the one source of the plant's plate ---------

def _shipped(name):
    from pathlib import Path
    return Path(__file__).resolve().parents[2] / "ros_ws/src/delta_wing_sim/config" / name


def test_plant_yaml_unknown_key_and_bad_values_refused(tmp_path):
    """Reference: issue 13 item 3 (PlantConfig.from_yaml used to drop unknown keys silently):
    a plant.yaml with a typo, a wrong type or an out-of-range value names file, line and key."""
    from deltawing_contract.settings import SettingsError

    from delta_wing_sim.plant import PlantConfig
    shipped = _shipped("plant.yaml").read_text()
    f = tmp_path / "plant.yaml"
    f.write_text(shipped.replace("\nanalyses:", "\n  newton_tols: 1.0e-9\nanalyses:"))
    line = 1 + f.read_text().splitlines().index("  newton_tols: 1.0e-9")
    with pytest.raises(SettingsError, match=rf"^{f}:{line}: plant\.newton_tols: unknown key "
                                            r"\(did you mean 'newton_tol'\?\)"):
        PlantConfig.from_yaml(f)
    for text, where in (("plant:\n  rom_modes: 9.5\n", ":2: plant.rom_modes: must be an integer"),
                        ("plant:\n  nonlinear: 1\n", ":2: plant.nonlinear: must be a boolean"),
                        ("plant:\n  form: fast\n", ":2: plant.form: must be one of 'rom', 'full'"),
                        ("analyses:\n  lco_speed_m_s: 70.0\n",
                         ":2: analyses.lco_speed_m_s: must be <= 60 m/s"),
                        ("analyses:\n  lco_window_s: 9.0\n",
                         ":2: analyses.lco_window_s: must be <= lco_duration_s = 8 s")):
        f.write_text(text)
        with pytest.raises(SettingsError, match=re.escape(f"{f}{where}")):
            PlantConfig.from_yaml(f)


def test_plant_yaml_overlay_and_integers(tmp_path):
    """Reference: issue 13 item 3: integers accepted where floats are expected; a partial
    plant.yaml replaces only the keys it gives. The dataclass defaults equal the shipped file."""
    from delta_wing_sim.plant import PlantConfig
    f = tmp_path / "plant.yaml"
    f.write_text("plant:\n  air_density_kg_m3: 1\n  rom_modes: 5\n")
    c = PlantConfig.from_yaml(f)
    assert c.air_density_kg_m3 == 1.0 and isinstance(c.air_density_kg_m3, float)
    assert c.rom_modes == 5 and c.form == PlantConfig.from_yaml().form
    assert PlantConfig.from_yaml() == PlantConfig()
    with pytest.raises(TypeError, match="no option"):
        PlantConfig.from_yaml(None, rom_mode=3)


def test_edited_structure_yaml_changes_the_plant_and_rig_modes(tmp_path, monkeypatch, capsys):
    """Reference: issue 13 'must show': an edited structure.yaml changes both ./rig modes and the
    plant's frequencies (the plant used to build StructureParams() defaults). The edit is the
    calibration target f_1 = 8.0 Hz on a coarse mesh (a few seconds to build, private cache);
    f_1 is then 8.0 exactly, and both readers see the same model."""
    import argparse
    import json

    from delta_wing_sim.analyses import modes_report
    monkeypatch.setenv("DELTAWING_CACHE_DIR", str(tmp_path / "cache"))
    text = _shipped("structure.yaml").read_text()
    for old, new in (("target_first_frequency_hz: 7.47", "target_first_frequency_hz: 8.0 "),
                     ("mesh_divisions: 20", "mesh_divisions: 10"),
                     ("clamp_refinement_levels: 6", "clamp_refinement_levels: 2")):
        assert old in text
        text = text.replace(old, new)
    f = tmp_path / "structure.yaml"
    f.write_text(text)
    monkeypatch.setenv("DELTAWING_STRUCTURE_CONFIG", str(f))   # what a node would be given
    plant = build_plant(U=20.0)
    assert plant.model.frequencies_hz[0] == pytest.approx(8.0, rel=1e-9)
    assert plant.model.params.mesh_divisions == 10
    parser = argparse.ArgumentParser()
    modes_report.add_arguments(parser)
    assert modes_report.run(parser.parse_args(["--json", "--structure", str(f)])) == 0
    rep = json.loads(capsys.readouterr().out)
    assert np.allclose(rep["frequencies_hz"], plant.model.frequencies_hz, rtol=1e-12)
    # the explicit argument of build_plant reads the same file
    assert build_plant(U=20.0, structure=f, system=plant.system).model.params == plant.model.params


def test_run_gust_in_pieces_equals_one_run(rom44):
    """Reference: Plant.run in one call; analyses.common.run_gust splits it for a progress bar."""
    from delta_wing_sim.analyses.common import run_gust
    g = np.radians(0.75) * np.sin(2 * np.pi * 12.0 * rom44.dt * np.arange(700))
    rom44.disturb_w_over_h(0.3)
    one = rom44.run(g, record_modes=False)
    rom44.disturb_w_over_h(0.3)
    done = []
    parts = run_gust(rom44, g, progress=done.append, pieces=7)
    assert sum(done) == g.size and parts.status == one.status == 0
    assert np.array_equal(parts.w_over_h, one.w_over_h)
    assert np.array_equal(parts.w_dot_m_s, one.w_dot_m_s)
