"""Structural parameters (physics brief, section 1) and their YAML loader.

The defaults here mirror ``config/structure.yaml`` (a unit test checks that they agree);
the YAML file carries the source of every value. SI units throughout (REP-103).
"""
from __future__ import annotations

import dataclasses
import hashlib
import json
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Optional

#: Bump when a change in the code changes what a given parameter set builds (invalidates caches).
MODEL_VERSION = "structure-1"


@dataclass(frozen=True)
class StructureParams:
    """Everything that determines the built structural model (hashed for the disk cache)."""

    root_chord_m: float = 0.381            # brief s.1: 15 in
    span_m: float = 0.381                  # brief s.1: L = c
    thickness_m: float = 0.00238125        # brief s.1: 3/32 in Lucite
    poisson: float = 0.45                  # brief s.1
    density_kg_m3: float = 1190.0          # brief s.1: typical PMMA (assumption)
    youngs_modulus_pa: float = 3.1e9       # brief s.1: nominal; replaced by calibration if enabled
    target_first_frequency_hz: Optional[float] = 7.47  # brief s.1 / paper: f_1; None = no calibration
    clamp_start_frac: float = 0.2          # brief s.1: clamp over x in [0.2c, 0.8c] on y = 0
    clamp_end_frac: float = 0.8
    damping_ratio: float = 0.04            # brief s.1: measured, every mode
    n_modes: int = 10                      # brief s.2: n_xy = 10 transverse modes
    mesh_divisions: int = 20               # our choice: root edge split in 20 (nodes at 0.2c, 0.8c)
    clamp_refinement_levels: int = 6       # our choice: local refinements around the clamp ends
    clamp_refinement_radius_frac: float = 0.15  # radius (x c) of the first refinement, halved per level
    quadrature_order: int = 16             # exact for the degree-16 membrane-energy integrand
    inplane_element_order: int = 2         # Lagrange P2 plane stress (brief's prototype); 3, 4 allowed
    inplane_option: str = "modes"          # brief s.2: 'modes' (paper) or 'exact' (full condensation)
    m_xy: int = 10                         # brief s.2: number of in-plane natural modes
    inplane_basis: str = "vector"          # 'vector': the m_xy in-plane natural modes as (u, v) fields
                                           # (brief s.2); 'split': independent a_i, b_j on their parts
    measurement_x_frac: float = 0.95       # brief s.2: default measurement point x/c
    measurement_y_frac: float = 0.90       # brief s.2: default measurement point y/L

    def __post_init__(self):
        if self.inplane_option not in ("modes", "exact"):
            raise ValueError(f"inplane_option must be 'modes' or 'exact', not {self.inplane_option!r}")
        if self.inplane_basis not in ("split", "vector"):
            raise ValueError(f"inplane_basis must be 'split' or 'vector', not {self.inplane_basis!r}")
        if not 0.0 <= self.clamp_start_frac < self.clamp_end_frac <= 1.0:
            raise ValueError("need 0 <= clamp_start_frac < clamp_end_frac <= 1")

    def replace(self, **changes) -> "StructureParams":
        """A copy with some fields changed."""
        return dataclasses.replace(self, **changes)

    def as_dict(self) -> dict:
        return dataclasses.asdict(self)

    def cache_key(self) -> str:
        """Hash of the parameters and the model version (what the disk cache is keyed by)."""
        payload = json.dumps({"version": MODEL_VERSION, **self.as_dict()}, sort_keys=True)
        return hashlib.sha256(payload.encode()).hexdigest()[:20]


#: Fields that choose which variant of the model is built, set by the caller and not in structure.yaml:
#: the in-plane model is a choice of the run (plant.yaml plant.inplane_option, one source of truth;
#: `rig modes` reports both variants).
BUILD_ONLY = frozenset({'inplane_option'})


def default_config_path() -> Path:
    """``config/structure.yaml`` of the package source tree (or $DELTAWING_STRUCTURE_CONFIG)."""
    env = os.environ.get("DELTAWING_STRUCTURE_CONFIG")
    if env:
        return Path(env)
    p = Path(__file__).resolve().parents[2] / "config" / "structure.yaml"
    if not p.exists():   # installed layout: share/delta_wing_sim/config
        from ament_index_python.packages import get_package_share_directory  # pragma: no cover
        p = Path(get_package_share_directory("delta_wing_sim")) / "config" / "structure.yaml"
    return p


def _schema():
    """The keys of structure.yaml: the dataclass fields, typed and ranged (deltawing_contract)."""
    from deltawing_contract.settings import Choice, Float, Int, Schema

    d = StructureParams()
    pos = dict(min=0.0, min_exclusive=True)
    frac = dict(min=0.0, max=1.0)
    fields = {
        'root_chord_m': Float(d.root_chord_m, unit='m', **pos),
        'span_m': Float(d.span_m, unit='m', **pos),
        'thickness_m': Float(d.thickness_m, unit='m', **pos),
        'poisson': Float(d.poisson, min=0.0, max=0.5, max_exclusive=True),
        'density_kg_m3': Float(d.density_kg_m3, unit='kg/m^3', **pos),
        'youngs_modulus_pa': Float(d.youngs_modulus_pa, unit='Pa', **pos),
        'target_first_frequency_hz': Float(d.target_first_frequency_hz, optional=True, unit='Hz',
                                           **pos),
        'clamp_start_frac': Float(d.clamp_start_frac, **frac),
        'clamp_end_frac': Float(d.clamp_end_frac, **frac),
        'damping_ratio': Float(d.damping_ratio, min=0.0, max=1.0, max_exclusive=True),
        'n_modes': Int(d.n_modes, min=1),
        'mesh_divisions': Int(d.mesh_divisions, min=2),
        'clamp_refinement_levels': Int(d.clamp_refinement_levels, min=0),
        'clamp_refinement_radius_frac': Float(d.clamp_refinement_radius_frac, **pos),
        'quadrature_order': Int(d.quadrature_order, min=1),
        'inplane_element_order': Int(d.inplane_element_order, min=1),
        'm_xy': Int(d.m_xy, min=1),
        'inplane_basis': Choice(('vector', 'split'), d.inplane_basis),
        'measurement_x_frac': Float(d.measurement_x_frac, **frac),
        'measurement_y_frac': Float(d.measurement_y_frac, **frac),
    }
    missing = ({f.name for f in dataclasses.fields(StructureParams)} - BUILD_ONLY) ^ set(fields)
    assert not missing, f'structure.yaml schema and StructureParams differ: {sorted(missing)}'

    def clamp_order(v):
        if not v['clamp_start_frac'] < v['clamp_end_frac']:
            return 'clamp_end_frac', (f"must be > clamp_start_frac = {v['clamp_start_frac']:g}, "
                                      f"got {v['clamp_end_frac']:g}")
        return None
    return Schema(fields, checks=(clamp_order,))


def load_structure_params(path: Optional[os.PathLike] = None, **overrides) -> StructureParams:
    """Read StructureParams from YAML (keys = field names), strictly (deltawing_contract.settings).

    A key the file does not give keeps the dataclass default (= the shipped structure.yaml); an
    unknown key, a wrong type or an out-of-range value raises SettingsError (a ValueError) naming
    the file, the line and the key. ``overrides`` (field=value) are checked the same way.
    """
    from deltawing_contract.settings import check_mapping, load_yaml_strict

    schema = _schema()
    path = Path(path) if path is not None else default_config_path()
    values = load_yaml_strict(path, schema)
    if overrides:
        values = check_mapping(overrides, schema, source='overrides', base=values)
    return StructureParams(**values)
