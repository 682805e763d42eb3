"""`rig flutter` by_load_point, the load_point setting, and the full-order flutter solver (issue 18).

References: (1) the plant built with each load point alone (plant.yaml key / PlantConfig); (2) the
full-order plant's own discrete-time eigenvalues (plant.linear: Phi of the F_N = 0 step, a
different code path from FullOrderFlutter's small nonlinear eigenproblem).
"""
import argparse
import json

import numpy as np
import pytest

from delta_wing_sim.aero.loads import LOAD_POINTS
from delta_wing_sim.analyses import flutter
from delta_wing_sim.analyses.flutter import FullOrderFlutter, flutter_point, growth
from delta_wing_sim.plant import PlantConfig, build_plant

SPEEDS = "30:50:2"


@pytest.fixture(scope="module")
def rig_vortex():
    """`rig flutter --load-point vortex --speeds 30:50:2 --json` (in process, full-order checks on)."""
    import contextlib
    import io
    parser = argparse.ArgumentParser()
    flutter.add_arguments(parser)
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        assert flutter.run(parser.parse_args(["--load-point", "vortex", "--speeds", SPEEDS,
                                              "--json"])) == 0
    return json.loads(buf.getvalue())


def test_by_load_point_has_four_entries_equal_to_each_load_point_alone(rig_vortex):
    """Reference: a ROM plant built with PlantConfig(load_point=lp) for each lp, its flutter
    point on the same grid: the same U_F and f_F (1e-6), and --load-point picks the reported one."""
    res = rig_vortex
    assert res["load_point"] == "vortex"
    assert sorted(res["by_load_point"]) == sorted(LOAD_POINTS)
    assert res["flutter_speed_mps"] == pytest.approx(res["by_load_point"]["vortex"]["flutter_speed_mps"],
                                                     rel=1e-9)
    speeds = np.arange(30.0, 50.01, 2.0)
    model = None
    for lp in LOAD_POINTS:
        p = build_plant(U=30.0, config=PlantConfig.from_yaml(load_point=lp, nonlinear=False),
                        model=model)
        model = p.model
        assert p.system.coupling.load_point == lp
        alone = flutter_point(p, speeds)
        got = res["by_load_point"][lp]
        assert got["flutter_speed_mps"] == pytest.approx(alone["flutter_speed_mps"], rel=1e-6)
        assert got["flutter_frequency_hz"] == pytest.approx(alone["flutter_frequency_hz"], rel=1e-6)
    # the four differ (the choice matters: docs/plant.md "Load point")
    u = [res["by_load_point"][lp]["flutter_speed_mps"] for lp in LOAD_POINTS]
    assert max(u) - min(u) > 5.0


@pytest.mark.parametrize("lp", ["collocation"])
def test_full_order_flutter_pole_equals_full_plant_eigenvalue(lp):
    """Reference: the eigenvalues of the full-order plant's Phi (680 states, plant.linear) at
    U = 44 m/s, above this load point's U_F: FullOrderFlutter's root from the ROM's fastest-growing
    pole is one of them (s within 1e-7 relative), for a non-default load point (the aero eigen-analysis cache is
    keyed by the pencil only; the coupling, which holds the load point, is never cached)."""
    rom = build_plant(U=44.0, config=PlantConfig.from_yaml(load_point=lp, nonlinear=False))
    full = build_plant(U=44.0, config=PlantConfig.from_yaml(load_point=lp, nonlinear=False, form="full"),
                       model=rom.model, system=rom.system)
    _, _, s_rom = growth(rom, 44.0)
    guess = s_rom[np.argmax(s_rom.real)]
    fo = FullOrderFlutter(rom.model, rom.system, rom.config.air_density_kg_m3)
    s = fo.pole(complex(guess.real, abs(guess.imag)), 44.0)
    _, _, s_full = growth(full, 44.0)
    ref = s_full[np.argmin(np.abs(s_full - s))]
    assert abs(s - ref) < 1e-7 * abs(ref)
    assert abs(s - guess) > 1e-3 * abs(ref)          # the ROM's pole is not already the answer


def test_full_order_flutter_speed_matches_docs_for_every_load_point(rig_vortex):
    """Reference: the full-order flutter points measured with the full plant's Phi eigenvalues
    (issue 18: split 38.71 m/s / 19.62 Hz, vortex 36.43 / 21.59, collocation 43.27 / 20.62,
    centre 39.67 / 21.04) reproduced by by_load_point's full_order (FullOrderFlutter), within
    0.01 m/s and 0.01 Hz; the plant's own full-order check (Phi eigenvalues at 0.95 and 1.05 U_F,
    Brent) of the reported load point gives the same speed within 1e-3 m/s."""
    want = {"split": (38.71, 19.62), "vortex": (36.43, 21.59), "collocation": (43.27, 20.62),
            "centre": (39.67, 21.04)}
    for lp, (u, f) in want.items():
        r = rig_vortex["by_load_point"][lp]["full_order"]
        assert r["flutter_speed_mps"] == pytest.approx(u, abs=0.01)
        assert r["flutter_frequency_hz"] == pytest.approx(f, abs=0.01)
    # and the plant's own full-order check of the reported (vortex) point agrees
    assert rig_vortex["full_order"]["flutter_speed_mps"] == pytest.approx(
        rig_vortex["by_load_point"]["vortex"]["full_order"]["flutter_speed_mps"], abs=1e-3)


def test_load_point_setting_is_strict_and_a_mismatched_system_is_refused(tmp_path):
    """Reference: plant.yaml is read strictly (config_schema: a choice of the four); a plant whose
    aero system has another load point than its config is refused, not silently used."""
    from deltawing_contract.settings import SettingsError
    f = tmp_path / "plant.yaml"
    f.write_text("plant:\n  load_point: quarter\n")
    with pytest.raises(SettingsError, match="load_point"):
        PlantConfig.from_yaml(f)
    f.write_text("plant:\n  load_point: centre\n")
    assert PlantConfig.from_yaml(f).load_point == "centre"
    p = build_plant(U=30.0, config=PlantConfig.from_yaml(nonlinear=False))
    with pytest.raises(ValueError, match="load_point"):
        build_plant(U=30.0, config=PlantConfig.from_yaml(load_point="vortex", nonlinear=False),
                    model=p.model, system=p.system)
