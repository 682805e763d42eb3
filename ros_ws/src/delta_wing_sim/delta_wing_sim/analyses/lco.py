"""``./rig lco --speed U``: the settled limit cycle without gust (brief s.6: U = 44 m/s).

The nonlinear plant starts from q = q_1 e_1 (w/h = ``disturbance`` at the
measurement point, static flow) and runs without gust; the last ``window``
seconds give rms and peak of w/h and the frequency (FFT peak refined by
parabolic interpolation; zero-crossing count as a check).  A run that diverges
reports the plant's reason.
"""
from __future__ import annotations

import argparse
import sys

import numpy as np

from . import common
from .spectrum import dominant_frequency, spectrum


def lco_response(plant, disturbance_w_over_h: float, duration_s: float, window_s: float,
                 gust=None, progress=None) -> dict:
    """Run from the disturbance; statistics of the last window (and the FFT of it).

    ``progress(n)``: called with the number of steps done (a progress bar; ``common.run_gust``)."""
    plant.disturb_w_over_h(disturbance_w_over_h)
    n = int(round(duration_s / plant.dt))
    g = np.zeros(n) if gust is None else gust
    r = common.run_gust(plant, g, progress)
    nw = max(1, int(round(window_s / plant.dt)))
    w = r.w_over_h[-nw:]
    f, amp = spectrum(w, plant.dt) if w.size >= 4 else (np.zeros(0), np.zeros(0))
    moving = w.size >= 4 and bool(np.ptp(w) > 0)   # at rest (no disturbance): no frequency
    out = {"speed_mps": plant.U, "frequency_hz": dominant_frequency(w, plant.dt) if moving else None,
           "rms_w_over_h": common.rms(w), "peak_w_over_h": float(np.max(np.abs(w))) if w.size else 0.0,
           "status": r.reason, "diverged": r.diverged}
    out["_series"] = (r.t, r.w_over_h)
    out["_spectrum"] = (f, amp)
    out["rms_w_dot_m_s"] = common.rms(r.w_dot_m_s[-nw:])
    return out


def plot(res: dict, out, name="lco") -> list:
    plt = common.pyplot()
    t, w = res["_series"]
    f, a = res["_spectrum"]
    fig, ax = plt.subplots(2, 1, figsize=(7, 6))
    ax[0].plot(t, w, lw=0.6)
    ax[0].set_xlabel("t (s)")
    ax[0].set_ylabel("w/h")
    freq = "no oscillation" if res["frequency_hz"] is None else f"f = {res['frequency_hz']:.2f} Hz"
    ax[0].set_title(f"U = {res['speed_mps']:.1f} m/s: {freq}, "
                    f"rms = {res['rms_w_over_h']:.3f}")
    ax[1].semilogy(f, a + 1e-12)
    ax[1].set_xlim(0, 100)
    ax[1].set_xlabel("f (Hz)")
    ax[1].set_ylabel("|FFT| of w/h (window)")
    return common.save_figure(fig, out, name)


def public(res: dict) -> dict:
    return {k: v for k, v in res.items() if not k.startswith("_")}


#: Largest |initial w/h| the command takes: the von Karman plate model is meant for w ~ h (brief s.2,
#: plant.yaml divergence_bound_w_over_h); at 44 m/s a start from 20 h already ends in divergence.
MAX_DISTURBANCE_W_OVER_H = 10.0


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.epilog = "The limit cycle above flutter: docs/plant.md (section Results)."
    common.add_plant_arguments(parser)
    common.config_option(parser, "--speed", "analyses.lco_speed_m_s", common.T.airspeed, "U")
    common.config_option(parser, "--disturbance", "analyses.lco_disturbance_w_over_h",
                         common.T.float_in("w/h", -MAX_DISTURBANCE_W_OVER_H, False, MAX_DISTURBANCE_W_OVER_H,
                                           name="w/h"),
                         "W_OVER_H", extra=f"within +-{MAX_DISTURBANCE_W_OVER_H:g} (a few plate thicknesses: "
                                           "the von Karman model is meant for w ~ h)")
    common.config_option(parser, "--duration", "analyses.lco_duration_s", common.T.seconds, "S",
                         extra="at least 4 time steps dt = dx/U, no more than fit in memory")
    common.config_option(parser, "--window", "analyses.lco_window_s", common.T.seconds, "S",
                         extra="<= --duration")


@common.command("lco")
def run(args) -> int:
    common.check_disturbance(args)
    common.check_run_fits("--duration", args.duration, args.speed)
    common.check_run_fits("--window", args.window, args.speed)
    plant = common.plant_from_args(args, args.speed)
    n = int(round(args.duration / plant.dt))
    with common.progress(args, f"lco at {args.speed:g} m/s", n) as tick:
        res = lco_response(plant, args.disturbance, args.duration, args.window,
                           progress=tick if common.show_progress(args) else None)
    common.plot_if_asked(args, plot, res)
    pub = public(res)
    freq = "no oscillation" if pub["frequency_hz"] is None else f"f = {pub['frequency_hz']:.3f} Hz"
    common.emit(args, pub, [f"U = {args.speed} m/s: {freq}, rms w/h = "
                            f"{pub['rms_w_over_h']:.4f}, peak w/h = {pub['peak_w_over_h']:.4f} "
                            f"({pub['status']})"])
    if pub["diverged"]:
        print(f"rig lco: the run stopped before {args.duration:g} s: {pub['status']}", file=sys.stderr)
        return 1
    return 0
