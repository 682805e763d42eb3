"""``./rig sweep``: response to a linear frequency-sweep gust, its envelopes and the averaged-envelope
frequency response (brief s.5-6; paper case 0 <-> 40 Hz over T = 2.8 s, g0 = 0.75 deg).

Envelopes: the upper (lower) envelope interpolates the local maxima (minima) of w/h;
the averaged envelope is half their difference, an amplitude.  It is mapped to
frequency through the sweep's instantaneous frequency f(t) = f1 + (f2 - f1) t / T
(the gust_generator source's ``instantaneous_frequency_hz``) and averaged in bins of
``bin_hz``.  The gust is the gust_generator 'sweep-up' / 'sweep-down' source; the run
continues ``tail_s`` after the sweep ends.
"""
from __future__ import annotations

import argparse
import sys

import numpy as np
from gust_generator.sources.factory import build_source

from . import common


def envelopes(t, w):
    """(upper, lower, averaged amplitude) on t from the local extrema of w."""
    i_max = np.flatnonzero((w[1:-1] > w[:-2]) & (w[1:-1] >= w[2:])) + 1
    i_min = np.flatnonzero((w[1:-1] < w[:-2]) & (w[1:-1] <= w[2:])) + 1
    if i_max.size < 2 or i_min.size < 2:
        z = np.zeros_like(w)
        return z, z, z
    up = np.interp(t, t[i_max], w[i_max])
    lo = np.interp(t, t[i_min], w[i_min])
    return up, lo, 0.5 * (up - lo)


def sweep_response(plant, direction: str, amplitude_deg: float, duration_s: float, f_low: float,
                   f_high: float, tail_s: float = 0.2, bin_hz: float = 0.5,
                   disturbance_w_over_h: float = 0.0, progress=None) -> dict:
    """Run the sweep from rest (or from a disturbance, e.g. above flutter) and analyse it.

    ``progress(n)``: called with the number of steps done (a progress bar; ``common.run_gust``)."""
    mode = "sweep-up" if direction == "up" else "sweep-down"
    f1, f2 = (f_low, f_high) if direction == "up" else (f_high, f_low)
    fs = 1.0 / plant.dt
    src = build_source({"mode": mode, "amplitude_deg": amplitude_deg, "duration_s": duration_s,
                        "f_start_hz": f1, "f_end_hz": f2}, fs)
    n = int(round((duration_s + tail_s) * fs))
    g = src.samples(0, n, fs)
    if disturbance_w_over_h:
        plant.disturb_w_over_h(disturbance_w_over_h)
    else:
        plant.reset()
    r = common.run_gust(plant, g, progress)
    t, w = r.t, r.w_over_h
    up, lo, amp = envelopes(t, w)
    inside = t <= duration_s
    finst = f1 + (f2 - f1) * np.clip(t, 0, duration_s) / duration_s
    k = int(np.argmax(np.where(inside, amp, -1)))
    edges = np.arange(min(f1, f2), max(f1, f2) + bin_hz / 2, bin_hz)
    fr = []
    for a, b in zip(edges[:-1], edges[1:]):
        sel = inside & (finst >= a) & (finst < b)
        if sel.any():
            fr.append([float(0.5 * (a + b)), float(np.mean(amp[sel]))])
    return {"peak_time_s": float(t[k]), "peak_frequency_hz": float(finst[k]),
            "peak_amplitude_w_over_h": float(amp[k]), "frequency_response": fr,
            "direction": direction, "speed_mps": plant.U, "amplitude_deg": amplitude_deg,
            "status": r.reason, "_series": (t, w, up, lo, amp, finst)}


def plot(res: dict, out, name=None) -> list:
    plt = common.pyplot()
    t, w, up, lo, amp, finst = res["_series"]
    fig, ax = plt.subplots(2, 1, figsize=(7, 7))
    ax[0].plot(t, w, lw=0.4, label="w/h")
    ax[0].plot(t, up, "r", lw=0.8, label="envelopes")
    ax[0].plot(t, lo, "r", lw=0.8)
    ax[0].axvline(res["peak_time_s"], color="k", ls=":")
    ax[0].set_xlabel("t (s)")
    ax[0].set_ylabel("w/h")
    ax[0].legend(loc="upper right")
    ax[0].set_title(f"sweep {res['direction']}, U = {res['speed_mps']} m/s, g0 = {res['amplitude_deg']} deg")
    fr = np.array(res["frequency_response"])
    ax[1].plot(fr[:, 0], fr[:, 1], "o-", ms=3)
    ax[1].set_xlabel("f(t) (Hz)")
    ax[1].set_ylabel("averaged envelope amplitude w/h")
    return common.save_figure(fig, out, name or 'sweep_' + res['direction'])


def public(res):
    return {k: v for k, v in res.items() if not k.startswith("_")}


TAIL_S = 0.2   # the run continues this long after the sweep ends (sweep_response's default)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.epilog = "The sweep-gust response and its envelopes: docs/plant.md (section Results)."
    common.add_plant_arguments(parser)
    common.config_option(parser, "--speed", "analyses.harmonic_speed_m_s", common.T.airspeed, "U")
    parser.add_argument("--direction", choices=("up", "down"), default="up",
                        help="sweep from f-low to f-high (up) or back (down)")
    common.config_option(parser, "--amplitude-deg", "analyses.harmonic_amplitude_deg", common.T.amplitude_deg, "DEG")
    common.config_option(parser, "--duration", "analyses.sweep_duration_s", common.T.seconds, "S",
                         extra="no more than fit in memory")
    common.config_option(parser, "--f-low", "analyses.sweep_f_low_hz", common.T.float_in("Hz", 0.0), "HZ")
    common.config_option(parser, "--f-high", "analyses.sweep_f_high_hz", common.T.hertz, "HZ")


@common.command("sweep")
def run(args) -> int:
    # the sweep source's arrays (time, phase, frequency) on top of the run's
    common.check_run_fits("--duration", args.duration + TAIL_S, args.speed, 2 * common.BYTES_PER_STEP)
    common.check_gust("--f-high", {"mode": "sweep-up", "amplitude_deg": args.amplitude_deg,
                                   "duration_s": args.duration, "f_start_hz": args.f_low,
                                   "f_end_hz": args.f_high}, args.speed)
    plant = common.plant_from_args(args, args.speed)
    n = int(round((args.duration + TAIL_S) / plant.dt))
    with common.progress(args, f"sweep {args.direction}", n) as tick:
        res = sweep_response(plant, args.direction, args.amplitude_deg, args.duration, args.f_low,
                             args.f_high, TAIL_S,
                             progress=tick if common.show_progress(args) else None)
    common.plot_if_asked(args, plot, res)
    pub = public(res)
    common.emit(args, pub, [f"sweep {args.direction}: envelope peak {pub['peak_amplitude_w_over_h']:.4f} "
                            f"w/h at t = {pub['peak_time_s']:.3f} s (f = {pub['peak_frequency_hz']:.2f} Hz)"
                            + ("" if pub["status"] == "ok" else f" ({pub['status']})")])
    if pub["status"] != "ok":
        print(f"rig sweep: the run stopped before the sweep's end: {pub['status']}", file=sys.stderr)
        return 1
    return 0
