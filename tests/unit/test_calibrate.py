"""rig calibrate (delta_wing_sim.analyses.calibrate, deltawing_bringup.calibrate_cli; docs/plant.md
"Calibration"): recovery of known parameters from library-made bags.

Reference: the truth the bag was made with. Each bag is the library plant (tests/rigtest/plant_bag.py's
gust source, chunking and writer) run with known perturbed knobs (damping 0.06, stiffening 0.5, gust
gain 1.3) on the tunnel RSC sweep, its /wing_state w_dot with white measurement noise of a fixed seed
(the noise makes the confidence intervals a statistical statement: without it the residual at the
truth is zero and so is every interval). The fit must find each value within 5 % and its 95 %
interval must contain it; on an unperturbed bag the defaults must lie within the intervals. Short
bags (3 sweep periods, 10 s) keep the file to seconds.
"""
import json
from dataclasses import replace

import numpy as np
import pytest
from rclpy.serialization import serialize_message

from delta_wing_msgs.msg import GustChunk, WingStateChunk
from delta_wing_sim.analyses.calibrate import CalibrationError, Calibrator, parse_params
from delta_wing_sim.plant import build_plant
from delta_wing_sim.plant.plant import Plant, PlantConfig
from deltawing_bringup import cli
from deltawing_bringup.bag.writer import BagWriter
from deltawing_bringup.calibrate_cli import measurement_from_bag
from gust_generator.sources.factory import build_source
from rigtest.plant_bag import QOS, rsc_config

U = 20.0
NAMES = ('damping_ratio', 'stiffening_scale', 'gust_gain')
TRUTH = {'damping_ratio': 0.06, 'stiffening_scale': 0.5, 'gust_gain': 1.3}
DEFAULTS = {'damping_ratio': 0.04, 'stiffening_scale': 1.0, 'gust_gain': 1.0}
NOISE = 0.004      # m/s: white noise on w_dot, ~2 % of the response rms at the resonance


@pytest.fixture(scope='module')
def base():
    return build_plant(U, form='rom', nonlinear=True, inplane_option='modes')


def write_bag(path, base, knobs, duration_s=10.2, noise_mps=NOISE, seed=1, chunk=256, with_wing=True):
    """/gust and /wing_state of the library plant with the given knobs (plant_bag.write_plant_bag's
    messages), w_dot plus white noise."""
    fs = 1.0 / base.dt
    n = int(round(duration_s * fs))
    cfg = rsc_config(U)
    src = build_source(cfg, fs)
    g = src.samples(0, n, fs)
    f_inst = np.asarray(src.instantaneous_frequency_hz(np.arange(n) / fs), float)
    plant = Plant(base.model, base.system, replace(base.config, **knobs), aero=base._base)
    r = plant.run(g)
    wd = r.w_dot_m_s + noise_mps * np.random.default_rng(seed).standard_normal(n)
    h, t0 = plant.h, 1_000_000_000
    with BagWriter(str(path)) as w:
        w.add_topic('/gust', 'delta_wing_msgs/msg/GustChunk', QOS['reliable_latched'])
        if with_wing:
            w.add_topic('/wing_state', 'delta_wing_msgs/msg/WingStateChunk', QOS['reliable'])
        for seq, k in enumerate(range(0, n, chunk)):
            e = min(n, k + chunk)
            gm = GustChunk(sequence=seq, first_sample_index=k, sample_rate_hz=fs, airspeed_mps=U, mode=cfg['mode'],
                           angle_rad=g[k:e].tolist(), instantaneous_frequency_hz=f_inst[k:e].tolist(),
                           end_of_stream=e == n)
            gm.header.stamp.sec, gm.header.stamp.nanosec = int(k / fs), int((k / fs) % 1 * 1e9)
            t = t0 + int(e / fs * 1e9)
            w.write('/gust', bytes(serialize_message(gm)), t)
            if with_wing:
                wm = WingStateChunk(sequence=seq, first_step_index=k, gust_sequence=seq, airspeed_mps=U, dt_s=1 / fs,
                                    n_modes=r.q.shape[1], q=r.q[k:e].ravel().tolist(),
                                    q_dot=r.q_dot[k:e].ravel().tolist(), w_m=(r.w_over_h[k:e] * h).tolist(),
                                    w_dot_mps=wd[k:e].tolist(), gust_angle_rad=g[k:e].tolist(), thickness_m=h)
                wm.header.stamp = gm.header.stamp
                w.write('/wing_state', bytes(serialize_message(wm)), t + 1000)
    return path


def _fit(bag, base):
    cal = Calibrator(measurement_from_bag(bag), config=base.config)
    return cal.fit(NAMES)


def test_recovers_perturbed_parameters(tmp_path, base):
    res = _fit(write_bag(tmp_path / 'perturbed', base, TRUTH), base)
    for n, truth in TRUTH.items():
        p = res['parameters'][n]
        assert p['value'] == pytest.approx(truth, rel=0.05), (n, p)
        assert p['ci'][0] <= truth <= p['ci'][1], (n, p)
        assert p['ci'][1] - p['ci'][0] < 0.1 * truth, (n, p)   # an interval that says something
    assert res['converged']


def test_unperturbed_bag_returns_the_defaults(tmp_path, base):
    res = _fit(write_bag(tmp_path / 'default', base, {}, seed=2), base)
    for n, d in DEFAULTS.items():
        p = res['parameters'][n]
        assert p['ci'][0] <= d <= p['ci'][1], (n, p)
        assert p['value'] == pytest.approx(d, rel=0.05)


def test_cli_json_and_overlay_read_by_config(tmp_path, base, capsys):
    bag = write_bag(tmp_path / 'cli', base, {'damping_ratio': 0.06}, duration_s=6.0)
    out = tmp_path / 'cal.yaml'
    rc = cli.main(['calibrate', str(bag), '--params', 'damping_ratio', '--json', '--out', str(out),
                   '--plot', str(tmp_path / 'png')])
    assert rc == 0
    doc = json.loads(capsys.readouterr().out)
    assert set(doc['damping_ratio']) == {'value', 'ci'} and isinstance(doc['residual'], float)
    assert doc['damping_ratio']['value'] == pytest.approx(0.06, rel=0.05)
    cfg = PlantConfig.from_yaml(out)          # the overlay is a strict plant.yaml overlay
    assert cfg.damping_ratio == pytest.approx(doc['damping_ratio']['value'], rel=1e-5)
    assert (tmp_path / 'png' / 'calibration.png').stat().st_size > 10_000


def test_one_line_errors(tmp_path, base, capsys):
    assert cli.main(['calibrate', str(tmp_path), '--params', 'dampign']) == 2
    err = capsys.readouterr().err
    assert err.count('\n') == 1 and 'unknown parameter' in err
    # a bag without /wing_state and records: no response
    nowing = write_bag(tmp_path / 'gustonly', base, {}, duration_s=1.0, with_wing=False)
    assert cli.main(['calibrate', str(nowing)]) == 2
    err = capsys.readouterr().err
    assert err.count('\n') == 1 and 'no response' in err
    with pytest.raises(CalibrationError):
        parse_params('damping_ratio,damping_ratio')
