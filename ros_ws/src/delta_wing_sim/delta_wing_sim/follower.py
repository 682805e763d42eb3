"""The follower plant of the digital twin (docs/twin.md), without ROS.

The tunnel does not wait: measured gust blocks (the ingest's GustChunk: DAQ rate, measured
airspeed, NaN where samples were lost, stream time of the first sample) come at their own pace and
the plant follows them. Follower:

- resamples the measured gust to the plant's step rate U / dx with a cubic spline
  (scipy.interpolate.CubicSpline) over a short kept history: a step time is evaluated only once
  MARGIN samples of the stream lie on either side of it inside the spline's window, where the
  window's own ends no longer matter (a cubic spline's end influence decays by 2 - sqrt(3) = 0.27
  per sample: 0.27^20 = 4e-12), so the result is that of one spline through the whole signal,
  whatever the chunking (tests/unit/test_follower.py);
- time base: plant step m consumes the gust at the stream time tau_m and its state is at
  tau_m + dt = tau_{m+1}, the rig's convention (a GustChunk's sample n at n dt, WingStateChunk row
  j after step j at (j + 1) dt); so predicted and measured records line up sample for sample.
  Step times are anchor + (m - m_anchor) * dt within a run of constant dt (no drift from summing);
- airspeed: the plant switches U only when the measured airspeed (of the chunk) differs from the
  plant's by more than airspeed_tol_mps (Plant.set_airspeed rebuilds the U-dependent matrices:
  0.05 - 0.3 ms for the ROM, measured), at the first step at or after that chunk's first sample;
- gust probe station: the plant's gust angle is given at REFERENCE_STATION_X_M (the apex, x = 0:
  aero/gusts.py w_g(x, t) = U g(t - x/U); the gust generator publishes reference_station_x_m 0).
  A probe at x_p measures g(t - (x_p - x_ref)/U), so its sample taken at stream time t is the
  plant's gust at t - (x_p - x_ref)/U (a probe upstream, x_p < 0, is early): the follower shifts
  every measured sample's time by that convection delay at the airspeed the plant follows;
- gaps: a jump in first_sample_index or a NaN run in the gust is a gap. The follower steps up to
  the last sample before it (the spline ends there, never across), then steps the plant through
  the gap's grid times with zero gust (the gust angle's mean: the best estimate of an unknown
  zero-mean gust; those steps are not published), and resumes at the first grid time after the
  gap with a jump of at least one step in the step index (so downstream sees the gap); it never
  interpolates over a gap and never stalls. Counted in .gaps. The model's state after a gap
  differs from the tunnel's by the response to the gust it missed, which dies out with the
  plant's slowest aeroelastic pole: .settle_s = 3 / min(-ln|lambda| / dt) over the eigenvalues
  of the current linear step (plant.linear.linear_system), named in the gap event;
- duplicates and restarts: a chunk wholly at or below the next expected sample index is a
  duplicate (counted in .duplicates, dropped); one whose first index is below both the kept
  history and the first index of the last RECENT_CHUNKS chunks is a restart of the source (DAQ / ingest): event 'restart', the grid re-anchors
  at its first sample (the step index jumps by one) and the follower goes on (.restarts);
- lag: .lag_s is how far (stream seconds) the plant's state is behind the newest sample offered;
  above max_lag_s process() drops the backlog but the newest chunk and resumes there (a gap,
  counted in .resyncs, said in the event).

Each output block (Block) is one WingStateChunk: first_step_index, t0_s (time of row 0, the state
after that step), dt, q, q_dot, w, w_dot and the gust used.
"""
from __future__ import annotations

import collections
import math
from dataclasses import dataclass, field
from typing import List, Optional

import numpy as np
from scipy.interpolate import CubicSpline

from .lockstep import GustPiece

#: Stream samples kept on either side of an interpolated time (see the module doc).
MARGIN = 20
#: Airspeed tolerance of the switch [m/s]: 0.5 % of 20 m/s, 1 % in dynamic pressure.
AIRSPEED_TOL_MPS = 0.1
#: Station at which the plant's gust angle is given [m] (aero/gusts.py: g at the apex, x = 0).
REFERENCE_STATION_X_M = 0.0
#: A chunk starting below the kept history and below the last RECENT_CHUNKS chunks' starts is a
#: restart of the source; above, a duplicate.
RECENT_CHUNKS = 8
#: Decay of a model transient counted as settled: 3 time constants (5 %).
SETTLE_TIME_CONSTANTS = 3.0


@dataclass
class MeasuredGust(GustPiece):
    """A measured gust block: the GustChunk fields the lockstep reads (lockstep.GustPiece), and the
    station the angle was measured at (reference_station_x_m)."""
    station_x_m: float = REFERENCE_STATION_X_M

    @property
    def end_index(self) -> int:
        return self.first_sample_index + len(self.angle_rad)

    @property
    def t_end_s(self) -> float:
        """Stream time just after the last sample."""
        return self.t0_s + len(self.angle_rad) / self.sample_rate_hz


@dataclass
class Block:
    """Plant steps first_step_index .. (one WingStateChunk): row k is the state after step
    first_step_index + k, at t0_s + k dt; gust_angle_rad[k] is the gust that step consumed."""
    first_step_index: int
    t0_s: float
    dt_s: float
    airspeed_mps: float
    gust_sequence: int
    gust_angle_rad: np.ndarray
    q: np.ndarray
    q_dot: np.ndarray
    w_m: np.ndarray
    w_dot_mps: np.ndarray

    @property
    def n_steps(self) -> int:
        return self.w_m.size


@dataclass
class Event:
    """Something downstream should hear of: kind 'gap', 'resync', 'restart', 'airspeed', 'refused',
    'diverged'."""
    kind: str
    reason: str
    t_s: float = math.nan
    samples: int = 0


@dataclass
class _Segment:
    """Contiguous valid stream samples being interpolated: the kept tail of times and values."""
    k0: int                 # stream index of the segment's first sample
    t0: float               # its stream time
    fs: float
    k_end: int              # one past the last sample held
    shift: float = 0.0      # convection delay subtracted from the measured times [s]
    idx: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    val: np.ndarray = field(default_factory=lambda: np.zeros(0))

    def times(self, k):
        return self.t0 + (np.asarray(k) - self.k0) / self.fs


class Follower:
    """Feed measured gust blocks with offer(); process() steps the plant and returns Blocks.

    plant: a delta_wing_sim.plant Plant (its state is carried across gaps); max_lag_s: lag above
    which the backlog is dropped (0 = never); airspeed_tol_mps: see the module doc; history: stream
    samples kept for the spline (>= 2 MARGIN + 4)."""

    def __init__(self, plant, max_lag_s: float = 1.0, airspeed_tol_mps: float = AIRSPEED_TOL_MPS,
                 max_airspeed_mps: float = math.inf, history: int = 4 * MARGIN + 8):
        if history < 2 * MARGIN + 4:
            raise ValueError(f'history must be >= {2 * MARGIN + 4} samples, got {history}')
        self.plant = plant
        self.max_lag_s = float(max_lag_s)
        self.airspeed_tol_mps = float(airspeed_tol_mps)
        self.max_airspeed_mps = float(max_airspeed_mps)
        self.history = int(history)
        self.backlog = collections.deque()
        self.events: List[Event] = []
        self.gaps = 0               # gaps in the measured stream (index jumps and NaN runs)
        self.gap_samples = 0        # stream samples they missed
        self.resyncs = 0            # backlogs dropped for lag
        self.dropped_samples = 0
        self.airspeed_switches = 0
        self.duplicates = 0         # chunks already seen, dropped
        self.duplicate_samples = 0
        self.restarts = 0           # backward jumps beyond the kept history: the source restarted
        self.zero_gust_steps = 0    # steps taken through gaps with zero gust
        self._settle = None         # (U, settle_s) of the last computation
        self.diverged = ''
        self.next_step = 0          # step index of the next step
        self.t_state_s: Optional[float] = None   # stream time of the plant's state (= next step's gust time)
        self.t_newest_s: Optional[float] = None  # stream time just after the newest sample offered
        self._anchor = None         # (step index, time) of the current constant-dt run
        self._seg: Optional[_Segment] = None
        self._next_k: Optional[int] = None       # next stream sample index expected
        self._pending_u = collections.deque()    # (stream time, U) switches not yet reached
        self._u_target = float(plant.U)          # the airspeed the plant has or will switch to
        self._gust_sequence = 0
        self._shift_now = 0.0
        self._recent_k0 = collections.deque(maxlen=RECENT_CHUNKS)   # first indices of the last chunks taken

    # --- input --------------------------------------------------------------------------------
    def offer(self, chunk: MeasuredGust) -> None:
        """Queue a measured block (cheap; process() does the work)."""
        self.backlog.append(chunk)
        t_end = chunk.t_end_s
        self.t_newest_s = t_end if self.t_newest_s is None else max(self.t_newest_s, t_end)

    @property
    def lag_s(self) -> float:
        """Stream seconds between the newest sample offered and the plant's state (0 before any)."""
        if self.t_newest_s is None:
            return 0.0
        if self.t_state_s is None:
            return self.t_newest_s - self.backlog[0].t0_s if self.backlog else 0.0
        return max(0.0, self.t_newest_s - self.t_state_s)

    def process(self, max_chunks: Optional[int] = None) -> List[Block]:
        """Take queued blocks in order (all, or at most max_chunks) and step the plant through
        every step time they make computable; the new Blocks. Events go to .events."""
        out: List[Block] = []
        taken = 0
        while self.backlog and (max_chunks is None or taken < max_chunks) and not self.diverged:
            if self.max_lag_s > 0 and self.lag_s > self.max_lag_s and len(self.backlog) > 1:
                self._resync()
            out += self._take(self.backlog.popleft())
            taken += 1
        return out

    def finish(self) -> List[Block]:
        """End of the stream: step up to the last sample held (the spline's end there)."""
        out = self.process()
        if self._seg is not None and not self.diverged:
            out += self._close_segment()
        return out

    def _resync(self):
        lag = self.lag_s
        drop = list(self.backlog)[:-1]
        newest = self.backlog[-1]
        n = sum(len(c.angle_rad) for c in drop)
        for _ in drop:
            self.backlog.popleft()
        self.resyncs += 1
        self.dropped_samples += n
        self.events.append(Event('resync', f'lagging {lag:.3f} s of stream behind the newest input (max_lag_s '
                                           f'{self.max_lag_s:g} s): dropped {len(drop)} chunks ({n} samples) and '
                                           f'resynchronised at t = {newest.t0_s:.4f} s (gust sample '
                                           f'{newest.first_sample_index})', newest.t0_s, n))

    @property
    def settle_s(self) -> float:
        """3 time constants of the current plant's slowest aeroelastic pole [s] (module doc)."""
        U = float(self.plant.U)
        if self._settle is None or self._settle[0] != U:
            from .plant.linear import linear_system
            lam = linear_system(self.plant).eigenvalues()
            sigma = -np.log(np.abs(lam)) / self.plant.dt
            self._settle = (U, SETTLE_TIME_CONSTANTS / sigma.min() if sigma.min() > 0 else math.inf)
        return self._settle[1]

    def convection_delay_s(self, station_x_m: float) -> float:
        """(x_probe - x_ref) / U at the airspeed the plant follows [s]."""
        return (float(station_x_m) - REFERENCE_STATION_X_M) / self._u_target

    def _restart(self, c: MeasuredGust) -> List[Block]:
        out = self._close_segment() if self._seg is not None else []
        old = self._next_k
        self.restarts += 1
        self.next_step += 1                 # downstream sees a jump
        self._anchor, self.t_state_s, self._next_k = None, None, None
        self._pending_u.clear()
        self._recent_k0.clear()
        newest = [b.t_end_s for b in self.backlog] + [c.t_end_s]
        self.t_newest_s = max(newest)
        self.events.append(Event('restart', f'gust chunk {c.sequence}: first sample {c.first_sample_index} after '
                                            f'samples up to {old - 1}: the source restarted; the model re-anchors '
                                            f'at t = {c.t0_s:.4f} s (step {self.next_step}), state kept', c.t0_s))
        return out

    def _take(self, c: MeasuredGust) -> List[Block]:
        out: List[Block] = []
        x = np.asarray(c.angle_rad, dtype=float)
        k0, fs = int(c.first_sample_index), float(c.sample_rate_hz)
        if not (fs > 0 and math.isfinite(fs)):
            self.events.append(Event('refused', f'gust chunk {c.sequence}: sample rate {fs} Hz: refused'))
            return out
        if not math.isfinite(float(c.station_x_m)):
            self.events.append(Event('refused', f'gust chunk {c.sequence}: probe station {c.station_x_m} m: refused'))
            return out
        back = min([self._next_k - self.history] + list(self._recent_k0)) if self._next_k is not None else 0
        if self._next_k is not None and k0 < back:
            out += self._restart(c)
        elif self._next_k is not None and k0 + x.size <= self._next_k:
            self.duplicates += 1                          # already seen: counted, dropped
            self.duplicate_samples += x.size
            return out
        if self._next_k is not None and k0 < self._next_k:  # overlaps what we had: keep the new part
            skip = self._next_k - k0
            x, k0 = x[skip:], self._next_k
        if self._seg is not None and (k0 != self._seg.k_end or fs != self._seg.fs):
            missing = k0 - self._seg.k_end
            out += self._gap_at(self._seg.times(self._seg.k_end), max(missing, 0), self._seg.fs,
                                f'gust samples {self._seg.k_end}..{k0 - 1} missing'
                                if missing > 0 else f'sample rate changed to {fs:g} Hz')
        elif self._seg is None and self._next_k is not None and k0 > self._next_k:   # after a NaN tail
            self.gap_samples += k0 - self._next_k
        self._recent_k0.append(int(c.first_sample_index))
        self._next_k = k0 + x.size
        self._gust_sequence = int(c.sequence)
        switched = self._airspeed(c, c.t0_s)
        shift = self.convection_delay_s(c.station_x_m)
        t0 = c.t0_s - shift + (k0 - c.first_sample_index) / fs
        if switched:     # the switch is at the chunk's first sample, on the plant's time base
            self._pending_u[-1] = (t0, self._pending_u[-1][1])
        if self._seg is not None and shift != self._seg.shift:   # U or probe changed: same samples, new times
            self._seg.t0 -= shift - self._seg.shift
            self._seg.shift = shift
        self._shift_now = shift
        good = np.isfinite(x)
        pos = 0
        while pos < x.size:
            if not good[pos]:     # a NaN run: a gap
                end = pos
                while end < x.size and not good[end]:
                    end += 1
                if self._seg is not None:
                    out += self._gap_at(t0 + pos / fs, end - pos, fs,
                                        f'gust samples {k0 + pos}..{k0 + end - 1} lost (NaN)')
                else:
                    self._count_gap(end - pos)
                pos = end
                continue
            end = pos
            while end < x.size and good[end]:
                end += 1
            out += self._extend(k0 + pos, t0 + pos / fs, fs, x[pos:end])
            pos = end
        return out

    def _airspeed(self, c: MeasuredGust, t0: float):
        U = float(c.airspeed_mps)
        if not (math.isfinite(U) and 0 < U <= self.max_airspeed_mps):
            if not getattr(self, '_said_bad_u', False):
                self.events.append(Event('refused', f'gust chunk {c.sequence}: measured airspeed {U} m/s outside '
                                                    f'(0, {self.max_airspeed_mps:g}]: the plant keeps '
                                                    f'U = {self._u_target:g} m/s', t0))
                self._said_bad_u = True
            return False
        self._said_bad_u = False
        if abs(U - self._u_target) > self.airspeed_tol_mps:
            self._pending_u.append((t0, U))
            self._u_target = U
            return True
        return False

    # --- the spline and the steps -------------------------------------------------------------
    def _extend(self, k0, t0, fs, x) -> List[Block]:
        s = self._seg
        if s is None:
            s = self._seg = _Segment(k0, t0, fs, k0, shift=self._shift_now)
            if self.t_state_s is None:           # the very first sample: the grid starts here
                self._anchor = (self.next_step, t0)
                self.t_state_s = t0
            else:                                # after a gap: the first grid time in the segment
                self._resume(t0)
        s.idx = np.concatenate([s.idx, np.arange(k0, k0 + x.size, dtype=np.int64)])
        s.val = np.concatenate([s.val, x])
        s.k_end = k0 + x.size
        # computable: step times with MARGIN samples on both sides inside the window
        n = s.idx.size
        if n < 2 * MARGIN + 2:
            return []
        t_hi = s.times(s.idx[n - 1 - MARGIN])
        t_lo = s.times(s.idx[MARGIN]) if s.idx[0] != s.k0 else s.t0   # the segment's own start counts
        out = self._steps_until(t_hi, t_lo, inclusive=False)
        keep = self.history
        if s.idx.size > keep:
            s.idx, s.val = s.idx[-keep:], s.val[-keep:]
        return out

    def _spline(self):
        s = self._seg
        if s.idx.size >= 4:
            return CubicSpline(s.times(s.idx), s.val)
        if s.idx.size >= 2:
            t = s.times(s.idx)
            return lambda tq: np.interp(tq, t, s.val)
        v = float(s.val[0]) if s.val.size else 0.0
        return lambda tq: np.full(np.size(tq), v)

    def _step_times(self, t_limit, inclusive):
        """Step indices m >= next_step with tau_m < t_limit (<= if inclusive), in this dt run."""
        m0, ta = self._anchor
        dt = self.plant.dt
        x = (t_limit - ta) / dt
        last = math.floor(x + 1e-9) if inclusive else math.ceil(x - 1e-9) - 1
        m = np.arange(self.next_step, m0 + last + 1, dtype=np.int64)
        return m, ta + (m - m0) * dt

    def _steps_until(self, t_hi, t_lo, inclusive) -> List[Block]:
        out = []
        while True:
            limit, switch = t_hi, None
            if self._pending_u and self._pending_u[0][0] <= t_hi:
                limit, switch = self._pending_u[0][0], self._pending_u[0][1]
            m, tau = self._step_times(limit, inclusive if switch is None else False)
            if m.size:
                if tau[0] < t_lo - 1e-12:   # never before the window (cannot happen once running)
                    keep = tau >= t_lo - 1e-12
                    m, tau = m[keep], tau[keep]
                if m.size:
                    out += self._run(m, tau)
                    if self.diverged:
                        return out
            if switch is None:
                return out
            self._pending_u.popleft()
            self._switch(switch)

    def _switch(self, U):
        old = self.plant.U
        self.plant.set_airspeed(U)
        self.airspeed_switches += 1
        self._anchor = (self.next_step, self.t_state_s)
        self.events.append(Event('airspeed', f'airspeed {old:g} -> {U:g} m/s at step {self.next_step} '
                                             f'(t = {self.t_state_s:.6f} s), dt = {self.plant.dt * 1e3:.4f} ms',
                                 self.t_state_s))

    def _run(self, m, tau) -> List[Block]:
        g = np.asarray(self._spline()(tau), dtype=float)
        dt = self.plant.dt
        r = self.plant.run(g)
        n = r.n_steps
        h = self.plant.h
        block = Block(int(m[0]), float(tau[0] + dt), dt, float(self.plant.U), self._gust_sequence, g[:n],
                      r.q, r.q_dot, r.w_over_h * h, r.w_dot_m_s)
        self.next_step = int(m[0]) + n
        m0, ta = self._anchor
        self.t_state_s = ta + (self.next_step - m0) * dt
        if r.diverged:
            self.diverged = f'{r.reason} at t = {self.t_state_s:.4f} s'
            self.events.append(Event('diverged', self.diverged, self.t_state_s))
        return [block] if n else []

    def _close_segment(self) -> List[Block]:
        """Step up to the segment's last sample (the spline's end there), then forget it."""
        s = self._seg
        out = []
        if s.idx.size:
            t_last = s.times(s.idx[-1])
            t_lo = s.times(s.idx[0]) if s.idx[0] != s.k0 else s.t0
            out = self._steps_until(t_last, t_lo, inclusive=True)
        self._seg = None
        return out

    def _count_gap(self, samples):
        self.gaps += 1
        self.gap_samples += int(samples)

    def _gap_at(self, t_gap, samples, fs, what) -> List[Block]:
        out = self._close_segment()
        self._count_gap(samples)
        self.events.append(Event('gap', f'{what} ({samples / fs:.4f} s at t = {t_gap:.4f} s): the model steps '
                                        f'through it with zero gust and settles within {self.settle_s:.3f} s '
                                        f'after it', t_gap, samples))
        return out

    def _resume(self, t_resume):
        """After a gap: the first grid time at or after t_resume, at least one step on; the plant
        steps through the grid times in between with zero gust (not published)."""
        m0, ta = self._anchor
        dt = self.plant.dt
        m = max(self.next_step + 1, m0 + math.ceil((t_resume - ta) / dt - 1e-9))
        n = m - self.next_step
        r = self.plant.run(np.zeros(n), record_modes=False)
        self.zero_gust_steps += n
        if r.diverged:
            self.diverged = f'{r.reason} in a gap at t = {self.t_state_s:.4f} s'
            self.events.append(Event('diverged', self.diverged, self.t_state_s))
        self.next_step = m
        self.t_state_s = ta + (m - m0) * dt
