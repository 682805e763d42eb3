"""`./rig modes`: natural frequencies, calibrated E and cubic stiffening of the plate (issue 3).

Prints a table (rich) of the transverse frequencies against the paper's, the calibrated Young's
modulus, the first in-plane frequencies and the stiffening ratio F_N,1 / (omega_1^2 q_1) at
w/h = 1 at the measurement point for both in-plane options (physics brief s.2). --json prints
  {"frequencies_hz": [...], "youngs_modulus_pa": ..., "n_modes": ...,
   "inplane_frequencies_hz": [...], "stiffening_ratio_mode1": {"modes": ..., "exact": ...},
   "mesh": {...}}
--plot DIR writes PNGs of the first transverse and in-plane mode shapes. --convergence adds
the m_xy convergence study of the stiffening ratio (table; with --plot also a PNG; with --json
an extra top-level key "mxy_convergence").
Also runnable as `python -m delta_wing_sim.analyses.modes_report`.
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np
from deltawing_contract import cli_types as T

#: Paper's theoretical natural frequencies (physics brief s.1), Hz.
PAPER_HZ = [7.47, 29.61, 33.84, 70.27, 83.78, 107.01, 132.95, 143.91, 153.67, 180.58]


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.epilog = ("The plate model, its calibration and the in-plane truncation: "
                     "docs/structure.md. The plant builds its structure from the same file.")
    parser.add_argument("--json", action="store_true", help="print the results as JSON")
    parser.add_argument("--plot", metavar="DIR", type=T.output_dir, help="write mode-shape PNGs into DIR")
    from . import common
    common.add_config_arguments(parser)   # --config plant.yaml (checked, as every analysis), --structure
    parser.add_argument("--no-cache", action="store_true", help="rebuild, ignore the disk cache")
    parser.add_argument("--convergence", action="store_true",
                        help="also study the stiffening ratio versus m_xy (about 30 s)")


def _build(params, use_cache: bool, quiet: bool):
    """Both in-plane variants; a rich progress bar on stderr while a build runs."""
    from delta_wing_sim.structure import cache
    from delta_wing_sim.structure.model import build_structures

    variants = [params, params.replace(inplane_option="exact")]
    cached = use_cache and all(cache.cache_path("structure", cache.model_key(p)).exists()
                               for p in variants)
    if cached or quiet:
        models = build_structures(variants, use_cache=use_cache)
    else:
        from rich.console import Console
        from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

        with Progress(TextColumn("[bold]structure[/] {task.description}"), BarColumn(),
                      TimeElapsedColumn(), console=Console(stderr=True), transient=True) as bar:
            task = bar.add_task("building", total=1.0)
            models = build_structures(
                variants, use_cache=use_cache,
                progress=lambda stage, frac: bar.update(task, completed=frac, description=stage))
    return models[variants[0]], models[variants[1]]


def report(model, exact) -> dict:
    """The JSON-able summary (keys as issue 3 specifies)."""
    mesh = {k: v for k, v in model.mesh_info.items() if k != "build_seconds"}
    return {
        "frequencies_hz": [float(f) for f in model.frequencies_hz],
        "youngs_modulus_pa": float(model.youngs_modulus_pa),
        "n_modes": int(model.n_modes),
        "inplane_frequencies_hz": [float(f) for f in model.inplane_frequencies_hz],
        "stiffening_ratio_mode1": {"modes": model.stiffening_ratio(),
                                   "exact": exact.stiffening_ratio()},
        "mesh": mesh,
    }


def _print_table(model, rep: dict) -> None:
    from rich.console import Console
    from rich.table import Table

    console = Console()
    p = model.params
    t = Table(title="Delta-wing plate: transverse modes (Argyris Kirchhoff plate)")
    for col in ("mode", "f [Hz]", "paper [Hz]", "f_k/f_1", "paper f_k/f_1", "ratio error"):
        t.add_column(col, justify="right")
    f = rep["frequencies_hz"]
    for k, fk in enumerate(f):
        pk = PAPER_HZ[k] if k < len(PAPER_HZ) else None
        r, pr = fk / f[0], (pk / PAPER_HZ[0] if pk else None)
        t.add_row(str(k + 1), f"{fk:.2f}", f"{pk:.2f}" if pk else "-", f"{r:.4f}",
                  f"{pr:.4f}" if pr else "-", f"{100 * (r / pr - 1):+.2f}%" if pr else "-")
    console.print(t)
    calib = (f"calibrated to f_1 = {p.target_first_frequency_hz} Hz"
             if p.target_first_frequency_hz is not None else "as given")
    console.print(f"Young's modulus E = {rep['youngs_modulus_pa'] / 1e9:.4f} GPa ({calib}; "
                  f"rho = {p.density_kg_m3} kg/m^3, h = {p.thickness_m * 1e3:.5f} mm, "
                  f"nu = {p.poisson})")
    console.print("in-plane (plane stress) frequencies [Hz]: "
                  + ", ".join(f"{x:.0f}" for x in rep["inplane_frequencies_hz"]))
    s = rep["stiffening_ratio_mode1"]
    console.print(f"stiffening ratio F_N,1/(omega_1^2 q_1) at w/h = 1, point "
                  f"(x/c, y/L) = ({p.measurement_x_frac}, {p.measurement_y_frac}):  "
                  f"modes (m_xy = {p.m_xy}, {p.inplane_basis}) = {s['modes']:.4g},  "
                  f"exact = {s['exact']:.4g}")
    m = rep["mesh"]
    console.print(f"mesh: {m['n_triangles']} triangles, {m['n_plate_dofs']} Argyris dofs, "
                  f"{m['n_inplane_dofs']} {m['inplane_element']} dofs")


def write_plots(model, directory: Path, n_transverse: int = 6, n_inplane: int = 4) -> list:
    """PNGs of the first transverse mode shapes and in-plane mode shapes; returns the paths."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.tri import Triangulation

    directory.mkdir(parents=True, exist_ok=True)
    x, y = model.mesh_points
    tri = Triangulation(x, y, model.mesh_triangles.T)
    W = model.mode_values(x, y)
    paths = []
    nt = min(n_transverse, model.n_modes)
    fig, axes = plt.subplots(2, (nt + 1) // 2, figsize=(3.2 * ((nt + 1) // 2), 6.4), squeeze=False)
    for k, ax in enumerate(axes.flat):
        if k >= nt:
            ax.axis("off")
            continue
        lim = np.abs(W[k]).max()
        ax.tricontourf(tri, W[k], levels=21, cmap="RdBu_r", vmin=-lim, vmax=lim)
        ax.tricontour(tri, W[k], levels=[0.0], colors="k", linewidths=0.8)
        ax.set_title(f"mode {k + 1}: {model.frequencies_hz[k]:.2f} Hz")
        ax.set_aspect("equal")
        ax.plot([model.params.clamp_start_frac * model.root_chord_m,
                 model.params.clamp_end_frac * model.root_chord_m], [0, 0], "k-", lw=4)
    fig.suptitle("Transverse modes (clamp: thick line; x streamwise, y spanwise)")
    fig.tight_layout()
    paths.append(directory / "transverse_modes.png")
    fig.savefig(paths[-1], dpi=120)
    plt.close(fig)

    ni = min(n_inplane, model.inplane_shapes.shape[0])
    fig, axes = plt.subplots(1, ni, figsize=(3.4 * ni, 3.6), squeeze=False)
    for k, ax in enumerate(axes.flat):
        u, v = model.inplane_shapes[k]
        mag = np.hypot(u, v)
        s = 0.08 * model.root_chord_m / mag.max()
        ax.tricontourf(tri, mag, levels=21, cmap="viridis")
        ax.triplot(Triangulation(x + s * u, y + s * v, model.mesh_triangles.T), "w-", lw=0.2)
        ax.set_title(f"in-plane {k + 1}: {model.inplane_frequencies_hz[k]:.0f} Hz")
        ax.set_aspect("equal")
    fig.suptitle("In-plane (plane stress) modes: |u| and deformed mesh")
    fig.tight_layout()
    paths.append(directory / "inplane_modes.png")
    fig.savefig(paths[-1], dpi=120)
    plt.close(fig)
    return paths


CONVERGENCE_M_XY = (1, 2, 5, 10, 20, 40, 80, 160)


def _print_convergence(conv: dict, m_paper: int) -> None:
    from rich.console import Console
    from rich.table import Table

    t = Table(title="Stiffening ratio F_N,1/(omega_1^2 q_1) at w/h = 1 versus m_xy")
    for col in ("m_xy", "split: a, b independent (n_inplane)", "vector: (u, v) modes",
                "split / exact", "vector / exact"):
        t.add_column(col, justify="right")
    ex = conv["exact"]
    for i, m in enumerate(conv["m_xy"]):
        rs, rv = conv["ratio"]["split"][i], conv["ratio"]["vector"][i]
        mark = " (paper)" if m == m_paper else ""
        t.add_row(f"{m}{mark}", f"{rs:.4g} ({conv['n_inplane']['split'][i]})", f"{rv:.4g}",
                  f"{rs / ex:.0f}", f"{rv / ex:.0f}")
    t.add_row("exact", f"{ex:.4g}", f"{ex:.4g}", "1", "1")
    Console().print(t)


def write_convergence_plot(conv: dict, path: Path, m_paper: int = 10) -> Path:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    m = np.array(conv["m_xy"])
    for basis, style, label in (("split", "o-", "modes, split basis (u = sum a_i U_i, v = sum b_j V_j)"),
                                ("vector", "s--", "modes, vector basis ((u, v) = sum a_i Phi_i)")):
        ax.loglog(m, conv["ratio"][basis], style, label=label)
    ax.axhline(conv["exact"], color="k", lw=1, label=f"exact condensation ({conv['exact']:.2g})")
    ax.axvline(m_paper, color="grey", lw=0.8, ls=":")
    ax.text(m_paper * 1.05, ax.get_ylim()[1] * 0.5, "paper: m_xy = 10", color="grey")
    ax.set_xlabel("number of in-plane natural modes m_xy")
    ax.set_ylabel("F_N,1 / (omega_1^2 q_1) at w/h = 1")
    ax.set_title("Cubic stiffening of mode 1 vs in-plane truncation")
    ax.legend(fontsize=8, loc="lower left")
    ax.grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def run(args: argparse.Namespace) -> int:
    from deltawing_contract.settings import SettingsError

    from delta_wing_sim.structure.params import load_structure_params

    from .common import load_config
    try:
        load_config(getattr(args, "config", None))   # checked like every analysis (the plate is --structure's)
        params = load_structure_params(getattr(args, "structure", None))
    except SettingsError as exc:
        print(f"rig modes: {exc}", file=sys.stderr)
        return 2
    model, exact = _build(params, not args.no_cache, quiet=args.json)
    rep = report(model, exact)
    conv = None
    if getattr(args, "convergence", False):
        from delta_wing_sim.structure.convergence import mxy_convergence
        conv = mxy_convergence(params, CONVERGENCE_M_XY)
    if args.json:
        print(json.dumps(rep if conv is None else dict(rep, mxy_convergence=conv), indent=2))
    else:
        _print_table(model, rep)
        if conv is not None:
            _print_convergence(conv, 10)
    if args.plot:
        paths = write_plots(model, Path(args.plot))
        if conv is not None:
            paths.append(write_convergence_plot(conv, Path(args.plot) / "stiffening_vs_mxy.png"))
        if not args.json:
            for p in paths:
                print(f"wrote {p}")
    return 0





def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="rig modes", description=__doc__.splitlines()[0])
    add_arguments(parser)
    return run(parser.parse_args(argv))


if __name__ == "__main__":
    sys.exit(main())
