"""The PNGs of `rig compare`: one function per figure, each returning (file, description) or None
when neither run has its data. matplotlib is imported only when a figure is drawn."""
from __future__ import annotations

import os

import numpy as np

DPI = 110
PSD_PANELS = (
    ('gust_psd', 'gust PSD (averaged over the sweep periods)', 'deg$^2$/Hz'),
    ('response_psd', 'response PSD at the measurement point (plate velocity), over the periods', '(m/s)$^2$/Hz'),
    ('vib_psd', 'vibrometer velocity PSD, averaged over the records', '(m/s)$^2$/Hz'))
PSD_XMAX_HZ = {'vib_psd': 128}   # the vibrometer's Nyquist (256 Hz records); other PSDs to 100 Hz
PSD_XMAX_DEFAULT_HZ = 100
COHERENCE_XMAX_HZ = 50
PLATE_EXTENT_M = (0, 0.4)        # axes of the shape maps: the plate (root chord 0.381 m) with a margin


def _pyplot():
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    return plt


def _save(plt, fig, out_dir, name, tight=True):
    if tight:
        fig.tight_layout()
    fig.savefig(os.path.join(out_dir, name), dpi=DPI)
    plt.close(fig)


def spectra(A, B, out_dir, labels):
    """Gust, response and vibrometer PSDs of A (solid) and B (dashed), one panel each run has."""
    xa, xb = A['arrays'], B['arrays']
    panels = [(k, t, u) for k, t, u in PSD_PANELS if k in xa or k in xb]
    if not panels:
        return None
    plt = _pyplot()
    fig, axs = plt.subplots(len(panels), 1, figsize=(9, 3.3 * len(panels)), squeeze=False)
    for ax, (k, title, unit) in zip(axs[:, 0], panels):
        tops = []
        for x, lab, style in ((xa, labels[0], '-'), (xb, labels[1], '--')):
            if k in x:
                ax.semilogy(x[f'{k}_f'], x[k], style, label=lab)
                tops.append(np.max(x[k][1:]))
        ax.set_ylim(bottom=max(tops) * 1e-8)   # as rig report: not down to the detrended DC line
        ax.set(title=title, xlabel='frequency [Hz]', ylabel=unit, xlim=(0, PSD_XMAX_HZ.get(k, PSD_XMAX_DEFAULT_HZ)))
        ax.legend(title=None if len(tops) == 2 else f'only {labels[0] if k in xa else labels[1]} has this')
    _save(plt, fig, out_dir, 'spectra.png')
    return 'spectra.png', 'gust, response and vibrometer PSDs of A and B'


def rms_vs_frequency(A, B, out_dir, labels):
    """rms w/h versus the instantaneous gust frequency, the resonance of each run in the legend."""
    xa, xb = A['arrays'], B['arrays']
    if 'rms_f' not in xa and 'rms_f' not in xb:
        return None
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(9, 4))
    for x, s, lab, style in ((xa, A, labels[0], 'o-'), (xb, B, labels[1], 's--')):
        if 'rms_f' in x and x['rms_f'].size:
            ax.plot(x['rms_f'], x['rms_w_over_h'], style, label=f'{lab}: resonance {s["resonance_frequency_hz"]:.1f} Hz')
    ax.set(title='rms w/h versus instantaneous gust frequency', xlabel='gust frequency [Hz]', ylabel='rms w/h')
    if ax.get_legend_handles_labels()[0]:
        ax.legend()
    _save(plt, fig, out_dir, 'rms_vs_frequency.png')
    return 'rms_vs_frequency.png', 'rms w/h versus the instantaneous gust frequency'


def coherence(curves, out_dir, labels):
    """The coherence curves of metrics.coherences()."""
    if not curves:
        return None
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(9, 4))
    names = {'gust_to_response_a': f'gust -> response, {labels[0]}', 'gust_to_response_b': f'gust -> response, {labels[1]}',
             'response_a_to_b': 'response A -> response B (same gust)'}
    for k, (f, c) in curves.items():
        ax.plot(f, c, label=names[k])
    ax.set(title='coherence', xlabel='frequency [Hz]', ylabel='$\\gamma^2$', xlim=(0, COHERENCE_XMAX_HZ), ylim=(0, 1.05))
    ax.legend()
    _save(plt, fig, out_dir, 'coherence.png')
    return 'coherence.png', 'coherence of each response with its gust, and of the two responses'


def vibration_shapes(A, B, out_dir, labels):
    """rms velocity per scan point of A and B side by side, on one colour scale."""
    shapes = [A.get('vibration_shape'), B.get('vibration_shape')]
    if not any(shapes):
        return None
    plt = _pyplot()
    vals = [p['rms_velocity_mps'] for s in shapes if s for p in s]
    fig, axs = plt.subplots(1, 2, figsize=(10, 4.5))
    for ax, s, lab in zip(axs, shapes, labels):
        if s:
            sc = ax.scatter([p['x_m'] for p in s], [p['y_m'] for p in s], c=[p['rms_velocity_mps'] for p in s],
                            s=140, cmap='viridis', vmin=min(vals), vmax=max(vals))
        ax.set(title=f'vibration shape, {lab}', xlabel='x [m]', ylabel='y [m]', xlim=PLATE_EXTENT_M,
               ylim=PLATE_EXTENT_M, aspect='equal')
    fig.colorbar(sc, ax=axs, label='rms velocity [m/s]')
    _save(plt, fig, out_dir, 'vibration_shapes.png', tight=False)
    return 'vibration_shapes.png', 'rms velocity per scan point'


def write_figures(A, B, curves, out_dir, labels) -> list[tuple[str, str]]:
    """Every figure the two runs have data for, in report order: [(file name, description)]."""
    made = (spectra(A, B, out_dir, labels), rms_vs_frequency(A, B, out_dir, labels),
            coherence(curves, out_dir, labels), vibration_shapes(A, B, out_dir, labels))
    return [f for f in made if f is not None]
