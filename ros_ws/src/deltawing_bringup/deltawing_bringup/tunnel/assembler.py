"""Datagrams in, contiguous sample blocks out: what a real DAQ stream does to the data, undone.

Real streams lose, repeat and reorder datagrams, and the DAQ clock drifts from the PC's. Every
frame says where its samples sit (first_sample_index), so each is placed at its own index:
- a duplicate (a sequence number seen before, or samples already released) is counted and dropped;
- a datagram that arrives after a later one is counted as reordered and still placed where it
  belongs, if it comes within the reorder window;
- a hole that the window has passed is released as NaN at its own indices (never shifted, never
  interpolated) and its datagrams are counted as lost;
- a sample rate in the frames other than the declared one, and a jump of the DAQ's sample index
  with no datagram lost (a clock jump), are named in ``problems``;
- the DAQ clock against the receiving clock: offset and drift (ppm) of DAQ time vs arrival time.
No ROS: the ingest node feeds it frames and publishes what ``release`` returns.
"""
from __future__ import annotations

import numpy as np

from .frame import Frame


class Assembler:
    def __init__(self, n_channels: int, declared_rate_hz: float, reorder_window_s: float = 0.1,
                 rate_tolerance: float = 1e-3):
        self.n_channels, self.declared_rate_hz = int(n_channels), float(declared_rate_hz)
        self.window_s, self.rate_tolerance = float(reorder_window_s), float(rate_tolerance)
        self.pending = {}            # first_sample_index -> (frame, arrival time)
        self.next_index = None       # first sample not released yet
        self.last_sequence = None    # sequence of the last frame released
        self.max_sequence = None
        self.seen = set()            # sequences of pending and recently released frames
        self.received = self.lost = self.duplicated = self.reordered = self.late = 0
        self.samples = self.samples_lost = 0
        self.stream_rate_hz = float('nan')
        self.problems = []
        self._clock = []             # (arrival, DAQ time) of recent frames, for offset and drift
        self._t0 = None
        self.offset = 0              # added to every frame's index after a DAQ restart or a far jump
        self.restarts = 0
        # a jump this far (back or ahead) is not a late datagram nor a loss: the DAQ restarted (or a
        # header is corrupt); the stream is resynchronised, named, and NaN is never filled over it
        self.resync_samples = int(max(10.0, 20 * self.window_s) * self.declared_rate_hz)

    # --- in ----------------------------------------------------------------------------------
    def add(self, frame: Frame, arrival_s: float) -> None:
        self.received += 1
        if frame.volts.shape[1] != self.n_channels:
            self._problem(f'datagram {frame.sequence} has {frame.volts.shape[1]} channels, the map '
                          f'{self.n_channels}: dropped')
            return
        self._check_rate(frame.sample_rate_hz)
        frame = Frame(frame.sequence, frame.first_sample_index + self.offset, frame.sample_rate_hz, frame.volts)
        frontier = max([self.next_index or 0] + [k + f.n_samples for k, (f, _) in self.pending.items()])
        if (self.next_index is not None or self.pending) and abs(frame.first_sample_index - frontier) > self.resync_samples:
            frame = self._resync(frame, frontier)
        end = frame.first_sample_index + frame.n_samples
        if frame.sequence in self.seen:
            self.duplicated += 1
            return
        if self.next_index is not None and end <= self.next_index:
            self.late += 1    # its samples went out as NaN already (counted lost then)
            return
        if self.max_sequence is not None and frame.sequence < self.max_sequence:
            self.reordered += 1
        self.max_sequence = frame.sequence if self.max_sequence is None else max(self.max_sequence, frame.sequence)
        self.seen.add(frame.sequence)
        self.pending[frame.first_sample_index] = (frame, arrival_s)
        t_daq = frame.first_sample_index / self.declared_rate_hz
        if self._t0 is None:
            self._t0 = (arrival_s, t_daq)
        self._clock.append((arrival_s, t_daq))
        del self._clock[:-2000]

    def _resync(self, frame, frontier):
        """The DAQ's index jumped far (a restart, a corrupt header): continue this stream right after
        what is known, forget the old sequence numbers, and say so."""
        jump = frame.first_sample_index - frontier
        self.offset -= jump
        self.restarts += 1
        self.seen, self.last_sequence, self.max_sequence = set(), None, None
        self._problem(f'datagram {frame.sequence}: the DAQ sample index jumps by {jump} samples '
                      f'({jump / self.declared_rate_hz:.6g} s): the DAQ restarted or a header is corrupt; '
                      f'the stream continues at sample {frontier} (restart {self.restarts})')
        return Frame(frame.sequence, frontier, frame.sample_rate_hz, frame.volts)

    # --- out ---------------------------------------------------------------------------------
    def release(self, now_s: float, flush=False):
        """[(first_sample_index, volts (n, C) with NaN where lost)] that may go out now."""
        out = []
        if self.next_index is None:
            if not self.pending:
                return out
            oldest = min(a for _, a in self.pending.values())
            if not flush and now_s - oldest < self.window_s:
                return out   # the first datagrams may arrive out of order too
            self.next_index = min(self.pending)
        while self.pending:
            if self.next_index in self.pending:
                frame, _ = self.pending.pop(self.next_index)
                out.append(self._emit(frame))
                continue
            overlap = [k for k in self.pending if k < self.next_index]
            if overlap:   # starts before what was released: keep the new part only
                frame, _ = self.pending.pop(min(overlap))
                skip = self.next_index - frame.first_sample_index
                if skip < frame.n_samples:
                    out.append(self._emit(Frame(frame.sequence, self.next_index, frame.sample_rate_hz,
                                                frame.volts[skip:])))
                continue
            first = min(self.pending)
            frame, arrival = self.pending[first]
            if not flush and now_s - min(a for _, a in self.pending.values()) < self.window_s:
                break   # a hole: the missing datagram may still come
            n_gap = first - self.next_index
            gap_datagrams = 0 if self.last_sequence is None else frame.sequence - self.last_sequence - 1
            if gap_datagrams <= 0:
                self._problem(f'DAQ sample index jumps by {n_gap} samples ({n_gap / self.declared_rate_hz:.6g} s) at '
                              f'datagram {frame.sequence} with no datagram lost: a clock jump (NaN at those indices)')
            self.lost += max(gap_datagrams, 0)
            self.samples_lost += n_gap
            self.samples += n_gap
            out.append((self.next_index, np.full((n_gap, self.n_channels), np.nan)))
            self.next_index = first
        if len(self.seen) > 10_000:   # forget old sequences (duplicates that late are caught by index)
            floor = (self.last_sequence or 0) - 5_000
            self.seen = {s for s in self.seen if s >= floor}
        return out

    def _emit(self, frame):
        self.next_index = frame.first_sample_index + frame.n_samples
        self.last_sequence = frame.sequence
        self.samples += frame.n_samples
        return frame.first_sample_index, frame.volts

    # --- health ------------------------------------------------------------------------------
    def _check_rate(self, rate):
        if np.isnan(self.stream_rate_hz) or rate != self.stream_rate_hz:
            self.stream_rate_hz = rate
            if abs(rate - self.declared_rate_hz) > self.rate_tolerance * self.declared_rate_hz:
                self._problem(f'the stream runs at {rate:.6g} Hz, the map declares {self.declared_rate_hz:.6g} Hz; '
                              'samples are placed by the declared rate')

    def _problem(self, text):
        if text not in self.problems:
            self.problems.append(text)

    @property
    def clock(self):
        """(offset_s, drift_ppm): DAQ time minus arrival time since the first frame, and its slope."""
        if len(self._clock) < 2 or self._t0 is None:
            return 0.0, 0.0
        a, d = np.array(self._clock).T
        a0, d0 = self._t0
        offset = float((d[-1] - d0) - (a[-1] - a0))
        if a[-1] - a[0] < 1.0:
            return offset, 0.0
        slope = np.polyfit(a - a[0], d - d[0], 1)[0]
        return offset, float((slope - 1.0) * 1e6)
