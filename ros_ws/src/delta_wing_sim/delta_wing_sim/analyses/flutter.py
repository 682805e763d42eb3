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
    ax[0].set_title(f"V-g / V-f (ROM); U_F = {res['flutter_speed_mps']:.2f} m/s")
    p = out / "flutter_vg_vf.png"
    fig.tight_layout()
    fig.savefig(p, dpi=110)
    plt.close(fig)
    return [p]


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.epilog = "Results and V-g / V-f plots: docs/plant.md (section Results)."
    common.add_plant_arguments(parser)
    parser.add_argument("--speeds", metavar="START:STOP:STEP", type=common.T.range_of("m/s", 0.0, True),
                        default=common.FromConfig("analyses.flutter_speeds_m_s", common.range_text),
                        help=common.key_help("analyses.flutter_speeds_m_s", "or a,b,c"))
    parser.add_argument("--no-full", action="store_true",
                        help="skip the full-order check of the flutter point (0.95 and 1.05 U_F)")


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
    out = common.plot_dir(args)
    if out:
        plot(res, out)
    lines = [f"flutter speed {res['flutter_speed_mps']} m/s, frequency {res['flutter_frequency_hz']} Hz "
             f"({args.form})"]
    if "full_order" in res:
        lines.append(f"full order: {res['full_order']['flutter_speed_mps']} m/s, "
                     f"{res['full_order']['flutter_frequency_hz']} Hz")
    common.emit(args, res, lines)
    return 0
