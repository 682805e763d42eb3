"""Gust playback from a bag topic: what a GustStream recorded plays back sample for sample."""
import numpy as np
import pytest
from rclpy.serialization import serialize_message

from delta_wing_msgs.msg import GustChunk
from deltawing_bringup.bag.writer import BagWriter
from gust_generator.sources.factory import build_source
from gust_generator.sources.playback import PlaybackSource
from gust_generator.stream import GustStream

FS = 20.0 / (0.381 / 15)
CFG = {'mode': 'sweep-up'}


def _bag(path, skip=None):
    stream = GustStream(CFG, FS, 100, duration_s=2.8)
    with BagWriter(str(path)) as w:
        w.add_topic('/gust', 'delta_wing_msgs/msg/GustChunk')
        while not stream.finished:
            c = stream.next_chunk()
            if c['sequence'] == skip:
                continue
            m = GustChunk(sequence=c['sequence'], first_sample_index=c['first_sample_index'],
                          sample_rate_hz=FS, mode=c['mode'], angle_rad=c['angle_rad'].tolist(),
                          instantaneous_frequency_hz=c['instantaneous_frequency_hz'].tolist())
            w.write('/gust', serialize_message(m), log_time_ns=int(c['t0_s'] * 1e9))


def test_bag_playback_equals_the_recorded_source(tmp_path):
    """Reference: the sweep source called directly; at the recorded rate playback is exact."""
    _bag(tmp_path / 'bag')
    src = build_source({'mode': 'playback', 'bag_path': str(tmp_path / 'bag')}, FS)
    n = int(round(2.8 * FS))
    assert np.array_equal(src.samples(0, n, FS), build_source(CFG, FS).samples(0, n, FS))


def test_a_missing_chunk_is_refused_not_interpolated(tmp_path):
    _bag(tmp_path / 'bag', skip=7)
    with pytest.raises(ValueError, match=r'gust samples 700\.\.799 are missing'):
        PlaybackSource.from_bag(str(tmp_path / 'bag'))
