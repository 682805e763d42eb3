"""The DAQ block frame: one UDP datagram = one block of samples of every channel (documented in
docs/tunnel.md, with a minimal sender). Little-endian, a fixed 40-byte header then the samples:

    offset size  field
    0      4     magic b'DWRG'
    4      2     version (1)
    6      2     flags: bit 0 set = samples are float64, clear = float32
    8      8     sequence number of the datagram (0, 1, 2, ...; +1 per datagram)
    16     8     index of the block's first sample in the DAQ stream (sample k at k / rate)
    24     8     sample rate per channel [Hz] (float64)
    32     2     number of channels C
    34     2     number of samples N
    36     4     reserved (0)
    40     ...   N x C samples, sample-major (s0c0 s0c1 ... s1c0 ...), volts

A datagram of 16 channels x 64 float32 samples is 4136 bytes (below the 65507 of UDP/IPv4).
"""
from __future__ import annotations

import struct
from dataclasses import dataclass

import numpy as np

MAGIC = b'DWRG'
VERSION = 1
FLAG_FLOAT64 = 1
HEADER = struct.Struct('<4sHHQQdHHI')
assert HEADER.size == 40
MAX_DATAGRAM = 65507


class FrameError(ValueError):
    """A datagram that is not a valid frame (one line: why)."""


@dataclass
class Frame:
    sequence: int
    first_sample_index: int
    sample_rate_hz: float
    volts: np.ndarray          # (n_samples, n_channels) float64

    @property
    def n_samples(self):
        return self.volts.shape[0]


def encode(sequence: int, first_sample_index: int, sample_rate_hz: float, volts, float64=False) -> bytes:
    """One datagram of volts (n_samples, n_channels)."""
    v = np.asarray(volts, dtype='<f8' if float64 else '<f4')
    if v.ndim != 2:
        raise ValueError(f'volts must be (n_samples, n_channels), got shape {v.shape}')
    n, c = v.shape
    head = HEADER.pack(MAGIC, VERSION, FLAG_FLOAT64 if float64 else 0, int(sequence), int(first_sample_index),
                       float(sample_rate_hz), c, n, 0)
    data = head + v.tobytes()
    if len(data) > MAX_DATAGRAM:
        raise ValueError(f'{n} samples x {c} channels make a {len(data)}-byte datagram, more than UDP carries')
    return data


def decode(data: bytes) -> Frame:
    """The frame of a datagram; FrameError naming what is wrong."""
    if len(data) < HEADER.size:
        raise FrameError(f'datagram of {len(data)} bytes is shorter than the {HEADER.size}-byte header')
    magic, version, flags, seq, first, rate, c, n, _ = HEADER.unpack_from(data)
    if magic != MAGIC:
        raise FrameError(f'not a deltawing DAQ frame (magic {magic!r}, expected {MAGIC!r})')
    if version != VERSION:
        raise FrameError(f'frame version {version}, this ingest reads version {VERSION}')
    size = 8 if flags & FLAG_FLOAT64 else 4
    if len(data) != HEADER.size + n * c * size:
        raise FrameError(f'datagram of {len(data)} bytes, header says {n} samples x {c} channels x {size} bytes')
    if not (rate > 0 and np.isfinite(rate)):
        raise FrameError(f'sample rate {rate} in the header')
    volts = np.frombuffer(data, dtype='<f8' if size == 8 else '<f4', offset=HEADER.size).reshape(n, c)
    return Frame(seq, first, rate, volts.astype(float))
