"""`rig modal` (issue 16, item 4): H1 FRFs from the reference channel, sdypy-EMA LSCF/LSFD with the
automatic reading of the stabilisation diagram, MAC against the plant's aeroelastic modes.

References: an analytic two-mode mobility FRF set (poles and residues chosen here, so the exact
frequencies and damping are known); a FIR filter's own frequency response (scipy.signal.freqz) for
the H1 estimator; and, for a tunnel_20ms_grid_modal bag made from the libraries without the node
graph (rigtest/grid_bag.py), the linear plant's eigen-analysis at the run's airspeed
(plant.linear, as `rig flutter`).
"""
import contextlib
import io
import json

import numpy as np
import pytest
from scipy import signal

from deltawing_bringup import cli
from deltawing_bringup import modal

FS = 256.0                                   # the vibrometer's clock (rig brief)
F = np.arange(0, 128 + 1e-9, FS / 600)       # the lines of one 600-sample record


def two_mode_mobility(f_hz, poles, residues):
    """Mobility FRF sum_r i w [A_r / (i w - s_r) + conj(A_r) / (i w - conj(s_r))] at every point."""
    iw = 2j * np.pi * np.asarray(f_hz)[None, :]
    H = 0
    for s, A in zip(poles, residues.T):
        H = H + iw * (A[:, None] / (iw - s) + np.conj(A)[:, None] / (iw - np.conj(s)))
    return H


def pole(f_hz, zeta):
    w = 2 * np.pi * f_hz
    return -zeta * w + 1j * w * np.sqrt(1 - zeta ** 2)


def run_cli(*argv):
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = cli.main(['modal', *map(str, argv)])
    return code, out.getvalue(), err.getvalue()


def test_two_mode_synthetic_frf_set_is_identified_exactly():
    """Reference: the analytic FRFs' own poles (8.5 Hz, zeta 0.2; 27.5 Hz, zeta 0.07: the
    aeroelastic modes' size at 20 m/s) and complex residues at 12 points; LSCF + the automatic
    stabilisation picking + LSFD must give frequencies and damping within 0.1 % and the shapes
    with MAC > 0.999, and no third mode."""
    rng = np.random.default_rng(3)
    truth = [(8.5, 0.20), (27.5, 0.07)]
    s = np.array([pole(f, z) for f, z in truth])
    A = rng.normal(size=(12, 2)) * (1 + 0.1j * rng.normal(size=(12, 2)))
    H = two_mode_mobility(F, s, A)
    res = modal.identify(F, H, f_min=2.0, f_max=45.0)
    got = sorted(res['modes'], key=lambda m: m['frequency_hz'])
    assert len(got) == 2, got
    for m, (f, z) in zip(got, truth):
        assert m['frequency_hz'] == pytest.approx(f, rel=1e-3)
        assert m['damping_ratio'] == pytest.approx(z, rel=1e-3)
    order = np.argsort([m['frequency_hz'] for m in res['modes']])
    M = modal.mac(res['shapes'][:, order], A)
    assert np.diag(M).min() > 0.999, M


def test_h1_equals_the_filter_response():
    """Reference: scipy.signal.freqz of the FIR filter the velocity records are made with (input:
    seeded white noise as reference channel, 30 records of 600 samples, as a scan point's
    records); H1 within 2 % in magnitude and 0.02 rad in phase from the first line to 100 Hz, coherence > 0.97."""
    rng = np.random.default_rng(0)
    b = np.array([0.3, 1.0, -0.5, 0.25, 0.1])
    vel, ref = [], []
    for _ in range(30):
        x = rng.normal(size=600 + 8)
        y = signal.lfilter(b, [1.0], x)
        vel.append(y[8:]), ref.append(x[8:])
    f, h1, coh, n = modal.frf_h1(vel, ref, FS)
    assert n == 30 and f[1] == pytest.approx(FS / 600)
    _, h = signal.freqz(b, worN=f, fs=FS)
    band = (f > 0) & (f < 100)           # the 0 Hz line holds nothing: each record's mean is removed
    assert np.max(np.abs(np.abs(h1[band]) / np.abs(h[band]) - 1)) < 0.02
    assert np.max(np.abs(np.angle(h1[band] / h[band]))) < 0.02
    assert coh[band].min() > 0.97


def test_a_bag_without_a_grid_scan_is_refused_in_one_line(tmp_path):
    """Reference: issue 16 (one-line errors, exit 2): a single-point scan is no modal test."""
    from rigtest.grid_bag import write_grid_bag
    bag = tmp_path / 'single'
    write_grid_bag(bag, {'mode': 'harmonic', 'frequency_hz': 10.0, 'amplitude_deg': 0.1}, 6.0, 20.0,
                   scan_mode='single')
    code, out, err = run_cli(bag)
    assert code == 2, (out, err)
    assert len(err.strip().splitlines()) == 1 and 'grid scan' in err and 'Traceback' not in err


def test_grid_modal_scenario_gives_the_models_first_two_modes(tmp_path):
    """The must-show of issue 16 on the shipped tunnel_20ms_grid_modal scenario's settings (gust
    config, duration, airspeed, nonlinear plant, grid scan), the bag made from the libraries
    (rigtest/grid_bag.py) instead of a launch. Reference: the linear plant's aeroelastic modes at
    20 m/s (natural frequencies |s| / 2 pi of the tracked structural branches, mode shapes
    W_k(x, y) q at the scan points). Asserted: the first two identified modes within 3 % of the
    model's, MAC >= 0.9, each paired with a different model mode (1 and 2)."""
    from rigtest.grid_bag import scenario_settings, write_grid_bag
    gust, duration, U, plant_params, vib_params = scenario_settings('tunnel_20ms_grid_modal')
    assert vib_params['scan_mode'] == 'grid' and plant_params['nonlinear'] is True
    bag = tmp_path / 'grid_modal'
    records, _ = write_grid_bag(bag, gust, duration, U, nonlinear=plant_params['nonlinear'])
    assert len(records) >= 21 * 7
    code, out, err = run_cli(bag, '--json', '--plot', tmp_path / 'plots')
    assert code == 0, err
    res = json.loads(out)
    modes = sorted(res['modes'], key=lambda m: m['frequency_hz'])
    assert len(modes) >= 2, res['modes']
    for k, m in enumerate(modes[:2]):
        assert m['model_mode'] == k + 1, m
        assert abs(m['frequency_hz'] / m['model_frequency_hz'] - 1) < 0.03, m
        assert m['mac'] >= 0.9, m
    assert res['airspeed_mps'] == pytest.approx(U)
    assert (tmp_path / 'plots' / 'stabilisation.png').stat().st_size > 10_000
