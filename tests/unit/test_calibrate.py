"""rig calibrate (delta_wing_sim.analyses.calibrate, deltawing_bringup.calibrate_cli; docs/plant.md
"Calibration"): recovery of known parameters from library-made bags.

Reference: the truth the bag was made with. Each bag is the library plant (tests/rigtest/plant_bag.py's
gust source, chunking and writer) run with known perturbed knobs (damping 0.06, stiffening 0.5, gust
gain 1.3) on the tunnel RSC sweep, its /wing_state w_dot with white measurement noise of a fixed seed
(the noise makes the confidence intervals a statistical statement: without it the residual at the
truth is zero and so is every interval). The fit must find each value within 5 % and its 95 %
interval must contain it; on an unperturbed bag the defaults must lie within the intervals. Short
bags (3 sweep periods, 10 s) keep the file to seconds.

The instrument path: bags whose response is /vibrometer/records made by the vibrometer library
itself (tests/rigtest/vibrometer_records.py: instrument.Vibrometer fed chunk by chunk as the node
does, with its seeded noise). Reference for the instrument model the fit uses (calibrate_cli:
the twin's RecordPredictor): those records, noise-free, to rounding; and the same recovery of the
truth as above from noisy records.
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
from rigtest.vibrometer_records import rig_records

U = 20.0
NAMES = ('damping_ratio', 'stiffening_scale', 'gust_gain')
TRUTH = {'damping_ratio': 0.06, 'stiffening_scale': 0.5, 'gust_gain': 1.3}
DEFAULTS = {'damping_ratio': 0.04, 'stiffening_scale': 1.0, 'gust_gain': 1.0}
NOISE = 0.004      # m/s: white noise on w_dot, ~2 % of the response rms at the resonance
REC_NOISE = 0.001  # m/s: the vibrometer's noise on its records (3 records of 600 samples: 1/4 of the w_dot samples)


@pytest.fixture(scope='module')
def base():
    return build_plant(U, form='rom', nonlinear=True, inplane_option='modes')


def write_bag(path, base, knobs, duration_s=10.2, noise_mps=NOISE, seed=1, chunk=256, with_wing=True,
              records=False):
    """/gust and /wing_state of the library plant with the given knobs (plant_bag.write_plant_bag's
    messages), w_dot plus white noise; records: /vibrometer/records instead of /wing_state, made by
    the vibrometer library from the plant's rows with its own noise of noise_mps, seed."""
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
    recs = rig_records(base.model, r.q_dot, g, fs, noise_std_mps=noise_mps, seed=seed, chunk=chunk) if records else []
    with_wing = with_wing and not records
    with BagWriter(str(path)) as w:
        w.add_topic('/gust', 'delta_wing_msgs/msg/GustChunk', QOS['reliable_latched'])
        if recs:
            w.add_topic('/vibrometer/records', 'delta_wing_msgs/msg/VibrometerRecord', QOS['reliable'])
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
            for _, rm in (x for x in recs if x[0] == e):
                w.write('/vibrometer/records', bytes(serialize_message(rm)), t + 2000)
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


def test_instrument_model_reproduces_the_vibrometer_records(tmp_path, base):
    """The fit's instrument model (calibrate_cli.vibrometer_instrument: the twin's RecordPredictor
    on the whole run) against the vibrometer library's instrument fed chunk by chunk (noise off):
    the same records to rounding. Without it the model's velocity at the record instants (the old
    comparison) misses them by the anti-alias filter's phase: several % of the rms."""
    from deltawing_bringup.run_analysis import read_run
    bag = write_bag(tmp_path / 'rec', base, {'damping_ratio': 0.06}, noise_mps=0.0, records=True)
    recs = read_run(bag)['records']
    assert len(recs) == 3 and all(int(r.status) == 0 for r in recs)
    meas = measurement_from_bag(bag)
    cal = Calibrator(meas, config=base.config)
    assert cal.inside.all()                        # every record sample is predicted
    pred = cal.model_velocity({'damping_ratio': 0.06})
    rms = np.sqrt(np.mean(cal.v ** 2))
    assert np.max(np.abs(pred - cal.v)) < 1e-9 * rms
    direct = cal._velocity_splines({'damping_ratio': 0.06})(cal.t)
    assert np.sqrt(np.mean((direct - cal.v) ** 2)) > 0.02 * rms


def test_recovers_perturbed_parameters_from_vibrometer_records(tmp_path, base):
    """/vibrometer/records of the vibrometer library with its seeded noise (1 mm/s): the truth
    within 5 % and inside its 95 % interval; the noise floor found. (20 seeds at 4 mm/s in
    exploration: the truth inside 59 of 60 intervals, (value - truth) / std of spread 0.9-1.2.)"""
    res = _fit(write_bag(tmp_path / 'recs', base, TRUTH, noise_mps=REC_NOISE, seed=3, records=True), base)
    assert res['instrument']
    for n, truth in TRUTH.items():
        p = res['parameters'][n]
        assert p['value'] == pytest.approx(truth, rel=0.05), (n, p)
        assert p['ci'][0] <= truth <= p['ci'][1], (n, p)
        assert p['ci'][1] - p['ci'][0] < 0.1 * truth, (n, p)
    assert res['noise_floor_mps'] == pytest.approx(REC_NOISE, rel=0.25)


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
