"""Theory against measurement for a grid scan under a harmonic gust (the paper's vibration-shape
figure): per scan point the measured rms velocity and the model's, both as rms v / (h omega_F).

The model is the library plant (plant.yaml, structure.yaml) at the run's airspeed, driven by the
run's own gust record (the measured gust: what reached the wing, harmonics and all, not the
nominal tone), resampled to the plant's rate U / dx when the DAQ ran at another; its velocity at
each scan point v = sum q'_k W_k(x, y) over the same time window as each record. omega_F is the
linear flutter frequency from the eigen-analysis (delta_wing_sim.analyses.flutter.flutter_point).
The correlation is Pearson's r over the points and the ratio measured / model per point (the
paper reports "fair to good" correlation in the tunnel). No ROS.
"""
from __future__ import annotations

import numpy as np

FLUTTER_SPEEDS_MPS = np.arange(20.0, 60.0 + 1e-9, 2.0)   # bracket of the flutter search (physics brief: 35-45)


def is_harmonic(freq_hz) -> float | None:
    """The gust's one frequency [Hz] when its instantaneous frequency is constant, else None."""
    f = np.asarray(freq_hz, float)
    f = f[np.isfinite(f)]
    if f.size == 0 or np.ptp(f) > 1e-9 * max(1.0, abs(f.mean())) or f.mean() <= 0:
        return None
    return float(f.mean())


def ods_theory(gust_rad, fs_hz, airspeed_mps, records) -> dict:
    """Per point {id, x_m, y_m, measured, model, ratio} (rms v / (h omega_F)) and the correlation.

    gust_rad: the run's gust angle from sample 0 at fs_hz; records: VibrometerRecord-like objects."""
    from delta_wing_sim.analyses.flutter import flutter_point
    from delta_wing_sim.plant import build_plant

    plant = build_plant(float(airspeed_mps))
    fs_plant = 1.0 / plant.dt
    g = np.asarray(gust_rad, float)
    g = np.where(np.isfinite(g), g, 0.0)
    if abs(fs_hz - fs_plant) > 1e-9 * fs_plant:   # a DAQ-rate gust: to the plant's steps (t_n = n dt)
        t = np.arange(g.size) / fs_hz
        g = np.interp(np.arange(int(t[-1] * fs_plant)) / fs_plant, t, g)
    result = plant.run(g)
    h = float(plant.h)
    fl = flutter_point(build_plant(float(airspeed_mps)), FLUTTER_SPEEDS_MPS)
    f_F = fl['flutter_frequency_hz']
    if not f_F:
        raise ValueError(f'no flutter point between {FLUTTER_SPEEDS_MPS[0]:g} and {FLUTTER_SPEEDS_MPS[-1]:g} m/s')
    norm = h * 2.0 * np.pi * f_F
    t_rows = (np.arange(result.q_dot.shape[0]) + 1) * plant.dt   # row k: the state after step k
    by_point = {}
    for r in records:
        v = np.asarray(r.velocity_mps, float)
        if int(r.status) != 0 or not np.isfinite(v).any():
            continue
        t0, t1 = r.first_sample_index / r.sample_rate_hz, (r.first_sample_index + v.size) / r.sample_rate_hz
        rows = (t_rows >= t0) & (t_rows < t1)
        if rows.sum() < 2:
            continue
        W = plant.model.mode_values([r.position.x], [r.position.y])[:, 0]
        model_v = result.q_dot[rows] @ W * float(r.direction.z)
        p = by_point.setdefault(r.scan_point_id, {'id': r.scan_point_id, 'x_m': float(r.position.x),
                                                  'y_m': float(r.position.y), 'm': [], 't': []})
        p['m'].append(float(np.sqrt(np.nanmean(v * v))))
        p['t'].append(float(np.sqrt(np.mean(model_v * model_v))))
    points = []
    for p in by_point.values():
        meas, model = float(np.mean(p['m'])) / norm, float(np.mean(p['t'])) / norm
        points.append({'id': p['id'], 'x_m': p['x_m'], 'y_m': p['y_m'], 'records': len(p['m']),
                       'measured_rms_normalised': meas, 'model_rms_normalised': model,
                       'ratio_measured_over_model': meas / model if model > 0 else float('nan')})
    m = np.array([p['measured_rms_normalised'] for p in points])
    t = np.array([p['model_rms_normalised'] for p in points])
    r = float(np.corrcoef(m, t)[0, 1]) if len(points) >= 3 and m.std() > 0 and t.std() > 0 else float('nan')
    return {'definition': 'rms velocity / (h omega_F) per scan point, measured vs the library plant driven by '
                          'the run\'s own gust record', 'airspeed_mps': float(airspeed_mps),
            'flutter_frequency_hz': float(f_F), 'thickness_m': h, 'points': points, 'correlation_r': r,
            'mean_ratio_measured_over_model': float(np.nanmean(m / t)) if points else float('nan')}


def figure(th, out_dir):
    """theory_vs_measured.png: measured against model per point, and both on the planform."""
    from pathlib import Path

    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    from deltawing_contract.limits import ROOT_CHORD_M, SPAN_M
    pts = th['points']
    m = np.array([p['measured_rms_normalised'] for p in pts])
    t = np.array([p['model_rms_normalised'] for p in pts])
    fig, ax = plt.subplots(1, 2, figsize=(10, 4.2))
    top = 1.1 * max(m.max(), t.max())
    ax[0].plot([0, top], [0, top], 'k:', lw=0.8)
    ax[0].plot(t, m, 'o')
    ax[0].set_xlabel('model rms v / (h omega_F)')
    ax[0].set_ylabel('measured rms v / (h omega_F)')
    ax[0].set_title(f"per scan point: r = {th['correlation_r']:.3f}, mean ratio {th['mean_ratio_measured_over_model']:.3f}")
    ax[1].plot([0, ROOT_CHORD_M, ROOT_CHORD_M, 0], [0, SPAN_M, 0, 0], 'k-', lw=0.8)
    sc = ax[1].scatter([p['x_m'] for p in pts], [p['y_m'] for p in pts], c=m / t, cmap='coolwarm', vmin=0.8, vmax=1.2)
    fig.colorbar(sc, ax=ax[1], label='measured / model')
    ax[1].set_aspect('equal')
    ax[1].set_xlabel('x [m]')
    ax[1].set_ylabel('y [m]')
    ax[1].set_title(f"U = {th['airspeed_mps']:g} m/s, f_F = {th['flutter_frequency_hz']:.2f} Hz")
    fig.tight_layout()
    path = Path(out_dir) / 'theory_vs_measured.png'
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
