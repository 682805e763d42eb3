"""A vibrometer grid-scan bag straight from the libraries: gust source, plant, vibrometer.

What `rig launch <scenario> --record` puts on /gust and /vibrometer/records, without the node
graph: the gust source of the scenario's generator config, the library plant (plant_bag.py's way),
and the vibrometer library (vibrometer.instrument.Vibrometer) with the scenario's scan, fed the
plant's modal velocities in the plant's own chunks; records serialized as the node does
(vibrometer.node.record_message). For tests of `rig modal` on a scenario's data in seconds.
"""
import numpy as np
import yaml
from rclpy.serialization import serialize_message

from delta_wing_msgs.msg import GustChunk
from delta_wing_sim.plant import build_plant
from deltawing_bringup.bag.writer import BagWriter
from gust_generator.sources.factory import build_source
from rigtest.plant_bag import DX_M, QOS
from rigtest.rig import TOP
from vibrometer.config import load_config, settings_from_config
from vibrometer.instrument import Vibrometer
from vibrometer.node import record_message

SCENARIOS = f'{TOP}/ros_ws/src/deltawing_bringup/scenarios'


def scenario_settings(name):
    """(gust config dict, duration_s, airspeed, plant parameters, vibrometer parameters) of a shipped scenario."""
    sc = yaml.safe_load(open(f'{SCENARIOS}/{name}.yaml'))
    gp = sc['nodes']['gust_generator']['parameters']
    return (yaml.safe_load(gp['config_yaml']), float(gp['duration_s']), float(gp['airspeed_mps']),
            sc['nodes']['delta_wing_sim']['parameters'], sc['nodes']['vibrometer']['parameters'])


def write_grid_bag(path, gust_config, duration_s, U, *, nonlinear=True, scan_mode='grid', chunk=256):
    """Bag with /gust and /vibrometer/records of a grid scan (endless scan cut by the stream's end,
    as in a launch). Returns (records, plant)."""
    fs = U / DX_M
    n = int(round(duration_s * fs))
    src = build_source(dict(gust_config, airspeed_m_s=U), fs)
    g = src.samples(0, n, fs)
    plant = build_plant(U, form='rom', nonlinear=nonlinear, inplane_option='modes')
    r = plant.run(g)
    cfg = load_config(None)
    cfg['scan']['mode'], cfg['scan']['cycles'] = scan_mode, None
    inst, sched, _ = settings_from_config(cfg)
    W = np.asarray(plant.model.mode_values(np.array([p.x_m for p in sched.points]),
                                           np.array([p.y_m for p in sched.points]))).T
    vib = Vibrometer(inst, sched, W)
    records = []
    t0 = 1_000_000_000
    with BagWriter(str(path)) as w:
        w.add_topic('/gust', 'delta_wing_msgs/msg/GustChunk', QOS['reliable_latched'])
        w.add_topic('/vibrometer/records', 'delta_wing_msgs/msg/VibrometerRecord', QOS['reliable'])
        for seq, k in enumerate(range(0, n, chunk)):
            e = min(n, k + chunk)
            gm = GustChunk(sequence=seq, first_sample_index=k, sample_rate_hz=fs, airspeed_mps=U,
                           mode=gust_config['mode'], angle_rad=g[k:e].tolist(),
                           instantaneous_frequency_hz=[0.0] * (e - k), end_of_stream=e == n)
            t = t0 + int(e / fs * 1e9)
            w.write('/gust', bytes(serialize_message(gm)), t)
            for rec in vib.feed(k, k / fs, 1 / fs, r.q_dot[k:e], g[k:e]):
                w.write('/vibrometer/records', bytes(serialize_message(record_message(rec, len(records)))), t + 1000)
                records.append(rec)
    return records, plant
