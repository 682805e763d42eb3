"""``./rig rms-vs-speed``: rms of w/h versus U for several gust frequencies (brief s.6).

Per (U, f): f = 0 is the natural response from a small disturbance (the LCO above
flutter, decay below); f > 0 a harmonic gust of g0 (default 0.75 deg) from the same
small disturbance, rms over the last ``window`` seconds of ``duration``.  Also the
rms velocity over h omega_F (omega_F the linear flutter frequency), the quantity
the paper compares with the tunnel.  Runs on Dask (``parallel``): chunks of speeds
per task, each task building its plant once and moving it with ``set_airspeed``.
"""
from __future__ import annotations

import argparse
import csv
import time

import numpy as np
from gust_generator.sources.factory import build_source

from . import common
from .parallel import dask_client, map_chunks, split


def _point(plant, f: float, amplitude_deg: float, duration_s: float, window_s: float,
           disturbance: float) -> dict:
    fs = 1.0 / plant.dt
    n = int(round(duration_s * fs))
    g = np.zeros(n) if f == 0 else build_source(
        {"mode": "harmonic", "frequency_hz": f, "amplitude_deg": amplitude_deg}, fs).samples(0, n, fs)
    plant.disturb_w_over_h(disturbance)
    r = plant.run(g, record_modes=False)
    nw = int(round(window_s * fs))
    if r.diverged:
        return {"rms_w_over_h": float("nan"), "rms_w_dot_m_s": float("nan"), "status": r.reason}
    return {"rms_w_over_h": common.rms(r.w_over_h[-nw:]), "rms_w_dot_m_s": common.rms(r.w_dot_m_s[-nw:]),
            "status": r.reason}


def chunk_task(job: dict) -> list:
    """One Dask task: every frequency at each of the chunk's speeds (plant built once)."""
    from ..plant import PlantConfig, build_plant
    t0 = time.perf_counter()
    cfg = PlantConfig.from_yaml(job.get("config"), nonlinear=job["nonlinear"],
                                inplane_option=job["inplane"])
    plant = build_plant(U=job["speeds"][0], config=cfg, structure=job.get("structure"))
    rows = []
    for U in job["speeds"]:
        plant.set_airspeed(U)
        for f in job["freqs"]:
            rows.append(dict(speed_mps=float(U), frequency_hz=float(f),
                             **_point(plant, f, job["amplitude_deg"], job["duration_s"],
                                      job["window_s"], job["disturbance"])))
    rows[0]["task_seconds"] = time.perf_counter() - t0
    return rows


def rms_vs_speed(speeds, freqs, amplitude_deg=0.75, duration_s=4.0, window_s=1.5, nonlinear=True,
                 inplane="modes", disturbance=0.01, scheduler=None, n_workers=2, progress=True,
                 chunks_per_worker=1, config=None, structure=None) -> dict:
    """The map {"speeds_mps", "freqs_hz", "rms_w_over_h": [f][U], ...} on Dask.

    ``progress``: a bar on stderr while the tasks complete; ``config`` / ``structure``: a
    plant.yaml / structure.yaml (paths) the workers build their plants from (default: shipped)."""
    base = dict(freqs=[float(f) for f in freqs], amplitude_deg=amplitude_deg, duration_s=duration_s,
                window_s=window_s, nonlinear=nonlinear, inplane=inplane, disturbance=disturbance,
                config=None if config is None else str(config),
                structure=None if structure is None else str(structure))
    with dask_client(scheduler, n_workers) as client:
        t0 = time.perf_counter()      # the map itself (workers build their plants inside it)
        nw = max(1, len(client.scheduler_info()["workers"]))
        jobs = [dict(base, speeds=c) for c in split([float(u) for u in speeds], nw * chunks_per_worker)]
        rows = [r for chunk in map_chunks(client, chunk_task, jobs, "rms vs U", progress) for r in chunk]
        elapsed = time.perf_counter() - t0
    speeds = sorted({r["speed_mps"] for r in rows})
    freqs = [float(f) for f in freqs]
    table = {(r["speed_mps"], r["frequency_hz"]): r for r in rows}
    return {"speeds_mps": speeds, "freqs_hz": freqs, "amplitude_deg": amplitude_deg,
            "rms_w_over_h": [[table[(u, f)]["rms_w_over_h"] for u in speeds] for f in freqs],
            "rms_w_dot_m_s": [[table[(u, f)]["rms_w_dot_m_s"] for u in speeds] for f in freqs],
            "status": [[table[(u, f)]["status"] for u in speeds] for f in freqs],
            "n_workers": nw, "seconds": elapsed,
            "task_seconds_sum": float(sum(r.get("task_seconds", 0.0) for r in rows))}


def add_velocity_scale(res: dict, flutter_frequency_hz: float, h: float) -> dict:
    """rms v / (h omega_F) at the edges (paper's experimental comparison)."""
    k = 1.0 / (h * 2 * np.pi * flutter_frequency_hz)
    res["flutter_frequency_hz"] = flutter_frequency_hz
    res["rms_velocity_over_h_omega_f"] = [[v * k for v in row] for row in res["rms_w_dot_m_s"]]
    return res


def plot(res: dict, out, name="rms_vs_speed") -> list:
    plt = common.pyplot()
    fig, ax = plt.subplots(figsize=(7, 4.5))
    U = np.array(res["speeds_mps"])
    for f, row in zip(res["freqs_hz"], res["rms_w_over_h"]):
        ax.plot(U, row, "o-", ms=3, label="natural (no gust)" if f == 0 else f"{f:g} Hz gust")
    ax.set_xlabel("U (m/s)")
    ax.set_ylabel("rms w/h")
    ax.set_title(f"rms w/h vs U, g0 = {res['amplitude_deg']} deg")
    ax.legend()
    return common.save_figure(fig, out, name)


def write_csv(res: dict, path) -> None:
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["speed_mps"] + [f"rms_w_over_h_f{f:g}Hz" for f in res["freqs_hz"]])
        for i, u in enumerate(res["speeds_mps"]):
            w.writerow([u] + [row[i] for row in res["rms_w_over_h"]])


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.epilog = "rms versus airspeed: docs/plant.md (section Results)."
    common.add_plant_arguments(parser)
    common.config_option(parser, "--freqs", "analyses.rms_freqs_hz",
                         common.T.range_of("Hz", 0.0, increasing=True, name="frequencies"), "F1,F2,...",
                         convert=common.list_text, extra="distinct, increasing; or START:STOP:STEP")
    common.config_option(parser, "--speeds", "analyses.rms_speeds_m_s", common.T.speed_list,
                         "START:STOP:STEP", convert=common.range_text,
                         extra=f"or a,b,c: distinct increasing airspeeds in [{common.T.MIN_AIRSPEED_MPS:g}, "
                               f"{common.T.MAX_AIRSPEED_MPS:g}] m/s")
    common.config_option(parser, "--amplitude-deg", "analyses.harmonic_amplitude_deg", common.T.amplitude_deg, "DEG")
    common.config_option(parser, "--duration", "analyses.rms_duration_s", common.T.seconds, "S",
                         extra="no more than fit in memory")
    common.config_option(parser, "--window", "analyses.rms_window_s", common.T.seconds, "S",
                         extra="<= --duration")
    parser.add_argument("--scheduler", default=None, metavar="ADDRESS",
                        help="address of an existing Dask scheduler (default: a local cluster)")
    parser.add_argument("--workers", type=common.T.positive_int, default=2, metavar="N",
                        help="worker processes of the local cluster (machine setting, not plant.yaml)")


@common.command("rms-vs-speed")
def run(args) -> int:
    speeds = common.parse_range(args.speeds)
    fastest, slowest = float(speeds[-1]), float(speeds[0])   # most time steps / lowest Nyquist
    common.check_run_fits("--duration", args.duration, fastest)
    common.check_run_fits("--window", args.window, slowest)
    freqs = common.parse_range(args.freqs)
    if freqs[-1] > 0:
        common.check_gust("--freqs", {"mode": "harmonic", "frequency_hz": float(freqs[-1]),
                                      "amplitude_deg": args.amplitude_deg}, slowest)
    res = rms_vs_speed(common.parse_range(args.speeds), common.parse_range(args.freqs),
                       args.amplitude_deg, args.duration, args.window, not args.linear, args.inplane,
                       scheduler=args.scheduler, n_workers=args.workers,
                       progress=common.show_progress(args), config=args.config,
                       structure=args.structure)
    from .flutter import flutter_point
    lin = common.plant_from_args(args, 30.0, nonlinear=False)
    fp = flutter_point(lin, common.grid(args.settings["analyses"]["flutter_speeds_m_s"]))
    if fp["flutter_frequency_hz"]:
        add_velocity_scale(res, fp["flutter_frequency_hz"], lin.h)
    out = common.plot_dir(args)
    if out:
        plot(res, out)
        write_csv(res, out / "rms_vs_speed.csv")
    lines = [f"{'U':>6} " + " ".join(f"{f:>9g}Hz" for f in res["freqs_hz"])]
    for i, u in enumerate(res["speeds_mps"]):
        lines.append(f"{u:6.1f} " + " ".join(f"{row[i]:11.4f}" for row in res["rms_w_over_h"]))
    common.emit(args, res, lines)
    return 0
