"""The ``Plant`` object: the coupled aeroelastic system of brief s.4, stepped in time.

State: aero state a (ROM gamma_d or full Gamma), q, q' (SI, mass-normalised modes),
the gust angles at the collocation stations, and F_N of the last step (Newton
predictor).  Input per step: the gust angle g (rad) reaching the first collocation
row; row m sees it m steps later (delay x/U, dt = dx/U).  Time reference: the
gust_generator sample n is taken as the gust at the first collocation row
(x = 0.75 dx) at t_n; the apex therefore sees it 0.75 dt earlier, a constant time
shift of the record (0.43 ms at 44 m/s) that leaves every response amplitude
unchanged.  Outputs: q, q', w/h and w' (m/s) at the measurement point.

Backends: 'numba' (ROM only, ``kernel.rom_loop`` compiled) and 'numpy' (plain
reference, both forms, F_N from ``model.cubic_force_and_jacobian``: an independent
code path for the tests).

Calibration knobs (plant.yaml, ``analyses/calibrate.py``; not physics, docs/plant.md
"Calibration"): ``damping_ratio`` (modal damping of every mode; None = structure.yaml's
damping_ratio, the paper's measured 0.04), ``stiffening_scale`` s (the von Karman force is
s F_N(q), its Jacobian s J_N; s = 0 is the linear plant exactly) and ``gust_gain`` g (the plant
is driven by g times the gust it is given: the fraction of the probe's gust that reaches the
wing; the gust recorded with the response stays the probe's).
"""
from __future__ import annotations

import copy
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from ..aero.system import AeroSystem
from ..structure.model import build_structure
from ..structure.params import StructureParams, load_structure_params
from . import kernel
from .aero_form import AeroForm, full_form, rom_form
from .structure_form import hessian_form, structure_form

CONFIG_PATH = Path(__file__).resolve().parents[2] / "config" / "plant.yaml"


def shipped_config_path() -> Path:
    """The package's plant.yaml: source tree, else the installed share/delta_wing_sim/config."""
    if CONFIG_PATH.exists():
        return CONFIG_PATH
    from ament_index_python.packages import get_package_share_directory  # pragma: no cover
    return Path(get_package_share_directory("delta_wing_sim")) / "config" / "plant.yaml"


def load_config(path: Path | None = None) -> dict:
    """plant.yaml as a dict (``plant`` and ``analyses`` sections), read strictly.

    ``path``: a plant.yaml in place of the shipped one; the keys it gives replace the shipped
    file's, keys it leaves out keep the shipped values (so a partial file works too). Unknown
    keys, wrong types and out-of-range values raise ``SettingsError`` (a ValueError) naming the
    file, the line and the key (schema: ``config_schema.PLANT_YAML``).
    """
    from deltawing_contract.settings import load_yaml_strict

    from .config_schema import PLANT_YAML
    base = shipped_config_path()
    if path is None or Path(path).resolve() == base.resolve():
        return load_yaml_strict(base, PLANT_YAML)
    return load_yaml_strict(base, PLANT_YAML, overlay=Path(path))


@dataclass(frozen=True)
class PlantConfig:
    """Plant options; defaults from config/plant.yaml (sources there)."""

    U: float = 20.0
    load_point: str = "split"      # where a box's load acts (aero.loads; docs/plant.md "Load point")
    air_density_kg_m3: float = 1.225
    form: str = "rom"              # 'rom' | 'full'
    rom_modes: int = 9
    nonlinear: bool = True
    inplane_option: str = "modes"  # 'modes' | 'exact'
    divergence_bound_w_over_h: float = 50.0
    newton_tol: float = 1e-10
    max_newton: int = 20
    damping_ratio: float | None = None  # None: structure.yaml's damping_ratio (module doc)
    stiffening_scale: float = 1.0       # multiplier of F_N (calibration knob, module doc)
    gust_gain: float = 1.0              # multiplier of the driving gust (calibration knob)
    backend: str = "auto"          # 'auto' (numba for the ROM) | 'numba' | 'numpy'

    @classmethod
    def from_yaml(cls, path=None, **overrides) -> "PlantConfig":
        """plant.yaml's ``plant`` section (strict: ``load_config``) with keyword overrides."""
        d = dict(load_config(path)["plant"])
        unknown = sorted(set(overrides) - set(cls.__dataclass_fields__))
        if unknown:
            raise TypeError(f"PlantConfig has no option(s) {unknown}; known: "
                            f"{sorted(cls.__dataclass_fields__)}")
        d.update(overrides)
        return cls(**d)


@dataclass
class RunResult:
    """Time histories of one run (row n = after step n)."""

    dt: float
    w_over_h: np.ndarray
    w_dot_m_s: np.ndarray
    q: np.ndarray | None
    q_dot: np.ndarray | None
    status: int = 0
    reason: str = "ok"

    @property
    def diverged(self) -> bool:
        return self.status != 0

    @property
    def n_steps(self) -> int:
        return self.w_over_h.size

    @property
    def t(self) -> np.ndarray:
        return self.dt * np.arange(1, self.n_steps + 1)


@dataclass
class PlantState:
    a: np.ndarray
    q: np.ndarray
    v: np.ndarray
    s: np.ndarray
    F_prev: np.ndarray            # F_N at the last two midpoints (Newton predictor)
    F_prev2: np.ndarray
    steps: int = 0

    def copy(self) -> "PlantState":
        return PlantState(self.a.copy(), self.q.copy(), self.v.copy(), self.s.copy(),
                          self.F_prev.copy(), self.F_prev2.copy(), self.steps)


class Plant:
    """Coupled plate + vortex-lattice plant (brief s.4); see the module doc."""

    def __init__(self, model, system: AeroSystem, config: PlantConfig, aero: AeroForm | None = None):
        if config.form not in ("rom", "full"):
            raise ValueError("form must be 'rom' or 'full'")
        if config.damping_ratio is not None:
            model = with_damping(model, config.damping_ratio)
        s = float(config.stiffening_scale)
        if not (np.isfinite(s) and s >= 0.0):
            raise ValueError(f"stiffening_scale must be >= 0, got {s}")
        if not np.isfinite(config.gust_gain):
            raise ValueError(f"gust_gain must be finite, got {config.gust_gain}")
        self.model, self.system, self.config = model, system, config
        self.n = model.n_modes
        self.h = float(model.thickness_m)
        x, y = model.measurement_point_m
        self.W_meas = np.ascontiguousarray(model.mode_values([x], [y])[:, 0])
        self.n_stations = system.G.shape[1]
        self._hess = hessian_form(model)
        # F_N scaled by stiffening_scale: H (numba) and the model's force (numpy), both linear in H
        self._H = np.ascontiguousarray(self._hess.H * s)
        self._nonlinear = bool(config.nonlinear) and s != 0.0
        self._base = aero or (rom_form(system, config.U, config.rom_modes) if config.form == "rom"
                              else full_form(system, config.U))
        self._fos = system.full_order() if config.form == "full" else None
        self.set_airspeed(config.U)
        self.reset()

    # -- configuration ----------------------------------------------------------
    def set_airspeed(self, U: float) -> None:
        """Rebuild only the U-dependent blocks (module ``aero_form``); the state is kept."""
        U = float(U)
        self.U = U
        self.aero = self._base.at_speed(U)
        self.dt = self.system.dt(U)
        self.sf = structure_form(self.model, self.aero.D1, self.dt,
                                 self.config.air_density_kg_m3, U)
        self.config = replace(self.config, U=U)

    @property
    def backend(self) -> str:
        b = self.config.backend
        if b == "auto":
            return "numba" if (self.config.form == "rom" and kernel.compiled_rom_loop()) else "numpy"
        if b == "numba" and self.config.form != "rom":
            raise ValueError("the numba loop is for the ROM form; use backend='numpy'")
        return b

    @property
    def q_scale(self) -> float:
        """Modal amplitude of mode 1 giving w/h = 1 at the measurement point."""
        return self.h / abs(self.W_meas[0])

    # -- state ------------------------------------------------------------------
    def reset(self, q0=None, v0=None) -> None:
        """At rest (or q0, v0), no gust, flow steady for the (static) state."""
        n = self.n
        self.state = PlantState(a=np.zeros(self.aero.n_aero), q=np.zeros(n), v=np.zeros(n),
                                s=np.zeros(self.n_stations), F_prev=np.zeros(n), F_prev2=np.zeros(n))
        if q0 is not None or v0 is not None:
            self.state.q[:] = 0.0 if q0 is None else q0
            self.state.v[:] = 0.0 if v0 is None else v0
            self._start_flow()

    def _start_flow(self) -> None:
        """Aero state consistent with the initial theta: the steady (static) flow.

        ROM: Gamma = Pi u + X gamma_d with gamma_d = 0 is the quasi-static flow.
        Full order: Gamma^0 = (A + B)^{-1} W_in u^0 (the ROM's Pi u, exact).
        """
        if self.config.form == "full":
            from ..aero.rom import StaticSolver
            u = np.concatenate([self.state.v, self.state.q, self.state.s])
            self.state.a = StaticSolver(self.system.pencil).solve(self.system.input_matrix(self.U) @ u)
        self.state.F_prev = (self.config.stiffening_scale * self.model.cubic_force(self.state.q)
                             if self._nonlinear else np.zeros(self.n))
        self.state.F_prev2 = self.state.F_prev.copy()

    def disturb_w_over_h(self, w_over_h: float, mode: int = 0) -> None:
        """Reset to q = q_mode e_mode with the given w/h at the measurement point."""
        q0 = np.zeros(self.n)
        q0[mode] = w_over_h * self.h / self.W_meas[mode]
        self.reset(q0=q0)

    def get_state(self) -> PlantState:
        return self.state.copy()

    def set_state(self, st: PlantState) -> None:
        self.state = st.copy()

    # -- stepping -----------------------------------------------------------------
    def step(self, g: float) -> dict:
        """One step with the gust angle g (rad) at the first collocation row."""
        r = self.run(np.array([float(g)]))
        return {"q": r.q[0], "q_dot": r.q_dot[0], "w_over_h": float(r.w_over_h[0]),
                "w_dot_m_s": float(r.w_dot_m_s[0]), "status": r.status, "reason": r.reason}

    def run(self, gust, record_modes: bool = True) -> RunResult:
        """Step over the gust samples (times gust_gain); stops early (status, reason) on divergence."""
        gust = np.ascontiguousarray(gust, dtype=float)
        if self.config.gust_gain != 1.0:
            gust = gust * float(self.config.gust_gain)
        if self.backend == "numba":
            return self._run_numba(gust, record_modes)
        return self._run_numpy(gust, record_modes)

    def warm_up(self) -> None:
        """Load (or compile) the time loop now: a zero-step run, the state untouched.

        numba compiles or loads its on-disk cache at the first call; a live rig must pay that
        before the first gust chunk arrives, not with it (the first chunk was 0.3-1.3 s late).
        """
        self.run(np.empty(0))

    def _tols(self):
        c = self.config
        return c.newton_tol * self.q_scale, c.newton_tol

    def _run_numba(self, gust, record_modes) -> RunResult:
        N, n, st, a, sf, c = gust.size, self.n, self.state, self.aero, self.sf, self.config
        wh, wd = np.empty(N), np.empty(N)
        qo = np.empty((N if record_modes else 1, n))
        vo = np.empty_like(qo)
        tol_abs, tol_rel = self._tols()
        hf = self._hess
        status, done = kernel.compiled_rom_loop()(
            a.Phi, a.M1, a.M0, a.Ca, a.D1, a.D0, sf.Mq, sf.Mq_inv, sf.K, sf.Dv, sf.Dq,
            sf.rhoU2, sf.dt, self._H, hf.pk, hf.mj, self.W_meas, self.h, self._nonlinear,
            float(c.divergence_bound_w_over_h), tol_abs, tol_rel, int(c.max_newton),
            st.a, st.v, st.q, st.s, st.F_prev, st.F_prev2, gust, bool(record_modes), wh, wd, qo, vo)
        st.steps += done
        return RunResult(self.dt, wh[:done], wd[:done], qo[:done] if record_modes else None,
                         vo[:done] if record_modes else None, int(status), kernel.STATUS[int(status)])

    def _run_numpy(self, gust, record_modes) -> RunResult:
        N, n, st, a, sf, c = gust.size, self.n, self.state, self.aero, self.sf, self.config
        wh, wd = np.empty(N), np.empty(N)
        qo = np.empty((N, n)) if record_modes else None
        vo = np.empty((N, n)) if record_modes else None
        tol_abs, tol_rel = self._tols()
        fj, scale = self.model.cubic_force_and_jacobian, float(c.stiffening_scale)
        if scale != 1.0:
            def fj(q, _fj=self.model.cubic_force_and_jacobian):
                F, J = _fj(q)
                return scale * F, scale * J
        G = self.system.G
        status, done = 0, N
        for t in range(N):
            s1 = np.concatenate([[gust[t]], st.s[:-1]])
            u0 = np.concatenate([st.v, st.q, st.s])
            if c.form == "rom":
                yk = a.Ca @ st.a + a.D1[:, 2 * n:] @ s1 + a.D0 @ u0
            else:
                free = self._fos.step(st.a, G @ s1)
                yk = self.system.coupling.F1 @ free + self.system.coupling.F0 @ st.a
            b = -2.0 * st.v / sf.dt + sf.K * st.q - sf.rhoU2 * (yk - sf.Dv @ st.v + sf.Dq @ st.q)
            d, F, ok = kernel.newton_numpy(sf.Mq, sf.Mq_inv, b, st.F_prev, st.F_prev2, st.q, fj,
                                           self._nonlinear, tol_abs, tol_rel, c.max_newton)
            q1, v1 = st.q + d, 2.0 * d / sf.dt - st.v
            u1 = np.concatenate([v1, q1, s1])
            if c.form == "rom":
                st.a = a.Phi @ st.a + a.M1 @ u1 + a.M0 @ u0
            else:
                st.a = free + a.AinvW[:, :2 * n] @ u1[:2 * n]
            st.q, st.v, st.s, st.F_prev, st.F_prev2 = q1, v1, s1, F, st.F_prev
            wh[t], wd[t] = self.W_meas @ q1 / self.h, self.W_meas @ v1
            if record_modes:
                qo[t], vo[t] = q1, v1
            if not (np.all(np.isfinite(st.a)) and np.isfinite(wh[t]) and np.isfinite(wd[t])):
                status = 1
            elif abs(wh[t]) > c.divergence_bound_w_over_h:
                status = 2
            elif not ok:
                status = 3
            if status:
                done = t + 1
                break
        st.steps += done
        return RunResult(self.dt, wh[:done], wd[:done], None if qo is None else qo[:done],
                         None if vo is None else vo[:done], status, kernel.STATUS[status])


def with_damping(model, damping_ratio: float):
    """The structural model with ``damping_ratio`` on every mode (a shallow copy; the model itself
    when it has it already). Damping enters only the structural step (``structure_form``) and the
    reports, never the modes or the lattice, so nothing is rebuilt."""
    z = float(damping_ratio)
    if not (0.0 <= z < 1.0):
        raise ValueError(f"damping_ratio must be in [0, 1), got {z}")
    if np.all(np.asarray(model.damping_ratio) == z):
        return model
    m = copy.copy(model)
    m.damping_ratio = np.full(model.n_modes, z)
    if hasattr(model, "params") and hasattr(model.params, "replace"):
        m.params = model.params.replace(damping_ratio=z)
    return m


def build_plant(U: float | None = None, config: PlantConfig | None = None, model=None,
                system: AeroSystem | None = None, structure=None, **overrides) -> Plant:
    """A plant from plant.yaml (+ overrides) with the cached structural model and lattice.

    The structural model is built from ``structure`` (StructureParams, or the path of a
    structure.yaml), by default from the shipped config/structure.yaml (or
    $DELTAWING_STRUCTURE_CONFIG), the file ``rig modes`` reports; plant.yaml's inplane_option
    selects the in-plane variant.
    """
    cfg = config or PlantConfig.from_yaml(**overrides)
    if config is not None and overrides:
        cfg = replace(cfg, **overrides)
    if U is not None:
        cfg = replace(cfg, U=float(U))
    if model is None:
        params = structure if isinstance(structure, StructureParams) else \
            load_structure_params(structure)
        model = build_structure(params.replace(inplane_option=cfg.inplane_option))
    system = system or AeroSystem(model, load_point=cfg.load_point)
    if system.coupling.load_point != cfg.load_point:
        raise ValueError(f"the aero system's load_point {system.coupling.load_point!r} is not the "
                         f"config's {cfg.load_point!r}")
    return Plant(model, system, cfg)
