"""Log the rig's messages to a Rerun recording: the one code path of the live bridge and bag2rrd.

Dashboard takes decoded messages (rclpy messages or rosbags' dataclasses: anything with the
fields of delta_wing_msgs, no ROS import here) and logs, on the simulation-time timeline:
- time series at full rate (row k of a chunk at header.stamp + k / rate): gust angle [deg]
  (/gust), w/h and plate velocity at the measurement point (/wing_state), vibrometer samples
  (/vibrometer/records), rms per scan point (/vibrometer/results);
- the plate as a Mesh3D deformed by w = sum_k q_k W_k (ModeShapes), with q low-passed and
  decimated to mesh_fps without aliasing (decimate.py), vertices coloured by w/h;
- scan points coloured by rms velocity; Welch PSDs of gust, w/h and vibrometer velocity over
  everything so far, every spectra_period_s of simulation time (spectra.py), as bar charts on
  linear axes and on log-log axes with labelled frequency ticks (/spectra_loglog/<name>: a 2-D
  line in log coordinates, spectra.loglog, since Rerun plots have no log axis);
- every node's RigStatus changes as a text log (FAULT and WARNING as warnings);
- the digital twin (/model/..., /twin/residuals) and the flutter-margin monitor (/flutter_margin):
  twin.py, in tabs of their own.
Wing states that come before the mode shapes keep their frames until the shapes arrive.
"""
from __future__ import annotations

import numpy as np
import rerun as rr
from deltawing_contract.stamps import seconds
from deltawing_contract.status import State

from .colors import lut, map_values
from .decimate import Decimator
from .paths import E, LOGLOG_PATH, SIM_TIME
from .spectra import RunningWelch, loglog
from .twin import TwinMixin

STATE_NAMES = {int(s): s.name for s in State}
STATE_LEVELS = {int(State.DIVERGED): rr.TextLogLevel.ERROR, int(State.FAULT): rr.TextLogLevel.WARN,
                int(State.WARNING): rr.TextLogLevel.WARN}
MESH_FPS = 40.0       # plate frames per second of simulation time: pass band to 16 Hz (first mode
                      # 7.5 Hz linear, 12.5 Hz stiffened resonance of the demo) without aliasing
EXAGGERATION = 30.0   # plate deflection scale in the 3-D view: w/h = 1 shows as 7 cm on the 38 cm plate
W_OVER_H_LIMIT = 1.0  # colour scale of the plate: -1 .. 1 (clipped beyond)
LOGLOG_FMIN_HZ = 0.5
PENDING_FRAMES_MAX = 2000   # frames kept while waiting for the mode shapes (~50 s at 40 fps)


stamp_s = seconds


class Dashboard(TwinMixin):
    def __init__(self, recording: rr.RecordingStream, mesh_fps: float = MESH_FPS, exaggeration: float = EXAGGERATION,
                 w_over_h_limit: float = W_OVER_H_LIMIT, spectra_period_s: float = 2.0, spectra_fmax_hz: float = 60.0,
                 nperseg_plant: int = 2048, nperseg_vibrometer: int = 256):
        self.rec = recording
        self.mesh_fps, self.exaggeration = float(mesh_fps), float(exaggeration)
        self.w_over_h_limit, self.spectra_period_s = float(w_over_h_limit), float(spectra_period_s)
        self.spectra_fmax_hz = float(spectra_fmax_hz)
        self.nperseg_plant, self.nperseg_vib = int(nperseg_plant), int(nperseg_vibrometer)
        self.shapes = None            # (n_modes, n_points) [1/kg^0.5]
        self.xy = None                # (n_points, 2) [m]
        self.thickness_m = None
        self.decimator = None
        self.pending = []             # (times, q frames) before the shapes are known
        self.welch = {}               # name -> RunningWelch
        self._next = {}               # stream -> next expected index (contiguity, duplicates)
        self.scan = {}                # point index -> (id, position, rms)
        self.status_seen = {}         # node -> (state, reason)
        self.t_spectra = 0.0
        self.sim_time_s = 0.0
        self.last_wing_sequence = None
        self.counts = {'gust': 0, 'wing_state': 0, 'mode_shapes': 0, 'vibrometer_record': 0,
                       'scan_result': 0, 'status': 0, 'mesh_frames': 0, 'spectra_updates': 0}
        self._wh_lut, self._rms_lut = lut('RdBu_r'), lut('viridis')
        self._twin_init(LOGLOG_FMIN_HZ)   # twin.py: the model, the residuals, the flutter margin
        self.rec.log('/plate', rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)

    # --- helpers -------------------------------------------------------------------------------
    def _series(self, path, t_s, values):
        self.rec.send_columns(path, indexes=[rr.TimeColumn(SIM_TIME, duration=np.asarray(t_s))],
                              columns=rr.Scalars.columns(scalars=np.asarray(values, dtype=np.float64)))

    def _fresh(self, stream, first, n):
        """Rows of a block not logged before (a re-sent or overlapping block logs only what is new)
        and whether it continues the previous block."""
        nxt = self._next.get(stream)
        skip = 0 if nxt is None else min(n, max(0, nxt - first))
        self._next[stream] = max(nxt or 0, first + n)
        return skip, nxt is not None and first + skip == nxt

    def _unseen(self, stream, counter, first, n):
        """Count a block; the row indices of it not logged before (None if none) and whether it
        continues the previous block (see ``_fresh``)."""
        skip, contiguous = self._fresh(stream, first, n)
        self.counts[counter] += 1
        return (skip + np.arange(n - skip) if skip < n else None), contiguous

    def _psd_push(self, name, fs, nperseg, x, contiguous):
        w = self.welch.get(name)
        if w is None or w.fs_hz != fs:
            w = self.welch[name] = RunningWelch(fs, nperseg)
            contiguous = False
        w.push(x, contiguous)

    # --- messages ------------------------------------------------------------------------------
    def mode_shapes(self, m):
        n, p = int(m.n_modes), int(m.n_points)
        self.shapes = np.asarray(m.shapes, dtype=np.float64).reshape(n, p)
        self.xy = np.column_stack([np.asarray(m.x_m, dtype=np.float64), np.asarray(m.y_m, dtype=np.float64)])
        self.thickness_m = float(m.thickness_m)
        tri = np.asarray(m.triangles, dtype=np.uint32).reshape(-1, 3)
        self.rec.log(E['mesh'], rr.Mesh3D.from_fields(triangle_indices=tri), static=True)
        self.counts['mode_shapes'] += 1
        pending, self.pending = self.pending, []
        for t, q in pending:
            self._log_frames(t, q)

    def gust(self, m):
        angle = np.asarray(m.angle_rad, dtype=np.float64)
        k, contiguous = self._unseen('gust', 'gust', int(m.first_sample_index), angle.size)
        if k is None:
            return
        fs, deg = float(m.sample_rate_hz), np.rad2deg(angle[k])
        self._series(E['gust'], stamp_s(m.header.stamp) + k / fs, deg)
        self._psd_push('gust', fs, self.nperseg_plant, deg, contiguous)

    def wing_state(self, m):
        w = np.asarray(m.w_m, dtype=np.float64)
        first, dt, n_modes = int(m.first_step_index), float(m.dt_s), int(m.n_modes)
        skip, contiguous = self._fresh('wing', first, w.size)
        self.counts['wing_state'] += 1
        self.last_wing_sequence = int(m.sequence)
        if skip >= w.size:
            return
        h = float(m.thickness_m)
        self.thickness_m = self.thickness_m or h
        if self.counts['wing_state'] == 1:
            self.rec.log(E['measurement_point'], rr.Points3D(
                [[m.measurement_x_m, m.measurement_y_m, 0.0]], radii=0.004, colors=[[255, 200, 0]]), static=True)
        steps = first + skip + np.arange(w.size - skip)
        t0 = stamp_s(m.header.stamp)   # time of row 0; row k at t0 + k dt (dt changes with U)
        t = t0 + (steps - first) * dt
        wh = w[skip:] / h
        self._series(E['w_over_h'], t, wh)
        self._series(E['w_dot'], t, np.asarray(m.w_dot_mps, dtype=np.float64)[skip:])
        self._psd_push('w_over_h', 1.0 / dt, self.nperseg_plant, wh, contiguous)
        q = np.asarray(m.q, dtype=np.float64).reshape(-1, n_modes)[skip:]
        if self.decimator is None or self.decimator.fs_in_hz != 1.0 / dt:
            self.decimator = Decimator(1.0 / dt, self.mesh_fps)
        frames = self.decimator.push(steps[0], q)
        if frames.step_index.size:
            tf = t0 + (frames.step_index - first) * dt
            if self.shapes is None:
                self.pending.append((tf, frames.values))
                while sum(len(p[0]) for p in self.pending) > PENDING_FRAMES_MAX:
                    self.pending.pop(0)
            else:
                self._log_frames(tf, frames.values)
        self.sim_time_s = max(self.sim_time_s, float(t[-1]))
        if self.sim_time_s - self.t_spectra >= self.spectra_period_s:
            self.log_spectra()

    def _log_frames(self, t, q):
        if q.shape[1] != self.shapes.shape[0]:
            raise ValueError(f'wing state has {q.shape[1]} modes but the mode shapes {self.shapes.shape[0]}')
        w = q @ self.shapes                                     # (frames, points) [m]
        k, p = w.shape
        pos = np.empty((k, p, 3), dtype=np.float32)
        pos[:, :, :2] = self.xy
        pos[:, :, 2] = self.exaggeration * w
        lim = self.w_over_h_limit
        colours = map_values(w / self.thickness_m, -lim, lim, self._wh_lut)
        self.rec.send_columns(
            E['mesh'], indexes=[rr.TimeColumn(SIM_TIME, duration=t)],
            columns=rr.Mesh3D.columns(vertex_positions=pos.reshape(-1, 3),
                                      vertex_colors=colours.reshape(-1, 3)).partition([p] * k))
        self.counts['mesh_frames'] += k

    def vibrometer_record(self, m):
        v = np.asarray(m.velocity_mps, dtype=np.float64)
        k, contiguous = self._unseen('vib', 'vibrometer_record', int(m.first_sample_index), v.size)
        if k is None:
            return
        fs = float(m.sample_rate_hz)
        self._series(E['vib'], stamp_s(m.header.stamp) + k / fs, v[k])
        self._psd_push('vib', fs, self.nperseg_vib, v[k], contiguous)

    def scan_result(self, m):
        self.counts['scan_result'] += 1
        pid = str(m.scan_point_id) or str(m.scan_point_index)
        self.scan[int(m.scan_point_index)] = (pid, (m.position.x, m.position.y, m.position.z),
                                              float(m.rms_velocity_mps))
        t = stamp_s(m.header.stamp)
        self.rec.set_time(SIM_TIME, duration=t)
        self.rec.log(f"{E['scan_rms']}/{rr.escape_entity_path_part(pid)}", rr.Scalars(float(m.rms_velocity_mps)))
        pts = list(self.scan.values())
        rms = np.array([r for _, _, r in pts])
        hi = float(np.nanmax(rms)) if np.isfinite(rms).any() else 1.0
        self.rec.log(E['scan_points'], rr.Points3D(
            [p for _, p, _ in pts], radii=0.006, colors=map_values(rms, 0.0, hi, self._rms_lut),
            labels=[f'{i}: {r * 1e3:.0f} mm/s' for i, _, r in pts]))

    def status(self, m):
        self.counts['status'] += 1
        node, state, reason = str(m.node), int(m.state), str(m.reason)
        if self.status_seen.get(node) == (state, reason):
            return
        self.status_seen[node] = (state, reason)
        self.rec.set_time(SIM_TIME, duration=float(m.sim_time_s))
        self.rec.log(f"{E['status']}/{rr.escape_entity_path_part(node)}",
                     rr.TextLog(f'{node}: {STATE_NAMES.get(state, state)}: {reason}',
                                level=STATE_LEVELS.get(state, rr.TextLogLevel.INFO)))

    # --- spectra, end ----------------------------------------------------------------------------
    def log_spectra(self):
        """Log the PSDs so far at the current simulation time."""
        self.t_spectra = self.sim_time_s
        self.rec.set_time(SIM_TIME, duration=self.sim_time_s)
        for name, path in (('gust', E['psd_gust']), ('w_over_h', E['psd_w_over_h']), ('vib', E['psd_vib'])):
            w = self.welch.get(name)
            r = w.psd() if w is not None else None
            if r is None:
                continue
            f, p = r
            keep = f <= self.spectra_fmax_hz
            self.rec.log(path, rr.BarChart(p[keep], abscissa=f[keep]))
            # the same PSD on log-log axes with labelled frequency ticks (a 2-D view of LOGLOG_PATH)
            line, ticks, labels = loglog(f, p, max(f[1], LOGLOG_FMIN_HZ), self.spectra_fmax_hz)
            if line.size:
                self.rec.log(f'{LOGLOG_PATH}/{name}/psd', rr.LineStrips2D([line]))
                self.rec.log(f'{LOGLOG_PATH}/{name}/ticks', rr.Points2D(ticks, labels=labels, radii=0.4,
                                                                        show_labels=True))
        self.counts['spectra_updates'] += 1

    def finish(self):
        """Final spectra (everything seen) and flush."""
        self.log_spectra()
        self.rec.flush()
