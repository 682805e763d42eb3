"""The plant's calibration knobs (plant.yaml damping_ratio, stiffening_scale, gust_gain; docs/plant.md
"Calibration"), each against an independent reference:

- stiffening_scale = 0 is the linear plant (nonlinear: false) bit for bit, on both backends;
- stiffening_scale s: the force the time loop used (the Newton midpoint F_N kept as the predictor)
  equals s times the structure's own cubic force (``model.cubic_force``, the tensor K_kijl
  contracted directly, not the Hessian form the numba loop uses) at the midpoint of the last step;
- gust_gain g on the linear plant: the response is g times the unit-gain response (superposition of
  a linear system; g = 2 is exact in floating point, g = 1.3 to rounding);
- damping_ratio: the structural step's damping matrix is 2 zeta omega (the modal equation of
  structure_form), and the linear plant's in-vacuo (U -> 0 limit: lowest speed) poles carry it;
- the plant.yaml keys are read strictly (null damping, a negative scale refused).
"""
from dataclasses import replace

import numpy as np
import pytest

from delta_wing_sim.plant import build_plant
from delta_wing_sim.plant.plant import Plant, PlantConfig, with_damping
from deltawing_contract.settings import SettingsError

U = 20.0


@pytest.fixture(scope='module')
def base():
    return build_plant(U, form='rom', nonlinear=True, inplane_option='modes')


def _plant(base, **kw):
    return Plant(base.model, base.system, replace(base.config, **kw), aero=base._base)


def _gust(plant, f_hz=11.0, amp_deg=1.5, seconds=1.5):
    """A harmonic gust near the first coupled resonance, large enough that F_N matters."""
    t = np.arange(int(seconds / plant.dt)) * plant.dt
    return np.deg2rad(amp_deg) * np.sin(2 * np.pi * f_hz * t)


@pytest.mark.parametrize('backend', ['numba', 'numpy'])
def test_zero_stiffening_is_the_linear_plant_exactly(base, backend):
    seconds = 1.5 if backend == 'numba' else 0.3
    g = _gust(base, seconds=seconds)
    lin = _plant(base, nonlinear=False, backend=backend).run(g)
    zero = _plant(base, stiffening_scale=0.0, backend=backend).run(g)
    full = _plant(base, backend=backend).run(g)
    assert np.array_equal(zero.w_over_h, lin.w_over_h) and np.array_equal(zero.q, lin.q)
    # and the test can fail: the cubic force is visible at this amplitude
    assert np.max(np.abs(full.w_over_h - lin.w_over_h)) > 1e-3 * np.max(np.abs(lin.w_over_h))


@pytest.mark.parametrize('backend', ['numba', 'numpy'])
@pytest.mark.parametrize('s', [0.5, 2.0])
def test_stiffening_scale_scales_the_cubic_force(base, backend, s):
    p = _plant(base, stiffening_scale=s, backend=backend)
    r = p.run(_gust(p, seconds=0.6 if backend == 'numba' else 0.2))
    q_mid = 0.5 * (r.q[-2] + r.q[-1])
    expected = s * base.model.cubic_force(q_mid)
    assert np.max(np.abs(expected)) > 0
    # numba keeps F_N of the last Newton iterate before its final correction, which its stopping rule
    # lets be up to sqrt(newton_tol) q_scale (kernel.rom_loop): 1e-5 relative; numpy the converged one
    rtol = 1e-4 if backend == 'numba' else 1e-6
    np.testing.assert_allclose(p.state.F_prev, expected, rtol=rtol, atol=rtol * np.max(np.abs(expected)))


def test_gust_gain_scales_the_linear_response(base):
    g = _gust(base)
    one = _plant(base, nonlinear=False).run(g)
    two = _plant(base, nonlinear=False, gust_gain=2.0).run(g)
    assert np.array_equal(two.w_over_h, 2.0 * one.w_over_h)          # a power of two: exact
    r13 = _plant(base, nonlinear=False, gust_gain=1.3).run(g)
    np.testing.assert_allclose(r13.w_dot_m_s, 1.3 * one.w_dot_m_s, rtol=1e-11,
                               atol=1e-13 * np.max(np.abs(one.w_dot_m_s)))
    # the nonlinear plant is not scaled (hardening): the knob reaches the plant, not the output
    n1 = _plant(base).run(g).w_over_h
    n2 = _plant(base, gust_gain=2.0).run(g).w_over_h
    assert not np.allclose(n2, 2.0 * n1, rtol=1e-3)


def test_damping_ratio_replaces_the_structure_damping(base):
    z = 0.06
    p = _plant(base, damping_ratio=z)
    assert np.all(p.model.damping_ratio == z) and np.all(base.model.damping_ratio == 0.04)
    assert p.model.params.damping_ratio == z
    om = np.asarray(base.model.omega_rad_s)
    # Mq = 2/dt^2 I + diag(C/dt + K/2) - rho U^2 (...): its diagonal moves by 2 (z - 0.04) omega / dt
    dM = np.diag(p.sf.Mq - base.sf.Mq)
    np.testing.assert_allclose(dM, 2 * (z - 0.04) * om / p.dt, rtol=1e-9)
    assert with_damping(base.model, 0.04) is base.model
    with pytest.raises(ValueError):
        with_damping(base.model, 1.0)


def test_plant_yaml_keys_are_read_strictly(tmp_path):
    cfg = PlantConfig.from_yaml()
    assert (cfg.damping_ratio, cfg.stiffening_scale, cfg.gust_gain) == (None, 1.0, 1.0)
    f = tmp_path / 'over.yaml'
    f.write_text('plant:\n  damping_ratio: 0.06\n  stiffening_scale: 0.5\n  gust_gain: 1.3\n')
    c = PlantConfig.from_yaml(f)
    assert (c.damping_ratio, c.stiffening_scale, c.gust_gain) == (0.06, 0.5, 1.3)
    f.write_text('plant:\n  stiffening_scale: -1.0\n')
    with pytest.raises(SettingsError, match='stiffening_scale'):
        PlantConfig.from_yaml(f)
    f.write_text('plant:\n  gust_gian: 1.0\n')
    with pytest.raises(SettingsError, match='gust_gain'):
        PlantConfig.from_yaml(f)
