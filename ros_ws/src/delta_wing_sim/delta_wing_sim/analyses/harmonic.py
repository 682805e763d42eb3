"""``./rig harmonic``: harmonic-gust frequency response stepping up then down (brief s.6).

Each frequency step starts from the previous steady state (``continuation``);
rms of w/h over a window of whole periods after ``settle`` seconds.  The FFT of
each steady response is summarised by the amplitudes at f, 2f and 3f (``fft``
in the JSON); ``--plot`` writes the two branches and the 3f/f ratio.
``branch_separation`` measures how far the two branches are apart (max |up - down|
rms over the common frequencies, and over the up peak), the quantity behind the
brief's question at which gust amplitude the branches separate.
"""
from __future__ import annotations

import argparse
import sys

import numpy as np

from . import common
from .continuation import up_down


def harmonic_response(plant, freqs, amplitude_deg: float, settle_s: float, measure_s: float,
                      progress=None) -> dict:
    """{"up": [[f, rms]...], "down": [[f, rms]...], "fft": {...}, ...} (issue 5 keys).

    ``progress(n)``: called once per frequency step (2 len(freqs) in all)."""
    r = up_down(plant, freqs, amplitude_deg, settle_s, measure_s, progress=progress)
    res = {"up": [[x["frequency_hz"], x["rms"]] for x in r["up"]],
           "down": [[x["frequency_hz"], x["rms"]] for x in r["down"]],
           "fft": {b: [[x["frequency_hz"], x["a1"], x["a2"], x["a3"]] for x in r[b]]
                   for b in ("up", "down")},
           "speed_mps": plant.U, "amplitude_deg": amplitude_deg,
           "linear": not plant.config.nonlinear, "inplane_option": plant.config.inplane_option,
           "settle_s": settle_s, "measure_s": measure_s,
           "status": {b: r[b][-1]["status"] for b in ("up", "down")}}
    res.update(summary(res))
    return res


def summary(res: dict) -> dict:
    """Resonance of each branch and the branch separation."""
    up, dn = np.array(res["up"], float), np.array(res["down"], float)
    d = dict(zip(dn[:, 0], dn[:, 1]))
    # steps both branches reached (a stopped step's rms is NaN)
    common_f = [f for f, u in up if f in d and np.isfinite(abs(u - d[f]))]
    diff = np.array([abs(u - d[f]) for f, u in up if f in common_f])

    def peak(b):   # a branch whose every step stopped (diverged) has no peak
        ok = np.isfinite(b[:, 1])
        if not ok.any():
            return [None, None], float("nan")
        m = int(np.nanargmax(b[:, 1]))
        return [float(b[m, 0]), float(b[m, 1])], float(b[m, 1])

    (up_peak, up_max), (down_peak, _) = peak(up), peak(dn)
    k = int(np.argmax(diff)) if diff.size else 0
    return {"up_peak": up_peak, "down_peak": down_peak,
            "branch_separation": {"max_abs_rms_difference": float(diff[k]) if diff.size else None,
                                  "at_frequency_hz": float(common_f[k]) if diff.size else None,
                                  # no response (g0 = 0): no peak to be relative to
                                  "relative_to_up_peak": float(diff[k] / up_max)
                                  if diff.size and up_max > 0 else None}}


def plot(res: dict, out, name="harmonic", lin: dict | None = None) -> list:
    plt = common.pyplot()
    fig, ax = plt.subplots(2, 1, figsize=(7, 7), sharex=True)
    up, dn = np.array(res["up"]), np.array(res["down"])
    ax[0].plot(up[:, 0], up[:, 1], "o-", ms=3, label="up")
    ax[0].plot(dn[:, 0], dn[:, 1], "s--", ms=3, mfc="none", label="down")
    if lin is not None:
        lu = np.array(lin["up"])
        ax[0].plot(lu[:, 0], lu[:, 1], "k:", label="linear (F_N = 0)")
    ax[0].set_ylabel("rms w/h")
    ax[0].legend()
    ax[0].set_title(f"U = {res['speed_mps']} m/s, g0 = {res['amplitude_deg']} deg"
                    f"{' (linear)' if res['linear'] else ''}, in-plane {res['inplane_option']}")
    fu = np.array(res["fft"]["up"])
    ratio = np.divide(fu[:, 3], fu[:, 1], out=np.full(len(fu), np.nan), where=fu[:, 1] > 0)
    ax[1].semilogy(fu[:, 0], ratio, "o-", ms=3, label="a(3f)/a(f), up")
    ax[1].set_xlabel("gust frequency (Hz)")
    ax[1].set_ylabel("3f / f amplitude")
    ax[1].legend()
    return common.save_figure(fig, out, name)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.epilog = ("The harmonic-gust branches and when they separate: docs/plant.md (sections "
                     "Results and 'When do the up and down branches separate?').")
    common.add_plant_arguments(parser)
    common.config_option(parser, "--speed", "analyses.harmonic_speed_m_s", common.T.airspeed, "U")
    common.config_option(parser, "--amplitude-deg", "analyses.harmonic_amplitude_deg", common.T.amplitude_deg, "DEG")
    common.config_option(parser, "--freqs", "analyses.harmonic_freqs_hz",
                         common.T.range_of("Hz", 0.0, increasing=True, name="frequencies"),
                         "START:STOP:STEP", convert=common.range_text,
                         extra="or a,b,c of distinct increasing values")
    common.config_option(parser, "--settle", "analyses.harmonic_settle_s", common.T.float_in("s", 0.0), "S")
    common.config_option(parser, "--measure", "analyses.harmonic_measure_s", common.T.seconds, "S")


@common.command("harmonic")
def run(args) -> int:
    freqs = common.parse_range(args.freqs)
    freqs = freqs[freqs > 0]
    if not freqs.size:
        raise ValueError(f"--freqs: no frequency > 0 Hz in {args.freqs} (0 Hz, no gust, is skipped)")
    # one step at the lowest frequency is the longest (whole periods in the measure window)
    period = 1.0 / float(freqs[0])
    common.check_run_fits("--measure", args.measure, args.speed)
    common.check_run_fits("--settle" if period <= args.measure else
                          f"--freqs (a step at {freqs[0]:g} Hz measures one whole period) / --settle",
                          args.settle + max(args.measure, period), args.speed)
    common.check_gust("--freqs", {"mode": "harmonic", "frequency_hz": float(freqs[-1]),
                                  "amplitude_deg": args.amplitude_deg}, args.speed)
    plant = common.plant_from_args(args, args.speed)
    with common.progress(args, "harmonic: up and down", 2 * len(freqs)) as tick:
        res = harmonic_response(plant, freqs, args.amplitude_deg, args.settle, args.measure,
                                progress=tick)
    stopped = {b: s for b, s in res["status"].items() if s != "ok"}
    if not stopped:
        common.plot_if_asked(args, plot, res)
    bs = res["branch_separation"]

    def pk(p):
        return "none (stopped)" if p[1] is None else f"{p[1]:.4f} rms w/h at {p[0]} Hz"
    common.emit(args, res, [
        f"up peak {pk(res['up_peak'])}; down peak {pk(res['down_peak'])}",
        "max |up - down| = " + ("none (no common steps)" if bs["max_abs_rms_difference"] is None else
                                f"{bs['max_abs_rms_difference']:.4f} at {bs['at_frequency_hz']} Hz")])
    if stopped:
        print("rig harmonic: the run stopped: " + "; ".join(f"{b} branch: {s}" for b, s in stopped.items()),
              file=sys.stderr)
        return 1
    return 0
