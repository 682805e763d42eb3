"""Theodorsen's 2-D unsteady thin-aerofoil theory: the analytic reference of the lattice's 2-D limit.

Not used by the plant; the load-point study (docs/plant.md "Load point", bench/bench_load_point.py,
tests/unit/test_aero_load_point.py) compares the lattice against it. Theodorsen (1935), NACA
Report 496; the coefficient form of Bisplinghoff, Ashley & Halfman, Aeroelasticity (1955), ch. 5.
"""
from __future__ import annotations

import numpy as np
from scipy.special import hankel2


def theodorsen_function(k):
    """C(k) = H1(2)(k) / (H1(2)(k) + i H0(2)(k)), k = omega b / U (b the half chord)."""
    h1, h0 = hankel2(1, k), hankel2(0, k)
    return h1 / (h1 + 1j * h0)


def section_coefficients(k) -> np.ndarray:
    """Theodorsen c_l, c_m (about mid chord, nose up) per h/b (plunge, down) and per alpha (pitch
    about mid chord), harmonic e^{i omega t}: rows (plunge, pitch), columns (c_l, c_m)."""
    C = theodorsen_function(k)
    return np.array([[np.pi * (-k ** 2 + 2j * k * C), 0.5 * np.pi * 1j * k * C],
                     [np.pi * (1j * k + 2 * C * (1 + 0.5j * k)),
                      0.5 * np.pi * (-0.5j * k + k ** 2 / 8 + C * (1 + 0.5j * k))]])
