"""The twin's report part (deltawing_bringup/twin/report.py) on library-made inputs: the record
pairs of rigtest/twin_records.py (as dicts, and as VibrometerRecord messages through a bag written
with the project's BagWriter and read back by read_twin). References: numpy sums of squares of
the sent velocities (the pooled ratio), the pairs' design (counts), the PNG signature."""
import numpy as np
import pytest
from rclpy.serialization import serialize_message

from deltawing_bringup.bag.writer import BagWriter
from deltawing_bringup.twin.report import read_twin, twin_png, twin_report, twin_summary

from rigtest.twin_records import message, pairs


def _split():
    ps = pairs()
    return [m for m, _ in ps], [p for _, p in ps if p is not None]


def test_summary_of_the_pairs():
    measured, model = _split()
    s = twin_summary(measured, model)
    compared = pairs()[:3]   # pair 3: invalidated prediction, pair 4: no prediction
    num = sum(np.sum(m['velocity_mps'] ** 2) for m, _ in compared)
    den = sum(np.sum(p['velocity_mps'] ** 2) for _, p in compared)
    assert s['measured_over_model_rms']['overall'] == pytest.approx(np.sqrt(num / den), rel=1e-12)
    assert s['measured_over_model_rms']['per_point'] == {'P0': pytest.approx(np.sqrt(num / den), rel=1e-12)}
    counts = ('pairs', 'compared', 'not_compared', 'lost', 'above_bound', 'warnings')
    assert tuple(s[k] for k in counts) == (4, 3, 1, 1, 3, 1)
    from deltawing_contract.parameters import table
    assert s['bound'] == table('twin_residuals')['bound'].default and s['nperseg'] == 256 and s['warn_after'] == 3
    assert 0.9 < s['coherence_mean'] <= 1.0
    assert twin_summary(measured, []) is None


def test_a_twin_bag_gives_the_same_summary_and_a_png(tmp_path):
    measured, model = _split()
    bag = tmp_path / 'bag'
    with BagWriter(str(bag), flush_interval_s=None) as w:
        w.add_topic('/vibrometer/records', 'delta_wing_msgs/msg/VibrometerRecord')
        w.add_topic('/model/vibrometer/records', 'delta_wing_msgs/msg/VibrometerRecord')
        t = 1_000_000_000
        for i, (m, p) in enumerate(pairs()):
            w.write('/vibrometer/records', bytes(serialize_message(message(m))), t + i * 10**8, sequence=i)
            if p is not None:
                w.write('/model/vibrometer/records', bytes(serialize_message(message(p))), t + i * 10**8 + 1,
                        sequence=i)
    got = read_twin(bag)
    assert len(got['measured']) == 5 and len(got['model']) == 4 and got['residuals'] == []
    s = twin_report(bag, tmp_path / 'out')
    ref = twin_summary(measured, model)
    assert s['measured_over_model_rms']['overall'] == pytest.approx(ref['measured_over_model_rms']['overall'],
                                                                    rel=1e-12)
    assert (s['pairs'], s['lost'], s['warnings']) == (4, 1, 1)
    assert s['figure'] == 'twin.png'
    png = (tmp_path / 'out' / 'twin.png').read_bytes()
    assert png[:8] == b'\x89PNG\r\n\x1a\n' and len(png) > 20_000
    assert twin_png(measured[4:], model, tmp_path) is None   # no compared pair: no figure


def test_the_live_segment_length_is_read_off_its_frequency_grid():
    """live_nperseg: the grid compare makes for an odd cut (a 301-sample record at 256 Hz: 151
    lines, df = 256/301) gives back 301, not 2 (151 - 1) = 300 (reference: scipy.signal.welch's
    frequency grid for nperseg 301); an even one (256) gives 256."""
    from scipy import signal
    from deltawing_bringup.twin.report import live_nperseg
    for L in (301, 256):
        f, _ = signal.welch(np.zeros(L), fs=256.0, nperseg=L)
        assert live_nperseg([{'frequency_hz': f}], [{'sample_rate_hz': 256.0}]) == L
