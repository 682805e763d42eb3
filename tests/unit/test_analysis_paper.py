"""./rig paper --quick: every figure it lists (PNG + CSV per index entry), and numbers that other
code paths must reproduce: the linear harmonic response against the frequency-domain transfer
function, the steady FFT peaks against the gust frequency, the LCO frequency against zero crossings,
and the natural rms map against the linear flutter speed."""
import csv
import re

import numpy as np
import pytest

from delta_wing_sim.analyses.paper import STEPS, Paper, make_paper, write_index
from delta_wing_sim.analyses.spectrum import dominant_frequency
from delta_wing_sim.plant.linear import linear_system


def _columns(path):
    with open(path) as fh:
        rows = list(csv.reader(fh))
    return {name: np.array([float(r[i]) for r in rows[1:]]) for i, name in enumerate(rows[0])}


@pytest.fixture(scope="module")
def paper(tmp_path_factory):
    out = tmp_path_factory.mktemp("paper")
    p = Paper.from_config(out, quick=True)
    idx = make_paper(out, paper=p)
    write_index(out, idx)
    return p, idx


def test_paper_quick_writes_indexed_figures(paper):
    """Reference: the index entries themselves (each must name an existing PNG, and CSV data)."""
    p, idx = paper
    text = (p.out / "index.md").read_text()
    stems = re.findall(r"!\[(.+?)\]\((.+?)\.png\)", text)
    assert len(stems) == len(idx) >= 26
    for stem, _ in stems:
        assert (p.out / f"{stem}.png").stat().st_size > 10000
        assert (p.out / f"{stem}.csv").stat().st_size > 100
    assert [n for n, _ in STEPS] == ["harmonic", "fft", "sweep", "lco", "lco-harmonic", "lco-sweep", "lco-fft",
                                     "rms-vs-speed", "flutter", "branches", "inplane"]


def test_paper_cases_come_from_plant_yaml(paper):
    """Reference: plant.yaml's analyses section (the file names and the frequency grid follow it)."""
    p, idx = paper
    d, stems = p.d, [s for s, _ in idx]
    assert f"harmonic_{d['harmonic_speed_m_s']:g}ms" in stems
    assert f"lco_{d['lco_speed_m_s']:g}ms" in stems
    assert [f"fft_{d['harmonic_speed_m_s']:g}ms_{f:g}hz" for f in d["paper_fft_freqs_hz"]] == \
        [s for s in stems if s.startswith("fft_")]
    ms = f"lco_{d['lco_speed_m_s']:g}ms"
    assert [f"{ms}_harmonic_{a:g}deg" for a in d["paper_44_harmonic_amplitudes_deg"]] == \
        [s for s in stems if s.startswith(f"{ms}_harmonic_")]
    assert [f"{ms}_sweep_{b}_{a:g}deg" for a in d["paper_44_sweep_amplitudes_deg"] for b in ("up", "down")] + \
        [f"{ms}_sweep_envelopes"] == [s for s in stems if s.startswith(f"{ms}_sweep_")]
    assert [f"{ms}_fft_{f:g}hz_{d['paper_44_fft_amplitude_deg']:g}deg" for f in d["paper_44_fft_freqs_hz"]] == \
        [s for s in stems if s.startswith(f"{ms}_fft_")]
    f = _columns(p.out / f"harmonic_{d['harmonic_speed_m_s']:g}ms.csv")["f_hz"]
    step = d["paper_quick_harmonic_step_hz"]
    assert f[0] == step and f[-1] == d["harmonic_freqs_hz"][1] and np.allclose(np.diff(f), step)


def test_paper_linear_harmonic_matches_transfer_function(paper):
    """Reference: LinearSystem.transfer (the discrete system solved in the frequency domain, no time
    stepping): steady rms = |H(f)| g0 / sqrt(2), g0 in rad; the paper's linear column is time-stepped
    (1 s settle, rms over 0.5 s: whole half periods at these integer frequencies)."""
    p, _ = paper
    d = p.d
    c = _columns(p.out / f"harmonic_{d['harmonic_speed_m_s']:g}ms.csv")
    H = linear_system(p.plant(p.U_harmonic, nonlinear=False)).transfer(c["f_hz"])
    expected = np.abs(H) * np.deg2rad(d["harmonic_amplitude_deg"]) / np.sqrt(2)
    assert np.allclose(c["rms_linear"], expected, rtol=0.005)
    # and the linear resonance is the transfer function's peak line
    assert c["f_hz"][np.argmax(c["rms_linear"])] == c["f_hz"][np.argmax(np.abs(H))]


def test_paper_fft_peaks_at_gust_frequency(paper):
    """Reference: the gust frequency of each FFT case (the steady response's dominant line)."""
    p, _ = paper
    d = p.d
    dt = p.plant(p.U_harmonic).dt
    for f in d["paper_fft_freqs_hz"]:
        w = _columns(p.out / f"fft_{d['harmonic_speed_m_s']:g}ms_{f:g}hz.csv")["w_over_h"]
        second = w[len(w) // 2:]
        assert abs(dominant_frequency(second, dt) - f) <= 1.0 / (len(second) * dt)


def test_paper_lco_frequency_and_rms_map_agree_with_flutter(paper):
    """References: zero crossings of the LCO time history (its frequency, independent of the FFT
    the lco analysis uses); the linear flutter speed from the V-g step (eigenvalues) against the
    natural-response column of the time-stepped rms map: decayed below U_F, an LCO above."""
    p, _ = paper
    d = p.d
    lco = p.results["lco"]
    c = _columns(p.out / f"lco_{d['lco_speed_m_s']:g}ms.csv")
    t, w = c["t_s"], c["w_over_h"]
    last = t >= t[-1] - d["lco_window_s"]
    tl, wl = t[last], w[last] - np.mean(w[last])
    up = np.nonzero((wl[:-1] < 0) & (wl[1:] >= 0))[0]
    f_zc = (len(up) - 1) / (tl[up[-1]] - tl[up[0]])
    assert abs(f_zc - lco["frequency_hz"]) <= 0.02 * lco["frequency_hz"]
    assert 0.1 < lco["rms_w_over_h"] < 1.0

    U_F = p.results["flutter"]["flutter_speed_mps"]
    assert d["flutter_speeds_m_s"][0] < U_F < d["lco_speed_m_s"]
    m = _columns(p.out / "rms_vs_speed.csv")
    natural = m["rms_w_over_h_f0Hz"]
    assert np.all(natural[m["speed_mps"] < U_F] < 1e-3)
    assert np.all(natural[m["speed_mps"] > U_F] > 1e-2)


# --- 44 m/s cases from the developed LCO (issue 18) ---------------------------------------------

@pytest.fixture(scope="module")
def natural_lco(paper):
    """Reference: the natural LCO of a plant built afresh by build_plant (its own aerodynamic ROM at
    44 m/s, not the paper's rescaled one), run by lco.lco_response from the disturbance."""
    from delta_wing_sim.analyses.lco import lco_response
    from delta_wing_sim.plant import build_plant
    p, _ = paper
    d = p.d
    return lco_response(build_plant(U=d["lco_speed_m_s"]), d["lco_disturbance_w_over_h"], d["lco_duration_s"],
                        d["lco_window_s"])


def _amplitude_spectrum(w, dt):
    """Amplitude spectrum by scipy.signal.periodogram (Hann): a sine of amplitude A on a bin gives A."""
    from scipy.signal import periodogram
    f, P = periodogram(w, fs=1.0 / dt, window="hann", scaling="spectrum", detrend="constant")
    return f, np.sqrt(2.0 * P)


def test_paper_44ms_sweeps_start_from_the_developed_lco(paper, natural_lco):
    """Reference: the natural LCO of a separately built plant (fixture natural_lco). Every 44 m/s
    sweep CSV has no gust before paper_44_gust_on_s and a gust from then on; before it the motion is
    that LCO: rms and peak within 2 %, frequency (zero crossings) within 1 %."""
    p, _ = paper
    d = p.d
    t_on, dt = d["paper_44_gust_on_s"], p.lco_plant().dt
    for a in d["paper_44_sweep_amplitudes_deg"]:
        for b in ("up", "down"):
            c = _columns(p.out / f"lco_{d['lco_speed_m_s']:g}ms_sweep_{b}_{a:g}deg.csv")
            t, g, w = c["t_s"], c["gust_deg"], c["w_over_h"]
            before = t < t_on
            assert np.all(g[before] == 0.0)
            assert abs(t[np.flatnonzero(g)[0]] - t_on) <= 3 * dt      # sin(0) = 0 first; t = end of a step
            assert np.max(np.abs(g)) == pytest.approx(a, rel=1e-3)
            x = w[before] - np.mean(w[before])
            up = np.flatnonzero((x[:-1] < 0) & (x[1:] >= 0))
            f_zc = (up.size - 1) / (t[before][up[-1]] - t[before][up[0]])
            assert f_zc == pytest.approx(natural_lco["frequency_hz"], rel=0.01)
            assert np.sqrt(np.mean(w[before] ** 2)) == pytest.approx(natural_lco["rms_w_over_h"], rel=0.02)
            assert np.max(np.abs(w[before])) == pytest.approx(natural_lco["peak_w_over_h"], rel=0.02)


def test_paper_44ms_harmonic_branches_coincide_away_from_the_jumps(paper):
    """Reference: uniqueness of a steady state. Away from the marked bistable steps (and their
    neighbours) the up and down branches, reached from different histories, agree: within 0.5 % of
    the peak where the response is locked to the gust (a periodic steady state), 3 % where the LCO
    survives (a quasi-periodic motion whose 0.5 s rms is a sample). At each marked jump both states
    are attractors: 3 more steps at that frequency on each branch leave its rms within 2 % and
    the two apart."""
    from delta_wing_sim.analyses.continuation import branch
    p, _ = paper
    d = p.d
    nat = p.results["lco"]["rms_w_over_h"]
    for a, r in p.results["lco_harmonic"].items():
        c = _columns(p.out / f"lco_{d['lco_speed_m_s']:g}ms_harmonic_{a:g}deg.csv")
        f, up, dn = c["f_hz"], c["rms_up"], c["rms_down"]
        peak = max(up.max(), dn.max())
        step = f[1] - f[0]
        near = np.zeros(f.size, bool)
        for j in r["jumps"]:
            lo, hi = j["bistable_hz"]
            near |= (f >= lo - 1.01 * step) & (f <= hi + 1.01 * step)
        locked = np.maximum(c["lco_part_rms_up"], c["lco_part_rms_down"]) < d["paper_44_lock_fraction"] * nat
        assert np.all(np.abs(up - dn)[~near & locked] < 0.005 * peak)
        assert np.all(np.abs(up - dn)[~near & ~locked] < 0.03 * peak)
        plant, more = p.lco_plant(), 3      # 3 more steps at the jump frequency, the gust's phase continued
        for j in r["jumps"]:
            lo, hi = j["bistable_hz"]
            p.developed_lco(plant)
            longer_up = branch(plant, list(f[f <= hi]) + [hi] * more, a, d["harmonic_settle_s"],
                               d["harmonic_measure_s"])[-1]
            p.developed_lco(plant)
            branch(plant, f, a, d["harmonic_settle_s"], d["harmonic_measure_s"])
            longer_down = branch(plant, list(f[::-1][f[::-1] >= lo]) + [lo] * more, a, d["harmonic_settle_s"],
                                 d["harmonic_measure_s"])[-1]
            assert longer_up["rms"] == pytest.approx(up[f == hi][0], rel=0.02), (a, hi)
            assert longer_down["rms"] == pytest.approx(dn[f == lo][0], rel=0.02), (a, lo)
            assert abs(longer_up["rms"] - longer_down["rms"]) > d["paper_44_jump_fraction"] * peak


def test_paper_44ms_fft_30hz_gust_line_and_quenched_lco(paper, natural_lco):
    """References: scipy.signal.periodogram of the CSV time histories; the natural LCO's own line
    (fixture natural_lco); the stepped harmonic response's gust line at the same frequency (reached
    by a different history). Brief s.6: at 0.1 deg a 30 Hz gust quenches the LCO. The 30 Hz case's
    largest line is the gust's, with the stepped response's amplitude (3 %), and near the natural
    LCO frequency there is less than 1 % of the natural line; the 1 Hz case, in contrast, keeps an
    LCO line above 10 % of it (the test tells a quenched LCO from a surviving one)."""
    p, _ = paper
    d = p.d
    a, win, dt = d["paper_44_fft_amplitude_deg"], d["paper_44_fft_window_s"], p.lco_plant().dt
    fl, al = _amplitude_spectrum(natural_lco["_series"][1][-int(round(win / dt)):], dt)
    f_lco = natural_lco["frequency_hz"]
    lco_line = al[np.abs(fl - f_lco) <= 1.0].max()
    harm = p.results["lco_harmonic"][a]
    for fg, quenched in ((30.0, True), (1.0, False)):
        assert fg in d["paper_44_fft_freqs_hz"]
        c = _columns(p.out / f"lco_{d['lco_speed_m_s']:g}ms_fft_{fg:g}hz_{a:g}deg.csv")
        fs, A = _amplitude_spectrum(c["w_over_h"][-int(round(win / dt)):], dt)
        k = int(np.argmax(A[1:])) + 1
        assert abs(fs[k] - fg) <= fs[1]
        band = np.abs(fs - f_lco) <= 1.0
        if quenched:
            assert A[band].max() < 0.01 * lco_line
            a1 = [harm[b][harm["freqs"] == fg, 1][0] for b in ("up", "down")]
            assert A[k] == pytest.approx(a1[0], rel=0.03) and A[k] == pytest.approx(a1[1], rel=0.03)
        else:
            assert A[band].max() > 0.1 * lco_line
        assert p.results["lco_fft"][fg]["quenched"] is quenched
