"""The ingest's work without ROS: DAQ sample blocks in, the rig's messages (as plain data) out.

Blocks come from the assembler (UDP), the topic reader or the CSV tail: (first sample index, volts
(n, C), NaN where lost). Each channel is calibrated (channel_map.Channel.to_si) and goes to:
- the gust probe -> gust chunks (GustChunk fields) of records.chunk_s, at the DAQ rate, with the
  airspeed of the airspeed channel (mean over the latest block) or the map's nominal airspeed;
- each LDV channel -> VibrometerRecords (ldv.LdvRecords: the vibrometer library's own sampler),
  with the gust probe as reference;
- every other channel -> channel chunks (ChannelChunk fields).
Sequence numbers count per topic from 0 (a gap is a lost message); a chunk with lost samples says so.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .ldv import LdvRecords


@dataclass
class Chunk:
    kind: str                 # 'gust' | 'channel'
    channel: object           # channel_map.Channel
    sequence: int
    first_sample_index: int
    sample_rate_hz: float
    values: np.ndarray        # SI
    airspeed_mps: float = float('nan')

    @property
    def n_lost(self):
        return int(np.isnan(self.values).sum())


class Ingest:
    def __init__(self, cmap):
        self.cmap = cmap
        self.fs = float(cmap.daq['sample_rate_hz'])
        self.chunk_n = max(1, int(round(cmap.records['chunk_s'] * self.fs)))
        self.gust = cmap.gust
        self.airspeed = next(iter(cmap.by_role('airspeed')), None)
        self.ldv = {c.name: LdvRecords(c, cmap.records) for c in cmap.by_role('ldv_velocity')}
        self.others = [c for c in cmap.channels if c.role not in ('gust_angle', 'ldv_velocity')]
        self._buf = {}            # channel name -> (first index, list of arrays) not yet chunked
        self._seq = {}            # stream -> next sequence
        self.record_sequence = 0
        self.next_index = None
        self.u_now = None

    @property
    def burst_bytes(self) -> int:
        """Bytes of float64 payload published at once when a chunk of every channel completes: the
        gust probe (angle and instantaneous frequency, two arrays) and each other channel."""
        return 8 * self.chunk_n * ((2 if self.gust else 0) + len(self.others))

    def _si(self, channel, volts_block):
        return channel.to_si(volts_block[:, channel.index], self.cmap.air_density_kg_m3)

    def feed(self, first_index: int, volts: np.ndarray):
        """One block; returns (chunks, records) completed by it."""
        volts = np.asarray(volts, float)
        if self.next_index is not None and first_index != self.next_index:
            raise ValueError(f'block at sample {first_index}, expected {self.next_index} (blocks must be contiguous)')
        self.next_index = first_index + volts.shape[0]
        gust = self._si(self.gust, volts) if self.gust else None
        if self.airspeed is not None:
            u = self._si(self.airspeed, volts)
            if np.isfinite(u).any():
                self.u_now = float(np.nanmean(u))
        chunks, records = [], []
        for c in ([self.gust] if self.gust else []) + self.others:
            chunks += self._chunks(c, first_index, self._si(c, volts))
        for name, ldv in self.ldv.items():
            c = self.cmap.channel(name)
            records += ldv.feed(first_index, self.fs, self._si(c, volts), gust)
        return chunks, records

    def flush(self):
        """The partial chunks still held (end of the stream)."""
        out = []
        for c in ([self.gust] if self.gust else []) + self.others:
            out += self._chunks(c, None, None, flush=True)
        return out

    def _chunks(self, channel, first, values, flush=False):
        start, parts = self._buf.get(channel.name, (first, []))
        if start is None:   # flushed before any block came: nothing held
            return []
        if values is not None:
            parts.append(values)
        data = np.concatenate(parts) if parts else np.zeros(0)
        out, k = [], 0
        while data.size - k >= self.chunk_n or (flush and data.size - k > 0):
            n = min(self.chunk_n, data.size - k)
            out.append(self._chunk(channel, start + k, data[k:k + n]))
            k += n
        rest = data[k:]
        self._buf[channel.name] = (start + k, [rest] if rest.size else [])
        return out

    def _chunk(self, channel, first, values):
        kind = 'gust' if channel.role == 'gust_angle' else 'channel'
        seq = self._seq.get(kind, 0)   # one counter per topic: /gust, /tunnel/channels
        self._seq[kind] = seq + 1
        c = Chunk(kind, channel, seq, int(first), self.fs, values)
        if kind == 'gust':
            c.airspeed_mps = self.u_now if self.u_now is not None else float(self.cmap.airspeed_mps)
        return c
