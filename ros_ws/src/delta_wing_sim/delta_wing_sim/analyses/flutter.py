"""``./rig flutter``: eigenvalues of the linear coupled system versus U; flutter speed (brief s.4, s.6).

The linear plant (F_N = 0) is a discrete-time system x^{t+1} = Phi(U) x^t
(``plant.linear``); an eigenvalue lambda maps to s = ln(lambda)/dt, growth rate
sigma = Re s, frequency Im s / 2 pi, damping ratio zeta = -Re s / |s|.  The flutter
speed is the lowest U where max sigma crosses zero, bracketed on the V-g grid and
refined by Brent's method; the frequency is that of the critical eigenvalue.
Branches for the V-g / V-f plots are tracked from the structural modes by nearest
neighbour in mode shape and s-plane distance on a 0.5 m/s grid (plots only; the flutter speed uses every eigenvalue).
"""
from __future__ import annotations

import argparse
from dataclasses import replace

import numpy as np
from scipy.optimize import brentq

from ..plant.linear import linear_system
from . import common


def growth(plant, U: float):
    """(max sigma in 1/s, its frequency in Hz, all s) at speed U."""
    plant.set_airspeed(U)
    L = linear_system(plant)
    s = np.log(L.eigenvalues().astype(complex)) / L.dt
    i = int(np.argmax(s.real))
    return float(s[i].real), float(abs(s[i].imag) / (2 * np.pi)), s


def _tick(progress):
    return progress if progress is not None else (lambda n=1: None)


def flutter_point(plant, speeds, progress=None) -> dict:
    """Flutter speed and frequency: bracket on ``speeds``, then Brent on max sigma(U).

    ``progress(n)``: called once per grid speed (a progress bar)."""
    tick = _tick(progress)
    sig = []
    for U in speeds:
        sig.append(growth(plant, U)[0])
        tick(1)
    for k in range(1, len(speeds)):
        if sig[k - 1] < 0 <= sig[k]:
            Uf = brentq(lambda U: growth(plant, U)[0], speeds[k - 1], speeds[k], xtol=1e-4)
            return {"flutter_speed_mps": float(Uf), "flutter_frequency_hz": growth(plant, Uf)[1]}
    return {"flutter_speed_mps": None, "flutter_frequency_hz": None}


class FullOrderFlutter:
    """Linear flutter of the full-order plant as a small nonlinear eigenproblem (any lattice).

    The plant's discrete-time eigenvalues lambda (``plant.linear``: Phi of the F_N = 0 step) are,
    apart from the decaying aero and gust-register ones, the roots of the n_modes x n_modes

        T(lambda) = (lambda + 1)/2 (s_T^2 + C s_T + K)
                    - rho U^2 (F1 lambda + F0) lambda (lambda A + B)^{-1} E(U) [s_T I; I],

    s_T = (2/dt)(lambda - 1)/(lambda + 1): the midpoint structural step of ``structure_form``
    (v = s_T q, Q at t + 1/2) with the pencil's z-domain solution (``aero.frequency``, wake
    eliminated exactly; valid off the unit circle).  No 645-size (or 3000-size for 30 x 30
    boxes) eigenproblem: each T costs one wing-size solve.  A root is found by the secant method
    on the eigenvalue of T nearest zero, in s = ln(lambda)/dt, from a guess (the ROM's critical
    pole); the flutter speed is the zero of Re s(U) (Brent).  Checked against the plant's Phi
    eigenvalues (tests/unit/test_flutter_by_load_point.py).
    """

    def __init__(self, model, system, rho: float):
        self.model, self.system, self.rho = model, system, float(rho)
        self.om = np.asarray(model.omega_rad_s, float)
        self.C = 2.0 * np.asarray(model.damping_ratio, float) * self.om
        self.n = int(model.n_modes)

    def T(self, s: complex, U: float) -> np.ndarray:
        from ..aero.frequency import harmonic_response
        dt = self.system.dt(U)
        lam = np.exp(s * dt)
        st = (2.0 / dt) * (lam - 1.0) / (lam + 1.0)
        cp = self.system.coupling
        W = cp.E(U) @ np.vstack([st * np.eye(self.n), np.eye(self.n)])
        g = harmonic_response(self.system.pencil, lam, W)
        Q = self.rho * U * U * ((cp.F1 * lam + cp.F0) @ g)
        return 0.5 * (lam + 1.0) * np.diag(st * st + self.C * st + self.om ** 2) - Q

    def _mu(self, s, U):
        ev = np.linalg.eigvals(self.T(s, U))
        return ev[np.argmin(np.abs(ev))]

    def pole(self, s0: complex, U: float, tol: float = 1e-11, max_iter: int = 60) -> complex:
        """The root s (1/s) of T nearest the guess ``s0`` at speed U (secant)."""
        s_a, s_b = complex(s0), complex(s0) * (1 + 1e-4)
        f_a, f_b = self._mu(s_a, U), self._mu(s_b, U)
        for _ in range(max_iter):
            if f_b == f_a:
                break
            s_a, s_b, f_a = s_b, s_b - f_b * (s_b - s_a) / (f_b - f_a), f_b
            f_b = self._mu(s_b, U)
            if abs(s_b - s_a) <= tol * abs(s_b):
                return s_b
        raise RuntimeError(f"full-order pole did not converge at U = {U:g} m/s from s = {s0}")

    def flutter(self, U0: float, s0: complex | None = None, rom_plant=None,
                half_width: float = 2.0) -> dict:
        """Flutter speed and frequency near U0; guess s0, else the ROM plant's critical pole at U0.

        The critical pole is followed in U (each solve starts from the last root) and Re s = 0 is
        bracketed within U0 +- half_width, widened once if needed."""
        if s0 is None:
            _, _, s = growth(rom_plant, U0)
            s0 = s[np.argmax(s.real)]
        state = {"s": complex(s0.real, abs(s0.imag))}

        def sigma(U):
            state["s"] = self.pole(state["s"], U)
            return state["s"].real

        s_mid = sigma(U0)
        lo, hi = (U0, U0 + half_width) if s_mid < 0 else (U0 - half_width, U0)
        for _ in range(3):
            state_mid = state["s"]
            if sigma(lo) < 0 <= sigma(hi):
                break
            state["s"] = state_mid
            lo, hi = lo - half_width, hi + half_width
        Uf = brentq(sigma, lo, hi, xtol=1e-5)
        s = self.pole(state["s"], Uf)
        return {"flutter_speed_mps": float(Uf), "flutter_frequency_hz": float(s.imag / (2 * np.pi)),
                "s": complex(s)}


def track_modes(model, eig_by_speed):
    """Structural branches (n_speeds, n_modes) of s, tracked by mode shape and pole distance.

    Score of candidate j for branch k: MAC(q_prev_k, q_j) / (1 + |s_j - s_prev_k| / |s_prev_k|),
    starting from the in-vacuo poles and unit modal vectors; each eigenvalue used once.
    """
    om, ze = np.asarray(model.omega_rad_s), np.asarray(model.damping_ratio)
    n = om.size
    s_prev = -ze * om + 1j * om * np.sqrt(1 - ze ** 2)
    q_prev = np.eye(n, dtype=complex)
    out = []
    for s, Q in eig_by_speed:
        up = s.imag > 0
        s, Q = s[up], Q[:, up]
        Qn = Q / np.maximum(np.linalg.norm(Q, axis=0), 1e-300)
        mac = np.abs(q_prev.conj().T @ Qn) ** 2                       # (n, k)
        score = mac / (1 + np.abs(s[None, :] - s_prev[:, None]) / np.abs(s_prev)[:, None])
        row_s, row_q = s_prev.copy(), q_prev.copy()
        taken = np.zeros(s.size, bool)
        for k in np.argsort(-score.max(axis=1)):
            sc = np.where(taken, -1.0, score[k])
            j = int(np.argmax(sc))
            taken[j] = True
            row_s[k], row_q[:, k] = s[j], Qn[:, j]
        s_prev, q_prev = row_s, row_q
        out.append(row_s)
    return np.array(out)


def _eig_s(plant, U):
    plant.set_airspeed(U)
    L = linear_system(plant)
    lam, Q = L.eig()
    return np.log(lam.astype(complex)) / L.dt, Q


def fine_speeds(speeds) -> np.ndarray:
    """The 0.5 m/s grid from 1 m/s the branches are tracked on."""
    return np.arange(1.0, float(np.max(speeds)) + 1e-9, 0.5)


def flutter_analysis(plant, speeds, full_plant=None, progress=None) -> dict:
    """V-g data on ``speeds`` and the flutter point (ROM plant); the full order's if given.

    ``progress(n)``: called per grid speed, per branch-tracking speed and per full-order speed."""
    tick = _tick(progress)
    res = flutter_point(plant, speeds, tick)
    res["grid_mps"] = [float(np.min(speeds)), float(np.max(speeds))]
    # branches on a fine grid from near zero speed, so nearest-neighbour tracking does not
    # jump to the aero eigenvalues (whose s = ln z U / dx sweep with U)
    fine = fine_speeds(speeds)
    eigs = []
    for U in fine:
        eigs.append(_eig_s(plant, U))
        tick(1)
    branches = track_modes(plant.model, eigs)
    # reported from the V-g grid's first speed: below ~5 m/s dt = dx/U is so long that the
    # trapezoidal rule warps the higher structural frequencies (2/dt atan(omega dt/2))
    show = fine >= float(np.min(speeds)) - 1e-9
    fine, branches = fine[show], branches[show]
    res["speeds_mps"] = [float(u) for u in fine]
    res["branches_frequency_hz"] = (branches.imag / (2 * np.pi)).tolist()
    res["branches_damping_ratio"] = (-branches.real / np.abs(branches)).tolist()
    if full_plant is not None and res["flutter_speed_mps"] is not None:
        Uf = res["flutter_speed_mps"]
        fp = flutter_point(full_plant, [0.95 * Uf, 1.05 * Uf], tick)
        res["full_order"] = fp
    return res


def by_load_point(plant, speeds, full: bool = True, progress=None) -> dict:
    """U_F and f_F of the plant's configuration for each of the four load points (aero.loads).

    ``plant``: a linear plant (ROM or full form); its model, lattice, eigen-analysis (the ROM's,
    speed and load-point independent) and config are reused, only the load point changes. Each
    entry is the flutter point of that form (ROM: ``flutter_point`` on ``speeds``; full form: the
    full order, ``FullOrderFlutter`` from the ROM's critical pole) and, with ``full``, a
    ``full_order`` sub-entry (``FullOrderFlutter``). Same numbers as building the plant with
    ``load_point`` set (tests/unit/test_flutter_by_load_point.py)."""
    from ..aero.loads import LOAD_POINTS
    from ..aero.system import AeroSystem
    from ..plant import build_plant
    tick = _tick(progress)
    cfg = plant.config
    eig = plant.system.eigen_analysis()
    out = {}
    for lp in LOAD_POINTS:
        system = AeroSystem(plant.model, plant.system.lattice, load_point=lp,
                            alpha=plant.system.pencil.alpha, eigen=eig)
        rom = build_plant(U=float(speeds[0]), config=replace(cfg, load_point=lp, form="rom",
                                                               nonlinear=False),
                          model=plant.model, system=system)
        r = flutter_point(rom, speeds, tick)
        fo = None
        if r["flutter_speed_mps"] is not None and (full or cfg.form == "full"):
            f = FullOrderFlutter(rom.model, system, cfg.air_density_kg_m3).flutter(
                r["flutter_speed_mps"], rom_plant=rom)
            fo = {"flutter_speed_mps": f["flutter_speed_mps"],
                  "flutter_frequency_hz": f["flutter_frequency_hz"]}
        entry = dict(fo) if cfg.form == "full" and fo else dict(r)
        if full and fo and cfg.form != "full":
            entry["full_order"] = fo
        out[lp] = entry
    return out


def plot(res: dict, out) -> list:
    plt = common.pyplot()
    U = np.array(res["speeds_mps"])
    f = np.array(res["branches_frequency_hz"])
    z = np.array(res["branches_damping_ratio"])
    fig, ax = plt.subplots(2, 1, figsize=(6, 7), sharex=True)
    nshow = min(4, f.shape[1])
    for k in range(nshow):
        ax[0].plot(U, z[:, k], label=f"mode {k + 1}")
        ax[1].plot(U, f[:, k])
    ax[0].axhline(0, color="k", lw=0.5)
    if res["flutter_speed_mps"]:
        for a in ax:
            a.axvline(res["flutter_speed_mps"], color="r", ls="--", lw=0.8)
    ax[0].set_ylabel("damping ratio zeta")
    ax[1].set_ylabel("frequency (Hz)")
    ax[1].set_xlabel("U (m/s)")
    ax[0].legend()
    uf = res["flutter_speed_mps"]
    ax[0].set_title("V-g / V-f (ROM); " + (f"U_F = {uf:.2f} m/s" if uf is not None else
                                           f"no flutter in {_band(res['grid_mps'])}"))
    p = out / "flutter_vg_vf.png"
    fig.tight_layout()
    fig.savefig(p, dpi=110)
    plt.close(fig)
    return [p]


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.epilog = "Results and V-g / V-f plots: docs/plant.md (section Results)."
    common.add_plant_arguments(parser)
    parser.add_argument("--speeds", metavar="START:STOP:STEP", type=common.T.speed_grid,
                        default=common.FromConfig("analyses.flutter_speeds_m_s", common.range_text,
                                                  common.T.speed_grid, "--speeds"),
                        help=common.key_help("analyses.flutter_speeds_m_s",
                                             "or a,b,c: 2 or more increasing airspeeds in "
                                             f"[{common.T.MIN_AIRSPEED_MPS:g}, {common.T.MAX_AIRSPEED_MPS:g}] m/s"))
    parser.add_argument("--no-full", action="store_true",
                        help="skip the full-order checks: the plant's at 0.95 and 1.05 U_F, and by_load_point's "
                             "full_order entries (docs/plant.md 'Load point')")


@common.command("flutter")
def run(args) -> int:
    speeds = common.parse_range(args.speeds)
    # the linear system is the plant's with F_N = 0, whatever --linear says
    plant = common.plant_from_args(args, float(speeds[0]), nonlinear=False)
    full = None
    if not args.no_full and args.form == "rom":
        full = common.plant_from_args(args, float(speeds[0]), nonlinear=False, form="full")
    total = len(speeds) + len(fine_speeds(speeds)) + (2 if full is not None else 0)
    with common.progress(args, "flutter: V-g", total) as tick:
        res = flutter_analysis(plant, speeds, full, progress=tick)
    with common.progress(args, "flutter: load points", 4 * len(speeds)) as tick:
        res["load_point"] = plant.config.load_point
        res["by_load_point"] = by_load_point(plant, speeds, full=not args.no_full, progress=tick)
    common.plot_if_asked(args, plot, res)
    band = _band(res["grid_mps"])
    head = f"no flutter in {band}" if res["flutter_speed_mps"] is None else \
        f"flutter speed {res['flutter_speed_mps']} m/s, frequency {res['flutter_frequency_hz']} Hz"
    lines = [f"{head} ({args.form})"]
    if "full_order" in res:
        lines.append(f"full order: {_point_text(res['full_order'], 'the 0.95-1.05 U_F bracket')}")
    for lp, r in res["by_load_point"].items():
        fo = r.get("full_order")
        lines.append(f"load point {lp:11s}: {_point_text(r, band)}"
                     + (f"; full order {_point_text(fo, band)}" if fo else "")
                     + (" (used)" if lp == res["load_point"] else ""))
    common.emit(args, res, lines)
    return 0


def _band(speeds) -> str:
    """'20-40 m/s': the airspeeds a flutter search covered."""
    return f"{float(np.min(speeds)):g}-{float(np.max(speeds)):g} m/s"


def _point_text(r: dict, band: str) -> str:
    """'38.2 m/s, 11.4 Hz', or 'no flutter in 20-40 m/s' when the search found none."""
    if r.get("flutter_speed_mps") is None:
        return f"no flutter in {band}"
    return f"{r['flutter_speed_mps']} m/s, {r['flutter_frequency_hz']} Hz"
