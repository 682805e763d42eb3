"""Planar vortex-lattice geometry (physics brief section 3).

A lattice is a set of equal-length boxes (dx streamwise) arranged in spanwise
strips.  Each strip holds a contiguous run of wing boxes followed by wake boxes
up to a common last row ``kmm - 1``.  Every box carries a spanwise line vortex
at its quarter chord; each wing box has a collocation point at its
three-quarter chord, mid-strip.

Box inclusion rule for a planform ``planform(y) -> (x_le, x_te)``: a box of
row i (x in [i dx, (i+1) dx]) in strip j belongs to the wing when its centre
((i+1/2) dx, y_j mid) lies inside [x_le, x_te] (closed, with a round-off
tolerance).  For the brief's delta (leading edge x = y, trailing edge x = c,
15 x 15 boxes) this reproduces the staircase: strip j holds rows j..14,
120 wing boxes, and with kmm = 50 the 525 wake boxes.

Ordering of unknowns: all wing boxes first (strip by strip, rows increasing
downstream), then all wake boxes (strip by strip, rows increasing).  All
geometry is in metres; nothing here depends on the flight speed.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np
from deltawing_contract.limits import ROOT_CHORD_M, SPAN_M

ROOT_CHORD = ROOT_CHORD_M  # m, brief section 1 (15 in)
SEMI_SPAN = SPAN_M        # m, brief section 1 (L = c)

Planform = Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]]


@dataclass(frozen=True)
class Lattice:
    """Geometry of a planar wing + wake lattice (arrays are read-only views)."""

    chord: float            # reference (root) chord c, m; Gamma is scaled by U c
    dx: float               # box length, m; dt = dx / U
    y_edges: np.ndarray     # (n_strips + 1,) strip edges, m, y_edges[0] = 0 (wall)
    kmm: int                # total number of rows (wing + wake) per strip
    strip: np.ndarray       # (n_total,) strip index of every box
    row: np.ndarray         # (n_total,) global chordwise row index i
    n_wing: int             # number of wing boxes (they come first)
    area_ref: float         # planform area of the half wing (true outline), m^2
    description: str = ""

    # -- sizes -------------------------------------------------------------
    @property
    def n_total(self) -> int:
        return int(self.strip.size)

    @property
    def n_wake(self) -> int:
        return self.n_total - self.n_wing

    @property
    def n_strips(self) -> int:
        return int(self.y_edges.size - 1)

    # -- per-box geometry ----------------------------------------------------
    @property
    def y_lo(self) -> np.ndarray:
        return self.y_edges[self.strip]

    @property
    def y_hi(self) -> np.ndarray:
        return self.y_edges[self.strip + 1]

    @property
    def dy(self) -> np.ndarray:
        """Strip width of every box, m."""
        return self.y_hi - self.y_lo

    @property
    def x_vortex(self) -> np.ndarray:
        """Quarter-chord x of every box (wing and wake), m."""
        return (self.row + 0.25) * self.dx

    @property
    def y_mid(self) -> np.ndarray:
        return 0.5 * (self.y_lo + self.y_hi)

    @property
    def x_colloc(self) -> np.ndarray:
        """Three-quarter-chord x of the wing boxes, m."""
        return (self.row[: self.n_wing] + 0.75) * self.dx

    @property
    def y_colloc(self) -> np.ndarray:
        return self.y_mid[: self.n_wing]

    @property
    def x_centre(self) -> np.ndarray:
        """Box-centre x of the wing boxes, m."""
        return (self.row[: self.n_wing] + 0.5) * self.dx

    @property
    def area(self) -> np.ndarray:
        """Area of each wing box, m^2."""
        return self.dx * self.dy[: self.n_wing]

    @property
    def wing_area(self) -> float:
        """Area covered by the wing boxes (the staircase), m^2."""
        return float(self.area.sum())

    # -- strip bookkeeping ----------------------------------------------------
    def wing_slice(self, j: int) -> slice:
        """Index range of strip j's wing boxes in the global ordering."""
        idx = np.flatnonzero(self.strip[: self.n_wing] == j)
        return slice(int(idx[0]), int(idx[-1]) + 1)

    def wake_slice(self, j: int) -> slice:
        """Index range of strip j's wake boxes in the global ordering."""
        idx = self.n_wing + np.flatnonzero(self.strip[self.n_wing:] == j)
        return slice(int(idx[0]), int(idx[-1]) + 1)

    def fingerprint(self) -> bytes:
        """Bytes that identify the geometry exactly (for cache keys)."""
        parts = [np.float64([self.chord, self.dx, self.kmm, self.n_wing]).tobytes(),
                 np.ascontiguousarray(self.y_edges, np.float64).tobytes(),
                 np.ascontiguousarray(self.strip, np.int64).tobytes(),
                 np.ascontiguousarray(self.row, np.int64).tobytes()]
        return b"|".join(parts)


def build_lattice(planform: Planform, chord: float, nx: int, y_edges,
                  kmm: int, area_ref: float | None = None,
                  description: str = "") -> Lattice:
    """Lattice of ``planform`` with dx = chord / nx and the given strip edges.

    ``planform(y)`` returns the leading- and trailing-edge x (m, from x = 0) at
    spanwise stations y (vectorised).  Wing boxes are the boxes whose centre
    lies inside the outline; each strip's wake continues to row ``kmm - 1``.
    ``area_ref`` defaults to the trapezoidal integral of the outline chord.
    """
    y_edges = np.asarray(y_edges, dtype=float)
    if y_edges[0] != 0.0 or np.any(np.diff(y_edges) <= 0):
        raise ValueError("y_edges must start at the wall y = 0 and increase")
    dx = chord / nx
    n_strips = y_edges.size - 1
    y_mid = 0.5 * (y_edges[:-1] + y_edges[1:])
    x_le, x_te = (np.broadcast_to(np.asarray(a, float), y_mid.shape)
                  for a in planform(y_mid))
    rows = np.arange(kmm)
    xc = (rows + 0.5) * dx
    tol = 1e-9 * chord
    inside = (xc[None, :] >= x_le[:, None] - tol) & (xc[None, :] <= x_te[:, None] + tol)
    if not inside.any(axis=1).all():
        raise ValueError("every strip needs at least one wing box")
    first = inside.argmax(axis=1)
    last = kmm - 1 - inside[:, ::-1].argmax(axis=1)
    if np.any(inside.sum(axis=1) != last - first + 1):
        raise ValueError("wing boxes of a strip must be contiguous")
    if np.any(last >= kmm - 1):
        raise ValueError("kmm leaves no wake row behind some strip")
    jw, iw = np.nonzero(inside)                       # strip-major, rows increasing
    wake = (rows[None, :] > last[:, None])
    jk, ik = np.nonzero(wake)
    if area_ref is None:
        yy = np.linspace(0.0, y_edges[-1], 2001)
        le, te = (np.broadcast_to(np.asarray(a, float), yy.shape) for a in planform(yy))
        area_ref = float(np.trapezoid(te - le, yy))
    lat = Lattice(chord=float(chord), dx=float(dx), y_edges=y_edges, kmm=int(kmm),
                  strip=np.concatenate([jw, jk]), row=np.concatenate([iw, ik]),
                  n_wing=int(jw.size), area_ref=float(area_ref),
                  description=description)
    for a in (lat.y_edges, lat.strip, lat.row):
        a.setflags(write=False)
    return lat


def delta_planform(chord: float = ROOT_CHORD, span: float = SEMI_SPAN) -> Planform:
    """Half delta of the brief: leading edge x = y c / L (45 deg for L = c), TE x = c."""
    def outline(y):
        y = np.asarray(y, float)
        return y * chord / span, np.full_like(y, chord)
    return outline


def delta_lattice(n: int = 15, kmm: int | None = None, chord: float = ROOT_CHORD,
                  span: float = SEMI_SPAN) -> Lattice:
    """The brief's lattice: n x n boxes (default 15), wake to kmm rows (default 50 n/15).

    The defaults give 120 wing and 525 wake boxes.  The reference area is the
    true half-wing planform area c L / 2 (not the staircase's larger area).
    """
    if kmm is None:
        kmm = int(round(50 * n / 15))
    return build_lattice(delta_planform(chord, span), chord, n,
                         np.linspace(0.0, span, n + 1), kmm,
                         area_ref=0.5 * chord * span,
                         description=f"delta {n}x{n}, kmm={kmm}")


def rectangle_lattice(chord: float, semi_span: float, nx: int, y_edges=None,
                      n_strips: int | None = None, kmm: int | None = None) -> Lattice:
    """Rectangular half wing of chord ``chord`` and semi-span ``semi_span`` at the wall.

    Give either explicit ``y_edges`` or ``n_strips`` equal strips.  ``kmm``
    defaults to a wake of 10 chords.
    """
    if y_edges is None:
        y_edges = np.linspace(0.0, semi_span, (n_strips or nx) + 1)
    if kmm is None:
        kmm = 11 * nx

    def outline(y):
        y = np.asarray(y, float)
        return np.zeros_like(y), np.full_like(y, chord)
    return build_lattice(outline, chord, nx, y_edges, kmm, area_ref=chord * semi_span,
                         description=f"rectangle c={chord} s={semi_span} nx={nx}")
