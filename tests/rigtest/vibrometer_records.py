"""The /vibrometer/records the rig's vibrometer node would publish for given plant rows, from the
vibrometer library itself, to add to a library-made bag (plant_bag.py's way) without the graph.

As the node does it (vibrometer/node.py): the instrument (vibrometer.instrument.Vibrometer) with the
settings and scan of vibrometer.yaml (shipped, or overridden here: noise, seed), the mode values at
the scan points interpolated on the plant's published mesh (vibrometer.shapes.mode_values_at on
model.mesh_points / mesh_triangles / mode_values: what the plant's ModeShapes message holds), fed
the plant's modal velocities and gust chunk by chunk, chunk rows stamped as the plant node stamps
them (row k of the stream at (k + 1) / fs), records serialized by vibrometer.node.record_message.
"""
import numpy as np

from vibrometer.config import load_config, settings_from_config
from vibrometer.instrument import Vibrometer
from vibrometer.node import record_message
from vibrometer.shapes import mode_values_at


def rig_records(model, q_dot, gust_rad, fs_hz, *, noise_std_mps=0.0, seed=0, chunk=256, instrument=None):
    """[(plant rows consumed when it was published, VibrometerRecord)] for plant rows q_dot
    (n, n_modes) driven by gust_rad (n,) at fs_hz. instrument: vibrometer.yaml instrument keys to
    override."""
    cfg = load_config(None)
    cfg['instrument'].update(dict(instrument or {}, noise_std_mps=float(noise_std_mps), seed=int(seed)))
    inst, sched, _ = settings_from_config(cfg)
    x, y = model.mesh_points
    W = mode_values_at(x, y, model.mesh_triangles.T, model.mode_values(x, y), sched.points)
    vib = Vibrometer(inst, sched, W)
    out = []
    n = q_dot.shape[0]
    for k in range(0, n, chunk):
        e = min(n, k + chunk)
        for rec in vib.feed(k, (k + 1) / fs_hz, 1.0 / fs_hz, np.asarray(q_dot[k:e]), np.asarray(gust_rad[k:e])):
            out.append((e, record_message(rec, len(out))))
    return out
