"""Vibrometer records and gust records as plain data, and their rig bag topics (no ROS).

The in-between form of import and export: a Record is one VibrometerRecord, a Gust one continuous
gust record. to_bag() writes them with BagWriter as /vibrometer/records and /gust, serialized by
rosbags' CDR serializer with the rig's own message definitions (bag/typesupport.py), so an imported
bag is the same rosbag2/MCAP format, topics, QoS and types as a recorded one. from_bag() reads
them back (gust chunks placed at their first_sample_index, NaN where one was lost). Log times are the times of the data (a record is logged at its last sample), so replay
of an imported bag plays at the pace of the measurement.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from deltawing_contract.chunks import gust_arrays, rate_change
from deltawing_contract.stamps import seconds
from deltawing_contract.status import RecordStatus
from deltawing_contract.topics import FRAME_ID

from ..bag.contents import load
from ..bag.typesupport import TypeSupport
from ..bag.writer import BagWriter

REC_TYPE = 'delta_wing_msgs/msg/VibrometerRecord'
GUST_TYPE = 'delta_wing_msgs/msg/GustChunk'
STATUS_VALID, STATUS_INVALIDATED = int(RecordStatus.VALID), int(RecordStatus.INVALIDATED)
_INF = {'sec': 2147483647, 'nsec': 4294967295}


def _qos(durability):
    """rosbag2 v9 QoS dict of the rig's publishers (reliable; see README's graph table)."""
    return {'history': 'keep_last', 'depth': 0, 'reliability': 'reliable', 'durability': durability,
            'deadline': _INF, 'lifespan': _INF, 'liveliness': 'automatic', 'liveliness_lease_duration': _INF,
            'avoid_ros_namespace_conventions': False}


@dataclass
class Record:
    sequence: int
    scan_point_index: int
    scan_point_id: str
    x_m: float
    y_m: float
    z_m: float
    direction: tuple
    sample_rate_hz: float
    first_sample_index: int
    velocity_mps: np.ndarray
    reference_angle_rad: np.ndarray = None      # NaN-filled when there is none
    status: int = STATUS_VALID
    status_reason: str = ''

    def __post_init__(self):
        self.velocity_mps = np.asarray(self.velocity_mps, float)
        if self.reference_angle_rad is None:
            self.reference_angle_rad = np.full(self.velocity_mps.size, np.nan)
        self.reference_angle_rad = np.asarray(self.reference_angle_rad, float)

    @property
    def t_first_s(self):
        return self.first_sample_index / self.sample_rate_hz


@dataclass
class Gust:
    sample_rate_hz: float
    first_sample_index: int
    angle_rad: np.ndarray
    instantaneous_frequency_hz: np.ndarray = None
    airspeed_mps: float = float('nan')
    reference_station_x_m: float = 0.0
    mode: str = 'playback'
    chunk_size: int = 256
    extra: dict = field(default_factory=dict)


def _time(store, t_s):
    sec = int(np.floor(t_s))
    return store.types['builtin_interfaces/msg/Time'](sec=sec, nanosec=min(999_999_999, int(round((t_s - sec) * 1e9))))


def to_bag(bag_dir, records, gust=None, custom_data=None) -> dict:
    """Write records (and a gust record) as a rig bag; returns message counts per topic."""
    ts = TypeSupport()
    ts.definition(REC_TYPE)
    ts.definition(GUST_TYPE)
    store = ts.store
    T = store.types
    counts = {}
    with BagWriter(bag_dir, custom_data=custom_data, typesupport=ts) as w:
        if records:
            w.add_topic('/vibrometer/records', REC_TYPE, [_qos('volatile')])
        if gust is not None:
            w.add_topic('/gust', GUST_TYPE, [_qos('transient_local')])
        items = []
        for r in records:
            n = r.velocity_mps.size
            msg = T[REC_TYPE](
                header=T['std_msgs/msg/Header'](stamp=_time(store, r.t_first_s), frame_id=FRAME_ID),
                sequence=int(r.sequence), scan_point_index=int(r.scan_point_index), scan_point_id=str(r.scan_point_id),
                position=T['geometry_msgs/msg/Point'](x=float(r.x_m), y=float(r.y_m), z=float(r.z_m)),
                direction=T['geometry_msgs/msg/Vector3'](*(float(v) for v in r.direction)),
                sample_rate_hz=float(r.sample_rate_hz), first_sample_index=int(r.first_sample_index),
                velocity_mps=r.velocity_mps.astype(np.float64), reference_angle_rad=r.reference_angle_rad.astype(np.float64),
                status=int(r.status), status_reason=str(r.status_reason),
                n_dropouts=int(np.count_nonzero(~np.isfinite(r.velocity_mps))))
            t_end = (r.first_sample_index + n) / r.sample_rate_hz
            items.append((t_end, '/vibrometer/records', bytes(store.serialize_cdr(msg, REC_TYPE))))
        if gust is not None:
            g = np.asarray(gust.angle_rad, float)
            f = (np.full(g.size, np.nan) if gust.instantaneous_frequency_hz is None
                 else np.asarray(gust.instantaneous_frequency_hz, float))
            for seq, start in enumerate(range(0, g.size, gust.chunk_size)):
                stop = min(g.size, start + gust.chunk_size)
                k0 = gust.first_sample_index + start
                msg = T[GUST_TYPE](
                    header=T['std_msgs/msg/Header'](stamp=_time(store, k0 / gust.sample_rate_hz), frame_id=FRAME_ID),
                    sequence=seq, first_sample_index=k0, sample_rate_hz=float(gust.sample_rate_hz),
                    reference_station_x_m=float(gust.reference_station_x_m), airspeed_mps=float(gust.airspeed_mps),
                    mode=gust.mode, angle_rad=g[start:stop], instantaneous_frequency_hz=f[start:stop],
                    end_of_stream=stop == g.size)
                items.append(((gust.first_sample_index + stop) / gust.sample_rate_hz, '/gust',
                              bytes(store.serialize_cdr(msg, GUST_TYPE))))
        items.sort(key=lambda i: i[0])
        for t, topic, data in items:
            w.write(topic, data, log_time_ns=int(round(t * 1e9)))
            counts[topic] = counts.get(topic, 0) + 1
    return counts


def from_bag(bag):
    """(records, gust or None, BagContents) of a bag's /vibrometer/records and /gust."""
    c = load(bag, ['/vibrometer/records', '/gust'])
    records = []
    for _, m in c.decoded('/vibrometer/records'):
        records.append(Record(int(m.sequence), int(m.scan_point_index), m.scan_point_id, m.position.x, m.position.y,
                              m.position.z, (m.direction.x, m.direction.y, m.direction.z), float(m.sample_rate_hz),
                              int(m.first_sample_index), np.asarray(m.velocity_mps, float),
                              np.asarray(m.reference_angle_rad, float), int(m.status), m.status_reason))
    records.sort(key=lambda r: r.sequence)
    chunks = sorted((m for _, m in c.decoded('/gust')), key=lambda m: m.first_sample_index)
    gust = None
    if chunks:
        gust = _gust(bag, chunks)
    return records, gust, c


def _gust(bag, chunks):
    """One Gust of the chunks, each at its own first_sample_index (NaN where a chunk was lost).

    A Gust has one sample rate: a bag whose /gust rate changes (a run-time airspeed change) is
    refused, naming the time of the first chunk at the new rate (its header.stamp)."""
    from .mapping import MappingError
    fs = float(chunks[0].sample_rate_hz)
    i = rate_change(chunks, lambda m: float(m.sample_rate_hz))
    if i is not None:
        m = chunks[i]
        raise MappingError(f'{bag}: /gust: the run changes airspeed at t = {seconds(m.header.stamp):.3f} s (sample '
                           f'rate {fs:.6g} -> {float(m.sample_rate_hz):.6g} Hz); one gust record has one sample rate')
    k0, angle, freq = gust_arrays(chunks)
    c0 = chunks[0]
    return Gust(fs, k0, angle, freq, float(c0.airspeed_mps), float(c0.reference_station_x_m), c0.mode,
                len(c0.angle_rad))
