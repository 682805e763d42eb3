"""Pressure jump per box and generalised forces (physics brief section 3).

Pressure jump on wing box j between t and t+1 (t + 1/2), non-dimensional by
rho_inf U^2, Gamma scaled by U c:

    dp_j = (c/dx) [ (Gamma_j^{t+1} + Gamma_j^t)/2
                    + sum_{i <= j, same strip} (Gamma_i^{t+1} - Gamma_i^t) ].

The first term is the Kutta-Joukowski load of box j's bound vortex; the second
is rho d(phi jump)/dt, the potential jump at box j being the running sum of
the circulation upstream of and including box j.

Generalised forces, dimensional SI:  Q_k = rho_inf U^2 sum_j dp_j area_j W_k(point_j).
Choice of the evaluation point (the brief leaves it open), ``load_point``:

* ``"split"`` (default): the Kutta-Joukowski term acts where its vortex is
  (quarter chord) and the d(phi)/dt term where the potential jump it
  differentiates lives, between vortex j and j+1, i.e. at the three-quarter
  chord (the collocation point).  For a flat plate this puts the steady load
  at each box's quarter chord, which gives the exact 2-D aerodynamic centre.
* ``"vortex"``, ``"collocation"``, ``"centre"``: both terms at that point.

With W_k mass-normalised (1/sqrt(kg)) Q_k has units N/sqrt(kg), matching
q_k'' + ... = Q_k.  The operators are returned as a pair (F1, F0) with

    Q = rho_inf U^2 (F1 Gamma^{t+1} + F0 Gamma^t)

so that F1, F0 are speed independent; only the factor rho U^2 carries U.
They act on the full Gamma vector (zero columns for the wake).
"""
from __future__ import annotations

import numpy as np

from .lattice import Lattice

LOAD_POINTS = ("split", "vortex", "collocation", "centre")


def upstream_sum_matrix(lat: Lattice) -> np.ndarray:
    """S_up (n_wing, n_wing): (S_up g)_j = sum of g_i over strip boxes i <= j."""
    nb = lat.n_wing
    strip, row = lat.strip[:nb], lat.row[:nb]
    return ((strip[:, None] == strip[None, :]) & (row[None, :] <= row[:, None])).astype(float)


def pressure_operators(lat: Lattice) -> tuple[np.ndarray, np.ndarray]:
    """(P1, P0), each (n_wing, n_total): dp = P1 Gamma^{t+1} + P0 Gamma^t."""
    nb, n = lat.n_wing, lat.n_total
    s_up = upstream_sum_matrix(lat)
    k = lat.chord / lat.dx
    p1, p0 = np.zeros((nb, n)), np.zeros((nb, n))
    p1[:, :nb] = k * (0.5 * np.eye(nb) + s_up)
    p0[:, :nb] = k * (0.5 * np.eye(nb) - s_up)
    return p1, p0


def pressure(lat: Lattice, gamma_next: np.ndarray, gamma: np.ndarray) -> np.ndarray:
    """dp per wing box at t + 1/2 (non-dimensional by rho U^2); accepts (n,) or (n, m)."""
    p1, p0 = pressure_operators(lat)
    return p1 @ gamma_next + p0 @ gamma


def load_points(lat: Lattice, where: str) -> tuple[tuple[np.ndarray, np.ndarray],
                                                    tuple[np.ndarray, np.ndarray]]:
    """Points (x, y) where W is sampled for the KJ term and for the d(phi)/dt term."""
    nb = lat.n_wing
    xv, xc, xm, y = lat.x_vortex[:nb], lat.x_colloc, lat.x_centre, lat.y_colloc
    if where == "split":
        return (xv, y), (xc, y)
    pts = {"vortex": xv, "collocation": xc, "centre": xm}
    if where not in pts:
        raise ValueError(f"load_point must be one of {LOAD_POINTS}")
    return (pts[where], y), (pts[where], y)


def force_operators(lat: Lattice, w_kj: np.ndarray, w_dphi: np.ndarray
                    ) -> tuple[np.ndarray, np.ndarray]:
    """(F1, F0), each (n_modes, n_total), from mode values at the two load points.

    ``w_kj`` and ``w_dphi`` are (n_modes, n_wing) mode values at the points of
    ``load_points``.  Q = rho U^2 (F1 Gamma^{t+1} + F0 Gamma^t).
    """
    nb, n = lat.n_wing, lat.n_total
    k = lat.chord / lat.dx
    kj = 0.5 * k * np.atleast_2d(w_kj) * lat.area
    dphi = k * (np.atleast_2d(w_dphi) * lat.area) @ upstream_sum_matrix(lat)
    f1 = np.zeros((kj.shape[0], n))
    f0 = np.zeros_like(f1)
    f1[:, :nb] = kj + dphi
    f0[:, :nb] = kj - dphi
    return f1, f0


def lift_coefficient_operator(lat: Lattice, strips=None) -> tuple[np.ndarray, np.ndarray]:
    """(F1, F0) of the lift coefficient L / (rho U^2 / 2 S) (1, n_total).

    S is the half-wing reference area ``lat.area_ref`` for ``strips=None``;
    for a set of strips it is their chord times width (sectional c_l).
    """
    nb = lat.n_wing
    sel = np.ones(nb) if strips is None else np.isin(lat.strip[:nb], strips).astype(float)
    ref = lat.area_ref if strips is None else float((lat.area * sel).sum())
    f1, f0 = force_operators(lat, sel, sel)
    return 2.0 * f1 / ref, 2.0 * f0 / ref


def section_coefficient_operators(lat: Lattice, x_ref: float, where: str = "split",
                                  strips=None) -> tuple[np.ndarray, np.ndarray]:
    """(F1, F0) (2, n_total) of c_l and c_m about x = ``x_ref`` (nose up), for ``load_point`` where.

    c_l = L / (rho U^2 / 2 S), c_m = M / (rho U^2 / 2 S c) with S the strips' area (the half
    wing's ``area_ref`` for ``strips=None``) and c the reference chord ``lat.chord``.  The lift
    row does not depend on the load point (its mode value is 1 at every point); the moment row
    samples -(x - x_ref) at the points of ``load_points``.
    """
    nb = lat.n_wing
    sel = np.ones(nb) if strips is None else np.isin(lat.strip[:nb], strips).astype(float)
    ref = lat.area_ref if strips is None else float((lat.area * sel).sum())
    (xa, _), (xb, _) = load_points(lat, where)
    f1, f0 = force_operators(lat, np.vstack([sel, -(xa - x_ref) * sel / lat.chord]),
                             np.vstack([sel, -(xb - x_ref) * sel / lat.chord]))
    return 2.0 * f1 / ref, 2.0 * f0 / ref
