"""Theory vs measurement of a grid scan under a harmonic gust (deltawing_bringup.theory, `rig report`).

Reference: the library plant measured by the vibrometer library (tests/rigtest/grid_bag.py: no
node graph) is the "measurement"; the model side re-runs the plant on the bag's own gust. They
must agree point by point (r > 0.999) up to what the instrument does to the signal (its 100 Hz
anti-alias low-pass and 256 Hz clock: measured/model within 2 % of 1), and the normalisation must
be rms / (h 2 pi f_F) with f_F from the linear eigen-analysis (flutter_point)."""
import numpy as np
import pytest

from deltawing_bringup.bag.contents import load
from deltawing_bringup.theory import is_harmonic, ods_theory
from rigtest.grid_bag import write_grid_bag


def test_model_and_measurement_of_one_plant_agree_per_point(tmp_path):
    U = 20.0
    records, plant = write_grid_bag(tmp_path / 'bag', {'mode': 'harmonic', 'frequency_hz': 10.5,
                                                       'amplitude_deg': 0.75}, 52.0, U)
    c = load(tmp_path / 'bag')
    gust = np.concatenate([m.angle_rad for _, m in c.decoded('/gust')])
    msgs = [m for _, m in c.decoded('/vibrometer/records')]
    th = ods_theory(gust, U / (0.381 / 15), U, msgs)
    assert len(th['points']) == len({m.scan_point_id for m in msgs}) >= 15
    assert th['correlation_r'] > 0.999
    for p in th['points']:
        if p['model_rms_normalised'] > 0.05:   # the clamped corner points barely move
            assert p['ratio_measured_over_model'] == pytest.approx(1.0, abs=0.02), p
    assert 15.0 < th['flutter_frequency_hz'] < 25.0 and th['thickness_m'] == pytest.approx(0.00238125)


def test_is_harmonic():
    assert is_harmonic(np.full(100, 10.5)) == 10.5
    assert is_harmonic(np.linspace(1, 40, 100)) is None
    assert is_harmonic(np.full(10, np.nan)) is None and is_harmonic(np.zeros(10)) is None
