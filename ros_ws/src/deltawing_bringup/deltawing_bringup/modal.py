"""`./rig modal BAG [--json] [--plot DIR]`: experimental modal analysis of a vibrometer grid scan.

What a modal tester does with a scanning-vibrometer measurement, on a rig bag (issue 16, item 4):

1. FRFs. Every /vibrometer/records message holds the velocity at one scan point and, sampled by
   the same clock after the same anti-alias filter, the reference channel (the gust probe's
   angle, `reference_angle_rad`). Per scan point the H1 estimator over all valid records of that
   point: H1(f) = sum_r S_xy,r(f) / sum_r S_xx,r(f), x the reference, y the velocity, the cross
   and auto spectra of each record from scipy.signal.csd / welch (Hann window, mean removed;
   default one segment per record: 600 samples = 0.427 Hz lines), with the ordinary coherence
   gamma^2 = |S_xy|^2 / (S_xx S_yy). The filter is common to both channels and cancels.
   Records are never joined across the scan's moves: each is its own average.
2. Poles. sdypy-EMA's LSCF (least-squares complex frequency, common denominator over all
   points) on the band [--f-min, --f-max], model orders 2 .. 2 x --max-order. The FRF is velocity
   per gust angle, so frf_form='mobility'. The stabilisation diagram is read automatically: a
   pole (positive frequency in the band, 0 < zeta < --max-damping) is stable when the next lower
   order has one within --stable-f (relative frequency) and --stable-zeta (relative damping);
   stable poles are grouped by frequency (neighbours within --stable-f); a group holding stable
   poles at --min-stable or more of the orders is a physical mode, represented by its pole
   nearest the group's median frequency and damping. sdypy's natural frequency is |s| / 2 pi
   and zeta = -Re s / |s| (tools.complex_freq_to_freq_and_damp).
3. Mode shapes: sdypy-EMA's LSFD (residues at every point with lower and upper residuals, on the
   same band) for the selected poles: complex mode shapes at the scan points.
4. Model: the aeroelastic modes of the linear plant (F_N = 0) at the run's airspeed (from the
   /gust chunks), from the eigen-analysis of the discrete-time system x^{t+1} = Phi x^t
   (delta_wing_sim.plant.linear; s = ln(lambda) / dt), the structural branches tracked up from
   1 m/s as `./rig flutter` does (analyses.flutter.track_modes). The model's mode shape at the
   scan points is W_k(x, y) times the modal part q of the eigenvector (model.mode_values), times
   the beam's direction . e_z (the vibrometer sees that component). MAC (sdypy.EMA.tools.MAC)
   between every identified and every model mode; each identified mode is paired with the model
   mode of the largest MAC. Frequencies on both sides are natural frequencies |s| / 2 pi.

Refused (one line, exit 2): a bag whose records cover fewer than --min-points scan points (no grid
scan), records without a reference channel, no valid records, a band outside the records'
Nyquist frequency. A bag that cannot be read at all: exit 1 (as `rig report`).
"""
from __future__ import annotations

import json
import sys
import warnings
from dataclasses import dataclass, field

import numpy as np

#: Defaults (each option's help says its unit and default).
F_MIN_HZ = 2.0          # below the first aeroelastic mode (7.5-8.6 Hz) and above the DC line
F_MAX_HZ = 45.0         # above the third mode (33-34 Hz), below the fourth (67-70 Hz)
MAX_ORDER = 40          # sdypy's pol_order_high: LSCF orders 2, 4, .., 2 x 40
STABLE_F = 0.01         # relative frequency change between consecutive orders of a stable pole
STABLE_ZETA = 0.05      # relative damping change of a stable pole
MIN_STABLE = 0.4        # a mode is stable at >= this fraction of the orders
MAX_DAMPING = 0.5       # poles with more damping are not structural modes (aero lags)
MIN_POINTS = 3          # a grid scan: at least this many scan points


class ModalError(ValueError):
    """A bag or a setting the analysis refuses (one line, exit 2)."""


@dataclass
class ScanPointData:
    index: int
    id: str
    x_m: float
    y_m: float
    normal_gain: float
    velocity: list = field(default_factory=list)      # one array per valid record [m/s]
    reference: list = field(default_factory=list)     # the same records' reference [rad]


@dataclass
class Scan:
    bag: str
    sample_rate_hz: float
    airspeed_mps: float | None
    points: list                                      # ScanPointData, by scan point index
    skipped: dict                                     # reason -> count of records left out
    problems: list


# ---------------------------------------------------------------------------------------------
# reading
# ---------------------------------------------------------------------------------------------

def read_scan(bag, min_points: int = MIN_POINTS) -> Scan:
    """The vibrometer records of a bag, grouped by scan point; the airspeed from /gust."""
    from .bag.contents import load
    contents = load(bag, topics=['/vibrometer/records', '/gust', '/wing_state'], require_messages=False)
    recs = contents.decoded('/vibrometer/records')
    if not recs:
        raise ModalError(f'{bag}: no /vibrometer/records in the bag: a modal analysis needs a vibrometer grid scan '
                         f'(e.g. scenarios/tunnel_20ms_grid_modal.yaml)')
    points, skipped, rates = {}, {}, set()
    for _, m in recs:
        v = np.asarray(m.velocity_mps, float)
        r = np.asarray(m.reference_angle_rad, float)
        key = str(m.scan_point_id) or f'#{m.scan_point_index}'
        p = points.get(key)
        if p is None:
            d = np.array([m.direction.x, m.direction.y, m.direction.z], float)
            gain = float(d[2] / np.linalg.norm(d)) if np.linalg.norm(d) > 0 else 1.0
            p = points[key] = ScanPointData(int(m.scan_point_index), key, float(m.position.x), float(m.position.y), gain)
        why = ''
        if m.status != 0:
            why = 'status not valid'
        elif v.size < 16 or r.size != v.size:
            why = 'too short or reference of another length'
        elif not np.all(np.isfinite(r)):
            why = 'no reference channel (NaN)'
        elif not np.all(np.isfinite(v)):
            why = 'dropouts (NaN samples)'
        if why:
            skipped[why] = skipped.get(why, 0) + 1
            continue
        rates.add(round(float(m.sample_rate_hz), 9))
        p.velocity.append(v)
        p.reference.append(r)
    if len(points) < min_points:
        raise ModalError(f'{bag}: the vibrometer records cover {len(points)} scan point(s), a modal analysis needs a '
                         f'grid scan of at least {min_points} (e.g. scenarios/tunnel_20ms_grid_modal.yaml)')
    used = [p for p in points.values() if p.velocity]
    if not used:
        reasons = ', '.join(f'{n} {k}' for k, n in skipped.items())
        raise ModalError(f'{bag}: no usable vibrometer record ({reasons})')
    if len(rates) != 1:
        raise ModalError(f'{bag}: the records have several sample rates {sorted(rates)} Hz')
    if len(used) < min_points:
        raise ModalError(f'{bag}: only {len(used)} scan point(s) have usable records (at least {min_points} needed)')
    speeds = set()
    for topic in ('/gust', '/wing_state'):
        if speeds:
            break
        for _, m in contents.decoded(topic):
            speeds.add(round(float(m.airspeed_mps), 6))
    speeds.discard(0.0)
    if len(speeds) > 1:
        raise ModalError(f'{bag}: the airspeed changed during the run ({sorted(speeds)} m/s): one airspeed per '
                         f'modal analysis')
    return Scan(str(bag), float(rates.pop()), speeds.pop() if speeds else None,
                sorted(used, key=lambda p: p.index), skipped, list(contents.problems))


# ---------------------------------------------------------------------------------------------
# FRFs
# ---------------------------------------------------------------------------------------------

def frf_h1(velocity, reference, fs: float, nperseg: int | None = None, window: str = 'hann', overlap: float = 0.5):
    """H1 = sum S_xy / sum S_xx over records (x reference, y velocity), coherence, n segments.

    velocity, reference: lists of equal-length arrays, one pair per record. nperseg None: the
    record length (one segment per record)."""
    from scipy import signal
    n = min(len(v) for v in velocity)
    nseg = n if not nperseg else int(nperseg)
    if nseg > n:
        raise ModalError(f'--nperseg {nseg} is longer than the records ({n} samples)')
    kw = dict(fs=fs, window=window, nperseg=nseg, noverlap=int(overlap * nseg) if nseg < n else 0,
              detrend='constant', scaling='density')
    sxy = sxx = syy = 0.0
    count = 0
    for v, r in zip(velocity, reference):
        v, r = np.asarray(v[:n], float), np.asarray(r[:n], float)
        f, pxy = signal.csd(r, v, **kw)
        _, pxx = signal.welch(r, **kw)
        _, pyy = signal.welch(v, **kw)
        sxy, sxx, syy = sxy + pxy, sxx + pxx, syy + pyy
        count += 1 + (n - nseg) // max(1, nseg - kw['noverlap']) if nseg < n else 1
    with np.errstate(divide='ignore', invalid='ignore'):
        h1 = np.where(sxx > 0, sxy / sxx, 0.0)
        coh = np.where(sxx * syy > 0, np.abs(sxy) ** 2 / (sxx * syy), 0.0)
    return f, h1, coh, count


# ---------------------------------------------------------------------------------------------
# identification (sdypy-EMA)
# ---------------------------------------------------------------------------------------------

def _poles_per_order(model, f_min, f_max, max_damping):
    """[(order, index in all_poles[j], f, zeta)] of the candidate poles of every LSCF order."""
    out = []
    for j, poles in enumerate(model.all_poles):
        f = np.abs(poles) / (2 * np.pi)
        z = -poles.real / np.maximum(np.abs(poles), 1e-300)
        ok = (poles.imag > 0) & (f >= f_min) & (f <= f_max) & (z > 0) & (z < max_damping)
        out.append([(j, int(i), float(f[i]), float(z[i])) for i in np.flatnonzero(ok)])
    return out


def stabilisation(model, f_min, f_max, stable_f=STABLE_F, stable_zeta=STABLE_ZETA, max_damping=MAX_DAMPING):
    """Candidate poles per order, each marked stable (frequency and damping) against the order below."""
    per = _poles_per_order(model, f_min, f_max, max_damping)
    rows = []
    for j, cands in enumerate(per):
        prev = per[j - 1] if j > 0 else []
        for (o, i, f, z) in cands:
            stable = any(abs(f - pf) <= stable_f * f and abs(z - pz) <= stable_zeta * z for (_, _, pf, pz) in prev)
            rows.append({'order_index': o, 'order': 2 * (o + 1), 'pole_index': i, 'frequency_hz': f,
                         'damping_ratio': z, 'stable': bool(stable)})
    return rows


def pick_modes(rows, n_orders: int, stable_f=STABLE_F, min_stable=MIN_STABLE):
    """Physical modes from the stabilisation rows: groups of stable poles close in frequency that
    appear at >= min_stable of the orders; one representative pole per group."""
    st = sorted((r for r in rows if r['stable']), key=lambda r: r['frequency_hz'])
    groups, cur = [], []
    for r in st:
        if cur and r['frequency_hz'] - cur[-1]['frequency_hz'] > stable_f * r['frequency_hz']:
            groups.append(cur)
            cur = []
        cur.append(r)
    if cur:
        groups.append(cur)
    picked = []
    for g in groups:
        orders = {r['order_index'] for r in g}
        if len(orders) < min_stable * n_orders:
            continue
        fm = float(np.median([r['frequency_hz'] for r in g]))
        zm = float(np.median([r['damping_ratio'] for r in g]))
        best = min(g, key=lambda r: abs(r['frequency_hz'] - fm) / fm + abs(r['damping_ratio'] - zm) / zm)
        picked.append(dict(best, n_stable_orders=len(orders)))
    return picked


def identify(freq, H, f_min=F_MIN_HZ, f_max=F_MAX_HZ, max_order=MAX_ORDER, stable_f=STABLE_F,
             stable_zeta=STABLE_ZETA, min_stable=MIN_STABLE, max_damping=MAX_DAMPING, frf_form='mobility'):
    """LSCF poles, automatic stabilisation picking, LSFD shapes. H: (n_points, n_freq) on freq
    (uniform, from 0 Hz). Returns dict(modes=[...], shapes (n_points, n_modes) complex, rows=stabilisation)."""
    from sdypy import EMA
    freq = np.asarray(freq, float)
    if f_max > freq[-1] or f_min < 0 or f_min >= f_max:
        raise ModalError(f'band {f_min:g} .. {f_max:g} Hz: must satisfy 0 <= f-min < f-max <= {freq[-1]:g} Hz '
                         f'(the records\' Nyquist frequency)')
    with warnings.catch_warnings():
        warnings.simplefilter('ignore')
        model = EMA.Model(frf=np.asarray(H), freq=freq, lower=f_min, upper=f_max, pol_order_high=int(max_order),
                          frf_form=frf_form)
        model.get_poles(method='lscf', show_progress=False)
    rows = stabilisation(model, f_min, f_max, stable_f, stable_zeta, max_damping)
    picked = pick_modes(rows, len(model.all_poles), stable_f, min_stable)
    modes, shapes = [], np.zeros((np.asarray(H).shape[0], 0), complex)
    if picked:
        model.pole_ind = np.array([[p['order_index'], p['pole_index']] for p in picked], dtype=int)
        model.nat_freq = [p['frequency_hz'] for p in picked]
        model.nat_xi = [p['damping_ratio'] for p in picked]
        with warnings.catch_warnings():
            warnings.simplefilter('ignore')
            _, A = model.get_constants(method='lsfd', whose_poles='own', f_lower=f_min, f_upper=f_max)
        shapes = np.asarray(A)
        modes = [{'frequency_hz': p['frequency_hz'], 'damping_ratio': p['damping_ratio'], 'order': p['order'],
                  'stable_orders': p['n_stable_orders']} for p in picked]
    return {'modes': modes, 'shapes': shapes, 'rows': rows, 'n_orders': len(model.all_poles),
            'freq': model.freq, 'band': (f_min, f_max)}


# ---------------------------------------------------------------------------------------------
# model modes (linear eigen-analysis of the plant)
# ---------------------------------------------------------------------------------------------

def model_modes(plant, U: float, x_m, y_m, gains=None, n_keep: int = 6):
    """Aeroelastic modes of the linear plant at U: natural frequency |s|/2 pi, damping, damped
    frequency, and the mode shapes at the points (n_points, n_keep), structural branches tracked
    from 1 m/s (analyses.flutter.track_modes, as `rig flutter`)."""
    from delta_wing_sim.analyses.flutter import fine_speeds, track_modes
    from delta_wing_sim.plant.linear import linear_system

    def eig_at(u):
        plant.set_airspeed(float(u))
        L = linear_system(plant)
        lam, Q = L.eig()
        return np.log(lam.astype(complex)) / L.dt, Q

    speeds = list(fine_speeds([U]))
    if not speeds or abs(speeds[-1] - U) > 1e-9:
        speeds.append(float(U))
    eigs = [eig_at(u) for u in speeds]
    branches = track_modes(plant.model, eigs)[-1]            # s of each structural branch at U
    s_all, Q_all = eigs[-1]
    W = np.asarray(plant.model.mode_values(np.asarray(x_m, float), np.asarray(y_m, float)))   # (n_modes, n_pts)
    g = np.ones(W.shape[1]) if gains is None else np.asarray(gains, float)
    out = []
    for k, s in enumerate(branches[:n_keep]):
        j = int(np.argmin(np.abs(s_all - s)))
        shape = (W.T @ Q_all[:, j]) * g
        out.append({'mode': k + 1, 'frequency_hz': float(abs(s) / (2 * np.pi)),
                    'damped_frequency_hz': float(abs(s.imag) / (2 * np.pi)),
                    'damping_ratio': float(-s.real / abs(s)), 'shape': shape})
    return out


def mac(a, b) -> np.ndarray:
    """MAC matrix (sdypy.EMA.tools.MAC) of shape sets a (n, k) and b (n, m)."""
    from sdypy.EMA import tools
    with warnings.catch_warnings():   # its denominators are real but complex-typed (ComplexWarning)
        warnings.simplefilter('ignore')
        return np.atleast_2d(np.real(tools.MAC(np.asarray(a, complex), np.asarray(b, complex))))


# ---------------------------------------------------------------------------------------------
# the whole analysis
# ---------------------------------------------------------------------------------------------

def analyse(scan: Scan, plant=None, nperseg=None, window='hann', overlap=0.5, progress=None, **ident):
    """FRFs, identification and (with a plant) MAC against the model's modes. Returns a dict."""
    tick = progress or (lambda n=1: None)
    fs = scan.sample_rate_hz
    H, C, counts = [], [], []
    for p in scan.points:
        f, h, c, n = frf_h1(p.velocity, p.reference, fs, nperseg, window, overlap)
        H.append(h), C.append(c), counts.append(n)
        tick(1)
    H, C = np.array(H), np.array(C)
    res = identify(f, H, **ident)
    tick(1)
    band = (f >= res['band'][0]) & (f <= res['band'][1])
    out = {'bag': scan.bag, 'airspeed_mps': scan.airspeed_mps, 'sample_rate_hz': fs,
           'scan_points': len(scan.points), 'records_per_point': [len(p.velocity) for p in scan.points],
           'records_skipped': scan.skipped,
           'frf': {'estimator': 'H1 = S_xy / S_xx (x: reference_angle_rad, y: velocity)',
                   'unit': 'm/s per rad', 'resolution_hz': float(f[1] - f[0]), 'window': window,
                   'nperseg': int(nperseg or min(len(v) for p in scan.points for v in p.velocity)),
                   'averages_per_point_min': int(min(counts)),
                   'coherence_mean_in_band': float(C[:, band].mean()),
                   'coherence_min_point_mean_in_band': float(C[:, band].mean(axis=1).min())},
           'identification': {'method': 'sdypy-EMA LSCF poles + LSFD residues', 'band_hz': list(res['band']),
                              'orders': [2, 2 * res['n_orders']], 'stable_frequency_tol': ident.get('stable_f', STABLE_F),
                              'stable_damping_tol': ident.get('stable_zeta', STABLE_ZETA),
                              'min_stable_fraction': ident.get('min_stable', MIN_STABLE)},
           'points': [{'id': p.id, 'index': p.index, 'x_m': p.x_m, 'y_m': p.y_m} for p in scan.points],
           'modes': [dict(m) for m in res['modes']], 'problems': scan.problems}
    shapes = res['shapes']
    for k, m in enumerate(out['modes']):
        phi = shapes[:, k]
        i = int(np.argmax(np.abs(phi)))
        phi = phi / phi[i] if abs(phi[i]) > 0 else phi
        m['shape_real'] = [float(v) for v in phi.real]
        m['shape_imag'] = [float(v) for v in phi.imag]
    arrays = {'freq': f, 'H': H, 'coherence': C, 'shapes': shapes, 'rows': res['rows']}
    if plant is not None and scan.airspeed_mps:
        mm = model_modes(plant, scan.airspeed_mps, [p.x_m for p in scan.points], [p.y_m for p in scan.points],
                         [p.normal_gain for p in scan.points])
        tick(1)
        M = mac(shapes, np.column_stack([m['shape'] for m in mm])) if out['modes'] else np.zeros((0, len(mm)))
        out['model_modes'] = [{k: v for k, v in m.items() if k != 'shape'} for m in mm]
        out['mac_matrix'] = M.tolist()
        for k, m in enumerate(out['modes']):
            j = int(np.argmax(M[k]))
            mj = mm[j]
            m.update({'model_mode': mj['mode'], 'model_frequency_hz': mj['frequency_hz'],
                      'model_damping_ratio': mj['damping_ratio'], 'mac': float(M[k, j]),
                      'frequency_error': m['frequency_hz'] / mj['frequency_hz'] - 1.0})
        arrays['model_modes'] = mm
    elif plant is not None:
        out['problems'] = out['problems'] + ['no airspeed in the bag (/gust, /wing_state): no model comparison']
    for m in out['modes']:
        m.setdefault('model_frequency_hz', None)
        m.setdefault('mac', None)
    return out, arrays


# ---------------------------------------------------------------------------------------------
# plots
# ---------------------------------------------------------------------------------------------

def plot(out: dict, arrays: dict, directory) -> list:
    import os
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    os.makedirs(directory, exist_ok=True)
    files = []
    f, H, C = arrays['freq'], arrays['H'], arrays['coherence']
    lo, hi = out['identification']['band_hz']
    rows = arrays['rows']
    # stabilisation diagram over the mean FRF magnitude
    fig, ax = plt.subplots(figsize=(9, 6))
    uns = [r for r in rows if not r['stable']]
    st = [r for r in rows if r['stable']]
    ax.scatter([r['frequency_hz'] for r in uns], [r['order'] for r in uns], s=8, marker='o', facecolors='none',
               edgecolors='0.6', label='pole')
    ax.scatter([r['frequency_hz'] for r in st], [r['order'] for r in st], s=14, marker='x', color='tab:blue',
               label='stable (frequency and damping)')
    for m in out['modes']:
        ax.axvline(m['frequency_hz'], color='tab:green', lw=1.2)
        ax.scatter([m['frequency_hz']], [m['order']], s=80, marker='s', facecolors='none', edgecolors='tab:green')
    for k, mm in enumerate(out.get('model_modes', [])):
        if lo <= mm['frequency_hz'] <= hi:
            ax.axvline(mm['frequency_hz'], color='tab:red', ls='--', lw=0.9,
                       label='model (linear eigen-analysis)' if k == 0 else None)
    ax.set(xlim=(lo, hi), xlabel='frequency [Hz]', ylabel='LSCF model order',
           title=f'stabilisation diagram ({out["scan_points"]} points, U = {out["airspeed_mps"]} m/s); '
                 f'green: identified modes')
    ax2 = ax.twinx()
    band = (f >= lo) & (f <= hi)
    ax2.semilogy(f[band], np.mean(np.abs(H[:, band]), axis=0), color='k', lw=1.0)
    ax2.set_ylabel('mean |H1| [m/s per rad]')
    ax.legend(loc='upper left', fontsize=8)
    fig.tight_layout()
    p = os.path.join(directory, 'stabilisation.png')
    fig.savefig(p, dpi=110)
    plt.close(fig)
    files.append(p)
    # FRFs and coherence
    fig, ax = plt.subplots(3, 1, figsize=(9, 9), sharex=True)
    for h, c in zip(H, C):
        ax[0].semilogy(f[band], np.abs(h[band]), lw=0.6)
        ax[1].plot(f[band], np.degrees(np.angle(h[band])), lw=0.6)
        ax[2].plot(f[band], c[band], lw=0.6)
    ax[0].set(ylabel='|H1| [m/s per rad]', title='H1 per scan point (velocity over gust angle)')
    ax[1].set(ylabel='phase [deg]')
    ax[2].set(ylabel='coherence', xlabel='frequency [Hz]', ylim=(0, 1.05))
    fig.tight_layout()
    p = os.path.join(directory, 'frf.png')
    fig.savefig(p, dpi=110)
    plt.close(fig)
    files.append(p)
    # mode shapes (real part after normalising to the largest point) vs the paired model modes
    if out['modes']:
        n = len(out['modes'])
        fig, axs = plt.subplots(2, n, figsize=(3.2 * n, 6), squeeze=False)
        x = np.array([q['x_m'] for q in out['points']])
        y = np.array([q['y_m'] for q in out['points']])
        mm = {m['mode']: m for m in arrays.get('model_modes', [])}
        for k, m in enumerate(out['modes']):
            _shape_axis(axs[0, k], x, y, np.array(m['shape_real']) + 1j * np.array(m['shape_imag']),
                        f'measured {m["frequency_hz"]:.2f} Hz, zeta {m["damping_ratio"]:.3f}')
            if m.get('model_mode') in mm:
                ref = mm[m['model_mode']]
                _shape_axis(axs[1, k], x, y, ref['shape'],
                            f'model {ref["frequency_hz"]:.2f} Hz, MAC {m["mac"]:.3f}')
            else:
                axs[1, k].axis('off')
        fig.tight_layout()
        p = os.path.join(directory, 'mode_shapes.png')
        fig.savefig(p, dpi=110)
        plt.close(fig)
        files.append(p)
    return files


def _shape_axis(ax, x, y, phi, title):
    phi = np.asarray(phi, complex)
    i = int(np.argmax(np.abs(phi)))
    phi = phi / phi[i] if abs(phi[i]) > 0 else phi
    c = 0.381
    ax.plot([0, c, c, 0], [0, c, 0, 0], color='k', lw=0.8)          # planform: apex, tip, trailing edge
    ax.plot([0.2 * c, 0.8 * c], [0, 0], color='k', lw=3)             # the clamped root segment
    sc = ax.scatter(x, y, c=phi.real, cmap='coolwarm', vmin=-1, vmax=1, s=70, edgecolors='k', linewidths=0.4)
    ax.set(title=title, aspect='equal', xlabel='x [m]', ylabel='y [m]')
    ax.title.set_fontsize(8)
    ax.figure.colorbar(sc, ax=ax, shrink=0.7)


# ---------------------------------------------------------------------------------------------
# command line
# ---------------------------------------------------------------------------------------------

def add_arguments(parser):
    from deltawing_contract import cli_types as T
    from delta_wing_sim.analyses import common
    parser.add_argument('bag', type=T.existing_path, help='bag directory (or one .mcap file) with a vibrometer grid scan')
    parser.add_argument('--json', action='store_true', help='print one JSON object on stdout (no progress bar)')
    parser.add_argument('--plot', metavar='DIR', default=None, type=T.output_dir,
                        help='write stabilisation.png, frf.png and mode_shapes.png into DIR')
    parser.add_argument('--f-min', metavar='HZ', type=T.float_in('Hz', 0.0), default=F_MIN_HZ,
                        help='lower edge of the identification band [Hz]')
    parser.add_argument('--f-max', metavar='HZ', type=T.float_in('Hz', 0.0, exclusive=True), default=F_MAX_HZ,
                        help='upper edge of the identification band [Hz] (at most the records\' Nyquist frequency)')
    parser.add_argument('--max-order', metavar='N', type=T.int_in(2, 200), default=MAX_ORDER,
                        help='highest LSCF order / 2 (sdypy pol_order_high) [1]')
    parser.add_argument('--nperseg', metavar='N', type=T.int_in(16, 1 << 20, 'samples'), default=None,
                        help='samples per FFT segment [samples] (default: the record length, one segment per record)')
    parser.add_argument('--overlap', metavar='FRACTION', type=T.float_in('', 0.0, maximum=0.9), default=0.5,
                        help='segment overlap when --nperseg is shorter than a record [1]')
    parser.add_argument('--window', choices=('hann', 'boxcar', 'hamming', 'blackman', 'flattop'), default='hann',
                        help='FFT window of the cross and auto spectra')
    parser.add_argument('--stable-f', metavar='FRACTION', type=T.float_in('', 0.0, exclusive=True, maximum=0.5),
                        default=STABLE_F, help='stable pole: relative frequency change from the order below [1]')
    parser.add_argument('--stable-zeta', metavar='FRACTION', type=T.float_in('', 0.0, exclusive=True, maximum=1.0),
                        default=STABLE_ZETA, help='stable pole: relative damping change from the order below [1]')
    parser.add_argument('--min-stable', metavar='FRACTION', type=T.float_in('', 0.0, exclusive=True, maximum=1.0),
                        default=MIN_STABLE, help='a mode is stable at this fraction of the orders at least [1]')
    parser.add_argument('--max-damping', metavar='ZETA', type=T.float_in('', 0.0, exclusive=True, maximum=1.0),
                        default=MAX_DAMPING, help='poles with more damping are not taken as modes [1]')
    parser.add_argument('--no-model', action='store_true', help='skip the model eigen-analysis and the MAC')
    common.add_config_arguments(parser)


def run(args) -> int:
    from delta_wing_sim.analyses import common
    from .bag.reader import BagError, exit_status
    try:
        scan = read_scan(args.bag)
    except BagError as exc:
        print(f'rig modal: {exc}', file=sys.stderr)
        return exit_status(exc)
    for d in scan.problems:
        print(f'rig modal: warning: damaged bag: {d}', file=sys.stderr)
    if args.f_max > scan.sample_rate_hz / 2:
        raise ModalError(f'--f-max {args.f_max:g} Hz is above the records\' Nyquist frequency '
                         f'{scan.sample_rate_hz / 2:g} Hz')
    if args.f_min >= args.f_max:
        raise ModalError(f'--f-min {args.f_min:g} Hz must be below --f-max {args.f_max:g} Hz')
    plant = None
    if not args.no_model and scan.airspeed_mps:
        plant = common.plant_from_args(args, scan.airspeed_mps, nonlinear=False, form='rom')
    total = len(scan.points) + 1 + (1 if plant is not None else 0)
    with common.progress(args, 'modal: FRFs, LSCF, model', total) as tick:
        out, arrays = analyse(scan, plant, args.nperseg, args.window, args.overlap, progress=tick,
                              f_min=args.f_min, f_max=args.f_max, max_order=args.max_order, stable_f=args.stable_f,
                              stable_zeta=args.stable_zeta, min_stable=args.min_stable, max_damping=args.max_damping)
    if args.plot:
        out['plots'] = plot(out, arrays, args.plot)
    if args.json:
        print(json.dumps(out))
        return 0
    fr = out['frf']
    lo, hi = min(out['records_per_point']), max(out['records_per_point'])
    print(f'{out["scan_points"]} scan points, {lo if lo == hi else f"{lo}-{hi}"} records '
          f'each, U = {out["airspeed_mps"]} m/s; H1 at {fr["resolution_hz"]:.3f} Hz lines, {fr["window"]} window, '
          f'>= {fr["averages_per_point_min"]} averages, mean coherence {fr["coherence_mean_in_band"]:.3f} '
          f'in {out["identification"]["band_hz"][0]:g}-{out["identification"]["band_hz"][1]:g} Hz')
    if not out['modes']:
        print('no stable mode found (see the stabilisation diagram with --plot)')
    for k, m in enumerate(out['modes'], 1):
        line = f'mode {k}: {m["frequency_hz"]:.3f} Hz, zeta {m["damping_ratio"]:.4f}'
        if m.get('mac') is not None:
            line += (f'; model mode {m["model_mode"]}: {m["model_frequency_hz"]:.3f} Hz, zeta '
                     f'{m["model_damping_ratio"]:.4f} ({100 * m["frequency_error"]:+.2f} %), MAC {m["mac"]:.3f}')
        print(line)
    if args.plot:
        print(f'plots in {args.plot}')
    return 0
