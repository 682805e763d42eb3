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
    """rms velocity per scan point of A and B side by side on the planform outline, one colour
    scale, each titled with whether it is an operating shape (run_analysis._shape_kind)."""
    return rms_shape_figure([(labels[0], A.get('vibration_shape'), A.get('vibration_shape_kind')),
                             (labels[1], B.get('vibration_shape'), B.get('vibration_shape_kind'))],
                            out_dir, 'vibration_shapes.png')


def _frf_columns(pa, pb, section):
    """Points of A and B drawn in frf.png: the matched pairs (same columns), else each run's own."""
    if section and section['matched']:
        ia = {p['id']: p for p in pa}
        ib = {p['id']: p for p in pb}
        rows = section['matched'][:FRF_MAX_POINTS]
        return [ia[r['a']] for r in rows], [ib[r['b']] for r in rows]
    return pa[:FRF_MAX_POINTS], pb[:FRF_MAX_POINTS]


def _first_peak(points, summaries):
    for p, s in zip(points, summaries):
        if s['peaks'] and s['peaks'][0]['circle_fit'].get('centre'):
            return p, s['peaks'][0]
    return None, None


def write_figures(A, B, curves, out_dir, labels, pa=(), pb=(), section=None) -> list[tuple[str, str]]:
    """Every figure the two runs have data for, in report order: [(file name, description)]."""
    ca, cb = _frf_columns(list(pa), list(pb), section)
    made = [spectra(A, B, out_dir, labels), rms_vs_frequency(A, B, out_dir, labels),
            coherence(curves, out_dir, labels), vibration_shapes(A, B, out_dir, labels),
            frf_figure([(labels[0], '-', ca), (labels[1], '--', cb)], out_dir)]
    if section:
        na = _first_peak(pa, section['points']['a'])
        nb = _first_peak(pb, section['points']['b'])
        made.append(nyquist_figure([(labels[0], '-', *na), (labels[1], '--', *nb)], out_dir))
        made.append(ods_figure([(labels[0], section['ods']['a']), (labels[1], section['ods']['b'])], out_dir))
    return [f for f in made if f is not None]


# --- FRF, Nyquist and operating-shape figures (rig compare and rig report) ---------------------
FRF_MAX_POINTS = 4              # columns of frf.png
FRF_XMIN_HZ = 0.5
EXCITED = 1e-3                  # frf.EXCITED_FRACTION: lines where the reference has power


def _outline(ax):
    from .frf import planform_outline
    x, y = planform_outline()
    ax.plot(x, y, 'k-', lw=1)
    ax.set(xlabel='x [m] (root chord, y = 0)', ylabel='y [m]', aspect='equal',
           xlim=(-0.02, PLATE_EXTENT_M[1]), ylim=(-0.02, PLATE_EXTENT_M[1]))


def frf_figure(runs, out_dir, name='frf.png'):
    """|H1|, |H2| (log-log, labelled frequency ticks), phase of H1 and coherence of up to
    FRF_MAX_POINTS points; runs: [(label, style, [point])] with the points to draw, same order."""
    cols = max((len(p[:FRF_MAX_POINTS]) for _, _, p in runs), default=0)
    if not cols:
        return None
    from matplotlib.ticker import FuncFormatter, LogLocator
    plt = _pyplot()
    fig, axs = plt.subplots(3, cols, figsize=(4.6 * cols, 9), squeeze=False, sharex='col')
    fmt = FuncFormatter(lambda v, _: f'{v:g}')
    fmax = [0.0] * cols                     # x axis: to 1.5 x the highest line the reference excites
    plotted = 0
    for label, style, pts in runs:
        for c, p in enumerate(pts[:FRF_MAX_POINTS]):
            fr = p['frf']
            if fr is None:
                continue
            f = fr['f']
            k = f >= FRF_XMIN_HZ
            h = np.abs(fr['H1'][k])
            if not np.any(np.isfinite(h) & (h > 0)):   # a reference with no power (none recorded): no FRF to draw
                continue
            plotted += 1
            ex = f[fr['Gxx'] >= EXCITED * np.max(fr['Gxx'][1:])]
            fmax[c] = max(fmax[c], min(f[-1], 1.5 * ex[-1]) if ex.size else f[-1])
            axs[0, c].loglog(f[k], np.abs(fr['H1'][k]), style, label=f'{label} H1')
            axs[0, c].loglog(f[k], np.abs(fr['H2'][k]), style, alpha=0.45, lw=0.8, label=f'{label} H2')
            axs[1, c].semilogx(f[k], np.degrees(np.angle(fr['H1'][k])), style, label=label)
            if fr['coherence'] is not None:
                axs[2, c].semilogx(f[k], fr['coherence'][k], style, label=label)
            axs[0, c].set_title(f'{p["id"]}' + (f' ({p["x_m"]:.3f}, {p["y_m"]:.3f}) m' if p['x_m'] is not None else ''))
    for c in range(cols):
        axs[0, c].set(ylabel='|H| [m/s per rad]')
        axs[1, c].set(ylabel='phase of H1 [deg]', ylim=(-185, 185), yticks=[-180, -90, 0, 90, 180])
        axs[2, c].set(ylabel='coherence $\\gamma^2$', ylim=(0, 1.05), xlabel='frequency [Hz]')
        if fmax[c] > FRF_XMIN_HZ:
            axs[2, c].set_xlim(FRF_XMIN_HZ, fmax[c])
        for r in range(3):
            ax = axs[r, c]
            ax.xaxis.set_major_locator(LogLocator(base=10, subs=(1, 2, 5)))
            ax.xaxis.set_major_formatter(fmt)
            ax.xaxis.set_minor_formatter(FuncFormatter(lambda v, _: ''))
            ax.grid(True, which='both', alpha=0.3)
        axs[0, c].legend(fontsize=7)
    if not plotted:
        plt.close(fig)
        return None
    fig.suptitle('frequency response reference -> velocity (H1 = Gxy/Gxx, H2 = Gyy/Gyx) and coherence')
    _save(plt, fig, out_dir, name)
    return name, 'H1 and H2 magnitude, phase and coherence per point (log frequency axis)'


def nyquist_figure(runs, out_dir, name='nyquist.png'):
    """Nyquist plot of H1 around the strongest peak of each run's first point with a peak, and the
    circle of the Kennedy-Pancu fit; runs: [(label, style, point, peak)]."""
    runs = [r for r in runs if r[2] is not None and r[3] is not None and r[3]['circle_fit'].get('centre')]
    if not runs:
        return None
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(6, 6))
    for label, style, p, pk in runs:
        fr, cf = p['frf'], pk['circle_fit']
        lo, hi = cf['f_range_hz']
        k = (fr['f'] >= lo - 3 * fr['resolution_hz']) & (fr['f'] <= hi + 3 * fr['resolution_hz'])
        h = fr['H1'][k]
        ax.plot(h.real, h.imag, style + 'o' if len(style) == 1 else style, ms=3, label=f'{label}: {p["id"]} H1')
        t = np.linspace(0, 2 * np.pi, 200)
        ax.plot(cf['centre'][0] + cf['radius'] * np.cos(t), cf['centre'][1] + cf['radius'] * np.sin(t), 'k:', lw=0.8)
        ax.plot([], [], 'k:', label=f'{label} circle fit: {cf["natural_frequency_hz"]:.3f} Hz, zeta {cf["damping_ratio"]:.4f}')
    ax.set(title='Nyquist plot of H1 around the peak', xlabel='Re H1 [m/s per rad]', ylabel='Im H1', aspect='equal')
    ax.legend(fontsize=7)
    _save(plt, fig, out_dir, name)
    return name, 'Nyquist plot of H1 around the main peak with the fitted circle (damping by circle fit)'


def ods_figure(runs, out_dir, name='ods.png'):
    """Operating deflection shapes on the planform outline: per frequency a row, per run two panels
    (|H1| and phase of H1 per point); runs: [(label, ods list)] (frf.ods)."""
    freqs = [o['frequency_hz'] for o in runs[0][1]] if runs else []
    if not freqs or not any(len(o['points']) >= 2 for _, ods in runs for o in ods):
        return None
    plt = _pyplot()
    n = len(runs)
    fig, axs = plt.subplots(len(freqs), 2 * n, figsize=(4.2 * 2 * n, 3.9 * len(freqs)), squeeze=False)
    for r, f0 in enumerate(freqs):
        for c, (label, ods) in enumerate(runs):
            o = ods[r]
            ex = [p for p in o['points'] if p['excited']]
            no = [p for p in o['points'] if not p['excited']]
            am, ap = axs[r, 2 * c], axs[r, 2 * c + 1]
            for ax in (am, ap):
                _outline(ax)
                if no:
                    ax.plot([p['x_m'] for p in no], [p['y_m'] for p in no], 'x', color='0.6', label='not excited at f')
            if ex:
                sc = am.scatter([p['x_m'] for p in ex], [p['y_m'] for p in ex], c=[p['magnitude'] for p in ex],
                                s=90, cmap='viridis')
                fig.colorbar(sc, ax=am, label='|H1| [m/s per rad]', shrink=0.8)
                sp = ap.scatter([p['x_m'] for p in ex], [p['y_m'] for p in ex], c=[p['phase_deg'] for p in ex],
                                s=90, cmap='twilight', vmin=-180, vmax=180)
                fig.colorbar(sp, ax=ap, label='phase [deg]', shrink=0.8)
            am.set_title(f'{label}: ODS |H1| at {f0:.2f} Hz', fontsize=9)
            ap.set_title(f'{label}: ODS phase at {f0:.2f} Hz', fontsize=9)
            if no:
                am.legend(fontsize=7, loc='upper left')
    _save(plt, fig, out_dir, name)
    return name, 'operating deflection shapes (|H1| and phase per point) on the planform outline'


def rms_shape_figure(runs, out_dir, name):
    """rms velocity per point on the planform outline, one panel per run, one colour scale;
    runs: [(label, shape, kind)] (run_analysis vibration_shape, vibration_shape_kind)."""
    runs = [r for r in runs if r[1]]
    if not runs:
        return None
    plt = _pyplot()
    vals = [p['rms_velocity_mps'] for _, s, _ in runs for p in s]
    fig, axs = plt.subplots(1, len(runs), figsize=(5.2 * len(runs), 5), squeeze=False)
    for ax, (label, s, kind) in zip(axs[0], runs, strict=True):
        _outline(ax)
        sc = ax.scatter([p['x_m'] for p in s], [p['y_m'] for p in s], c=[p['rms_velocity_mps'] for p in s],
                        s=120, cmap='viridis', vmin=min(vals), vmax=max(vals))
        op = (kind or {}).get('operating')
        what = 'rms per point' + {True: ': operating shape', False: ': NOT an operating shape (many gust frequencies)',
                                  None: ''}[op]
        ax.set_title(f'{label}: {what}', fontsize=9)
    fig.colorbar(sc, ax=list(axs[0]), label='rms velocity [m/s]')
    fig.savefig(os.path.join(out_dir, name), dpi=DPI)
    plt.close(fig)
    return name, 'rms velocity per scan point on the planform outline'
