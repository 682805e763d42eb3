"""Lockstep coupling of the plant to the gust stream, without ROS.

The plant advances only through gust samples it has: chunks are taken strictly in order of
first_sample_index; a chunk that starts later than the next needed sample means a lost chunk:
the plant holds (does not advance) and reports a fault naming the missing samples, it never
interpolates. A chunk that was already consumed (a duplicate, or a restarted generator replaying
history) is dropped.

Each chunk says the airspeed U it was generated for; the plant's time step is dx / U, one gust
sample per step, so a chunk must be sampled at U / dx for its own U (else it is refused), and U
must lie in the plant's range. A chunk at another U than the previous one is how an airspeed
change reaches the plant: the plant switches U when it takes that chunk, at a chunk boundary, so
the whole graph changes speed at one gust sample.
"""
from __future__ import annotations

import enum
import math
from dataclasses import dataclass

import numpy as np


class Refusal(enum.Enum):
    """Why Lockstep.offer did not queue a chunk (NONE: it did)."""
    NONE = 'queued'
    OUT_OF_RANGE = 'airspeed outside the plant\'s range'   # a fault: the stream is unusable
    WRONG_RATE = 'sampled at another rate than U / dx'    # a fault: the stream is unusable
    DUPLICATE = 'already consumed'                        # harmless: dropped

    @property
    def is_fault(self) -> bool:
        return self in (Refusal.OUT_OF_RANGE, Refusal.WRONG_RATE)


@dataclass(frozen=True)
class Offer:
    """The answer of Lockstep.offer: what happened to the chunk, and a line saying why."""
    refusal: Refusal = Refusal.NONE
    reason: str = ''

    def __bool__(self):   # truthy when the chunk was not queued
        return self.refusal is not Refusal.NONE


@dataclass
class GustPiece:
    sequence: int
    first_sample_index: int
    sample_rate_hz: float
    angle_rad: np.ndarray
    airspeed_mps: float
    t0_s: float            # stream time of the first sample


class Lockstep:
    def __init__(self, box_length_m: float, max_airspeed_mps: float, next_index: int = 0,
                 rel_tol: float = 1e-9):
        self.box_length_m = float(box_length_m)
        self.max_airspeed_mps = float(max_airspeed_mps)
        self.next_index = int(next_index)
        self.next_time_s = None      # stream time of next_index once a chunk was taken
        self.last_sequence = None
        self.rel_tol = rel_tol
        self._pending = {}
        self.fault = ''

    def offer(self, piece: GustPiece) -> Offer:
        """Queue a chunk; the Offer says whether it was refused (a fault) or dropped, and why."""
        U = piece.airspeed_mps
        if not (math.isfinite(U) and 0.0 < U <= self.max_airspeed_mps):
            return Offer(Refusal.OUT_OF_RANGE, f'gust chunk {piece.sequence} generated for U = {U} m/s, outside '
                                               f'the plant\'s (0, {self.max_airspeed_mps:g}] m/s: refused')
        rate = U / self.box_length_m
        if not abs(piece.sample_rate_hz - rate) <= self.rel_tol * rate:
            return Offer(Refusal.WRONG_RATE, f'gust chunk {piece.sequence} sampled at {piece.sample_rate_hz:.4f} Hz, '
                                             f'the plant steps at U/dx = {rate:.4f} Hz for its U = {U:g} m/s: refused')
        end = piece.first_sample_index + len(piece.angle_rad)
        if end <= self.next_index:
            return Offer(Refusal.DUPLICATE, f'gust chunk {piece.sequence} already consumed: dropped')
        self._pending[piece.first_sample_index] = piece
        return Offer()

    def take(self):
        """The next in-order chunk (trimmed to unconsumed samples), or None; sets .fault on a gap."""
        piece = self._pending.pop(self.next_index, None)
        if piece is None:
            # a chunk overlapping next_index (e.g. a restart at another chunking)
            for first in sorted(self._pending):
                p = self._pending[first]
                if first < self.next_index < first + len(p.angle_rad):
                    piece = self._pending.pop(first)
                    skip = self.next_index - first
                    piece = GustPiece(p.sequence, self.next_index, p.sample_rate_hz, p.angle_rad[skip:],
                                      p.airspeed_mps, p.t0_s + skip / p.sample_rate_hz)
                    break
        if piece is None:
            later = [f for f in self._pending if f > self.next_index]
            where = '' if self.next_time_s is None else f'; holding at t = {self.next_time_s:.4f} s'
            self.fault = (f'gust samples {self.next_index}..{min(later) - 1} missing (chunk lost)'
                          f'{where}') if later else ''
            return None
        self.fault = ''
        self.next_index += len(piece.angle_rad)
        self.next_time_s = piece.t0_s + len(piece.angle_rad) / piece.sample_rate_hz
        self.last_sequence = piece.sequence
        return piece

    @property
    def waiting(self) -> int:
        return len(self._pending)
