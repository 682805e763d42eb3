"""A foreign bag (std_msgs/Float64MultiArray DAQ blocks, written here with the rig's bag writer and
rosbags' serializer, as a DAQ program's bag would be) read through a channel map. Reference: the
volts written, calibrated back by the map (channel_map.Channel.to_si), and the rms of a sine
A / sqrt(2) over whole periods (analytic)."""
import numpy as np
import pytest

from deltawing_bringup.bag.contents import load
from deltawing_bringup.bag.typesupport import TypeSupport
from deltawing_bringup.bag.writer import BagWriter
from deltawing_bringup.tunnel import channel_map
from deltawing_bringup.tunnel.emulator import synthetic_signals, volts
from deltawing_bringup.tunnel.foreign import convert, rig_bag
from deltawing_contract.chunks import gust_arrays

MAP = 'channel_map_emulated_topics.yaml'
SPEC = 'gust_angle=sine:10.24:0.0131 ldv_velocity=sine:10.24:0.05'
TYPE = 'std_msgs/msg/Float64MultiArray'
QOS = {'history': 'keep_last', 'depth': 10, 'reliability': 'reliable', 'durability': 'volatile'}


def _foreign_bag(path, seconds=6.0):
    cmap = channel_map.load(MAP)
    ts = TypeSupport()
    ts.definition(TYPE)
    T = ts.store.types
    fs, block = cmap.daq['sample_rate_hz'], 128
    v = volts(cmap, synthetic_signals(SPEC), 0, int(seconds * fs))
    with BagWriter(path, typesupport=ts) as w:
        for c in cmap.channels:
            w.add_topic(c.topic, TYPE, [QOS])
        for k in range(0, v.shape[0], block):
            for c in cmap.channels:
                msg = T[TYPE](layout=T['std_msgs/msg/MultiArrayLayout'](dim=[], data_offset=0),
                              data=v[k:k + block, c.index].copy())
                w.write(c.topic, bytes(ts.store.serialize_cdr(msg, TYPE)), log_time_ns=int((k + block) / fs * 1e9))
    return cmap, v


def test_a_foreign_bag_becomes_a_rig_bag_through_the_map(tmp_path):
    cmap, v = _foreign_bag(tmp_path / 'daq')
    out, problems = convert(tmp_path / 'daq', MAP, tmp_path / 'rig')
    assert problems == []
    c = load(out)
    k0, angle, _ = gust_arrays([m for _, m in c.decoded('/gust')])
    assert k0 == 0 and np.array_equal(angle, cmap.gust.to_si(v[:, cmap.gust.index]))
    records = [m for _, m in c.decoded('/vibrometer/records')]
    assert len(records) == int(6.0 * 256) // 600 and records[0].scan_point_id == 'P001'
    for r in records[1:]:
        assert np.sqrt(np.mean(np.square(r.velocity_mps))) == pytest.approx(0.05 / np.sqrt(2), rel=2e-4)
    assert c.custom_data['channel_map_name'] == 'emulated-rig-topics'


def test_rig_bag_converts_only_a_foreign_bag_and_asks_for_the_map(tmp_path):
    _foreign_bag(tmp_path / 'daq', seconds=3.0)
    with pytest.raises(ValueError, match=r"none of the rig's topics .* --map MAP.yaml"):
        rig_bag(tmp_path / 'daq')
    rig = rig_bag(tmp_path / 'daq', MAP, work_dir=tmp_path)
    assert '/gust' in load(rig).topics and rig_bag(rig) == rig
