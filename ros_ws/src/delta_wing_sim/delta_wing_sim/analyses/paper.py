"""``./rig paper --out DIR``: every theoretical figure of the paper (docs/plant.md) as PNG + CSV + index.md.

One step per figure group, each drawing on the analysis modules with the speeds, amplitudes,
frequencies and times of plant.yaml's ``analyses`` section (``--config FILE``: a plant.yaml in
place of the shipped one):

- ``harmonic``: frequency response at the harmonic speed (nonlinear up/down vs linear, 3f ratio);
- ``fft``: response and FFT of steady responses to single-frequency gusts;
- ``sweep``: sweep responses up/down with envelopes, and the averaged-envelope frequency
  response against the harmonic one;
- ``lco``: the LCO above flutter and its gust cases (harmonic gusts and a sweep);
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
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from gust_generator.sources.factory import build_source

from ..plant import build_plant
from ..plant.plant import PlantConfig, load_config
from . import branches, common, flutter, harmonic, lco, rms_map, sweep
from .spectrum import spectrum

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
        """A plant at U from the run's plant options; the structural model and lattice are built
        once (the in-plane option 'exact' needs its own model and gets one)."""
        if self._base is None:
            self._base = build_plant(config=self.plant_config, U=self.U_harmonic)
        if overrides.get("inplane_option", self.plant_config.inplane_option) != self.plant_config.inplane_option:
            return build_plant(config=self.plant_config, U=U, **overrides)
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
    a = d["paper_lco_sweep_amplitude_deg"]
    f_lo, f_hi = d["sweep_f_low_hz"], d["sweep_f_high_hz"]
    cases.append((f"lco_{ms}_sweep_up_{a:g}deg",
                  {"mode": "sweep-up", "amplitude_deg": float(a), "duration_s": float(d["sweep_duration_s"]),
                   "f_start_hz": float(f_lo), "f_end_hz": float(f_hi)},
                  d["paper_lco_sweep_run_s"], f"sweep up {f_lo:g}-{f_hi:g} Hz, {a:g} deg"))
    return cases


def step_lco(p: Paper) -> list[tuple[str, str]]:
    """The natural LCO above flutter, then gust cases started from the same disturbance."""
    d, plant = p.d, p.plant(p.U_lco)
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
