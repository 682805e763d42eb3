"""The four load points of aero.loads in the 2-D limit, against Theodorsen (issue 18 item 1a).

Reference: Theodorsen's function C(k) = H1(2)/(H1(2) + i H0(2)) from scipy.special.hankel2 (a
library nobody here wrote) and Theodorsen's closed-form lift and moment (Bisplinghoff, Ashley &
Halfman, Aeroelasticity, s. 5-6; moment about mid chord, a = 0): per h/b (plunge, down) and per
alpha (pitch about mid chord), harmonic e^{i omega t}, k = omega b / U,

    c_l,h = pi (-k^2 + 2 i k C),            c_m,h = (pi/2) i k C,
    c_l,a = pi (i k + 2 C (1 + i k/2)),     c_m,a = (pi/2) (-i k/2 + k^2/8 + C (1 + i k/2)).

Model: the project's own discrete-time operators (pencil, z-domain solution, loads) on a
rectangular half wing of semi-span 40 chords at the wall, 15 boxes per chord as the brief's
lattice, root strip (as tests/unit/test_aero_structural_coupling.py). Lift does not depend on the
load point (its mode value is 1 everywhere); the moment does. Each load point has its own stated
tolerance: what holds, measured (docs/plant.md "Load point", bench/bench_load_point.py).
"""
import numpy as np
import pytest

from delta_wing_sim.aero import frequency, lattice, loads, pencil, structural_coupling as sc
from delta_wing_sim.aero.theodorsen import section_coefficients as reference

K_LIST = (0.05, 0.1, 0.25, 0.5, 0.75, 1.0)


def strip_pencil(nx):
    y = np.r_[0.0, np.geomspace(0.5, 40.0, 16)]
    return pencil.build_pencil(lattice.rectangle_lattice(1.0, 40.0, nx, y_edges=y, kmm=11 * nx))


def model(p, k, U=7.0):
    """{where: root-strip [[c_l,h, c_m,h], [c_l,a, c_m,a]]} at t + 1/2, centred (/ sqrt z).

    The circulation does not depend on the load point (only the force operators do)."""
    lat = p.lattice
    b = 0.5 * lat.chord
    z = np.exp(2j * k * lat.dx / lat.chord)
    om = k * U / b
    cp = sc.couple(lat, sc.RigidModes(b))
    theta = np.column_stack([[-1j * om * b, 0, -b, 0], [0, 1j * om, 0, 1.0]])   # plunge h = b, pitch
    g = frequency.harmonic_response(p, z, cp.E(U) @ theta)
    out = {}
    for where in loads.LOAD_POINTS:
        f1, f0 = loads.section_coefficient_operators(lat, b, where, strips=[0])
        out[where] = (((f1 * z + f0) @ g) / np.sqrt(z)).T
    return out


K_FINE = (0.05, 1.0)      # the 30-box level: the quasi-steady end and k = 1


@pytest.fixture(scope="module")
def ratios():
    """model / Theodorsen, {n: {where: (n_k, 2, 2)}}: 15 boxes on K_LIST, 30 boxes on K_FINE."""
    out = {}
    for n, ks in ((15, K_LIST), (30, K_FINE)):
        p = strip_pencil(n)
        per_k = [{w: v / reference(k) for w, v in model(p, k).items()} for k in ks]
        out[n] = {w: np.array([r[w] for r in per_k]) for w in loads.LOAD_POINTS}
    return out


def test_lift_is_the_same_for_every_load_point_and_matches_theodorsen(ratios):
    """Lift (plunge and pitch), 15 boxes: within 4 % in magnitude and 1.5 deg in phase for
    k <= 1 (measured 3.5 %, 1.2 deg), identical for the four load points."""
    r = ratios[15]
    for w in loads.LOAD_POINTS:
        np.testing.assert_allclose(r[w][:, :, 0], r["split"][:, :, 0], rtol=1e-12)
    lift = r["split"][:, :, 0]
    assert np.max(np.abs(np.abs(lift) - 1)) < 0.04
    assert np.max(np.abs(np.degrees(np.angle(lift)))) < 1.5


# (max |magnitude ratio - 1|, max |phase error| deg) of the mid-chord moment, plunge and pitch,
# k = 0.05 ... 1, 15 boxes per chord. Measured: split 4.2 %, 5.1 deg; vortex 1.4 %, 4.8 deg;
# collocation 13.4 %, 5.4 deg; centre 7.4 %, 1.3 deg.
MOMENT_TOL = {"split": (0.045, 5.5), "vortex": (0.016, 5.0), "collocation": (0.14, 5.7),
              "centre": (0.08, 1.5)}


@pytest.mark.parametrize("where", loads.LOAD_POINTS)
def test_moment_against_theodorsen_per_load_point(ratios, where):
    """Moment about mid chord, plunge and pitch about mid chord, k <= 1, 15 boxes: each load
    point within its stated magnitude and phase tolerance (MOMENT_TOL, what holds)."""
    m = ratios[15][where][:, :, 1]
    tol_mag, tol_deg = MOMENT_TOL[where]
    assert np.max(np.abs(np.abs(m) - 1)) < tol_mag
    assert np.max(np.abs(np.degrees(np.angle(m)))) < tol_deg


@pytest.mark.parametrize("where, shift", [("split", 0.0), ("vortex", 0.0), ("collocation", 0.5),
                                          ("centre", 0.25)])
def test_quasi_steady_moment_shows_the_aerodynamic_centre_shift(ratios, where, shift):
    """Reference: thin-aerofoil theory, the steady load acts at the quarter chord. At k = 0.05
    the d(phi)/dt term is negligible, so each box's Kutta-Joukowski load sits at the point the
    choice puts it: the quarter-chord vortex ('split', 'vortex': exact centre), or `shift` boxes
    aft of it ('collocation' dx/2, 'centre' dx/4), which moves the aerodynamic centre aft by
    shift dx and scales the mid-chord moment per lift (lever c/4) by 1 - 4 shift / n. The moment
    is taken relative to the model's own lift (the wake truncation's 0.7 % at 30 boxes cancels).
    Within 0.3 %."""
    for n in (15, 30):
        r = ratios[n][where][0]                       # k = 0.05: rows plunge, pitch
        np.testing.assert_allclose(np.abs(r[:, 1] / r[:, 0]), 1 - 4 * shift / n, atol=0.003)


@pytest.mark.parametrize("where", loads.LOAD_POINTS)
def test_moment_error_is_first_order_in_the_box_length(ratios, where):
    """Reference: convergence rate. Doubling the chordwise boxes (15 -> 30) cuts the complex
    moment error |model/Theodorsen - 1| at k = 1 by a factor 0.4-0.65 for every load point, and
    at k = 0.05 for the two whose steady centre is off (collocation, centre): first order in dx,
    none of them converges faster."""
    e15 = np.abs(ratios[15][where][[0, -1], :, 1] - 1)     # k = 0.05 and 1
    e30 = np.abs(ratios[30][where][:, :, 1] - 1)
    rows = [1] if where in ("split", "vortex") else [0, 1]
    for i in rows:
        assert np.all((0.4 < e30[i] / e15[i]) & (e30[i] / e15[i] < 0.65)), (i, e30[i] / e15[i])
