"""``./rig paper --out DIR``: every theoretical figure of the paper (docs/plant.md) as PNG + CSV + index.md.

One step per figure group, each drawing on the analysis modules with the speeds, amplitudes,
frequencies and times of plant.yaml's ``analyses`` section (``--config FILE``: a plant.yaml in
place of the shipped one):

- ``harmonic``: frequency response at the harmonic speed (nonlinear up/down vs linear, 3f ratio);
- ``fft``: response and FFT of steady responses to single-frequency gusts;
- ``sweep``: sweep responses up/down with envelopes, and the averaged-envelope frequency
  response against the harmonic one;
- ``lco``: the LCO above flutter and its gust cases (harmonic gusts from the disturbance);
- ``lco-harmonic``, ``lco-sweep``, ``lco-fft``: the cases at the LCO speed that start from the
  developed natural LCO (see "44 m/s cases" below): the harmonic response stepped up and down
  with its jumps, the sweeps up and down with envelope-versus-frequency curves, and the FFTs of
  harmonic responses;
- ``rms-vs-speed``: rms w/h versus U (Dask);
- ``flutter``: V-g / V-f;
- ``branches``: the amplitude at which the up and down branches separate;
- ``inplane``: the in-plane model comparison ('modes' vs 'exact').
"""
from __future__ import annotations

import argparse
import csv
import json
import sys
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np
from gust_generator.sources.factory import build_source

from ..plant import build_plant
from ..plant.plant import Plant, PlantConfig, load_config
from . import branches, common, continuation, flutter, harmonic, lco, rms_map, sweep
from .spectrum import amplitude_at, spectrum

DPI = 110
FLUTTER_CSV_BRANCHES = 4   # aeroelastic branches written to flutter_vg_vf.csv


# --- helpers ----------------------------------------------------------------------------------
def _csv(path: Path, header, rows) -> None:
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(header)
        w.writerows(rows)


def _series_fig(out: Path, name: str, t, w, dt, title: str, fmax: float) -> None:
    """Time history and the FFT of its second half (up to fmax Hz); CSV of the time history."""
    plt = common.pyplot()
    f, a = spectrum(w[len(w) // 2:], dt)
    fig, ax = plt.subplots(2, 1, figsize=(7, 6))
    ax[0].plot(t, w, lw=0.5)
    ax[0].set_xlabel("t (s)")
    ax[0].set_ylabel("w/h")
    ax[0].set_title(title)
    ax[1].semilogy(f, a + 1e-9)
    ax[1].set_xlim(0, fmax)
    ax[1].set_xlabel("f (Hz)")
    ax[1].set_ylabel("|FFT| (second half)")
    fig.tight_layout()
    fig.savefig(out / f"{name}.png", dpi=DPI)
    plt.close(fig)
    _csv(out / f"{name}.csv", ["t_s", "w_over_h"], zip(t, w))


def _gust_run(plant, cfg: dict, duration: float, disturbance: float):
    fs = 1.0 / plant.dt
    n = int(round(duration * fs))
    g = build_source(cfg, fs).samples(0, n, fs)
    if disturbance:
        plant.disturb_w_over_h(disturbance)
    else:
        plant.reset()
    r = plant.run(g, record_modes=False)
    return r.t, r.w_over_h, r.reason


def _harmonic_gust(f_hz: float, amplitude_deg: float) -> dict:
    return {"mode": "harmonic", "frequency_hz": float(f_hz), "amplitude_deg": float(amplitude_deg)}


def _ms(U: float) -> str:
    return f"{U:g}ms"


# --- the run's settings and shared state -------------------------------------------------------
@dataclass
class Paper:
    """What every step reads: the output directory, plant.yaml's analyses section, the plant
    options, the shared structural model and lattice, and results later steps reuse."""

    out: Path
    d: dict
    plant_config: PlantConfig
    quick: bool = False
    scheduler: str | None = None
    results: dict = field(default_factory=dict)
    _base: object = None
    _lco_plant: object = None

    @classmethod
    def from_config(cls, out: Path, config=None, quick=False, scheduler=None) -> "Paper":
        """Settings from plant.yaml (or ``config``, a file of the same form)."""
        return cls(Path(out), dict(load_config(config)["analyses"]), PlantConfig.from_yaml(config),
                   quick, scheduler)

    @property
    def U_harmonic(self) -> float:
        return float(self.d["harmonic_speed_m_s"])

    @property
    def U_lco(self) -> float:
        return float(self.d["lco_speed_m_s"])

    @property
    def g0(self) -> float:
        return float(self.d["harmonic_amplitude_deg"])

    def plant(self, U: float, **overrides):
        """A plant at U from the run's plant options; the structural model, the lattice and the
        aerodynamic ROM are built once (the ROM is rescaled to U as Plant.set_airspeed does, equal
        to a fresh one: test_plant_core; the in-plane option 'exact' needs its own model and gets one)."""
        if self._base is None:
            self._base = build_plant(config=self.plant_config, U=self.U_harmonic)
        if overrides.get("inplane_option", self.plant_config.inplane_option) != self.plant_config.inplane_option:
            return build_plant(config=self.plant_config, U=U, **overrides)
        if set(overrides) <= {"nonlinear"}:      # structure-side options only: the same aero form
            return Plant(self._base.model, self._base.system, replace(self.plant_config, U=float(U), **overrides),
                         aero=self._base._base)
        return build_plant(config=self.plant_config, U=U, model=self._base.model, system=self._base.system,
                           **overrides)

    def harmonic_freqs(self) -> np.ndarray:
        """The harmonic frequency steps (quick: the coarser step), from the first step up (no 0 Hz)."""
        _, stop, step = self.d["harmonic_freqs_hz"]
        if self.quick:
            step = self.d["paper_quick_harmonic_step_hz"]
        return common.grid([step, stop, step])

    def harmonic(self, plant) -> dict:
        return harmonic.harmonic_response(plant, self.harmonic_freqs(), self.g0, self.d["harmonic_settle_s"],
                                          self.d["harmonic_measure_s"])

    def lco_plant(self):
        """The plant at the LCO speed, built once for the steps there (each sets its state first)."""
        if self._lco_plant is None:
            self._lco_plant = self.plant(self.U_lco)
        return self._lco_plant

    def natural_lco(self) -> dict:
        """The natural LCO at the LCO speed (step_lco's result, or the same run made here)."""
        if "lco" not in self.results:
            d = self.d
            self.results["lco"] = lco.lco_response(self.lco_plant(), d["lco_disturbance_w_over_h"],
                                                   d["lco_duration_s"], d["lco_window_s"])
        return self.results["lco"]

    def developed_lco(self, plant) -> None:
        """Put ``plant`` (at the LCO speed) on the developed natural LCO: the state after the
        unforced run of paper_44_lco_settle_s from lco_disturbance_w_over_h (run once, cached)."""
        if "_lco_state" not in self.results:
            plant.disturb_w_over_h(self.d["lco_disturbance_w_over_h"])
            plant.run(np.zeros(int(round(self.d["paper_44_lco_settle_s"] / plant.dt))), record_modes=False)
            self.results["_lco_state"] = plant.get_state()
        plant.set_state(self.results["_lco_state"])


# --- the steps: each writes its figures and returns [(file stem, description)] ---------------
def step_harmonic(p: Paper) -> list[tuple[str, str]]:
    """Harmonic frequency response, nonlinear up/down against linear; 3f/f ratio."""
    rn = p.harmonic(p.plant(p.U_harmonic))
    rl = p.harmonic(p.plant(p.U_harmonic, nonlinear=False))
    p.results["harmonic_nonlinear"], p.results["harmonic_linear"] = rn, rl
    name = f"harmonic_{_ms(p.U_harmonic)}"
    harmonic.plot(rn, p.out, name, lin=rl)
    _csv(p.out / f"{name}.csv", ["f_hz", "rms_up", "rms_down", "rms_linear", "a3_over_a1_up"],
         [[u[0], u[1], dn[1], li[1], fu[3] / fu[1]] for u, dn, li, fu in
          zip(rn["up"], rn["down"][::-1], rl["up"], rn["fft"]["up"])])
    return [(name, f"Harmonic gust {p.g0:g} deg at {p.U_harmonic:g} m/s, frequency stepped up then down "
             f"(settle {p.d['harmonic_settle_s']} s, rms over {p.d['harmonic_measure_s']} s): nonlinear up peak "
             f"{rn['up_peak'][1]:.3f} at {rn['up_peak'][0]} Hz vs linear {rl['up_peak'][1]:.3f} at "
             f"{rl['up_peak'][0]} Hz; lower panel: 3f/f amplitude ratio.")]


def step_fft(p: Paper) -> list[tuple[str, str]]:
    """Steady responses to single-frequency gusts and their FFTs (the f and 3f components)."""
    plant, idx = p.plant(p.U_harmonic), []
    for f in p.d["paper_fft_freqs_hz"]:
        t, w, why = _gust_run(plant, _harmonic_gust(f, p.g0), p.d["paper_fft_duration_s"], 0.0)
        name = f"fft_{_ms(p.U_harmonic)}_{f:g}hz"
        _series_fig(p.out, name, t, w, plant.dt, f"{p.U_harmonic:g} m/s, {f:g} Hz gust, {p.g0:g} deg ({why})",
                    p.d["paper_fft_max_hz"])
        idx.append((name, f"Response and FFT (second half) to a {f:g} Hz gust at {p.U_harmonic:g} m/s: "
                    "the f and 3f components."))
    return idx


def step_sweep(p: Paper) -> list[tuple[str, str]]:
    """Sweeps up and down with envelopes; averaged envelopes against the harmonic response."""
    rn = p.results.get("harmonic_nonlinear") or p.harmonic(p.plant(p.U_harmonic))
    plant, ms, idx = p.plant(p.U_harmonic), _ms(p.U_harmonic), []
    T, f_lo, f_hi = p.d["sweep_duration_s"], p.d["sweep_f_low_hz"], p.d["sweep_f_high_hz"]
    plt = common.pyplot()
    fig, ax = plt.subplots(figsize=(7, 4.5))
    env_rows = []
    for direction in ("up", "down"):
        s = sweep.sweep_response(plant, direction, p.g0, T, f_lo, f_hi)
        name = f"sweep_{direction}_{ms}"
        sweep.plot(s, p.out, name)
        t, w, up, lo, amp, finst = s["_series"]
        _csv(p.out / f"{name}.csv", ["t_s", "f_inst_hz", "w_over_h", "env_up", "env_low", "avg_env"],
             zip(t, finst, w, up, lo, amp))
        a = np.array(s["frequency_response"])
        ax.plot(a[:, 0], a[:, 1], label=f"sweep {direction}: averaged envelope")
        env_rows += [[direction, f, v] for f, v in s["frequency_response"]]
        idx.append((name, f"Sweep {direction} {f_lo:g}<->{f_hi:g} Hz over {T:g} s, {p.g0:g} deg, "
                    f"{p.U_harmonic:g} m/s: envelope peak {s['peak_amplitude_w_over_h']:.3f} at "
                    f"t = {s['peak_time_s']:.3f} s (f = {s['peak_frequency_hz']:.2f} Hz)."))
    for b, st in (("up", "-"), ("down", "--")):
        h = np.array(rn[b])
        ax.plot(h[:, 0], np.sqrt(2) * h[:, 1], "k" + st, lw=0.8, label=f"harmonic {b} (sqrt2 rms)")
    ax.set_xlabel("frequency (Hz)")
    ax.set_ylabel("amplitude w/h")
    ax.legend(fontsize=8)
    fig.tight_layout()
    name = f"sweep_vs_harmonic_{ms}"
    fig.savefig(p.out / f"{name}.png", dpi=DPI)
    plt.close(fig)
    _csv(p.out / f"{name}.csv", ["series", "f_hz", "amplitude_w_over_h"],
         env_rows + [[f"harmonic_{b}", f, np.sqrt(2) * v] for b in ("up", "down") for f, v in rn[b]])
    idx.append((name, "Averaged sweep envelopes mapped through f(t) against the "
                "harmonic response (amplitude = sqrt(2) rms)."))
    return idx


def _lco_gust_cases(p: Paper) -> list[tuple[str, dict, float, str]]:
    """(file stem, gust source config, run length [s], description) of the gust cases at the LCO speed."""
    d, ms = p.d, _ms(p.U_lco)
    cases = []
    for f, a, dur in zip(d["paper_lco_gust_freqs_hz"], d["paper_lco_gust_amplitudes_deg"],
                         d["paper_lco_gust_durations_s"]):
        stem = f"lco_{ms}_gust_{f:g}hz" + ("" if a == p.g0 else f"_{a:g}deg")
        cases.append((stem, _harmonic_gust(f, a), dur, f"{f:g} Hz gust, {a:g} deg"))
    return cases


def step_lco(p: Paper) -> list[tuple[str, str]]:
    """The natural LCO above flutter, then harmonic-gust cases started from the same disturbance."""
    d, plant = p.d, p.lco_plant()
    r = lco.lco_response(plant, d["lco_disturbance_w_over_h"], d["lco_duration_s"], d["lco_window_s"])
    p.results["lco"] = r
    t, w = r["_series"]
    name = f"lco_{_ms(p.U_lco)}"
    _series_fig(p.out, name, t, w, plant.dt, f"LCO {p.U_lco:g} m/s: {r['frequency_hz']:.2f} Hz, rms "
                f"{r['rms_w_over_h']:.3f}, peak {r['peak_w_over_h']:.3f}", d["paper_fft_max_hz"])
    idx = [(name, f"Natural LCO at {p.U_lco:g} m/s from w/h = {d['lco_disturbance_w_over_h']}: "
            f"f = {r['frequency_hz']:.2f} Hz, rms w/h = {r['rms_w_over_h']:.3f}, "
            f"peak = {r['peak_w_over_h']:.3f}.")]
    window = d["paper_lco_gust_window_s"]
    for stem, cfg, dur, text in _lco_gust_cases(p):
        t, w, why = _gust_run(plant, cfg, dur, d["lco_disturbance_w_over_h"])
        rms_last = common.rms(w[-int(round(window / plant.dt)):])
        _series_fig(p.out, stem, t, w, plant.dt, f"{p.U_lco:g} m/s, {text} ({why})", d["paper_fft_max_hz"])
        idx.append((stem, f"{p.U_lco:g} m/s from the LCO disturbance, {text}; rms w/h of the last "
                    f"{window:g} s {rms_last:.3f} (natural LCO {r['rms_w_over_h']:.3f}); run status: {why}."))
    return idx


# --- 44 m/s cases from the developed natural LCO ------------------------------------------------
ENVELOPE_BIN_HZ = 0.5   # envelope-to-frequency bins (sweep.sweep_response's bin_hz)
LCO_LINE_BAND_HZ = 1.5  # the LCO line of an FFT: largest line of lco_part within this of the natural f
MIN_PERIODS = 2         # gust periods a harmonic step's window needs for its LCO part (_lco_part_rms)


def lco_part(w, dt: float, f: float) -> np.ndarray:
    """What of ``w`` breaks the half-wave symmetry of a forced response: the LCO, where it survives.

    The plate and the flow are symmetric under w -> -w, g -> -g, and a sine gust has
    g(t + 1/2f) = -g(t); a response with that symmetry (the gust's own periodic response) holds only
    the odd harmonics (2k+1) f. Even harmonics, a mean and lines off the harmonics need the
    self-excited motion. ``w`` spans whole periods of f (the harmonic steps' window), so the odd
    harmonics are the DFT bins at odd multiples of the number of periods; those are removed."""
    x = np.asarray(w, float)
    periods = int(round(x.size * dt * f))
    X = np.fft.rfft(x)
    if periods >= 1:
        X[periods::2 * periods] = 0.0
    return np.fft.irfft(X, x.size)


def _from_lco(p: Paper, plant, cfg: dict, run_s: float):
    """Run from the developed LCO; the gust ``cfg`` switched on at paper_44_gust_on_s, run_s after it.
    (t, gust angle [deg], w/h, status); t = 0 is the start on the developed LCO."""
    fs = 1.0 / plant.dt
    n_on, n = int(round(p.d["paper_44_gust_on_s"] * fs)), int(round(run_s * fs))
    g = np.concatenate([np.zeros(n_on), build_source(cfg, fs).samples(0, n, fs)])
    p.developed_lco(plant)
    r = plant.run(g, record_modes=False)
    return r.t, np.rad2deg(g[:r.n_steps]), r.w_over_h, r.reason


def _zero_crossing_frequency(t, w) -> float:
    x = w - np.mean(w)
    up = np.flatnonzero((x[:-1] < 0) & (x[1:] >= 0))
    return float((up.size - 1) / (t[up[-1]] - t[up[0]])) if up.size > 2 else float("nan")


def _before_gust(p: Paper, t, w) -> dict:
    """rms, peak and frequency (zero crossings) of w/h before the gust is switched on."""
    sel = t < p.d["paper_44_gust_on_s"]
    return {"rms": common.rms(w[sel]), "peak": float(np.max(np.abs(w[sel]))),
            "frequency_hz": _zero_crossing_frequency(t[sel], w[sel])}


def _bands(freqs, mask) -> list[list[float]]:
    """Contiguous runs of True in mask as [first, last] frequencies."""
    out, start = [], None
    for i, m in enumerate(mask):
        if m and start is None:
            start = i
        if start is not None and (not m or i == len(mask) - 1):
            end = i if m else i - 1
            out.append([float(freqs[start]), float(freqs[end])])
            start = None
    return out


def jumps(freqs, up, down, fraction: float) -> list[dict]:
    """Bistable bands of a stepped response (|up - down| > fraction of the larger branch peak) and
    the jump each branch makes at the band's edge: the up branch leaves it at its top (to the next
    step up), the down branch at its bottom (to the next step down)."""
    freqs, up, down = (np.asarray(x, float) for x in (freqs, up, down))
    peak = np.nanmax(np.concatenate([up, down]))
    two = np.abs(up - down) > fraction * peak
    out = []
    for lo, hi in _bands(freqs, two):
        i, j = int(np.flatnonzero(freqs == lo)[0]), int(np.flatnonzero(freqs == hi)[0])
        row = {"bistable_hz": [lo, hi]}
        if j + 1 < freqs.size:
            row["up_jump"] = {"from_hz": hi, "to_hz": float(freqs[j + 1]), "rms": [float(up[j]), float(up[j + 1])]}
        if i >= 1:
            row["down_jump"] = {"from_hz": lo, "to_hz": float(freqs[i - 1]),
                                "rms": [float(down[i]), float(down[i - 1])]}
        out.append(row)
    return out


def _lco_part_rms(row: dict, dt: float) -> float:
    """rms of lco_part over a harmonic step's window; NaN where the window holds fewer than
    MIN_PERIODS gust periods (one period puts every DFT bin on a harmonic of f: nothing resolved)."""
    if "series" not in row or round(row["series"].size * dt * row["frequency_hz"]) < MIN_PERIODS:
        return float("nan")
    return common.rms(lco_part(row["series"], dt, row["frequency_hz"]))


def lco_harmonic_response(p: Paper, amplitude_deg: float) -> dict:
    """Harmonic gust stepped up then down at the LCO speed from the developed LCO, the state carried
    from step to step (continuation.branch); rms, the gust line a1 and the rms of lco_part per step."""
    d, plant = p.d, p.lco_plant()
    freqs = p.harmonic_freqs()
    p.developed_lco(plant)
    res = {}
    for b, fs in (("up", freqs), ("down", freqs[::-1])):
        rows = continuation.branch(plant, fs, amplitude_deg, d["harmonic_settle_s"], d["harmonic_measure_s"],
                                   keep_series=True)
        by_f = {r["frequency_hz"]: r for r in rows}
        res[b] = np.array([[by_f[f]["rms"], by_f[f]["a1"], _lco_part_rms(by_f[f], plant.dt)]
                           if f in by_f else [np.nan] * 3 for f in freqs])
        res[f"status_{b}"] = rows[-1]["status"]
    nat = p.natural_lco()["rms_w_over_h"]
    res.update(freqs=freqs, amplitude_deg=amplitude_deg,
               jumps=jumps(freqs, res["up"][:, 0], res["down"][:, 0], d["paper_44_jump_fraction"]),
               locked={b: _bands(freqs, res[b][:, 2] < d["paper_44_lock_fraction"] * nat) for b in ("up", "down")})
    return res


def _jump_text(js) -> str:
    if not js:
        return "no bistable step (up and down branches coincide within the jump fraction)"
    parts = []
    for j in js:
        lo, hi = j["bistable_hz"]
        t = f"two steady states at {lo:g}" + (f"-{hi:g}" if hi != lo else "") + " Hz"
        if "up_jump" in j:
            u = j["up_jump"]
            t += f"; up jumps {u['from_hz']:g} -> {u['to_hz']:g} Hz (rms {u['rms'][0]:.3f} -> {u['rms'][1]:.3f})"
        if "down_jump" in j:
            u = j["down_jump"]
            t += f"; down jumps {u['from_hz']:g} -> {u['to_hz']:g} Hz (rms {u['rms'][0]:.3f} -> {u['rms'][1]:.3f})"
        parts.append(t)
    return "; ".join(parts)


def _band_text(bands) -> str:
    return ", ".join(f"{a:g}-{b:g}" if a != b else f"{a:g}" for a, b in bands) + " Hz" if bands else "none"


def step_lco_harmonic(p: Paper) -> list[tuple[str, str]]:
    """Harmonic frequency response at the LCO speed, stepped up and down from the developed LCO, jumps marked."""
    d, idx, ms = p.d, [], _ms(p.U_lco)
    nat = p.natural_lco()
    p.results["lco_harmonic"] = {}
    plt = common.pyplot()
    for a in d["paper_44_harmonic_amplitudes_deg"]:
        r = lco_harmonic_response(p, a)
        p.results["lco_harmonic"][a] = r
        f, up, dn = r["freqs"], r["up"], r["down"]
        fig, ax = plt.subplots(2, 1, figsize=(7, 7), sharex=True)
        ax[0].plot(f, up[:, 0], "o-", ms=3, label="up")
        ax[0].plot(f, dn[:, 0], "s--", ms=3, mfc="none", label="down")
        ax[0].axhline(nat["rms_w_over_h"], color="k", ls=":", lw=0.8, label="natural LCO")
        for j in r["jumps"]:
            lo, hi = j["bistable_hz"]
            ax[0].axvspan(lo - 0.1, hi + 0.1, color="orange", alpha=0.3)
            for key, style in (("up_jump", "C0"), ("down_jump", "C1")):
                if key in j:
                    u = j[key]
                    ax[0].annotate("", xy=(u["to_hz"], u["rms"][1]), xytext=(u["from_hz"], u["rms"][0]),
                                   arrowprops=dict(arrowstyle="->", color=style, lw=1.5))
        ax[0].set_ylabel("rms w/h")
        ax[0].legend(fontsize=8)
        ax[0].set_title(f"U = {p.U_lco:g} m/s from the developed LCO, g0 = {a:g} deg: stepped up then down "
                        "(jumps: arrows)", fontsize=9)
        ax[1].semilogy(f, up[:, 2] + 1e-6, "o-", ms=3, label="up")
        ax[1].semilogy(f, dn[:, 2] + 1e-6, "s--", ms=3, mfc="none", label="down")
        ax[1].axhline(nat["rms_w_over_h"], color="k", ls=":", lw=0.8, label="natural LCO rms")
        ax[1].axhline(d["paper_44_lock_fraction"] * nat["rms_w_over_h"], color="r", ls=":", lw=0.8,
                      label="quenched below")
        ax[1].set_xlabel("gust frequency (Hz)")
        ax[1].set_ylabel("rms w/h of the LCO part")
        ax[1].legend(fontsize=8)
        name = f"lco_{ms}_harmonic_{a:g}deg"
        common.save_figure(fig, p.out, name)
        _csv(p.out / f"{name}.csv", ["f_hz", "rms_up", "rms_down", "a1_up", "a1_down", "lco_part_rms_up",
                                     "lco_part_rms_down"],
             [[fi, u[0], v[0], u[1], v[1], u[2], v[2]] for fi, u, v in zip(f, up, dn)])
        iu, idn = int(np.nanargmax(up[:, 0])), int(np.nanargmax(dn[:, 0]))
        idx.append((name, f"Harmonic gust {a:g} deg at {p.U_lco:g} m/s, stepped up then down from the developed "
                    f"LCO (state carried between steps; settle {d['harmonic_settle_s']:g} s, rms over "
                    f"{d['harmonic_measure_s']:g} s): up peak {up[iu, 0]:.3f} at {f[iu]:g} Hz, down peak "
                    f"{dn[idn, 0]:.3f} at {f[idn]:g} Hz (natural LCO rms {nat['rms_w_over_h']:.3f}); "
                    f"{_jump_text(r['jumps'])}. Lower panel: rms of the LCO part (what is not at the gust's odd "
                    f"harmonics; not resolved below {MIN_PERIODS} gust periods per window); quenched (< {d['paper_44_lock_fraction']:g} of the natural rms) on the "
                    f"up branch at {_band_text(r['locked']['up'])}, down {_band_text(r['locked']['down'])}."))
    return idx


def _binned(finst, values, sel, f_lo: float, f_hi: float) -> list[list[float]]:
    edges = np.arange(f_lo, f_hi + ENVELOPE_BIN_HZ / 2, ENVELOPE_BIN_HZ)
    out = []
    for a, b in zip(edges[:-1], edges[1:]):
        m = sel & (finst >= a) & (finst < b)
        if m.any():
            out.append([float(0.5 * (a + b)), float(np.mean(values[m]))])
    return out


def step_lco_sweep(p: Paper) -> list[tuple[str, str]]:
    """Sweeps up and down at the LCO speed from the developed LCO (gust on at paper_44_gust_on_s):
    time histories with envelopes, envelopes against the instantaneous gust frequency."""
    d, idx, ms = p.d, [], _ms(p.U_lco)
    plant, nat = p.lco_plant(), p.natural_lco()
    t_on, T, tail = d["paper_44_gust_on_s"], d["sweep_duration_s"], d["paper_44_sweep_tail_s"]
    f_lo, f_hi = d["sweep_f_low_hz"], d["sweep_f_high_hz"]
    plt = common.pyplot()
    curves, p.results["lco_sweep"] = [], {}
    for a in d["paper_44_sweep_amplitudes_deg"]:
        for direction in ("up", "down"):
            f1, f2 = (f_lo, f_hi) if direction == "up" else (f_hi, f_lo)
            cfg = {"mode": f"sweep-{direction}", "amplitude_deg": float(a), "duration_s": float(T),
                   "f_start_hz": float(f1), "f_end_hz": float(f2)}
            t, g, w, why = _from_lco(p, plant, cfg, T + tail)
            env_up, env_lo, amp = sweep.envelopes(t, w)
            active = (t >= t_on) & (t <= t_on + T)
            finst = np.where(active, f1 + (f2 - f1) * (t - t_on) / T, np.nan)
            fr = _binned(finst, amp, active, f_lo, f_hi)
            k = int(np.argmax(np.where(active, amp, -1)))
            before, last = _before_gust(p, t, w), common.rms(w[t > t[-1] - 0.5])
            p.results["lco_sweep"][(a, direction)] = {"before": before, "frequency_response": fr,
                                                      "peak": [float(finst[k]), float(amp[k])], "status": why,
                                                      "tail_rms": last}
            curves.append((a, direction, np.array(fr)))
            fig, ax = plt.subplots(2, 1, figsize=(7, 7))
            ax[0].plot(t, w, lw=0.4, label="w/h")
            ax[0].plot(t, env_up, "r", lw=0.8, label="envelopes")
            ax[0].plot(t, env_lo, "r", lw=0.8)
            for x in (t_on, t_on + T):
                ax[0].axvline(x, color="k", ls=":", lw=0.8)
            ax[0].set_xlabel("t (s): developed LCO from 0, gust on at the first dotted line")
            ax[0].set_ylabel("w/h")
            ax[0].legend(loc="upper right", fontsize=8)
            ax[0].set_title(f"U = {p.U_lco:g} m/s, sweep {direction} {f1:g} -> {f2:g} Hz over {T:g} s, "
                            f"g0 = {a:g} deg ({why})", fontsize=9)
            ax[1].plot(finst[active], env_up[active], "r", lw=0.6, label="upper envelope")
            ax[1].plot(finst[active], env_lo[active], "b", lw=0.6, label="lower envelope")
            fa = np.array(fr)
            ax[1].plot(fa[:, 0], fa[:, 1], "k.-", ms=3, label=f"averaged amplitude ({ENVELOPE_BIN_HZ:g} Hz bins)")
            ax[1].axhline(nat["peak_w_over_h"], color="g", ls=":", label="natural LCO peak")
            ax[1].axhline(-nat["peak_w_over_h"], color="g", ls=":")
            ax[1].set_xlabel("instantaneous gust frequency f(t) (Hz)")
            ax[1].set_ylabel("envelope of w/h")
            ax[1].legend(fontsize=7)
            name = f"lco_{ms}_sweep_{direction}_{a:g}deg"
            common.save_figure(fig, p.out, name)
            _csv(p.out / f"{name}.csv", ["t_s", "gust_deg", "f_inst_hz", "w_over_h", "env_up", "env_low", "avg_env"],
                 zip(t, g, finst, w, env_up, env_lo, amp))
            idx.append((name, f"{p.U_lco:g} m/s, sweep {direction} {f1:g} -> {f2:g} Hz over {T:g} s at {a:g} deg, "
                        f"from the developed LCO (rms {before['rms']:.3f}, {before['frequency_hz']:.2f} Hz before the "
                        f"gust; natural LCO {nat['rms_w_over_h']:.3f}, {nat['frequency_hz']:.2f} Hz), gust on at "
                        f"{t_on:g} s: averaged envelope peak {amp[k]:.3f} at f(t) = {finst[k]:.2f} Hz; rms of the "
                        f"last 0.5 s ({tail:g} s after the sweep) {last:.3f}; run status: {why}. Lower panel: "
                        "envelopes against the instantaneous gust frequency."))
    harm = p.results.get("lco_harmonic", {})
    amps = list(d["paper_44_sweep_amplitudes_deg"])
    fig, axs = plt.subplots(len(amps), 1, figsize=(7, 3.5 * len(amps)), squeeze=False)
    rows = []
    for ax, a in zip(axs[:, 0], amps):
        for a2, direction, fa in curves:
            if a2 == a:
                ax.plot(fa[:, 0], fa[:, 1], "-" if direction == "up" else "--", label=f"sweep {direction}")
                rows += [[f"sweep_{direction}", a, f, v] for f, v in fa]
        if a in harm:
            for b, st in (("up", "k-"), ("down", "k--")):
                ax.plot(harm[a]["freqs"], np.sqrt(2) * harm[a][b][:, 0], st, lw=0.7, label=f"harmonic {b} (sqrt2 rms)")
                rows += [[f"harmonic_{b}", a, f, np.sqrt(2) * v] for f, v in zip(harm[a]["freqs"], harm[a][b][:, 0])]
        ax.axhline(nat["peak_w_over_h"], color="g", ls=":", label="natural LCO peak")
        ax.set_title(f"{p.U_lco:g} m/s, g0 = {a:g} deg, from the developed LCO", fontsize=9)
        ax.set_ylabel("amplitude w/h")
        ax.legend(fontsize=7)
    axs[-1, 0].set_xlabel("gust frequency (Hz)")
    name = f"lco_{ms}_sweep_envelopes"
    common.save_figure(fig, p.out, name)
    _csv(p.out / f"{name}.csv", ["series", "amplitude_deg", "f_hz", "amplitude_w_over_h"], rows)
    idx.append((name, f"{p.U_lco:g} m/s: averaged sweep envelopes (up, down) mapped through f(t) against the "
                "stepped harmonic response from the developed LCO (amplitude = sqrt(2) rms), per gust amplitude."))
    return idx


def step_lco_fft(p: Paper) -> list[tuple[str, str]]:
    """Harmonic responses at the LCO speed from the developed LCO and their FFTs: the gust line
    and the LCO line (or its quenching)."""
    d, idx, ms = p.d, [], _ms(p.U_lco)
    plant, nat = p.lco_plant(), p.natural_lco()
    a, t_on, win = d["paper_44_fft_amplitude_deg"], d["paper_44_gust_on_s"], d["paper_44_fft_window_s"]
    plt = common.pyplot()
    p.results["lco_fft"] = {}
    for f in d["paper_44_fft_freqs_hz"]:
        t, g, w, why = _from_lco(p, plant, _harmonic_gust(f, a), d["paper_44_fft_run_s"])
        n_w = int(round(max(1.0, np.floor(win * f)) / f / plant.dt))   # whole gust periods at the end
        x = w[-n_w:]
        F, A = spectrum(x, plant.dt)
        ns = lco_part(x, plant.dt, f)
        Fn, An = spectrum(ns, plant.dt)
        band = np.abs(Fn - nat["frequency_hz"]) <= LCO_LINE_BAND_HZ
        k = int(np.flatnonzero(band)[np.argmax(An[band])])
        ns_rms = common.rms(ns)
        quenched = ns_rms < d["paper_44_lock_fraction"] * nat["rms_w_over_h"]
        row = {"gust_line": amplitude_at(x, plant.dt, f), "lco_line_hz": float(Fn[k]), "lco_line": float(An[k]),
               "lco_part_rms": ns_rms, "quenched": bool(quenched), "status": why}
        p.results["lco_fft"][f] = row
        fig, ax = plt.subplots(2, 1, figsize=(7, 6))
        ax[0].plot(t, w, lw=0.4)
        ax[0].axvline(t_on, color="k", ls=":", lw=0.8)
        ax[0].axvspan(t[-n_w], t[-1], color="grey", alpha=0.15)
        ax[0].set_xlabel("t (s): developed LCO from 0, gust on at the dotted line, FFT of the shaded part")
        ax[0].set_ylabel("w/h")
        ax[0].set_title(f"U = {p.U_lco:g} m/s, {f:g} Hz gust, {a:g} deg: LCO "
                        f"{'quenched' if quenched else 'present'} ({why})", fontsize=9)
        ax[1].semilogy(F, A + 1e-9, lw=0.8, label="|FFT| w/h")
        ax[1].axvline(f, color="r", ls=":", lw=0.8, label=f"gust {f:g} Hz")
        ax[1].axvline(nat["frequency_hz"], color="g", ls=":", lw=0.8,
                      label=f"natural LCO {nat['frequency_hz']:.2f} Hz")
        ax[1].set_xlim(0, d["paper_fft_max_hz"])
        ax[1].set_ylim(1e-5, None)
        ax[1].set_xlabel("f (Hz)")
        ax[1].set_ylabel(f"|FFT| (last {win:g} s)")
        ax[1].legend(fontsize=7)
        name = f"lco_{ms}_fft_{f:g}hz_{a:g}deg"
        common.save_figure(fig, p.out, name)
        _csv(p.out / f"{name}.csv", ["t_s", "gust_deg", "w_over_h"], zip(t, g, w))
        idx.append((name, f"{p.U_lco:g} m/s, {f:g} Hz gust at {a:g} deg switched on at {t_on:g} s on the developed "
                    f"LCO; FFT of the last {n_w * plant.dt:.2f} s (whole gust periods): gust line {row['gust_line']:.4f}, "
                    f"largest line off the gust's odd harmonics within {LCO_LINE_BAND_HZ:g} Hz of the natural LCO "
                    f"({nat['frequency_hz']:.2f} Hz) {row['lco_line']:.2g} at {row['lco_line_hz']:.2f} Hz, "
                    f"rms of the LCO part {ns_rms:.2g} (natural LCO rms {nat['rms_w_over_h']:.3f}): LCO "
                    f"{'quenched' if quenched else 'present'}; run status: {why}."))
    return idx


def step_rms_vs_speed(p: Paper) -> list[tuple[str, str]]:
    """rms w/h versus U for the natural response and harmonic gusts (Dask)."""
    d = p.d
    a, b, s = d["rms_speeds_m_s"]
    speeds = common.grid([a, b, d["paper_quick_rms_speed_step_m_s"] if p.quick else s])
    m = rms_map.rms_vs_speed(speeds, d["rms_freqs_hz"], p.g0, d["rms_duration_s"], d["rms_window_s"],
                             nonlinear=p.plant_config.nonlinear, inplane=p.plant_config.inplane_option,
                             scheduler=p.scheduler, progress=False)
    p.results["rms_vs_speed"] = m
    rms_map.plot(m, p.out)
    rms_map.write_csv(m, p.out / "rms_vs_speed.csv")
    gusts = [f"{f:g}" for f in d["rms_freqs_hz"] if f > 0]
    natural = "the natural response and " if any(f == 0 for f in d["rms_freqs_hz"]) else ""
    return [("rms_vs_speed", f"rms w/h versus U for {natural}{', '.join(gusts)} Hz gusts at {p.g0:g} deg "
             "(harmonic gust from a small disturbance, rms of the last "
             f"{d['rms_window_s']} s of {d['rms_duration_s']} s).")]


def step_flutter(p: Paper) -> list[tuple[str, str]]:
    """Linear V-g / V-f of the ROM."""
    fl = flutter.flutter_analysis(p.plant(p.U_harmonic, nonlinear=False), common.grid(p.d["flutter_speeds_m_s"]))
    p.results["flutter"] = fl
    flutter.plot(fl, p.out)
    k = FLUTTER_CSV_BRANCHES
    _csv(p.out / "flutter_vg_vf.csv", ["U_mps"] + [f"f{i + 1}_hz" for i in range(k)] +
         [f"zeta{i + 1}" for i in range(k)],
         [[u] + list(f[:k]) + list(z[:k]) for u, f, z in
          zip(fl["speeds_mps"], fl["branches_frequency_hz"], fl["branches_damping_ratio"])])
    return [("flutter_vg_vf", f"Linear V-g / V-f (ROM): flutter at {fl['flutter_speed_mps']:.2f} m/s, "
             f"{fl['flutter_frequency_hz']:.2f} Hz.")]


def step_branches(p: Paper) -> list[tuple[str, str]]:
    """Up and down branches for several gust amplitudes: the first amplitude that separates them."""
    d = p.d
    f_lo, f_hi, step = d["paper_branch_freqs_hz"]
    if p.quick:
        step = d["paper_quick_branch_step_hz"]
    st = branches.study(p.plant(p.U_harmonic), d["paper_branch_amplitudes_deg"], f_lo, f_hi, step,
                        d["paper_branch_settle_s"], d["harmonic_measure_s"])
    p.results["branches"] = st
    branches.plot(st, p.out / "branch_separation.png")
    _csv(p.out / "branch_separation.csv", ["amplitude_deg", "max_abs_rms_difference", "at_frequency_hz",
                                           "relative", "separated"],
         [[r["amplitude_deg"], r["max_abs_difference"], r["at_frequency_hz"], r["relative"], r["separated"]]
          for r in st["rows"]])
    return [("branch_separation", f"Up (solid) and down (dashed) branches at {p.U_harmonic:g} m/s for several "
             f"gust amplitudes (settle {d['paper_branch_settle_s']:g} s): first separated amplitude "
             f"{st['first_separated_amplitude_deg']} deg (threshold {100 * st['threshold']:g}% of the peak).")]


def step_inplane(p: Paper) -> list[tuple[str, str]]:
    """The harmonic up branch with the in-plane 'exact' condensation against the run's option and linear."""
    rn = p.results.get("harmonic_nonlinear") or p.harmonic(p.plant(p.U_harmonic))
    rl = p.results.get("harmonic_linear") or p.harmonic(p.plant(p.U_harmonic, nonlinear=False))
    base = p.plant(p.U_harmonic)
    rx = p.harmonic(p.plant(p.U_harmonic, inplane_option="exact"))
    option = p.plant_config.inplane_option
    label = f"in-plane {option}" + (f" (m_xy = {base.model.params.m_xy})" if option == "modes" else "")
    plt = common.pyplot()
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for res, lab in ((rn, label), (rx, "in-plane exact"), (rl, "linear")):
        h = np.array(res["up"])
        ax.plot(h[:, 0], h[:, 1], label=lab)
    ax.set_xlabel("gust frequency (Hz)")
    ax.set_ylabel("rms w/h (up branch)")
    ax.legend()
    fig.tight_layout()
    name = f"inplane_comparison_{_ms(p.U_harmonic)}"
    fig.savefig(p.out / f"{name}.png", dpi=DPI)
    plt.close(fig)
    _csv(p.out / f"{name}.csv", ["f_hz", f"rms_up_{option}", "rms_up_exact", "rms_up_linear"],
         [[a[0], a[1], b[1], c[1]] for a, b, c in zip(rn["up"], rx["up"], rl["up"])])
    return [(name, f"{p.U_harmonic:g} m/s, {p.g0:g} deg: in-plane '{option}' (peak {rn['up_peak'][0]} Hz) "
             f"vs 'exact' condensation (peak {rx['up_peak'][0]} Hz) vs linear ({rl['up_peak'][0]} Hz).")]


#: The steps in index order: (name, function).
STEPS = (("harmonic", step_harmonic), ("fft", step_fft), ("sweep", step_sweep), ("lco", step_lco),
         ("lco-harmonic", step_lco_harmonic), ("lco-sweep", step_lco_sweep), ("lco-fft", step_lco_fft),
         ("rms-vs-speed", step_rms_vs_speed), ("flutter", step_flutter), ("branches", step_branches),
         ("inplane", step_inplane))


def _progress(enabled: bool):
    """A rich progress bar on stderr over the steps, or a stand-in that shows nothing."""
    if not enabled:
        return None
    from rich.console import Console
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn
    return Progress(TextColumn("paper: {task.description}"), BarColumn(), MofNCompleteColumn(),
                    TimeElapsedColumn(), console=Console(stderr=True), transient=True)


def make_paper(out: Path, scheduler=None, quick: bool = False, config=None, progress: bool = False,
               paper: Paper | None = None) -> list[tuple[str, str]]:
    """Write every figure into ``out``; returns (file stem, description) for the index.

    config: a plant.yaml to read in place of the shipped one; progress: a bar on stderr;
    paper: the settings object to run with (its ``results`` keep each step's numbers)."""
    p = paper or Paper.from_config(out, config, quick, scheduler)
    p.out.mkdir(parents=True, exist_ok=True)
    idx = []
    bar = _progress(progress)
    if bar is None:
        for _, fn in STEPS:
            idx += fn(p)
        return idx
    with bar:
        task = bar.add_task(STEPS[0][0], total=len(STEPS))
        for name, fn in STEPS:
            bar.update(task, description=name)
            idx += fn(p)
            bar.advance(task)
    return idx


def write_index(out: Path, idx, config=None) -> None:
    source = f"`{config}`" if config else "config/plant.yaml"
    lines = ["# Paper figures (delta_wing_sim analyses)", "",
             f"Generated by `./rig paper`; parameters in {source}. Each figure has a CSV "
             "of the same name where it has data.", ""]
    for stem, text in idx:
        lines += [f"## {stem}", "", f"![{stem}]({stem}.png)", "", text, ""]
    (out / "index.md").write_text("\n".join(lines))


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--out", required=True, metavar="DIR", type=common.T.output_dir,
                        help="output directory for the PNGs, CSVs and index.md")
    parser.add_argument("--config", metavar="FILE", default=None, type=common.T.existing_file,
                        help="a plant.yaml read in place of the shipped config/plant.yaml: the speeds [m/s], "
                             "gust amplitudes [deg], frequencies [Hz] and times [s] of every figure "
                             "(its analyses section, keys paper_*) and the plant options")
    parser.add_argument("--scheduler", default=None, metavar="ADDRESS",
                        help="address of an existing Dask scheduler for the rms-vs-speed map "
                             "(default: a local cluster)")
    parser.add_argument("--quick", action="store_true",
                        help="coarser grids (smoke run): harmonic and branch frequency steps [Hz] and the "
                             "rms-vs-speed speed step [m/s] from the paper_quick_* keys of plant.yaml")
    parser.add_argument("--json", action="store_true",
                        help="print one JSON object (output directory, figures with their descriptions); "
                             "no progress bar")


@common.command("paper")   # a refused --config file: one line file:line: key on stderr, exit 2
def run(args) -> int:
    out = Path(args.out)
    config = getattr(args, "config", None)
    as_json = getattr(args, "json", False)
    idx = make_paper(out, args.scheduler, args.quick, config=config,
                     progress=not as_json and sys.stderr.isatty())
    write_index(out, idx, config)
    if as_json:
        print(json.dumps({"out": str(out), "config": config, "quick": bool(args.quick),
                          "figures": [{"stem": s, "description": t} for s, t in idx]}))
    else:
        print(f"wrote {len(idx)} figures and index.md to {out}")
    return 0
