"""Frequency stepping ("continuation in frequency") of a harmonically forced system (brief s.6).

The paper's procedure: the gust frequency is stepped up, then down; each step
starts from the steady state the previous one reached, so a hysteretic system
stays on its branch until the branch ends (fold) and then jumps.  The gust is a
gust_generator harmonic source (one source of truth for the gust signal) with its
phase continued across steps, so a frequency change does not kick the system.
Works with anything that has ``dt``, ``run(gust) -> result`` (``w_over_h``,
``status``, ``reason``): the wing ``Plant`` and the Duffing reference.
"""
from __future__ import annotations

import math

import numpy as np
from gust_generator.sources.factory import build_source

from .spectrum import amplitude_at


def branch(system, freqs, amplitude_deg: float, settle_s: float, measure_s: float,
           keep_series: bool = False, progress=None) -> list[dict]:
    """Step through ``freqs`` in the given order from the system's current state.

    ``progress(n)``: called once per frequency step (a progress bar)."""
    fs = 1.0 / system.dt
    phase = 0.0
    out = []
    for f in freqs:
        f = float(f)
        # whole periods in the window, so rms and single-bin amplitudes are unbiased
        periods = max(1, round(measure_s * f))
        n_meas = int(round(periods / f * fs)) if f > 0 else int(round(measure_s * fs))
        n = int(round(settle_s * fs)) + n_meas
        src = build_source({"mode": "harmonic", "frequency_hz": f, "amplitude_deg": amplitude_deg,
                            "phase_rad": phase}, fs)
        g = src.samples(0, n, fs)
        phase = math.fmod(phase + 2 * math.pi * f * n / fs, 2 * math.pi)
        r = system.run(g, record_modes=False)
        row = {"frequency_hz": f, "status": r.reason}
        if r.status != 0:
            row.update(rms=float("nan"), a1=float("nan"), a2=float("nan"), a3=float("nan"))
            out.append(row)
            if progress is not None:
                progress(len(freqs) - len(out) + 1)   # the steps left are not run
            break
        w = r.w_over_h[-n_meas:]
        row.update(rms=float(np.sqrt(np.mean(w * w))), mean=float(np.mean(w)),
                   a1=amplitude_at(w, system.dt, f), a2=amplitude_at(w, system.dt, 2 * f),
                   a3=amplitude_at(w, system.dt, 3 * f))
        if keep_series:
            row["series"] = w.copy()
        out.append(row)
        if progress is not None:
            progress(1)
    return out


def up_down(system, freqs, amplitude_deg: float, settle_s: float, measure_s: float,
            keep_series: bool = False, progress=None) -> dict:
    """Up branch from rest, then the down branch continuing from the up branch's last state.

    ``progress(n)``: called once per frequency step of either branch (2 len(freqs) in all)."""
    freqs = np.sort(np.asarray(freqs, float))
    system.reset()
    up = branch(system, freqs, amplitude_deg, settle_s, measure_s, keep_series, progress)
    down = branch(system, freqs[::-1], amplitude_deg, settle_s, measure_s, keep_series, progress)
    return {"up": up, "down": down}
