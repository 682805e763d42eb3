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
    assert len(stems) == len(idx) >= 14
    for stem, _ in stems:
        assert (p.out / f"{stem}.png").stat().st_size > 10000
        assert (p.out / f"{stem}.csv").stat().st_size > 100
    assert [n for n, _ in STEPS] == ["harmonic", "fft", "sweep", "lco", "rms-vs-speed", "flutter", "branches",
                                     "inplane"]


def test_paper_cases_come_from_plant_yaml(paper):
    """Reference: plant.yaml's analyses section (the file names and the frequency grid follow it)."""
    p, idx = paper
    d, stems = p.d, [s for s, _ in idx]
    assert f"harmonic_{d['harmonic_speed_m_s']:g}ms" in stems
    assert f"lco_{d['lco_speed_m_s']:g}ms" in stems
    assert [f"fft_{d['harmonic_speed_m_s']:g}ms_{f:g}hz" for f in d["paper_fft_freqs_hz"]] == \
        [s for s in stems if s.startswith("fft_")]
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
