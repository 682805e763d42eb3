"""Tunnel ingest, ROS-free parts: channel maps (strict, units never assumed), the UDP frame.
References: the settings loader's file:line contract, units by definition (1 deg = pi/180 rad,
1 in = 25.4 mm), the pitot formula U = sqrt(2 dp / rho) (rig brief), float32 rounding (numpy)."""
import math
import textwrap

import numpy as np
import pytest

from deltawing_bringup.tunnel import channel_map, frame
from deltawing_contract.settings import SettingsError

GOOD = """\
name: t
daq: {sample_rate_hz: 2560.0, n_channels: 3, source: udp}
airspeed_mps: 20.0
channels:
  probe: {role: gust_angle, index: 0, unit: deg, scale: 2.0, offset: 0.1}
  ldv:
    role: ldv_velocity
    index: 1
    unit: mm/s
    scale: 125.0
    point: {id: P001, x_m: 0.36195, y_m: 0.3429}
  pitot: {role: airspeed, index: 2, unit: Pa, scale: 200.0}
"""


def _load(tmp_path, text):
    p = tmp_path / 'map.yaml'
    p.write_text(textwrap.dedent(text))
    return channel_map.load(p), p


def test_shipped_maps_load_and_calibrate_both_ways():
    for name in ('channel_map_emulated.yaml', 'channel_map_emulated_topics.yaml'):
        m = channel_map.load(name)
        assert [c.role for c in m.channels] == ['gust_angle', 'ldv_velocity', 'airspeed', 'cylinder_rate']
        for c in m.channels:
            si = np.array([0.001, 0.3, 20.0, 44.0]) if c.role == 'airspeed' else np.array([-0.01, 0.0, 0.02])
            assert np.allclose(c.to_si(c.to_volts(si)), si, rtol=1e-12, atol=1e-15)


def test_calibration_is_scale_offset_then_si(tmp_path):
    m, _ = _load(tmp_path, GOOD)
    probe, ldv, pitot = m.channels
    assert probe.to_si(1.0) == pytest.approx((2.0 * 1.0 + 0.1) * math.pi / 180)   # deg -> rad
    assert ldv.to_si(2.0) == pytest.approx(0.25)                                   # 250 mm/s
    U = pitot.to_si(0.5 * 1.225 * 20.0 ** 2 / 200.0)                               # dp = rho U^2 / 2
    assert U == pytest.approx(20.0, rel=1e-12)
    assert probe.si_unit == 'rad' and ldv.si_unit == 'm/s' and pitot.si_unit == 'm/s'


BAD = [
    ('channels:\n  probe: {role: gust_angle, index: 0, scale: 2.0}', 'channels.probe.unit: missing key'),
    ('channels:\n  probe: {role: gust_angle, index: 0, unit: mm/s, scale: 2.0}',
     "channels.probe.unit: 'mm/s' is not a unit of a gust_angle channel"),
    ('channels:\n  probe: {role: gust_angle, index: 0, unit: deg, scale: 0.0}', 'channels.probe.scale: must not be 0'),
    ('channels:\n  probe: {role: gust_angle, index: 0, unit: deg, scale: 1.0, gain: 2}', 'channels.probe.gain: unknown key'),
    ('channels:\n  v: {role: ldv_velocity, index: 0, unit: mm/s, scale: 1.0}', 'needs its scan point'),
    ('channels:\n  v: {role: ldv_velocity, index: 0, unit: mm/s, scale: 1.0, point: {id: A, x_m: 0.1, y_m: 0.3}}',
     'is outside the plate'),
    ('channels:\n  a: {role: gust_angle, index: 0, unit: deg, scale: 1.0}\n  b: {role: gust_angle, index: 1, unit: deg, '
     'scale: 1.0}', 'at most one gust_angle channel'),
    ('channels:\n  a: {role: gust_angle, index: 7, unit: deg, scale: 1.0}', 'index 7 >= daq.n_channels = 1'),
    ('channels:\n  a: {role: gust_angle, index: 1, unit: deg, scale: 1.0}\n  b: {role: other, index: 1, unit: V, '
     'scale: 1.0}', 'two channels share an index'),
    ('channels:\n  a: {role: gust_angle, unit: deg, scale: 1.0}', 'source udp needs index'),
    ('channels:\n  a: {role: tornado, index: 0, unit: deg, scale: 1.0}', "channels.a.role: must be one of"),
    ('channels:\n  a: {role: gust_angle, index: 0, unit: deg, scale: one}', 'channels.a.scale: must be a number'),
    ('channels: {}', 'the map names no channel'),
    ('channels:\n  a: {role: gust_angle, index: 0, unit: deg, scale: 1.0\n', 'not valid YAML'),
    # cross-checks of the frame against the channels (audit item 27): a column nobody reads is refused
    ('channels:\n  a: {role: gust_angle, index: 0, unit: deg, scale: 1.0}\n  b: {role: other, index: 1, unit: V, '
     'scale: 1.0}\nN=3', ':2: daq: n_channels is 3 but channels lists 2'),
]


@pytest.mark.parametrize('channels, words', BAD, ids=[w[:28] for _, w in BAD])
def test_bad_maps_are_refused_with_file_line_and_key(channels, words, tmp_path):
    channels, _, n = channels.partition('\nN=')   # n_channels: as many as the row lists, unless it says N=
    n = int(n) if n else max(1, channels.count('role:'))
    text = f'name: t\ndaq: {{sample_rate_hz: 2560.0, n_channels: {n}, source: udp}}\nairspeed_mps: 20.0\n' + channels + '\n'
    p = tmp_path / 'map.yaml'
    p.write_text(text)
    with pytest.raises((SettingsError, ValueError)) as e:
        channel_map.load(p)
    msg = str(e.value)
    assert words in msg and msg.startswith(f'{p}'), msg
    assert '\n' not in msg


def test_a_map_without_airspeed_channel_needs_the_nominal_airspeed(tmp_path):
    text = GOOD.replace('airspeed_mps: 20.0\n', '').replace('  pitot: {role: airspeed, index: 2, unit: Pa, scale: 200.0}\n', '')
    with pytest.raises(SettingsError, match=r'map.yaml: airspeed_mps: no airspeed channel'):
        _load(tmp_path, text)


@pytest.mark.parametrize('float64', [False, True])
def test_frame_round_trip(float64):
    rng = np.random.default_rng(1)
    v = rng.normal(size=(64, 16))
    f = frame.decode(frame.encode(7, 123456789012, 51200.0, v, float64))
    assert (f.sequence, f.first_sample_index, f.sample_rate_hz) == (7, 123456789012, 51200.0)
    expected = v if float64 else v.astype(np.float32).astype(float)
    assert np.array_equal(f.volts, expected)
    assert len(frame.encode(0, 0, 1.0, v)) == 40 + 64 * 16 * 4


@pytest.mark.parametrize('data, words', [
    (b'DWRG', 'shorter than the 40-byte header'),
    (b'XXXX' + bytes(36), 'not a deltawing DAQ frame'),
    (frame.HEADER.pack(b'DWRG', 2, 0, 0, 0, 1.0, 1, 1, 0) + bytes(4), 'frame version 2'),
    (frame.HEADER.pack(b'DWRG', 1, 0, 0, 0, 1.0, 2, 3, 0) + bytes(4), 'header says 3 samples x 2 channels'),
    (frame.HEADER.pack(b'DWRG', 1, 0, 0, 0, -5.0, 1, 1, 0) + bytes(4), 'sample rate -5.0'),
])
def test_bad_frames_are_refused(data, words):
    with pytest.raises(frame.FrameError, match=words):
        frame.decode(data)
