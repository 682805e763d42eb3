"""The flutter-margin monitor in the graph (issue 17): the shipped scenarios/flutter_margin_steps.yaml
(gust generator with turbulence, nonlinear ROM plant, vibrometer, flutter_monitor as processes over
DDS, airspeed stepped 20 -> 34 m/s by the timeline), recorded, then `rig report`.

References: the linear eigen-analysis of the plant at each step (delta_wing_sim.analyses.flutter:
_eig_s + track_modes, branches 1 and 2: frequency within 2 %, damping within 20 %), and its flutter
point (flutter_point, what `./rig flutter --json` prints: the predicted speed within 5 %)."""
import json
import os

import numpy as np
import pytest

from rigtest.rig import TOP, rig

SCENARIO = os.path.join(TOP, 'ros_ws', 'src', 'deltawing_bringup', 'scenarios', 'flutter_margin_steps.yaml')


@pytest.fixture(scope='module')
def report(tmp_path_factory):
    work = tmp_path_factory.mktemp('fm')
    bag, out = str(work / 'bag'), str(work / 'report')
    p = rig(['launch', SCENARIO, '--record', bag], dict(os.environ))
    log, err = p.communicate(timeout=240)
    assert p.returncode == 0, log + err
    p = rig(['report', bag, '--out', out], dict(os.environ))
    text, err = p.communicate(timeout=120)
    assert p.returncode == 0, text + err
    return json.load(open(os.path.join(out, 'summary.json'))), log + text


def test_each_step_matches_the_eigen_analysis_and_the_flutter_speed_is_predicted(report):
    from delta_wing_sim.analyses.flutter import _eig_s, flutter_point, track_modes
    from delta_wing_sim.plant import build_plant
    summary, log = report
    fm = summary['flutter_margin']
    assert fm['speeds_used_mps'] == [20.0, 24.0, 28.0, 31.0, 34.0], fm
    plant = build_plant(20.0, nonlinear=False)
    fine = np.arange(1.0, 34.0 + 1e-9, 0.5)
    branches = track_modes(plant.model, [_eig_s(plant, U) for U in fine])
    for row in fm['per_speed']:
        s = branches[int(np.argmin(abs(fine - row['airspeed_mps']))), :2]
        np.testing.assert_allclose(row['frequency_hz'], s.imag / (2 * np.pi), rtol=0.02)
        np.testing.assert_allclose(row['damping_ratio'], -s.real / np.abs(s), rtol=0.20)
    uf = flutter_point(build_plant(20.0), np.arange(36.0, 42.01, 1.0))['flutter_speed_mps']
    assert fm['predicted_flutter_speed_mps'] == pytest.approx(uf, rel=0.05)
    lo, hi = fm['interval_mps']
    assert lo <= fm['predicted_flutter_speed_mps'] <= hi
    live = fm['live_last']   # what the node published during the run agrees with the recomputation
    assert live['valid'] and live['predicted_flutter_speed_mps'] == pytest.approx(fm['predicted_flutter_speed_mps'],
                                                                                  rel=0.01)
    assert 'flutter margin: predicted flutter speed' in log and 'flutter_margin.png' in summary['figures']
