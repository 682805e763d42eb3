"""Where each box's pressure acts (issue 18 item 1): evidence for the four load points.

The brief leaves open where the vortex-lattice box load is applied (``aero.loads``: "split",
"vortex", "collocation", "centre"). Three pieces of evidence, none of which uses the paper:

* ``twod``:   2-D limit (rectangular half wing, semi-span 40 chords at the wall, root strip) of
              the project's discrete-time operators against Theodorsen's function (scipy Hankel
              functions): lift and moment about mid chord, plunge and pitch about mid chord,
              k = 0.05 ... 1, at 15 and 30 boxes per chord.
* ``ptera``:  an independent unsteady VLM, PteraSoftware 5.1.0 (ring vortices, prescribed wake,
              its own load evaluation), on the same half delta with the wall as symmetry plane:
              heave and pitch (about mid root chord) oscillation at k = omega c / 2U around the
              flutter point, first harmonic of lift and of the moment about mid root chord,
              against the project's full order (harmonic solution, 15 x 15 boxes) per load point.
              PteraSoftware is optional (tools/requirements-bench.txt); without it the part is
              reported as skipped.
* ``refine``: linear flutter speed and frequency of the full-order plant versus the lattice
              (n x n boxes, n = 15, 20, 30 by default; wake 50 n / 15 rows, i.e. the same 3.3
              chords), per load point, and a Richardson estimate of the converged value from
              the three levels (observed order p from the three, and the p = 1 estimate of the
              two finest). Full order by ``analyses.flutter.FullOrderFlutter`` (the plant's
              discrete-time eigenvalue as a 10 x 10 nonlinear eigenproblem; checked against
              the plant's Phi eigenvalues in tests/unit/test_flutter_by_load_point.py).

Prints one JSON object (figures + machine info); ``--out FILE`` also writes it (parts already in
FILE and not re-run are kept), ``--plot DIR`` writes docs/img-style PNGs (load_point_*.png).

    nice -n 10 .venv/bin/python bench/bench_load_point.py --parts twod,refine --out /tmp/lp.json
    nice -n 10 .venv/bin/python bench/bench_load_point.py --parts ptera --out /tmp/lp.json
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from machine import machine_info  # noqa: E402

from delta_wing_sim.aero import frequency, lattice, loads, pencil  # noqa: E402
from delta_wing_sim.aero import structural_coupling as sc  # noqa: E402
from delta_wing_sim.aero.system import AeroSystem  # noqa: E402
from delta_wing_sim.aero.theodorsen import section_coefficients as theodorsen_section  # noqa: E402
from delta_wing_sim.aero.theodorsen import theodorsen_function as theodorsen  # noqa: E402,F401
from delta_wing_sim.analyses.flutter import FullOrderFlutter, flutter_point  # noqa: E402
from delta_wing_sim.plant import PlantConfig, build_plant  # noqa: E402
from delta_wing_sim.structure.model import build_structure  # noqa: E402

LP = loads.LOAD_POINTS
RHO = 1.225
K_2D = (0.05, 0.1, 0.25, 0.5, 0.75, 1.0)


# -- (a) 2-D limit vs Theodorsen ------------------------------------------------------------------

def strip_lattice(nx):
    y = np.r_[0.0, np.geomspace(0.5, 40.0, 16)]
    return lattice.rectangle_lattice(1.0, 40.0, nx, y_edges=y, kmm=11 * nx)


def model_section(p, k, where, U=7.0):
    """The lattice's root-strip c_l, c_m (mid chord) in the layout of ``theodorsen_section``."""
    lat = p.lattice
    b = 0.5 * lat.chord
    z = np.exp(2j * k * lat.dx / lat.chord)          # omega dt, omega = k U / b
    om = k * U / b
    cp = sc.couple(lat, sc.RigidModes(b))
    f1, f0 = loads.section_coefficient_operators(lat, b, where, strips=[0])
    out = np.empty((2, 2), complex)
    # plunge h = b down: z_s = q0 = -b; pitch alpha = 1 rad about mid chord
    for r, th in enumerate((np.array([-1j * om * b, 0, -b, 0]), np.array([0, 1j * om, 0, 1.0]))):
        g = frequency.harmonic_response(p, z, cp.E(U) @ th)
        out[r] = ((f1 * z + f0) @ g) / np.sqrt(z)
    return out


def part_twod(levels=(15, 30)) -> dict:
    res = {"k": list(K_2D), "reference": "Theodorsen C(k), scipy.special.hankel2",
           "axis": "moment about mid chord, nose up; pitch about mid chord", "levels": {}}
    for nx in levels:
        p = pencil.build_pencil(strip_lattice(nx))
        lev = {}
        for where in LP:
            rows = {"lift_plunge": [], "moment_plunge": [], "lift_pitch": [], "moment_pitch": []}
            for k in K_2D:
                r = model_section(p, k, where) / theodorsen_section(k)
                for name, v in zip(rows, (r[0, 0], r[0, 1], r[1, 0], r[1, 1])):
                    rows[name].append({"mag_ratio": float(abs(v)),
                                       "phase_deg": float(np.degrees(np.angle(v))),
                                       "complex_error": float(abs(v - 1))})
            lev[where] = rows
        res["levels"][str(nx)] = lev
    return res


# -- (b) PteraSoftware on the delta -----------------------------------------------------------------

def ptera_run(mode, k, U, nc, ns, cycles=3, amp_deg=0.5, amp_m=0.002, tip=0.02):
    """PteraSoftware UVLM, half delta (symmetry plane y = 0), heave or pitch about mid root chord.

    Returns the first-harmonic lift (N) and moment about mid root chord (N m, nose up) of the
    HALF wing per unit motion (heave: per metre up; pitch: per rad nose up), phasor of e^{i w t}.
    """
    import pterasoftware as ps
    c = lattice.ROOT_CHORD
    L = lattice.SEMI_SPAN
    af = ps.geometry.airfoil.Airfoil(name="naca0012")            # symmetric: flat mean line
    root = ps.geometry.wing_cross_section.WingCrossSection(
        airfoil=af, num_spanwise_panels=ns, chord=c, spanwise_spacing="uniform",
        control_surface_symmetry_type="symmetric")
    tip_cs = ps.geometry.wing_cross_section.WingCrossSection(
        airfoil=af, num_spanwise_panels=None, chord=tip * c,
        Lp_Wcsp_Lpp=((1 - tip) * c, (1 - tip) * L, 0.0), spanwise_spacing=None,
        control_surface_symmetry_type="symmetric")
    # apex at x = -c/2: the geometry origin (moment centre CgP1) is the mid root chord
    wing = ps.geometry.wing.Wing(wing_cross_sections=[root, tip_cs], Ler_Gs_Cgs=(-c / 2, 0, 0),
                                 symmetric=True, symmetryNormal_G=(0, 1, 0),
                                 symmetryPoint_G_Cg=(0, 0, 0), num_chordwise_panels=nc,
                                 chordwise_spacing="uniform")
    ap = ps.geometry.airplane.Airplane(wings=[wing], s_ref=c * L, c_ref=c, b_ref=2 * L)
    w = ap.wings[0]
    om = 2 * k * U / c
    T = 2 * np.pi / om
    if mode == "pitch":      # + rotation about geometry +y (y starboard, z up): trailing edge down
        kw = dict(ampAngles_Gs_to_Wn_ixyz=(0, amp_deg, 0), periodAngles_Gs_to_Wn_ixyz=(0, T, 0),
                  rotationPointOffset_Gs_Ler=(c / 2, 0, 0))
        amp = np.radians(amp_deg)
    else:                    # heave, geometry z up
        kw = dict(ampLer_Gs_Cgs=(0, 0, amp_m), periodLer_Gs_Cgs=(0, 0, T))
        amp = amp_m
    wcs = [ps.movements.wing_cross_section_movement.WingCrossSectionMovement(
        base_wing_cross_section=x) for x in w.wing_cross_sections]
    wm = ps.movements.wing_movement.WingMovement(base_wing=w, wing_cross_section_movements=wcs, **kw)
    am = ps.movements.airplane_movement.AirplaneMovement(base_airplane=ap, wing_movements=[wm])
    op = ps.operating_point.OperatingPoint(rho=RHO, vCg__E=U, alpha=0.0)
    dt = (c / nc) / U                                          # wake rows as long as the panels
    n = int(round(cycles * T / dt))
    mv = ps.movements.movement.Movement(
        airplane_movements=[am],
        operating_point_movement=ps.movements.operating_point_movement.OperatingPointMovement(
            base_operating_point=op),
        delta_time=dt, num_steps=n, max_wake_rows=8 * nc)
    pr = ps.problems.UnsteadyProblem(movement=mv, only_final_results=False)
    sol = ps.unsteady_ring_vortex_lattice_method.UnsteadyRingVortexLatticeMethodSolver(pr)
    sol.run(prescribed_wake=True, show_progress=False)
    ts, lift, mom = [], [], []
    for st in range(pr.first_results_step, sol.num_steps):
        a = sol.steady_problems[st].airplanes[0]
        if a.forces_W is None:
            continue
        ts.append(st * mv.delta_time)
        lift.append(-a.forces_W[2])           # wind axes: z down
        mom.append(a.moments_W_CgP1[1])       # about +y of x-forward/z-down axes: nose up
    ts, lift, mom = (np.asarray(v) for v in (ts, lift, mom))
    last = ts > ts[-1] - T                                     # the last cycle
    A = np.column_stack([np.ones(last.sum()), np.cos(om * ts[last]), np.sin(om * ts[last])])
    out = []
    for y in (lift, mom):
        co = np.linalg.lstsq(A, y[last], rcond=None)[0]
        # motion amp sin(w t) = Re(-i amp e^{iwt}); response Re((a - i b) e^{iwt})
        out.append(complex(co[1] - 1j * co[2]) / (-1j * amp) / 2.0)   # half wing
    return out, n


def project_delta(model_lat_p, k, U, where):
    """Project full order (harmonic), half delta: lift, moment about mid root chord per unit
    heave (m, up) and pitch (rad, nose up about mid root chord) -> {mode: (L, M)}."""
    lat, p = model_lat_p
    c = lat.chord
    om = 2 * k * U / c
    z = np.exp(1j * om * lat.dx / U)
    cp = sc.couple(lat, sc.RigidModes(0.5 * c), where)
    out = {}
    for mode, th in (("heave", np.array([1j * om, 0, 1.0, 0])), ("pitch", np.array([0, 1j * om, 0, 1.0]))):
        g = frequency.harmonic_response(p, z, cp.E(U) @ th)
        q = RHO * U * U * ((cp.F1 * z + cp.F0) @ g) / np.sqrt(z)
        out[mode] = (complex(q[0]), complex(q[1]))
    return out


def part_ptera(ks=(0.4, 0.6, 0.8), U=38.7, meshes=((10, 12),), fine=(16, 12), fine_k=0.6) -> dict:
    try:
        import pterasoftware as ps
    except ImportError as exc:
        return {"skipped": f"pterasoftware not installed ({exc}); pip install -r tools/requirements-bench.txt"}
    lat = lattice.delta_lattice(15)
    p = pencil.build_pencil(lat)
    cases = []
    runs = [(nc, ns, k) for nc, ns in meshes for k in ks]
    if fine:
        runs.append((fine[0], fine[1], fine_k))
    for nc, ns, k in runs:
        for mode in ("heave", "pitch"):
            t = time.perf_counter()
            (Lp, Mp), n = ptera_run(mode, k, U, nc, ns)
            el = time.perf_counter() - t
            row = {"mode": mode, "k": k, "U_mps": U, "f_hz": k * U / (np.pi * lat.chord),
                   "ptera_mesh": [nc, ns], "ptera_steps": n, "ptera_s": round(el, 1),
                   "ptera": {"lift": [Lp.real, Lp.imag], "moment": [Mp.real, Mp.imag]}, "project": {}}
            for where in LP:
                Lm, Mm = project_delta((lat, p), k, U, where)[mode]
                row["project"][where] = {
                    "lift": [Lm.real, Lm.imag], "moment": [Mm.real, Mm.imag],
                    "lift_ratio_mag": abs(Lm / Lp), "lift_phase_deg": float(np.degrees(np.angle(Lm / Lp))),
                    "moment_ratio_mag": abs(Mm / Mp),
                    "moment_phase_deg": float(np.degrees(np.angle(Mm / Mp))),
                    "moment_complex_error": abs(Mm - Mp) / abs(Mp),
                    # moment per lift as a lever (centre of pressure ahead of mid root chord),
                    # project minus Ptera, in root chords: the load point's own measure
                    "cp_offset_chord": abs(Mm / Lm - Mp / Lp) / lat.chord}
            cases.append(row)
            print(f"ptera {mode} k={k} mesh {nc}x{ns}: {el:.0f} s", file=sys.stderr, flush=True)
    return {"version": ps.__version__ if hasattr(ps, "__version__") else "5.1.0",
            "setup": "half delta, symmetry plane y = 0, NACA0012 mean line (flat), tip chord 0.02 c, "
                     "uniform panels, prescribed wake 8 chords, dt = panel length / U, 3 cycles, "
                     "first harmonic of the last cycle; amplitudes 0.5 deg, 2 mm",
            "project": "full order harmonic solution, 15 x 15 boxes", "cases": cases}


# -- (c) refinement ---------------------------------------------------------------------------------

def richardson(n, u):
    """Observed order p from three levels h = 1/n and the converged estimates."""
    h = 1.0 / np.asarray(n, float)
    u = np.asarray(u, float)
    out = {"p1_estimate": float(u[-1] + (u[-1] - u[-2]) * h[-1] / (h[-2] - h[-1]))}
    if u.size < 3:
        return out
    d1, d2 = u[-2] - u[-3], u[-1] - u[-2]
    h = h[-3:]
    u = u[-3:]
    if d1 * d2 > 0:
        from scipy.optimize import brentq
        # u = u_inf + a h^p  ->  d2/d1 = (h1^p - h2^p)/(h0^p - h1^p)
        def g(p):
            return (h[1] ** p - h[2] ** p) / (h[0] ** p - h[1] ** p) - d2 / d1
        try:
            pp = brentq(g, 0.05, 8.0)
            a = d2 / (h[2] ** pp - h[1] ** pp)
            out.update(observed_order=float(pp), estimate=float(u[2] - a * h[2] ** pp))
        except ValueError:
            out.update(observed_order=None, estimate=None)
    else:
        out.update(observed_order=None, estimate=None, note="not monotone")
    return out


def part_refine(levels=(15, 20, 30)) -> dict:
    model = build_structure()
    eig = None
    res = {"levels": list(levels), "by_load_point": {}, "seconds": {}}
    for where in LP:
        system = AeroSystem(model, load_point=where, eigen=eig)
        eig = system.eigen_analysis()
        rom = build_plant(U=38.0, config=PlantConfig(nonlinear=False, load_point=where), model=model,
                         system=system)
        guess = flutter_point(rom, np.arange(30.0, 50.01, 1.0))
        rows = []
        U0, s0 = guess["flutter_speed_mps"], None
        for n in levels:
            t = time.perf_counter()
            fo = FullOrderFlutter(model, AeroSystem(model, lattice.delta_lattice(n), load_point=where),
                                  rho=RHO)
            r = fo.flutter(U0, s0=s0, rom_plant=rom if s0 is None else None)
            rows.append({"n": n, "flutter_speed_mps": r["flutter_speed_mps"],
                         "flutter_frequency_hz": r["flutter_frequency_hz"]})
            res["seconds"][f"{where}_{n}"] = round(time.perf_counter() - t, 1)
            U0, s0 = r["flutter_speed_mps"], r["s"]
            print(f"refine {where} n={n}: {rows[-1]}", file=sys.stderr, flush=True)
        res["by_load_point"][where] = {
            "rom_15": guess, "levels": rows,
            "speed_extrapolation": richardson(levels, [r["flutter_speed_mps"] for r in rows]),
            "frequency_extrapolation": richardson(levels, [r["flutter_frequency_hz"] for r in rows])}
    return res


# -- plots ------------------------------------------------------------------------------------------

def plots(res: dict, out: Path) -> list:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    out.mkdir(parents=True, exist_ok=True)
    files = []
    if "twod" in res:
        tw = res["twod"]
        k = np.array(tw["k"])
        fig, ax = plt.subplots(2, 2, figsize=(9, 6.5), sharex=True)
        for j, q in enumerate(("moment_plunge", "moment_pitch")):
            for where in LP:
                for nx, ls in (("15", "-"), ("30", ":")):
                    rows = tw["levels"][nx][where][q]
                    lab = f"{where} {nx}" if j == 0 else None
                    ax[0, j].plot(k, [r["mag_ratio"] for r in rows], ls, label=lab,
                                  color=f"C{LP.index(where)}")
                    ax[1, j].plot(k, [r["phase_deg"] for r in rows], ls, color=f"C{LP.index(where)}")
            rows = tw["levels"]["15"]["split"][q.replace("moment", "lift")]
            ax[0, j].plot(k, [r["mag_ratio"] for r in rows], "k--", lw=0.8, label="lift (all) 15" if j == 0 else None)
            ax[1, j].plot(k, [r["phase_deg"] for r in rows], "k--", lw=0.8)
            ax[0, j].set_title(f"2-D {q.replace('_', ', ')} / Theodorsen (mid chord)")
            ax[1, j].set_xlabel("k = omega b / U")
        ax[0, 0].set_ylabel("|model / Theodorsen|")
        ax[1, 0].set_ylabel("phase error (deg)")
        ax[0, 0].legend(fontsize=7, ncol=2)
        fig.tight_layout()
        p = out / "load_point_theodorsen.png"
        fig.savefig(p, dpi=110)
        plt.close(fig)
        files.append(p)
    if "refine" in res:
        rf = res["refine"]
        fig, ax = plt.subplots(1, 2, figsize=(9, 3.8))
        for where in LP:
            d = rf["by_load_point"][where]
            lv = sorted(d["levels"] + rf.get("extra_levels", {}).get(where, []), key=lambda r: r["n"])
            h = [1.0 / r["n"] for r in lv]
            c = f"C{LP.index(where)}"
            ax[0].plot(h, [r["flutter_speed_mps"] for r in lv], "o-", color=c, label=where)
            ax[1].plot(h, [r["flutter_frequency_hz"] for r in lv], "o-", color=c)
            e = d["speed_extrapolation"].get("p1_estimate")
            if e:
                ax[0].plot([0, 1.0 / d["levels"][-1]["n"]], [e, d["levels"][-1]["flutter_speed_mps"]], ":", color=c)
            e = d["frequency_extrapolation"].get("p1_estimate")
            if e:
                ax[1].plot([0, 1.0 / d["levels"][-1]["n"]], [e, d["levels"][-1]["flutter_frequency_hz"]], ":", color=c)
        for a in ax:
            a.set_xlabel("1 / n (boxes per root chord)")
            a.set_xlim(left=0)
        ax[0].set_ylabel("U_F (m/s), full order")
        ax[1].set_ylabel("f_F (Hz)")
        ax[0].legend(fontsize=8)
        ax[0].set_title("full-order flutter vs lattice n x n (dotted: p = 1 from 20, 30)", fontsize=9)
        fig.tight_layout()
        p = out / "load_point_refinement.png"
        fig.savefig(p, dpi=110)
        plt.close(fig)
        files.append(p)
    if "ptera" in res and "cases" in res["ptera"]:
        cases = [c for c in res["ptera"]["cases"] if c["ptera_mesh"] == res["ptera"]["cases"][0]["ptera_mesh"]]
        fig, ax = plt.subplots(2, 2, figsize=(9, 6.5), sharex=True)
        for j, mode in enumerate(("heave", "pitch")):
            cs = [c for c in cases if c["mode"] == mode]
            k = [c["k"] for c in cs]
            for where in LP:
                col = f"C{LP.index(where)}"
                ax[0, j].plot(k, [c["project"][where]["cp_offset_chord"] for c in cs], "o-", color=col, label=where)
                ax[1, j].plot(k, [c["project"][where]["moment_ratio_mag"] for c in cs], "o-", color=col)
            ax[1, j].plot(k, [c["project"]["split"]["lift_ratio_mag"] for c in cs], "k--", lw=0.8, label="lift (all)")
            ax[0, j].set_title(f"delta, {mode}: project vs PteraSoftware 10x12", fontsize=9)
            ax[1, j].set_xlabel("k = omega c_root / 2U")
        ax[0, 0].set_ylabel("|M/L (project) - M/L (Ptera)| / c")
        ax[1, 0].set_ylabel("|M project / M Ptera| (mid root chord)")
        ax[1, 0].legend(fontsize=7)
        ax[0, 0].legend(fontsize=7)
        fig.tight_layout()
        p = out / "load_point_ptera.png"
        fig.savefig(p, dpi=110)
        plt.close(fig)
        files.append(p)
    return files


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--parts", default="twod,refine,ptera",
                    help="comma list of twod, ptera, refine (default all)")
    ap.add_argument("--levels", default="15,20,30", help="boxes per root chord for refine (default 15,20,30)")
    ap.add_argument("--out", default=None, help="JSON file to write (parts not re-run are kept)")
    ap.add_argument("--plot", default=None, help="directory for load_point_*.png")
    a = ap.parse_args()
    res = {}
    if a.out and Path(a.out).exists():
        res = json.loads(Path(a.out).read_text())
    parts = [s for s in a.parts.split(",") if s]
    for part in parts:
        t = time.perf_counter()
        if part == "twod":
            res["twod"] = part_twod()
        elif part == "ptera":
            res["ptera"] = part_ptera()
        elif part == "refine":
            res["refine"] = part_refine(tuple(int(v) for v in a.levels.split(",")))
        elif part != "none":
            raise SystemExit(f"bench_load_point: unknown part {part!r}")
        res.setdefault("seconds", {})[part] = round(time.perf_counter() - t, 1)
    res["machine"] = machine_info()
    text = json.dumps(res, indent=1)
    if a.out:
        Path(a.out).write_text(text)
    if a.plot:
        plots(res, Path(a.plot))
    print(text)


if __name__ == "__main__":
    main()
