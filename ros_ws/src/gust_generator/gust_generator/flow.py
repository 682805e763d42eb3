"""Flow control of the gust stream: when the generator may publish its next chunk (no ROS).

The generator node is an adapter around this: it passes in what it observes (the number of /gust
readers, whether a plant publishes /plant/progress, the plant's progress messages, release calls)
and publishes the chunks this hands out. Rules, in order:
1. start gate (deltawing_contract.gate): nothing before the plant and the recorder listen;
2. resume: before the first chunk, wait (at most ``resume_wait_s``) for the plant's latched
   progress; if the plant has consumed samples already, continue at its next sample (a restarted
   generator resumes the plant's stream with no gap and no duplicate);
3. holds: in batch mode the stream stops before the first sample at or after each hold time until
   ``release()``: a timeline action then lands at that exact sample however fast the batch runs;
4. pacing: live, a chunk goes out once wall-clock time reaches its first sample; batch, at most
   ``window`` samples beyond the plant's next needed sample (back-pressure; 0 = free-running).
The clock is injectable, so tests drive it without waiting.
"""
from __future__ import annotations

import time

from deltawing_contract.gate import StartGate

from .stream import GustStream

NO_PLANT_WAIT_S = 0.2   # no /plant/progress publisher at all (a gust-only run): start after this


class FlowControl:
    def __init__(self, stream: GustStream, pacing: str = 'batch', window: int = 1024, gate: StartGate | None = None,
                 holds=(), resume: bool = True, resume_wait_s: float = 1.5, clock=time.monotonic):
        if pacing not in ('batch', 'live'):
            raise ValueError(f"pacing must be 'batch' or 'live', not {pacing!r}")
        self.stream, self.pacing, self.window = stream, pacing, int(window)
        self.gate = gate or StartGate()
        self.holds = sorted(float(h) for h in holds)
        self.resume, self.resume_wait_s, self.clock = bool(resume), float(resume_wait_s), clock
        self.resume_seen = False
        self.consumed = 0           # the plant's next needed sample (back-pressure)
        self.started = False        # first chunk handed out (no resume after that)
        self.holding = False
        self.t_gate = None          # when the start gate opened
        self.t_wall0 = self.t_stream0 = None   # live pacing origin

    # --- what the node observes ------------------------------------------------------------------
    def on_progress(self, next_gust_sample_index: int) -> None:
        self.consumed = max(self.consumed, int(next_gust_sample_index))

    def wants_resume(self, next_gust_sample_index: int) -> bool:
        """Whether the plant's latched progress should move the stream (before the first chunk)."""
        self.resume_seen = True
        return self.resume and not self.started and int(next_gust_sample_index) > self.stream.next_index

    def release(self):
        """Release the current hold: (success, message)."""
        if not self.holding:
            return False, 'not holding'
        t = self.holds.pop(0)
        self.holding = False
        return True, f'released the hold at t = {t:g} s'

    # --- the decision --------------------------------------------------------------------------
    def next_chunk(self, readers: int, plant_present: bool, topic_readers=()):
        """The next chunk to publish now (a GustStream chunk dict), or None (and why in .waiting).
        readers: matched /gust readers; topic_readers: the gate's named-reader check (StartGate.is_open)."""
        if self.stream.finished or not self._may_publish(readers, plant_present, topic_readers):
            return None
        limit = self._samples_before_hold()
        if limit == 0:
            self.holding = True
            return None
        self.started = True
        return self.stream.next_chunk(limit)

    @property
    def hold_time_s(self):
        return self.holds[0] if self.holding else None

    def _gate_open(self, readers, topic_readers=()):
        if not self.gate.is_open(readers, (), topic_readers):
            return False
        self.t_gate = self.t_gate if self.t_gate is not None else self.clock()
        return True

    def _resume_ready(self, plant_present):
        if not self.resume or self.started or self.resume_seen:
            return True
        waited = self.clock() - self.t_gate   # the gate is open: the plant's /gust reader is matched
        return waited >= (self.resume_wait_s if plant_present else NO_PLANT_WAIT_S)

    def _may_publish(self, readers, plant_present, topic_readers=()):
        if not self._gate_open(readers, topic_readers) or not self._resume_ready(plant_present):
            return False
        if self.pacing == 'live':
            t_next = self.stream.time_of(self.stream.next_index)
            if self.t_wall0 is None:
                self.t_wall0, self.t_stream0 = self.clock(), t_next
            return t_next - self.t_stream0 <= self.clock() - self.t_wall0
        if self.window <= 0:   # no consumer reports progress: free-running batch (e.g. a gust record)
            return True
        chunk = self.stream.chunk_size
        return self.stream.ahead_of(self.consumed) + chunk <= max(self.window, chunk)

    def _samples_before_hold(self):
        """Samples that may go out before the next hold (None: no hold ahead)."""
        while self.holds and not self.holding and self.stream.next_index > self.stream.index_at(self.holds[0]):
            self.holds.pop(0)   # passed already (e.g. resumed beyond it)
        if not self.holds:
            return None
        return max(0, self.stream.index_at(self.holds[0]) - self.stream.next_index)
