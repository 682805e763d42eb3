"""Tests of delta_wing_sim.structure.params (parameter dataclass and YAML defaults)."""
import re

import pytest
import yaml
from deltawing_contract.settings import SettingsError

from delta_wing_sim.structure.params import (StructureParams, default_config_path,
                                             load_structure_params)


def test_yaml_defaults_equal_dataclass_defaults():
    """Reference: the dataclass defaults (the physics brief's values); the YAML must agree."""
    assert load_structure_params() == StructureParams()


def test_every_yaml_value_cites_a_source():
    """Reference: the issue's rule that each parameter cites the brief, the paper or our choice."""
    lines = [ln for ln in default_config_path().read_text().splitlines()
             if ln.strip() and not ln.lstrip().startswith("#")]
    for ln in lines:
        assert "#" in ln, ln
        assert re.search(r"brief|paper|our choice", ln.split("#", 1)[1]), ln


def test_brief_values():
    """Reference: physics brief section 1 (15 in chord and span, 3/32 in, nu 0.45, zeta 0.04)."""
    p = StructureParams()
    assert p.root_chord_m == pytest.approx(15 * 0.0254)
    assert p.span_m == pytest.approx(15 * 0.0254)
    assert p.thickness_m == pytest.approx(3 / 32 * 0.0254)
    assert (p.poisson, p.damping_ratio, p.target_first_frequency_hz) == (0.45, 0.04, 7.47)
    assert (p.clamp_start_frac, p.clamp_end_frac, p.m_xy, p.n_modes) == (0.2, 0.8, 10, 10)


def test_cache_key_depends_on_every_field(tmp_path):
    """Reference: hashing contract, distinct parameter sets give distinct keys."""
    p = StructureParams()
    assert p.cache_key() == StructureParams().cache_key()
    assert p.cache_key() != p.replace(m_xy=11).cache_key()
    assert p.cache_key() != p.replace(inplane_option="exact").cache_key()
    assert p.cache_key() != p.replace(density_kg_m3=1191.0).cache_key()


def test_loader_rejects_unknown_keys_and_bad_options(tmp_path):
    """Reference: fail loudly on typos (no silent default)."""
    f = tmp_path / "s.yaml"
    f.write_text(yaml.safe_dump({"m_xz": 3}))
    with pytest.raises(SettingsError, match=r"s\.yaml:1: m_xz: unknown key \(did you mean 'm_xy'\?\)"):
        load_structure_params(f)
    with pytest.raises(ValueError):
        StructureParams(inplane_option="full")
    f.write_text("youngs_modulus_pa: 3.0e9\nn_modes: 6\n")
    p = load_structure_params(f)
    assert p.youngs_modulus_pa == 3.0e9 and p.n_modes == 6 and isinstance(p.n_modes, int)


@pytest.mark.parametrize("text, where", [
    ("n_modes: 10\nn_modes: 12\n", r":2: n_modes: duplicated key \(first given on line 1\)"),
    ("poisson: 0.45\ndensity_kg_m3: heavy\n", r":2: density_kg_m3: must be a number, got str"),
    ("n_modes: 2.5\n", r":1: n_modes: must be an integer, got float 2.5"),
    ("thickness_m: -0.002\n", r":1: thickness_m: must be > 0 m, got -0.002"),
    ("inplane_option: exact\n", r":1: inplane_option: unknown key"),   # plant.yaml's (one source of truth)
    ("clamp_start_frac: 0.5\nclamp_end_frac: 0.4\n", r":2: clamp_end_frac: must be > clamp_start_frac"),
])
def test_loader_names_file_line_and_key(tmp_path, text, where):
    """Reference: issue 13 item 3, every refusal names file:line: key (strict loader)."""
    f = tmp_path / "structure.yaml"
    f.write_text(text)
    with pytest.raises(SettingsError, match=re.escape(str(f)) + where):
        load_structure_params(f)


def test_loader_takes_integers_for_floats_and_null_target(tmp_path):
    """Reference: issue 13 item 3 (integers accepted where floats are expected)."""
    f = tmp_path / "structure.yaml"
    f.write_text("density_kg_m3: 1200\ntarget_first_frequency_hz: null\n")
    p = load_structure_params(f)
    assert p.density_kg_m3 == 1200.0 and isinstance(p.density_kg_m3, float)
    assert p.target_first_frequency_hz is None
    assert load_structure_params(f, n_modes=6).n_modes == 6
    with pytest.raises(SettingsError, match="overrides: n_modes: must be an integer"):
        load_structure_params(f, n_modes="six")
