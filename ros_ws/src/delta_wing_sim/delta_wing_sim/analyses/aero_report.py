"""``./rig aero``: vortex-lattice facts of the default delta lattice (issue 4).

Prints the steady lift slope (wall image, true half-wing area), the lattice
size, the retained ROM eigenvalues (discrete-time z, R_a = plant.yaml rom_modes, greedy rule of
``aero.rom`` applied to the gust input and rigid plunge/pitch loads) and the
ROM-vs-full-order error on the paper's sweep gust for several R_a.  The
eigen-analysis is cached on disk (``aero.cache``), so a second run is fast.
Also runnable as ``python -m delta_wing_sim.analyses.aero_report``.
"""
from __future__ import annotations

import argparse
import json
import sys
import time

from ..aero import analysis, cache, lattice, pencil, rom
from . import common


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.epilog = ("The vortex lattice and its reduced-order model: docs/plant.md (sections "
                     "The discrete-time system, Results).")
    common.add_config_arguments(parser)
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.add_argument("--ra", type=common.T.positive_int, metavar="N", default=common.FromConfig("plant.rom_modes"),
                        help=common.key_help("plant.rom_modes", "the reported eigenvalues and the "
                                             "R_a the plant runs with"))


def report() -> dict:
    t0 = time.perf_counter()
    lat = lattice.delta_lattice()
    p = pencil.build_pencil(lat)
    ea, hit = cache.cached_eigen_analysis(p)
    t_eig = time.perf_counter() - t0
    if RA > ea.z.size:   # was clipped silently: R_a = 100000 reported as if retained
        raise ValueError(f"--ra: the lattice has {ea.z.size} aerodynamic modes to retain, got {RA}")
    ls = analysis.lift_slope(lat)
    errs = analysis.rom_error_study(p, ea, ra_list=sorted({1, 3, 5, 9, 15, 25, RA}))
    return {
        "lift_slope_per_rad": ls["per_rad"],
        "lift_slope_per_rad_staircase_area": ls["per_rad_staircase_area"],
        "n_wing": lat.n_wing,
        "n_wake": lat.n_wake,
        "R_a": RA,
        "eigenvalues": errs[RA]["eigenvalues"],
        "mode_selection": "greedy, for the convected gust input and rigid plunge/pitch "
                          "generalised forces over 0 < omega dt <= 0.35 (aero.rom)",
        "rom_error": {
            "case": "sweep gust 0->40 Hz, 2.8 s, 0.75 deg, U = 20 m/s; relative L2 error "
                    "of lift and pitching moment vs full order (static correction on)",
            "by_R_a": {str(k): {"lift": v["lift"], "moment": v["moment"]} for k, v in errs.items()},
        },
        "cache_hit": hit,
        "seconds": {"lattice_and_eigen": t_eig, "total": time.perf_counter() - t0},
    }


#: R_a of the report; run() sets it from --ra, whose default is plant.yaml plant.rom_modes (the
#: plant's R_a). rom.DEFAULT_RA is only the library's default for direct calls.
RA = rom.DEFAULT_RA


@common.command("aero")
def run(args: argparse.Namespace) -> int:
    global RA
    RA = int(getattr(args, "ra", None) or args.settings["plant"]["rom_modes"])
    r = report()
    if getattr(args, "json", False):
        print(json.dumps(r))
        return 0
    print(f"delta lattice: {r['n_wing']} wing + {r['n_wake']} wake boxes")
    print(f"lift slope CL_alpha = {r['lift_slope_per_rad']:.4f} /rad (true half-wing area), "
          f"{r['lift_slope_per_rad_staircase_area']:.4f} /rad (staircase area)")
    print(f"retained eigenvalues (R_a = {RA}):")
    for re_, im_ in r["eigenvalues"]:
        print(f"  {re_:+.5f} {im_:+.5f}i")
    print("ROM error vs full order (sweep gust):")
    for k, v in r["rom_error"]["by_R_a"].items():
        print(f"  R_a = {k:>3}: lift {100 * v['lift']:6.2f} %  moment {100 * v['moment']:6.2f} %")
    print(f"eigen-analysis {'cached' if r['cache_hit'] else 'computed'}; "
          f"total {r['seconds']['total']:.2f} s")
    return 0


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="aero_report", description=__doc__.splitlines()[0])
    add_arguments(parser)
    return run(parser.parse_args(argv))


if __name__ == "__main__":
    sys.exit(main())
