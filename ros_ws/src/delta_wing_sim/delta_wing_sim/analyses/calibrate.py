"""Calibration of the plant's uncertain inputs to a measurement (issue 18; docs/plant.md "Calibration").

Fitted (any subset): ``damping_ratio`` (modal damping of every mode, structure.yaml's measured 0.04
by default), ``stiffening_scale`` (multiplier of the von Karman force F_N) and ``gust_gain`` (the
fraction of the probe's gust angle reaching the wing): plant.yaml keys (plant/plant.py module doc).

Method. The library plant is driven by the measured gust itself (resampled to its step rate U / dx
by a cubic spline when it was recorded at another rate) at the measured airspeed, so model and
measurement see the same sweep, period for period, and no steady-state assumption enters. The
model's response is made like the measured one before any feature is taken:

* measured by an instrument (``Measurement.instrument`` given: vibrometer records, the emulated
  rig's or a tunnel LDV's through the ingest): the model's modal velocities go through that
  instrument's own model, which returns the record the instrument would have made at each
  measured sample (its point, beam direction, anti-alias filter, sampling clock; no noise). The
  fit does not know the instrument: the bag side supplies it (deltawing_bringup/calibrate_cli.py,
  with the vibrometer library; delta_wing_sim does not depend on vibrometer);
* the plant's own rows (``on_plant_rows``: /wing_state w_dot): row for row;
* otherwise (samples at other instants, no instrument): the model's velocity at each sample's
  point and time, a cubic spline through the plant's steps.

The comparison is through one feature:

    y_b = log rms(v over the samples whose instantaneous gust frequency lies in bin b),

bins of ``bin_hz`` over the gust's band, pooled over every sweep period (the rms-versus-gust-
frequency curve of the rig brief). Residuals r_b = y_b(model) - y_b(measured), least squares
(scipy.optimize.least_squares, trust-region reflective within bounds). Why this feature makes the
three parameters identifiable: gust_gain multiplies the input, so on a linear plant it shifts every
y_b by the same log g (the level); damping sets the height of the resonance peaks against their
flanks (a peak's height goes as 1/zeta, the flanks barely move: a shape change, not a level); the
cubic stiffening acts only where the response is large, as the amplitude-dependent bending and
shift of the first (nonlinear) resonance peak, and its effect grows with the level, so it is told
from gust_gain by where in frequency the change sits (measured: docs/plant.md). The log makes the
residual a relative error, so the flanks count as much as the peaks. Bins whose measured rms is
below ``min_level`` of the largest are left out. Measurement noise adds its variance to every bin
(a bias up, largest where the response is small): the white-noise variance is the measured
response's PSD between 0.8 and 0.95 of its Nyquist frequency (above the gust band, where the
structure's own response is small) in excess of the model's there (the structure and the filter's
transition band put signal in that band too), times the noise's equivalent bandwidth (the Nyquist
frequency: noise added after any filter, as the emulated vibrometer adds it), and is added to the
model's mean square in every bin (so the measured features stay the data). A measurement whose
noise went through the instrument's filter (a tunnel LDV's, before the DAQ) gives its own band and
bandwidth (``Measurement.noise_band_hz``, ``noise_bandwidth_hz``).

Confidence intervals: from the Jacobian J at the optimum, covariance s^2 (J^T J)^-1 with
s^2 = sum r^2 / (m - p) (m bins, p parameters), intervals value +- t_{0.975, m-p} sigma. This
assumes the bins' residuals independent with one variance: the bins are disjoint sample sets and
white measurement noise is independent from sample to sample, but a sweep's ringing carries
response from one bin into the next, so where the residual is structured (a model error rather
than noise) the intervals are optimistic (the residual per bin is plotted). A parameter the
features do not determine (J^T J singular) gets an infinite interval.

Bag-free and ROS-free: a ``Measurement`` is arrays; deltawing_bringup/calibrate_cli.py reads a
bag (rig, imported, ingested) into one and is the ``rig calibrate`` command.
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Callable, Optional

import numpy as np
from scipy import stats
from scipy.interpolate import CubicSpline
from scipy.optimize import least_squares

from ..plant import build_plant
from ..plant.plant import Plant, PlantConfig

#: name -> (lower, upper bound, scale of the search variable). Bounds: the plant.yaml schema's ranges
#: cut to values a plant can run (zeta < 1; a gain of 0 drives nothing).
PARAMETERS = {
    'damping_ratio': (1e-4, 0.5, 0.04),
    'stiffening_scale': (0.0, 20.0, 1.0),
    'gust_gain': (1e-3, 20.0, 1.0),
}


class CalibrationError(ValueError):
    """A measurement or request the calibration cannot use (one line)."""


@dataclass
class Measurement:
    """What the calibration needs of a measured run (SI, stream seconds).

    gust_rad: probe gust angle at gust_fs_hz, sample k at gust_t0_s + k / gust_fs_hz (NaN: lost);
    gust_freq_hz: its instantaneous frequency per sample; response: velocity samples t_s,
    velocity_mps at points x_m, y_m (arrays of the samples' length) along a beam of z component
    direction_z (the model's velocity there is W(x, y) . q_dot times direction_z).
    on_plant_rows: the response samples are the plant's own rows (``/wing_state`` w_dot): the model is
    compared row for row.
    instrument: the instrument that made the response samples, as a model:
    ``instrument(model, t_first_s, dt_s, q_dot, gust_rad) -> (n_samples,)``, given the structural
    model (mode shapes) and the model's modal velocities q_dot (n_steps, n_modes; row k at
    t_first_s + k dt_s, NaN after a divergence) with the gust each step consumed, returns what
    the instrument would have recorded at every response sample (velocity_mps order, beam
    direction included; NaN where it makes no sample). The model is then compared with the
    measurement through it instead of point-wise (module doc)."""

    airspeed_mps: float
    gust_rad: np.ndarray
    gust_fs_hz: float
    gust_freq_hz: np.ndarray
    t_s: np.ndarray
    velocity_mps: np.ndarray
    x_m: np.ndarray
    y_m: np.ndarray
    direction_z: np.ndarray
    gust_t0_s: float = 0.0
    source: str = ''
    on_plant_rows: bool = False
    notes: list = field(default_factory=list)
    instrument: Optional[Callable] = None
    #: where the white-noise PSD is read [Hz] (None: 0.8-0.95 of the samples' Nyquist frequency) and
    #: the noise's equivalent bandwidth int |H|^2 df [Hz] (None: the Nyquist frequency)
    noise_band_hz: Optional[tuple] = None
    noise_bandwidth_hz: Optional[float] = None


def parse_params(text: str) -> tuple:
    names = tuple(p.strip() for p in str(text).split(',') if p.strip())
    if not names:
        raise CalibrationError('--params: give at least one of ' + ', '.join(PARAMETERS))
    bad = [n for n in names if n not in PARAMETERS]
    if bad:
        raise CalibrationError(f"unknown parameter(s) {', '.join(bad)}; known: {', '.join(PARAMETERS)}")
    if len(set(names)) != len(names):
        raise CalibrationError(f'--params names a parameter twice: {text}')
    return names


def plant_rows_t(t0_s: float, fs_hz: float, n: int) -> np.ndarray:
    """Stream time of plant rows 0..n-1: row k is the state after the step driven by gust sample k,
    stamped one step after it (delta_wing_sim node, WingStateChunk)."""
    return t0_s + (np.arange(n) + 1.0) / fs_hz


class Calibrator:
    """The measurement, a base plant and the features; ``fit(names)`` does the least squares."""

    def __init__(self, meas: Measurement, config: PlantConfig | None = None, structure=None,
                 bin_hz: float = 0.5, band_hz=(1.0, None), min_level: float = 0.05, min_samples: int = 20):
        if not np.isfinite(meas.gust_rad).any():
            raise CalibrationError('the measurement has no gust samples')
        if not np.isfinite(meas.velocity_mps).any():
            raise CalibrationError('the measurement has no response samples')
        self.meas = meas
        cfg = config or PlantConfig.from_yaml()
        self.base = build_plant(U=float(meas.airspeed_mps), config=cfg, structure=structure)
        self.config = self.base.config
        self.fs = 1.0 / self.base.dt
        self._drive(meas)
        self._points(meas)
        self._bins(meas, bin_hz, band_hz, min_level, min_samples)
        self.evaluations = 0

    # -- set-up ---------------------------------------------------------------------------------
    def _drive(self, m: Measurement) -> None:
        """The gust at the plant's step rate (a spline over the finite samples if the rates differ)."""
        g = np.asarray(m.gust_rad, float)
        t_g = m.gust_t0_s + np.arange(g.size) / m.gust_fs_hz
        lost = ~np.isfinite(g)
        if abs(m.gust_fs_hz - self.fs) <= 1e-9 * self.fs:
            self.t0, self.gust = m.gust_t0_s, np.where(lost, 0.0, g)
            self.lost = lost
        else:
            ok = ~lost
            n = int(np.floor((t_g[ok][-1] - t_g[ok][0]) * self.fs)) + 1
            self.t0 = float(t_g[ok][0])
            tp = self.t0 + np.arange(n) / self.fs
            self.gust = CubicSpline(t_g[ok], g[ok])(tp)
            # a plant sample is lost if its nearest measured sample was
            near = np.clip(np.rint((tp - m.gust_t0_s) * m.gust_fs_hz).astype(int), 0, g.size - 1)
            self.lost = lost[near]
            self.gust[self.lost] = 0.0
            m.notes.append(f'gust resampled from {m.gust_fs_hz:.6g} Hz to the plant rate {self.fs:.6g} Hz')
        self.t_rows = plant_rows_t(self.t0, self.fs, self.gust.size)
        t_f = t_g
        fi = np.asarray(m.gust_freq_hz, float)
        ok = np.isfinite(fi)
        self.f_of_t = (lambda t: np.interp(t, t_f[ok], fi[ok], left=np.nan, right=np.nan)) if ok.any() else None

    def _points(self, m: Measurement) -> None:
        """Response samples inside the model's run, their points' mode values."""
        t = np.asarray(m.t_s, float)
        v = np.asarray(m.velocity_mps, float)
        inside = (t >= self.t_rows[0]) & (t <= self.t_rows[-1]) & np.isfinite(v)
        if m.on_plant_rows:
            # row for row; the rows whose gust was lost are not compared
            k = np.rint((t - self.t_rows[0]) * self.fs).astype(int)
            inside &= (k >= 0) & (k < self.gust.size)
            inside[inside] &= ~self.lost[k[inside]]
        if m.instrument is not None and not m.on_plant_rows:
            # the samples the instrument model makes from the model's run (a record that starts
            # before the model's first step, or ends after its last, is not compared)
            n = self.gust.size
            probe = np.asarray(m.instrument(self.base.model, float(self.t_rows[0]), 1.0 / self.fs,
                                            np.zeros((n, self.base.n)), np.zeros(n)), float)
            if probe.shape != t.shape:
                raise CalibrationError(f'the instrument model returned {probe.size} samples for {t.size}')
            inside &= np.isfinite(probe)
        if not inside.any():
            raise CalibrationError('no response sample lies within the gust record')
        self.inside = inside
        self.t, self.v = t[inside], v[inside]
        xy = np.stack([np.asarray(m.x_m, float)[inside], np.asarray(m.y_m, float)[inside]])
        pts, self.point_of = np.unique(xy.T, axis=0, return_inverse=True)
        self.point_of = self.point_of.ravel()
        model = self.base.model
        self.W = model.mode_values(pts[:, 0], pts[:, 1])          # (n_modes, n_points)
        self.dz = np.asarray(m.direction_z, float)[inside]
        xm, ym = model.measurement_point_m
        self.at_plant_point = bool(len(pts) == 1 and np.allclose(pts[0], (xm, ym), atol=1e-9)
                                   and np.all(self.dz == 1.0))

    def _bins(self, m, bin_hz, band_hz, min_level, min_samples) -> None:
        if self.f_of_t is None:
            raise CalibrationError('the gust has no instantaneous frequency (give the gust track)')
        f = self.f_of_t(self.t)
        lo = float(band_hz[0]) if band_hz[0] is not None else 0.0
        hi = float(band_hz[1]) if band_hz[1] is not None else float(np.nanmax(f))
        edges = np.arange(lo, hi + 0.5 * bin_hz, bin_hz)
        if edges.size < 2:
            raise CalibrationError(f'the gust band {lo:g}-{hi:g} Hz holds no {bin_hz:g} Hz bin')
        b = np.digitize(f, edges) - 1
        b[~np.isfinite(f)] = -1
        b[b >= edges.size - 1] = -1
        nb = edges.size - 1
        count = np.bincount(b[b >= 0], minlength=nb)
        self._segments()
        self.psd_meas = self._band_psd(self.v)
        self.noise_var = 0.0
        rms = self._rms_bins(self.v, b, nb)
        level = np.nanmax(np.where(count >= min_samples, rms, np.nan))
        use = (count >= min_samples) & (rms >= min_level * level) & (rms > 0)
        if np.count_nonzero(use) < 4:
            raise CalibrationError(f'only {np.count_nonzero(use)} frequency bins with response: the '
                                   'measurement does not cover the gust band')
        self.edges, self.bin_of, self.nb, self.use = edges, b, nb, use
        self.centres = 0.5 * (edges[:-1] + edges[1:])
        self.y_meas_all = rms
        self.y_meas = np.log(rms[use])

    def _segments(self) -> None:
        """Contiguous stretches of the response samples (a record, a run of rows) for the PSD."""
        dt = np.diff(self.t)
        self.step = float(np.median(dt)) if dt.size else 1.0
        self.cuts = np.flatnonzero(np.abs(dt - self.step) > 0.01 * self.step) + 1

    def _band_psd(self, v) -> float:
        """Mean one-sided PSD of v in the noise band (default 0.8-0.95 of its Nyquist frequency:
        above the gust band, where the structure's response is small): Welch per contiguous
        stretch, weighted by its length. NaN when no stretch is usable."""
        from scipy import signal
        psd, weight, f = 0.0, 0, None
        for seg in np.split(np.asarray(v, float), self.cuts):
            if seg.size < 64 or not np.isfinite(seg).all():
                continue
            f, p = signal.welch(seg, 1.0 / self.step, nperseg=min(256, seg.size))
            psd, weight = psd + p * seg.size, weight + seg.size
        if f is None:
            return np.nan
        nyq = 0.5 / self.step
        lo, hi = self.meas.noise_band_hz or (0.8 * nyq, 0.95 * nyq)
        band = (f >= lo) & (f <= hi)
        return float(np.mean(psd[band] / weight)) if band.any() else np.nan

    def noise_variance(self, v_model) -> float:
        """White measurement-noise variance: the measured PSD in the band of _band_psd above the
        model's there (the model made like the measurement: through the instrument, or its rows),
        times the Nyquist frequency; 0 if the model has as much. The band is not empty for a
        noise-free record: the structure's response and the anti-alias filter's transition band
        put signal there, which a floor from the measurement alone would take for noise."""
        pm = self._band_psd(v_model)
        if not (np.isfinite(self.psd_meas) and np.isfinite(pm)):
            return 0.0
        bandwidth = self.meas.noise_bandwidth_hz or 0.5 / self.step
        return float(max(self.psd_meas - pm, 0.0) * bandwidth)

    @staticmethod
    def _rms_bins(v, b, nb):
        ok = b >= 0
        s = np.bincount(b[ok], weights=v[ok] ** 2, minlength=nb)
        c = np.bincount(b[ok], minlength=nb)
        with np.errstate(invalid='ignore', divide='ignore'):
            return np.sqrt(s / c)

    # -- model ----------------------------------------------------------------------------------
    def plant(self, values: dict) -> Plant:
        return Plant(self.base.model, self.base.system, replace(self.config, **values), aero=self.base._base)

    def model_velocity(self, values: dict) -> np.ndarray:
        """The model's velocity at the measured samples (NaN after a divergence)."""
        if self.meas.on_plant_rows:
            return self._rows_velocity(values)
        if self.meas.instrument is not None:
            return self._instrument_velocity(values)
        return self._velocity_splines(values)(self.t)

    def _instrument_velocity(self, values: dict) -> np.ndarray:
        """The measured samples as the instrument would have recorded the model's run."""
        p = self.plant(values)
        r = p.run(self.gust, record_modes=True)
        self.evaluations += 1
        qd = np.full((self.gust.size, p.n), np.nan)
        qd[:r.n_steps] = r.q_dot
        g = np.where(np.arange(self.gust.size) < r.n_steps, self.gust, np.nan)
        out = np.asarray(self.meas.instrument(p.model, float(self.t_rows[0]), 1.0 / self.fs, qd, g), float)
        return out[self.inside]

    def _rows_velocity(self, values: dict) -> np.ndarray:
        p = self.plant(values)
        if self.at_plant_point:
            r = p.run(self.gust, record_modes=False)
            rows = np.full(self.gust.size, np.nan)
            rows[:r.n_steps] = r.w_dot_m_s
        else:
            r = p.run(self.gust, record_modes=True)
            qd = np.full((self.gust.size, p.n), np.nan)
            qd[:r.n_steps] = r.q_dot
            rows = None
        self.evaluations += 1
        k = np.rint((self.t - self.t_rows[0]) * self.fs).astype(int)
        if rows is not None:
            return rows[k]
        return np.einsum('kn,nk->k', qd[k], self.W[:, self.point_of]) * self.dz

    def _velocity_splines(self, values: dict):
        """t -> the model's velocity at the measured samples' points at times t (cubic splines
        through the plant's rows, one per scan point)."""
        p = self.plant(values)
        self.evaluations += 1
        if self.at_plant_point:
            r = p.run(self.gust, record_modes=False)
            rows = np.full(self.gust.size, np.nan)
            rows[:r.n_steps] = r.w_dot_m_s
            sp = [self._spline(rows)]
        else:
            r = p.run(self.gust, record_modes=True)
            qd = np.full((self.gust.size, p.n), np.nan)
            qd[:r.n_steps] = r.q_dot
            sp = [self._spline(qd @ self.W[:, j]) for j in range(self.W.shape[1])]

        def at(t):
            if len(sp) == 1:
                return sp[0](t) * self.dz
            out = np.empty(self.t.size)
            for j, f in enumerate(sp):
                sel = self.point_of == j
                out[sel] = f(t[sel]) * self.dz[sel]
            return out
        return at

    def _spline(self, rows):
        ok = np.isfinite(rows)
        n = int(np.argmin(ok)) if not ok.all() else rows.size
        if n < 4:
            return lambda t: np.full(np.size(t), np.nan)
        cs = CubicSpline(self.t_rows[:n], rows[:n])
        tn = self.t_rows[n - 1]
        return lambda t: np.where(t <= tn, cs(np.minimum(t, tn)), np.nan)

    def model_rms(self, values: dict) -> np.ndarray:
        """rms per bin of the model's response plus the measurement's noise (noise_variance)."""
        v = self.model_velocity(values)
        self.noise_var = self.noise_variance(v)
        return np.sqrt(self._rms_bins(v, self.bin_of, self.nb) ** 2 + self.noise_var)

    def residual(self, values: dict) -> np.ndarray:
        y = self.model_rms(values)[self.use]
        with np.errstate(divide='ignore', invalid='ignore'):
            r = np.log(y) - self.y_meas
        # a diverged or silent model: a large finite residual keeps the optimiser away
        return np.where(np.isfinite(r), r, 10.0)

    # -- fit ------------------------------------------------------------------------------------
    def start(self, name: str) -> float:
        v = getattr(self.config, name)
        if v is None:   # damping_ratio null: the structure's
            v = float(np.asarray(self.base.model.damping_ratio)[0])
        return float(v)

    def fit(self, names, progress=None, confidence: float = 0.95) -> dict:
        names = tuple(names)
        lo = np.array([PARAMETERS[n][0] for n in names])
        hi = np.array([PARAMETERS[n][1] for n in names])
        scale = np.array([PARAMETERS[n][2] for n in names])
        x0 = np.clip(np.array([self.start(n) for n in names]), lo, hi) / scale

        def fun(x):
            r = self.residual(dict(zip(names, x * scale)))
            if progress is not None:
                progress(1)
            return r

        sol = least_squares(fun, x0, bounds=(lo / scale, hi / scale), x_scale='jac', diff_step=1e-4,
                            xtol=1e-10, ftol=1e-10, gtol=1e-10, max_nfev=200)
        values = sol.x * scale
        self.residual(dict(zip(names, values)))       # noise_var of the optimum
        r = sol.fun
        m, p = r.size, len(names)
        dof = max(1, m - p)
        s2 = float(np.sum(r ** 2) / dof)
        J = sol.jac * (1.0 / scale)        # d r / d value
        JTJ = J.T @ J
        try:
            cov = s2 * np.linalg.inv(JTJ)
            if np.linalg.cond(JTJ) > 1e14:
                raise np.linalg.LinAlgError
            sig = np.sqrt(np.maximum(np.diag(cov), 0.0))
        except np.linalg.LinAlgError:
            cov, sig = np.full((p, p), np.inf), np.full(p, np.inf)
        tq = float(stats.t.ppf(0.5 + confidence / 2.0, dof))
        out = {'parameters': {}, 'residual': {
            'rms_log': float(np.sqrt(np.mean(r ** 2))), 's': float(np.sqrt(s2)), 'bins': int(m),
            'dof': int(dof), 'cost': float(sol.cost)},
            'confidence': confidence, 'evaluations': int(sol.nfev), 'optimizer': sol.message,
            'converged': bool(sol.success), 'noise_floor_mps': float(np.sqrt(self.noise_var)),
            'instrument': self.meas.instrument is not None and not self.meas.on_plant_rows,
            'start': dict(zip(names, (x0 * scale).tolist()))}
        for i, n in enumerate(names):
            out['parameters'][n] = {'value': float(values[i]),
                                    'ci': [float(values[i] - tq * sig[i]), float(values[i] + tq * sig[i])],
                                    'std': float(sig[i])}
        with np.errstate(invalid='ignore', divide='ignore'):
            d = np.sqrt(np.diag(cov))
            out['correlation'] = (cov / np.outer(d, d)).tolist() if np.all(np.isfinite(d)) else None
        self.values = dict(zip(names, values.tolist()))
        return out


def overlay_yaml(result: dict, config: PlantConfig, source: str) -> str:
    """A plant.yaml overlay (the ``plant`` keys the fit found, plus the plant keys the calibration ran
    with that differ from the shipped file) that ``--config`` and the node's config_file read."""
    shipped = PlantConfig.from_yaml()
    plant = {k: getattr(config, k) for k in ('form', 'rom_modes', 'nonlinear', 'inplane_option',
                                            'air_density_kg_m3', 'damping_ratio', 'stiffening_scale',
                                            'gust_gain')
             if getattr(config, k) != getattr(shipped, k)}
    for n, p in result['parameters'].items():
        plant[n] = float(f"{p['value']:.6g}")
    lines = ['# plant.yaml overlay written by rig calibrate (docs/plant.md "Calibration"): the fitted',
             f'# calibration knobs; measurement: {source}',
             f"# fit residual: rms of log rms misfit {result['residual']['rms_log']:.4g} over "
             f"{result['residual']['bins']} frequency bins; {100 * result['confidence']:g} % intervals:"]
    for n, p in result['parameters'].items():
        lines.append(f"#   {n}: {p['value']:.6g} [{p['ci'][0]:.6g}, {p['ci'][1]:.6g}]")
    lines.append('plant:')
    for k, v in plant.items():
        text = 'true' if v is True else 'false' if v is False else 'null' if v is None else \
            (f'{v!r}' if isinstance(v, float) else str(v))
        lines.append(f'  {k}: {text}')
    return '\n'.join(lines) + '\n'


def plot(cal: Calibrator, result: dict, out_dir) -> list:
    """measured vs fitted (and start) rms per gust-frequency bin, and the residual per bin."""
    from .common import pyplot, save_figure
    plt = pyplot()
    names = list(result['parameters'])
    fitted = cal.model_rms({n: result['parameters'][n]['value'] for n in names})
    start = cal.model_rms(result['start'])
    f = cal.centres
    fig, (a, b) = plt.subplots(2, 1, figsize=(8, 6.5), sharex=True, gridspec_kw={'height_ratios': [3, 1.3]})
    a.semilogy(f, cal.y_meas_all, 'k.', label=f'measured ({cal.meas.source})')
    a.semilogy(f, fitted, 'C3-', label='fitted: ' + ', '.join(
        f"{n} {result['parameters'][n]['value']:.4g}" for n in names))
    a.semilogy(f, start, 'C0--', lw=1, label='start: ' + ', '.join(f'{n} {v:.4g}' for n, v in result['start'].items()))
    a.semilogy(f[~cal.use], cal.y_meas_all[~cal.use], 'x', color='0.6', label='not fitted (below the level floor)')
    a.set_ylabel('rms velocity [m/s]')
    a.set_title(f'Calibration at U = {cal.meas.airspeed_mps:g} m/s: rms vs gust frequency')
    a.legend(fontsize=8)
    a.grid(True, which='both', alpha=0.3)
    with np.errstate(divide='ignore', invalid='ignore'):
        r = np.log(fitted / cal.y_meas_all)
    b.plot(f[cal.use], 100 * r[cal.use], 'C3.-')
    b.axhline(0, color='k', lw=0.8)
    b.set_xlabel('gust frequency [Hz]')
    b.set_ylabel('log residual [%]')
    b.grid(True, alpha=0.3)
    return save_figure(fig, out_dir, 'calibration')
