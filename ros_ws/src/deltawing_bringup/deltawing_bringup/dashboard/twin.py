"""The digital twin and the flutter-margin monitor in the dashboard (Dashboard's twin methods).

- /model/vibrometer/records: the model's samples at the measured records' points and times, on
  T['model_vib'] (drawn over the measured E['vib'] in one view); /model/wing_state: the follower
  plant's w/h, plate velocity and airspeed at its measurement point.
- /twin/residuals, one per measured record, at the record's time: rms measured and model, their
  ratio, the disagreement with its bound as a line and a red marker on every record that warns
  (and a log line when the warning is raised or cleared); the record's PSDs and H1 (gust ->
  velocity) magnitude on log-log axes, H1 phase and coherence on log frequency, measured and
  model on the same axes (plots.py); the verdict in words.
- /flutter_margin: damping ratio and frequency of the two modes versus airspeed with their std
  as error bars, the normalised Zimmerman-Weissenburger margin versus dynamic pressure with the
  points the extrapolation used, the predicted flutter speed (and interval) on all three and as
  a time series; the latest estimate per airspeed (0.05 m/s bins) is what the plots keep.
The "twin" and "flutter margin" tabs are added to the blueprint when their first message comes
(a run without them keeps the rig's layout as it was).
"""
from __future__ import annotations

import numpy as np
import rerun as rr

from .blueprint import blueprint
from .colors import BOUND, MEASURED, MODEL, MODES, WARNING
from .paths import SIM_TIME, T
from .plots import WIDE_BOX, Axes, log_plot, span

AIRSPEED_BIN_MPS = 0.05   # flutter estimates closer than this in airspeed: the latest stands for them
PSD_DECADES = 8
H1_DECADES = 6


def _f(a):
    return np.asarray(a, dtype=np.float64)


def _ratio(a, b):
    return a / b if b != 0 and np.isfinite(b) else np.nan


def _stamp(st):
    return st.sec + st.nanosec * 1e-9


class TwinMixin:
    def _twin_init(self, fmin_hz):
        self.loglog_fmin_hz = float(fmin_hz)   # lowest frequency of the log-frequency plots [Hz]
        self.tabs = set()            # 'twin', 'flutter': the tabs the blueprint shows so far
        self.twin_warning = None     # warning of the last residual
        self.fm_points = {}          # airspeed bin -> latest valid estimate (dict)
        self.fm_last = None
        self.counts.update(model_record=0, model_wing_state=0, twin_residual=0, twin_warnings=0, flutter_margin=0)

    def _show(self, tab):
        """First message of a tab: its series' styles, and the blueprint with the tab (active)."""
        if tab in self.tabs:
            return
        self.tabs.add(tab)
        style = {'twin': ((T['model_vib'], MODEL, 'model'), (T['model_w_over_h'], MODEL, 'model w/h'),
                          (T['model_w_dot'], MODEL, 'model'), (T['model_airspeed'], MODEL, 'model airspeed'),
                          (f"{T['rms']}/measured", MEASURED, 'measured'), (f"{T['rms']}/model", MODEL, 'model'),
                          (T['rms_ratio'], MEASURED, 'measured / model'),
                          (f"{T['agreement']}/disagreement", MEASURED, 'disagreement'),
                          (f"{T['agreement']}/bound", BOUND, 'bound')),
                 'flutter': tuple((f"{T['fm_series']}/{q}_{k + 1}", MODES[k], f'{q} mode {k + 1}')
                                  for q in ('damping', 'frequency') for k in range(len(MODES)))
                 + ((f"{T['fm_series']}/margin_normalised", MEASURED, 'F / F0'),
                    (f"{T['fm_speed']}/estimate", WARNING, 'predicted'),
                    (f"{T['fm_speed']}/low", BOUND, '-1 sigma'), (f"{T['fm_speed']}/high", BOUND, '+1 sigma'),
                    (f"{T['fm_series']}/airspeed", BOUND, 'airspeed'))}[tab]
        for path, rgb, name in style:
            self.rec.log(path, rr.SeriesLines(colors=[rgb], names=[name]), static=True)
        if tab == 'twin':
            self.rec.log(f"{T['agreement']}/warning", rr.SeriesPoints(colors=[WARNING], names=['warning'],
                                                                       markers=['cross'], marker_sizes=[6.0]),
                         static=True)
        self.rec.send_blueprint(blueprint(self.exaggeration, twin='twin' in self.tabs, flutter='flutter' in self.tabs,
                                          active=tab), make_active=True, make_default=True)

    def _scalar(self, path, value):
        if np.isfinite(value):
            self.rec.log(path, rr.Scalars(float(value)))

    # --- model streams ---------------------------------------------------------------------------
    def model_vibrometer_record(self, m):
        """The model vibrometer's record: samples at their times, beside the measured ones."""
        self._show('twin')
        v = _f(m.velocity_mps)
        k, _ = self._unseen('model_vib', 'model_record', int(m.first_sample_index), v.size)
        if k is not None:
            self._series(T['model_vib'], _stamp(m.header.stamp) + k / float(m.sample_rate_hz), v[k])

    def model_wing_state(self, m):
        """The follower plant: w/h and velocity at its measurement point, and its airspeed."""
        self._show('twin')
        w = _f(m.w_m)
        k, _ = self._unseen('model_wing', 'model_wing_state', int(m.first_step_index), w.size)
        if k is None:
            return
        t = _stamp(m.header.stamp) + k * float(m.dt_s)
        self._series(T['model_w_over_h'], t, w[k] / float(m.thickness_m))
        self._series(T['model_w_dot'], t, _f(m.w_dot_mps)[k])
        self._series(T['model_airspeed'], t[:1], [float(m.airspeed_mps)])

    # --- residuals -------------------------------------------------------------------------------
    def twin_residual(self, m):
        """One measured record against the model: scalars versus time, the record's spectra."""
        self._show('twin')
        self.counts['twin_residual'] += 1
        t = _stamp(m.header.stamp)
        self.rec.set_time(SIM_TIME, duration=t)
        a = T['agreement']
        for path, v in ((f"{T['rms']}/measured", m.measured_rms_mps), (f"{T['rms']}/model", m.model_rms_mps),
                        (T['rms_ratio'], m.rms_ratio), (f'{a}/disagreement', m.disagreement), (f'{a}/bound', m.bound)):
            self._scalar(path, float(v))
        warn = bool(m.warning)
        point = str(m.scan_point_id) or str(m.scan_point_index)
        if warn:
            self.counts['twin_warnings'] += 1
            self.rec.log(f'{a}/warning', rr.Scalars(float(m.disagreement)))
        if warn != bool(self.twin_warning):
            self.rec.log(T['log'], rr.TextLog(
                f'{"WARNING: the model disagrees" if warn else "the model agrees again"}: disagreement '
                f'{m.disagreement:.3g} {">" if warn else "<="} bound {m.bound:.3g} (record {m.measured_sequence}, '
                f'point {point})', level=rr.TextLogLevel.WARN if warn else rr.TextLogLevel.INFO))
        self.twin_warning = warn
        self.rec.log(T['verdict'], rr.TextDocument(
            f"## {'⚠ WARNING: model disagrees' if warn else 'model agrees'}\n\n"
            f'disagreement **{m.disagreement:.3g}** (bound {m.bound:.3g})\n\n'
            f'record {m.measured_sequence} (model {m.model_sequence}) at point {point}, {m.n_samples} samples '
            f'at {m.sample_rate_hz:g} Hz\n\n'
            f'rms measured {m.measured_rms_mps * 1e3:.3g} mm/s, model {m.model_rms_mps * 1e3:.3g} mm/s, '
            f'ratio {m.rms_ratio:.4g}; residual rms {m.residual_rms_mps * 1e3:.3g} mm/s',
            media_type=rr.MediaType.MARKDOWN))
        self._residual_spectra(m)

    def _residual_spectra(self, m):
        f = _f(m.frequency_hz)
        fmax = min(self.spectra_fmax_hz, float(f.max())) if f.size else 0.0
        fmin = max(float(f[1]) if f.size > 1 else 0.0, self.loglog_fmin_hz)
        if f.size < 2 or not fmax > fmin:
            return
        band = (f >= fmin) & (f <= fmax)
        xr = (fmin, fmax)
        for key, meas, model, log, yr, unit in (
                ('psd', m.measured_psd, m.model_psd, True, PSD_DECADES, ''),
                ('h1_mag', m.h1_measured_mag, m.h1_model_mag, True, H1_DECADES, ''),
                ('h1_phase', m.h1_measured_phase_rad, m.h1_model_phase_rad, False, (-3.3, 3.3), ''),
                ('coherence', m.coherence_measured, m.coherence_model, False, (0.0, 1.02), '')):
            meas, model = _f(meas), _f(model)
            if meas.size != f.size or model.size != f.size:
                raise ValueError(f'twin residual: {key} has {meas.size} and {model.size} values for {f.size} '
                                 f'frequencies')
            y_range = span(np.concatenate([meas[band], model[band]]), log=True, decades=yr) if log else yr
            log_plot(self.rec, T[key], Axes(xr, y_range, x_log=True, y_log=log, box=WIDE_BOX),
                     lines=[('measured', f[band], meas[band], MEASURED), ('model', f[band], model[band], MODEL)],
                     y_unit=unit, x_hz=True, legend=[('measured', MEASURED), ('model', MODEL)])

    # --- flutter margin --------------------------------------------------------------------------
    def flutter_margin(self, m):
        """One estimate of the monitor: series versus time; the plots versus airspeed and q."""
        self._show('flutter')
        self.counts['flutter_margin'] += 1
        t = _stamp(m.header.stamp)
        self.rec.set_time(SIM_TIME, duration=t)
        freq, zeta = _f(m.frequency_hz), _f(m.damping_ratio)
        f_std, z_std = _f(m.frequency_std_hz), _f(m.damping_ratio_std)
        s = T['fm_series']
        for k in range(min(freq.size, zeta.size, len(MODES))):
            self._scalar(f'{s}/damping_{k + 1}', zeta[k])
            self._scalar(f'{s}/frequency_{k + 1}', freq[k])
        self._scalar(f'{s}/margin_normalised', float(m.margin_normalised))
        self._scalar(f'{s}/airspeed', float(m.airspeed_mps))
        u_f, u_lo, u_hi = (float(m.predicted_flutter_speed_mps), float(m.predicted_flutter_speed_low_mps),
                           float(m.predicted_flutter_speed_high_mps))
        for name, v in (('estimate', u_f), ('low', u_lo), ('high', u_hi)):
            self._scalar(f"{T['fm_speed']}/{name}", v)
        U, q = float(m.airspeed_mps), float(m.dynamic_pressure_pa)
        n = min(freq.size, zeta.size, len(MODES))
        if m.valid and n and np.isfinite(U):
            pad = lambda a: np.resize(a, n) if a.size else np.full(n, np.nan)   # noqa: E731 - missing std: NaN
            self.fm_points[int(round(U / AIRSPEED_BIN_MPS))] = dict(
                U=U, q=q, f=freq[:n], zeta=zeta[:n], f_std=pad(f_std)[:n], z_std=pad(z_std)[:n],
                F=float(m.margin_normalised), F_std=_ratio(float(m.margin_std) * float(m.margin_normalised),
                                                           float(m.margin)))
        self.fm_last = m
        self.rec.log(T['fm_text'], rr.TextDocument(self._fm_text(m, freq, zeta, f_std, z_std),
                                                   media_type=rr.MediaType.MARKDOWN))
        if self.fm_points:
            self._fm_plots(m, u_f, u_lo, u_hi)

    @staticmethod
    def _fm_text(m, freq, zeta, f_std, z_std):
        def pm(v, s, k, fmt):
            sd = f' ± {s[k]:{fmt}}' if k < s.size and np.isfinite(s[k]) else ''
            return f'{v[k]:{fmt}}{sd}'
        modes = '\n'.join(f'- mode {k + 1}: f = {pm(freq, f_std, k, ".3f")} Hz, zeta = {pm(zeta, z_std, k, ".4f")}'
                          for k in range(min(freq.size, zeta.size)))
        u_f = float(m.predicted_flutter_speed_mps)
        pred = (f'**predicted flutter speed {u_f:.2f} m/s** ({m.predicted_flutter_speed_low_mps:.2f} .. '
                f'{m.predicted_flutter_speed_high_mps:.2f}, from {len(m.speeds_used_mps)} airspeeds)'
                if np.isfinite(u_f) else 'predicted flutter speed: not yet (needs two airspeeds)')
        return (f"## {'flutter margin' if m.valid else 'flutter margin: no usable estimate'}\n\n"
                f'airspeed {m.airspeed_mps:.2f} m/s, q = {m.dynamic_pressure_pa:.1f} Pa, window {m.window_s:.1f} s '
                f'({m.n_records} records)\n\n{modes}\n\nmargin F/F0 = {m.margin_normalised:.3g}\n\n{pred}\n\n'
                f'{m.reason}')

    def _fm_plots(self, m, u_f, u_lo, u_hi):
        pts = [self.fm_points[k] for k in sorted(self.fm_points)]
        U = np.array([p['U'] for p in pts])
        qs = np.array([p['q'] for p in pts])
        n = min(len(p['f']) for p in pts)
        pred = [v for v in (u_f, u_lo, u_hi) if np.isfinite(v) and 0 < v < 3 * U.max()]
        x_range = span(U, include=pred)
        for key, val, std, unit in (('fm_damping', 'zeta', 'z_std', ''), ('fm_frequency', 'f', 'f_std', ' Hz')):
            y = np.array([p[val][:n] for p in pts])           # (airspeeds, modes)
            sd = np.array([p[std][:n] for p in pts])
            ok = np.isfinite(sd)
            lo, hi = np.where(ok, y - sd, y), np.where(ok, y + sd, y)
            y_range = span(np.concatenate([lo.ravel(), hi.ravel()]), include=(0.0,) if val == 'zeta' else ())
            lines = [(f'mode_{k + 1}', U, y[:, k], MODES[k]) for k in range(n)]
            segs = [(f'mode_{k + 1}_std', U, lo[:, k], U, hi[:, k], MODES[k]) for k in range(n)]
            points = [(f'mode_{k + 1}_points', U, y[:, k], MODES[k], None) for k in range(n)]
            segs += self._flutter_marks(u_f, u_lo, u_hi, x_range, y_range)
            log_plot(self.rec, T[key], Axes(x_range, y_range), lines=lines, points=points, segments=segs,
                     x_unit=' m/s', y_unit=unit, legend=[(f'mode {k + 1}', MODES[k]) for k in range(n)]
                     + ([('predicted flutter', WARNING)] if np.isfinite(u_f) else []))
        # margin versus dynamic pressure: the estimates, the points the extrapolation used, the flutter q
        F = np.array([p['F'] for p in pts])
        F_sd = np.array([p['F_std'] for p in pts])
        rho = 2.0 * float(m.dynamic_pressure_pa) / float(m.airspeed_mps) ** 2 if m.airspeed_mps else np.nan
        q_of = lambda u: 0.5 * rho * u * u   # noqa: E731
        q_pred = [q_of(v) for v in pred]
        F0 = _ratio(float(m.margin), float(m.margin_normalised))   # the margin at the first airspeed
        used_U, used_F = _f(m.speeds_used_mps), _f(m.margins_used) / F0 if np.isfinite(F0) else _f([])
        x_range = span(qs, include=q_pred + ([0.0] if q_pred else []))
        ok = np.isfinite(F_sd)
        y_range = span(np.concatenate([F, np.where(ok, F - F_sd, F), np.where(ok, F + F_sd, F)]), include=(0.0, 1.0))
        segs = [('std', qs, np.where(ok, F - F_sd, F), qs, np.where(ok, F + F_sd, F), MEASURED)]
        lines = [('used', q_of(used_U), used_F, BOUND)] if used_F.size == used_U.size and used_U.size >= 2 else []
        if np.isfinite(u_f) and used_F.size == used_U.size and used_U.size:
            lines.append(('extrapolation', [q_of(used_U[-1]), q_of(u_f)], [used_F[-1], 0.0], WARNING))
        marks = self._flutter_marks(*(q_of(v) for v in (u_f, u_lo, u_hi)), x_range, y_range)
        log_plot(self.rec, T['fm_margin'], Axes(x_range, y_range), lines=lines, segments=segs + marks,
                 points=[('estimates', qs, F, MEASURED, None)], x_unit=' Pa',
                 legend=[('F/F0 +- std', MEASURED), ('used', BOUND)] + ([('flutter', WARNING)] if marks else []))

    @staticmethod
    def _flutter_marks(x_f, x_lo, x_hi, x_range, y_range):
        """A vertical line at the predicted flutter point and its interval along the bottom edge
        (none when it is not known or off the plot)."""
        if not (np.isfinite(x_f) and x_range[0] <= x_f <= x_range[1]):
            return []
        x_lo, x_hi = (np.clip(v, *x_range) for v in (x_lo, x_hi))
        marks = [('predicted_flutter', x_f, y_range[0], x_f, y_range[1], WARNING)]
        if np.isfinite(x_lo) and np.isfinite(x_hi):
            y = y_range[0] + 0.02 * (y_range[1] - y_range[0])
            marks.append(('predicted_interval', x_lo, y, x_hi, y, WARNING))
        return marks
