"""A foreign bag (any rosbag2/MCAP bag of std_msgs channels, e.g. a DAQ program's) as a rig bag.

The channel map says which topic is which channel and how its volts become SI (channel_map.py);
the bag's messages are fed in log-time order through the same code as the live ingest
(sources.ChannelStreams, ingest.Ingest: calibration, the vibrometer library's sampler for LDV
channels), and what comes out is written as a rig bag (interchange.rigdata.to_bag: /gust and
/vibrometer/records, the rig's own types), which report, compare and export then read unchanged.
No ROS: the bag is read with the rig's bag reader (message definitions from the bag itself).
"""
from __future__ import annotations

import os
import tempfile

import numpy as np

from . import channel_map
from .ingest import Ingest
from .sources import ChannelStreams


def convert(bag, map_path, out_dir=None):
    """(path of the rig bag written, problems) of a foreign bag read through a channel map."""
    from ..bag.contents import load
    from ..interchange.rigdata import Gust, Record, to_bag
    cmap = channel_map.load(map_path)
    by_topic = {c.topic: c for c in cmap.channels if c.topic}
    block = cmap.daq['block_topic']
    if not by_topic and not block:
        raise ValueError(f'{cmap.path}: reading a bag needs a topic: per channel (or daq.block_topic)')
    wanted = [block] if block else list(by_topic)
    contents = load(bag, wanted)
    missing = [t for t in wanted if t not in contents.topics]
    if missing:
        raise ValueError(f'{bag}: no {", ".join(missing)} (the channel map {cmap.path} names them; the bag has: '
                         f'{", ".join(sorted(contents.topics)) or "nothing"})')
    decode = contents.decoder()
    streams = ChannelStreams(cmap.daq['n_channels'], [c.index for c in cmap.channels if c.topic or block])
    core = Ingest(cmap)
    chunks, records = [], []
    for raw in contents.messages:
        msg = decode(raw.data, contents.topics[raw.topic].type)
        data = np.atleast_1d(np.asarray(msg.data, float))
        if block:
            data = data.reshape(-1, cmap.daq['n_channels'])
            for c in streams.channels:
                streams.add(c, data[:, c])
        else:
            streams.add(by_topic[raw.topic].index, data)
        for first, volts in streams.pop():
            c, r = core.feed(first, volts)
            chunks += c
            records += r
    chunks += core.flush()
    gust_chunks = [c for c in chunks if c.kind == 'gust']
    gust = None
    if gust_chunks:
        g = np.concatenate([c.values for c in gust_chunks])
        gust = Gust(core.fs, gust_chunks[0].first_sample_index, g, np.full(g.size, np.nan),
                    float(np.nanmean([c.airspeed_mps for c in gust_chunks])), float(cmap.gust.station_x_m),
                    'measured', core.chunk_n)
    recs = [Record(i, r.point.index, r.point.id, r.point.x_m, r.point.y_m, 0.0, tuple(r.point.direction),
                   r.sample_rate_hz, r.first_sample_index, r.velocity_mps, r.reference_angle_rad, r.status,
                   r.status_reason) for i, r in enumerate(records)]
    out_dir = out_dir or os.path.join(tempfile.mkdtemp(prefix='rig-foreign-'), 'bag')
    to_bag(out_dir, recs, gust, custom_data={'converted_from': os.path.abspath(os.fspath(bag)),
                                             'channel_map': cmap.path, 'channel_map_name': cmap.name,
                                             'time_base': 'daq'})
    return out_dir, list(contents.problems)


RIG_TOPICS = ('/gust', '/vibrometer/records', '/wing_state')


def rig_bag(bag, map_path=None, work_dir=None):
    """The bag as the rig's tools read it: a rig bag as it is; a foreign bag (none of the rig's
    topics) converted through the channel map into work_dir (the caller removes it; ValueError
    when it is foreign and no map is given)."""
    from ..bag.contents import load
    topics = set(load(bag, require_messages=False).topics)
    if not topics or topics & set(RIG_TOPICS):
        return bag   # a rig bag, or nothing at all (the caller's reader names what is wrong)
    if not map_path:
        raise ValueError(f'{bag}: none of the rig\'s topics ({", ".join(RIG_TOPICS)}) but {", ".join(sorted(topics)) or "nothing"};'
                         ' a bag of other messages is read through a channel map: --map MAP.yaml (docs/tunnel.md)')
    out = os.path.join(work_dir, os.path.basename(os.path.normpath(os.fspath(bag))) + '.rig') if work_dir else None
    return convert(bag, map_path, out)[0]
