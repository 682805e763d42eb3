"""Scan points on the delta-wing plate and the scan schedule of the vibrometer (rig brief).

Geometry (physics brief s.1): x streamwise from the apex, y spanwise from the root, leading
edge x = y (scaled: x / c = y / L), trailing edge x = c, root y = 0; c = L = 0.381 m. The plate
is the triangle {0 <= y / L <= x / c <= 1}.

Schedule (rig brief, "Facts of the vibrometer measurement" and "How data flows"): the laser
dwells N samples (600) at a point on the instrument's own clock, moves to the next point (no
samples are recorded while it moves), and so on; a scan may repeat for several cycles. All
times of the schedule are integer sample indices of the instrument clock (sample n at
n / sample_rate), so the schedule is exact and independent of how the plant input is chunked.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Iterator, List, Optional, Sequence, Tuple

import numpy as np

from deltawing_contract.limits import MAX_DWELL_SAMPLES, MAX_GRID_SIDE, MAX_SCAN_POINTS
from deltawing_contract.limits import ROOT_CHORD_M as CHORD_M, SPAN_M  # noqa: F401  (brief s.1)
from deltawing_contract.status import RECORD_STATUS_NAMES as STATUS_NAMES, RecordStatus  # noqa: F401

#: Status of a scan point or record (deltawing_contract.status, as in msgs/VibrometerRecord.msg).
STATUS_VALID, STATUS_OVERRANGE, STATUS_INVALIDATED = (int(s) for s in RecordStatus)
#: Default single point "near the tip" (physics brief s.2): x / c = 0.95, y / L = 0.90.
TIP_POINT_FRAC = (0.95, 0.90)
#: Default measurement direction: along the plate normal z of the tunnel frame (GustChunk.msg).
NORMAL = (0.0, 0.0, 1.0)
#: Tolerance for "on the plate edge" [fraction of c or L].
_EDGE_TOL = 1e-9


@dataclass(frozen=True)
class ScanPoint:
    """One scan point: id as the vibrometer software shows it, index in the scan, position on
    the plate [m], unit measurement direction (tunnel frame), status."""
    index: int
    id: str
    x_m: float
    y_m: float
    direction: Tuple[float, float, float] = NORMAL
    status: int = STATUS_VALID

    @property
    def normal_gain(self) -> float:
        """Component of the plate-normal velocity seen along the beam: direction . e_z."""
        return float(self.direction[2])


def _check_direction(direction) -> Tuple[float, float, float]:
    d = np.asarray(direction, dtype=float)
    if d.shape != (3,) or not np.all(np.isfinite(d)):
        raise ValueError(f"measurement direction must be 3 finite numbers, got {direction!r}")
    if abs(np.linalg.norm(d) - 1.0) > 1e-9:
        raise ValueError(f"measurement direction must be a unit vector, |d| = {np.linalg.norm(d):.6g}")
    if abs(d[2]) < 1e-3:
        raise ValueError("measurement direction is (nearly) in the plate plane: it sees no normal "
                         f"velocity (d_z = {d[2]:.3g})")
    return (float(d[0]), float(d[1]), float(d[2]))


def on_plate(x_m: float, y_m: float, chord_m: float = CHORD_M, span_m: float = SPAN_M) -> bool:
    """True if (x, y) lies on the triangular planform (edges included)."""
    xf, yf = x_m / chord_m, y_m / span_m
    return -_EDGE_TOL <= yf <= xf + _EDGE_TOL and xf <= 1.0 + _EDGE_TOL


def request_error(pattern: str, n_points: int, nx: int, ny: int, dwell_samples: int, min_dwell_samples: int) -> str:
    """'' if a scan request can be honoured, else why not (one line). Checked before any work:
    a request must neither crash the instrument (a dwell shorter than one spectrum segment) nor
    block it (a huge grid) nor exhaust memory (a huge dwell). Limits: deltawing_contract.limits."""
    if not min_dwell_samples <= dwell_samples <= MAX_DWELL_SAMPLES:
        return (f'dwell_samples must be in [{min_dwell_samples}, {MAX_DWELL_SAMPLES}] (one spectrum segment to '
                f'2**20 samples), got {dwell_samples}')
    if pattern == 'grid':
        if not (1 <= nx <= MAX_GRID_SIDE and 1 <= ny <= MAX_GRID_SIDE):
            return f'a grid needs 1 <= grid_nx, grid_ny <= {MAX_GRID_SIDE}, got {nx} x {ny}'
    elif pattern == 'points':
        if not 1 <= n_points <= MAX_SCAN_POINTS:
            return f'a scan needs 1 to {MAX_SCAN_POINTS} points, got {n_points}'
    else:
        return f"pattern must be 'grid' or 'points', not {pattern!r}"
    return ''


def points_from_xy(xy: Sequence[Sequence[float]], direction=NORMAL, chord_m: float = CHORD_M,
                   span_m: float = SPAN_M) -> List[ScanPoint]:
    """Scan points at the given (x, y) [m], in this order; ValueError if one is off the plate."""
    if chord_m <= 0 or span_m <= 0:
        raise ValueError(f"chord and span must be positive, got c = {chord_m}, L = {span_m}")
    d = _check_direction(direction)
    pts = []
    for i, p in enumerate(xy):
        if len(p) != 2:
            raise ValueError(f"scan point {i}: expected (x, y), got {p!r}")
        x, y = float(p[0]), float(p[1])
        if not (math.isfinite(x) and math.isfinite(y)) or not on_plate(x, y, chord_m, span_m):
            raise ValueError(f"scan point {i} at (x, y) = ({x:.4g}, {y:.4g}) m is outside the plate "
                             f"(needs 0 <= y/L <= x/c <= 1, c = {chord_m} m, L = {span_m} m)")
        pts.append(ScanPoint(index=i, id=f"P{i + 1:03d}", x_m=x, y_m=y, direction=d))
    if not pts:
        raise ValueError("empty scan: no scan points")
    return pts


def single_point(x_frac: float = TIP_POINT_FRAC[0], y_frac: float = TIP_POINT_FRAC[1],
                 direction=NORMAL, chord_m: float = CHORD_M, span_m: float = SPAN_M
                 ) -> List[ScanPoint]:
    """A one-point scan near the tip (default x/c = 0.95, y/L = 0.90, physics brief s.2)."""
    return points_from_xy([(x_frac * chord_m, y_frac * span_m)], direction, chord_m, span_m)


def grid(nx: int, ny: int, margin_frac: float = 0.05, direction=NORMAL, chord_m: float = CHORD_M,
         span_m: float = SPAN_M) -> List[ScanPoint]:
    """A rectangular grid of nx x ny fractions (x/c, y/L) in [margin, 1 - margin], keeping only
    the points on the plate; ordered row by row (y outer, x inner) like a raster scan."""
    if nx < 1 or ny < 1:
        raise ValueError(f"grid needs nx, ny >= 1, got {nx} x {ny}")
    if not 0.0 <= margin_frac < 0.5:
        raise ValueError(f"grid margin must be in [0, 0.5), got {margin_frac}")
    xf = np.linspace(margin_frac, 1.0 - margin_frac, nx) if nx > 1 else np.array([1.0 - margin_frac])
    yf = np.linspace(margin_frac, 1.0 - margin_frac, ny) if ny > 1 else np.array([margin_frac])
    xy = [(a * chord_m, b * span_m) for b in yf for a in xf if b <= a + _EDGE_TOL]
    if not xy:
        raise ValueError(f"empty scan: no point of the {nx} x {ny} grid lies on the plate")
    return points_from_xy(xy, direction, chord_m, span_m)


@dataclass(frozen=True)
class ScheduledRecord:
    """Record number r of the schedule: its scan point and first sample on the instrument clock."""
    number: int
    point: ScanPoint
    first_sample_index: int


class ScanSchedule:
    """Dwell `dwell_samples` at each point, move (`move_samples`, nothing recorded) to the next
    point, repeat for `cycles` passes (None: endless). No move is needed between consecutive
    records of the same point (a one-point scan records back to back)."""

    def __init__(self, points: Sequence[ScanPoint], dwell_samples: int = 600,
                 move_samples: int = 0, start_sample: int = 0, cycles: Optional[int] = 1):
        if not points:
            raise ValueError("empty scan: no scan points")
        if int(dwell_samples) != dwell_samples or dwell_samples < 1:
            raise ValueError(f"dwell must be a positive whole number of samples, got {dwell_samples}")
        if int(move_samples) != move_samples or move_samples < 0:
            raise ValueError(f"move time must be >= 0 whole samples, got {move_samples}")
        if int(start_sample) != start_sample or start_sample < 0:
            raise ValueError(f"start sample must be >= 0, got {start_sample}")
        if cycles is not None and (int(cycles) != cycles or cycles < 1):
            raise ValueError(f"cycles must be a positive integer or None (endless), got {cycles}")
        self.points = list(points)
        self.dwell_samples = int(dwell_samples)
        self.move_samples = int(move_samples) if len(self.points) > 1 else 0
        self.start_sample = int(start_sample)
        self.cycles = None if cycles is None else int(cycles)

    @classmethod
    def from_seconds(cls, points: Sequence[ScanPoint], sample_rate_hz: float, dwell_samples: int = 600,
                     move_time_s: float = 0.0, start_time_s: float = 0.0,
                     cycles: Optional[int] = 1) -> "ScanSchedule":
        """Times in seconds rounded up to whole samples (the laser must have arrived)."""
        if move_time_s < 0 or start_time_s < 0:
            raise ValueError(f"move and start times must be >= 0 s, got {move_time_s}, {start_time_s}")
        return cls(points, dwell_samples, math.ceil(move_time_s * sample_rate_hz - 1e-9),
                   math.ceil(start_time_s * sample_rate_hz - 1e-9), cycles)

    @property
    def pitch_samples(self) -> int:
        """Samples from the start of one record to the start of the next."""
        return self.dwell_samples + self.move_samples

    @property
    def n_records(self) -> Optional[int]:
        return None if self.cycles is None else self.cycles * len(self.points)

    @property
    def end_sample(self) -> Optional[int]:
        """One past the last sample of the last record (None for an endless scan)."""
        n = self.n_records
        return None if n is None else self.record(n - 1).first_sample_index + self.dwell_samples

    def record(self, number: int) -> ScheduledRecord:
        if number < 0 or (self.n_records is not None and number >= self.n_records):
            raise IndexError(f"record {number} is not in the schedule")
        return ScheduledRecord(number, self.points[number % len(self.points)],
                               self.start_sample + number * self.pitch_samples)

    def records_between(self, n0: int, n1: int) -> Iterator[ScheduledRecord]:
        """Records with at least one sample in [n0, n1), in order."""
        p = self.pitch_samples
        first = max(0, (n0 - self.start_sample - self.dwell_samples) // p + 1)
        r = first
        while self.n_records is None or r < self.n_records:
            rec = self.record(r)
            if rec.first_sample_index >= n1:
                break
            if rec.first_sample_index + self.dwell_samples > n0:
                yield rec
            r += 1
