"""Measured / predicted vibrometer record pairs for the twin tests (plain dicts with the
VibrometerRecord field names), made from a 2nd-order mobility driven by white noise.

PAIRS, in publication order (point P0, 600 samples at 256 Hz, consecutive first sample indices):
  0  measured = 1.5 x model                 (above the bound: ln 1.5)
  1  measured zeta 0.06, model zeta 0.04     (above)
  2  measured zeta 0.06, model zeta 0.04     (above: the third in a row, WARNING)
  3  model INVALIDATED                        (reported, not compared)
  4  measured only                            (its prediction never comes: lost)
"""
import numpy as np
from scipy import signal

FS, N = 256.0, 600


def sdof(zeta, fn=10.0):
    w = 2 * np.pi * fn
    return signal.bilinear([1.0, 0.0], [1.0, 2 * zeta * w, w * w], fs=FS)


def record(seq, k, v, g, status=0, reason=''):
    return {'sequence': seq, 'scan_point_index': 0, 'scan_point_id': 'P0', 'position': (0.2, 0.05, 0.0),
            'sample_rate_hz': FS, 'first_sample_index': k, 'velocity_mps': np.asarray(v, float),
            'reference_angle_rad': np.asarray(g, float), 'status': status, 'status_reason': reason}


def pairs():
    """[(measured dict, model dict or None)] as listed in the module docstring."""
    g = 0.01 * np.random.default_rng(11).standard_normal(N * 6)
    v4, v6 = signal.lfilter(*sdof(0.04), g), signal.lfilter(*sdof(0.06), g)
    out = []
    for i in range(5):
        sl = slice((i + 1) * N, (i + 2) * N)   # the first N samples (start from rest) left out
        k = (i + 1) * N
        model = record(i, k, v4[sl], g[sl])
        measured = record(i, k, 1.5 * v4[sl] if i == 0 else v6[sl], g[sl])
        if i == 3:
            model.update(status=2, status_reason='model gap: no gust for 0.4 s')
        out.append((measured, None if i == 4 else model))
    return out


def message(d):
    """The VibrometerRecord of a record dict."""
    from delta_wing_msgs.msg import VibrometerRecord
    from deltawing_contract import topics
    from deltawing_contract.stamps import split
    m = VibrometerRecord()
    m.header.stamp.sec, m.header.stamp.nanosec = split(d['first_sample_index'] / d['sample_rate_hz'])
    m.header.frame_id = topics.FRAME_ID
    m.sequence, m.scan_point_index, m.scan_point_id = d['sequence'], d['scan_point_index'], d['scan_point_id']
    m.position.x, m.position.y, m.position.z = d['position']
    m.direction.z = 1.0
    m.sample_rate_hz, m.first_sample_index = d['sample_rate_hz'], d['first_sample_index']
    m.velocity_mps, m.reference_angle_rad = d['velocity_mps'].tolist(), d['reference_angle_rad'].tolist()
    m.status, m.status_reason = d['status'], d['status_reason']
    return m
