"""Playback of a measured gust-angle series (CSV file or arrays from a bag reader), resampled.

Rig brief: the tunnel's gust angle was measured by a probe (51,200 points over 34 s, about
1506 samples/s); the plant runs at U / dx (about 787 samples/s at 20 m/s). Playing such a record
into the rig at another rate needs a proper resampler, not interpolation: scipy.signal.
resample_poly (polyphase, Kaiser-windowed anti-alias FIR of about 90 dB rejection) with the
rate ratio as a fraction up / down. The whole series is resampled once per requested rate and
cached, so chunks are plain slices (chunk-invariant). After the end of the record the gust is
zero, held or looped.
"""
from __future__ import annotations

import csv
import math
from fractions import Fraction
from pathlib import Path

import numpy as np
from deltawing_contract.chunks import gust_arrays, rate_change
from scipy import signal

from gust_generator import validation
from gust_generator.sources.base import GustSource

AFTER_END = ('zero', 'hold', 'loop')
TIME_COLUMNS = ('time_s', 't_s', 'time', 't')
#: Largest up or down factor of the resampling fraction (filter length grows with it).
MAX_RESAMPLE_FACTOR = 10_000
#: Anti-alias FIR window of resample_poly: Kaiser beta 8.6, about 90 dB stop-band rejection
#: (scipy's default beta 5 gives about 55 dB, too little next to a 0.75 deg gust).
ANTI_ALIAS_WINDOW = ('kaiser', 8.6)
#: Relative spread of time steps accepted as uniform sampling.
UNIFORM_TOLERANCE = 1e-3


def uniform_rate_hz(times_s) -> float:
    """Sample rate (Hz) of uniformly spaced time stamps; ValueError if they are not uniform."""
    t = np.asarray(times_s, dtype=np.float64)
    if t.ndim != 1 or t.size < 2:
        raise ValueError('need at least two time stamps to infer a sample rate')
    dt = np.diff(t)
    step = float(np.median(dt))
    if not step > 0.0 or np.max(np.abs(dt - step)) > UNIFORM_TOLERANCE * step:
        raise ValueError('time stamps are not uniformly spaced (spread above '
                         f'{UNIFORM_TOLERANCE:g} of the step); resample them before playback')
    return 1.0 / step


def read_csv(path, column: str | None = None) -> tuple[np.ndarray, np.ndarray | None, str]:
    """Read (values, times or None, unit) from a CSV with a header row.

    The angle column is `column` or the first column whose name ends in '_rad' or '_deg' (that
    suffix is the unit); a time column is one of TIME_COLUMNS, in seconds.
    """
    with open(path, newline='') as fh:
        rows = [r for r in csv.reader(fh) if r and not r[0].lstrip().startswith('#')]
    if len(rows) < 3:
        raise ValueError(f'{path}: need a header row and at least two data rows')
    header = [h.strip() for h in rows[0]]
    names = [column] if column else [h for h in header if h.endswith(('_rad', '_deg'))]
    if not names or names[0] not in header:
        raise ValueError(f'{path}: no gust-angle column (a name ending in _rad or _deg, or the '
                         f'column given); header is {header}')
    name = names[0]
    unit = 'deg' if name.endswith('_deg') else 'rad'
    try:
        data = np.array([[float(x) for x in r] for r in rows[1:]], dtype=np.float64)
    except ValueError as exc:
        raise ValueError(f'{path}: non-numeric data ({exc})') from None
    values = data[:, header.index(name)]
    time_name = next((h for h in header if h in TIME_COLUMNS), None)
    times = data[:, header.index(time_name)] if time_name else None
    return values, times, unit


def read_bag_gust(bag_path, topic: str = '/gust') -> tuple[np.ndarray, float]:
    """(gust angle samples [rad], sample rate [Hz]) of a GustChunk topic in a rosbag2 bag."""
    from rosbags.highlevel import AnyReader  # only this path needs rosbags
    chunks = []
    with AnyReader([Path(bag_path)]) as reader:
        conns = [c for c in reader.connections if c.topic == topic]
        if not conns:
            raise ValueError(f'{bag_path}: no topic {topic}; topics: '
                             f'{sorted({c.topic for c in reader.connections})}')
        for conn, _, raw in reader.messages(connections=conns):
            m = reader.deserialize(raw, conn.msgtype)
            chunks.append(m)
    if not chunks:
        raise ValueError(f'{bag_path}: topic {topic} holds no messages')
    chunks.sort(key=lambda m: m.first_sample_index)
    if rate_change(chunks, lambda m: float(m.sample_rate_hz)) is not None:
        rates = sorted({float(m.sample_rate_hz) for m in chunks})
        raise ValueError(f'{bag_path}:{topic}: the sample rate changes within the record ({rates} Hz)')
    k0, angle, _ = gust_arrays(chunks)   # placed at their own indices: NaN where a chunk is missing
    lost = np.flatnonzero(np.isnan(angle))
    if lost.size:
        end = int(np.argmax(np.append(np.diff(lost) > 1, True)))   # last of the first run of lost samples
        raise ValueError(f'{bag_path}:{topic}: gust samples {k0 + lost[0]}..{k0 + lost[end]} are missing (a chunk '
                         'was lost); refusing to interpolate over it')
    return angle, float(chunks[0].sample_rate_hz)


class PlaybackSource(GustSource):
    """A measured gust-angle series (rad) at `source_rate_hz`, played at any requested rate."""

    def __init__(self, values_rad, source_rate_hz: float, after_end: str = 'zero',
                 label: str = 'arrays'):
        values = np.asarray(values_rad, dtype=np.float64).ravel()
        if values.size == 0:
            raise ValueError('playback series is empty')
        if not np.all(np.isfinite(values)):
            raise ValueError('playback series contains NaN or infinite values')
        validation.small_angle('playback peak |gust angle|', float(np.max(np.abs(values))))
        if after_end not in AFTER_END:
            raise ValueError(f'after_end must be one of {AFTER_END}, got {after_end!r}')
        self.values_rad = values
        self.source_rate_hz = validation.positive('source_rate_hz', source_rate_hz)
        self.after_end = after_end
        self.label = label
        self._resampled: dict[float, np.ndarray] = {}

    @classmethod
    def from_timestamped(cls, times_s, values_rad, after_end: str = 'zero',
                         label: str = 'arrays') -> 'PlaybackSource':
        """From time stamps and values (e.g. concatenated bag messages); must be uniform."""
        return cls(values_rad, uniform_rate_hz(times_s), after_end, label)

    @classmethod
    def from_bag(cls, bag_path, topic: str = '/gust', after_end: str = 'zero') -> 'PlaybackSource':
        """From the GustChunk messages of a rosbag2 bag (read with rosbags, no ROS needed).

        Chunks are ordered by first_sample_index; a missing chunk (a gap in the sequence
        numbers or sample indices) or a change of sample rate is refused, never interpolated.
        """
        values, rate = read_bag_gust(bag_path, topic)
        return cls(values, rate, after_end, label=f'{bag_path}:{topic}')

    @classmethod
    def from_csv(cls, path, column: str | None = None, source_rate_hz: float | None = None,
                 after_end: str = 'zero') -> 'PlaybackSource':
        """From a CSV file (see ``read_csv``); the rate from its time column or the argument."""
        values, times, unit = read_csv(path, column)
        if unit == 'deg':
            values = np.deg2rad(values)
        if source_rate_hz is None:
            if times is None:
                raise ValueError(f'{path}: no time column ({TIME_COLUMNS}); give source_rate_hz')
            source_rate_hz = uniform_rate_hz(times)
        return cls(values, source_rate_hz, after_end, label=str(Path(path)))

    def resample_fraction(self, sample_rate_hz: float) -> Fraction:
        """up / down with fs_out = fs_in * up / down, the best fraction with small terms."""
        ratio = Fraction(sample_rate_hz / self.source_rate_hz).limit_denominator(
            MAX_RESAMPLE_FACTOR)
        while ratio.numerator > MAX_RESAMPLE_FACTOR:
            ratio = Fraction(sample_rate_hz / self.source_rate_hz).limit_denominator(
                max(1, ratio.denominator // 2))
        if ratio == 0:
            raise ValueError(f'sample rate {sample_rate_hz} Hz is too low for a record at '
                             f'{self.source_rate_hz} Hz')
        return ratio

    def resampled(self, sample_rate_hz: float) -> np.ndarray:
        """The whole series at sample_rate_hz (anti-alias filtered polyphase resampling; cached)."""
        fs = float(sample_rate_hz)
        if fs not in self._resampled:
            ratio = self.resample_fraction(fs)
            if ratio == 1:
                out = self.values_rad.copy()
            else:
                out = signal.resample_poly(self.values_rad, ratio.numerator, ratio.denominator,
                                           window=ANTI_ALIAS_WINDOW, padtype='line')
            self._resampled[fs] = out
        return self._resampled[fs]

    def rate_error_rel(self, sample_rate_hz: float) -> float:
        """Relative error of the played rate against the requested one (time-scale error)."""
        ratio = self.resample_fraction(sample_rate_hz)
        return abs(self.source_rate_hz * ratio.numerator / ratio.denominator / sample_rate_hz - 1)

    def _samples(self, start_index, n, sample_rate_hz):
        series = self.resampled(sample_rate_hz)
        idx = start_index + np.arange(n, dtype=np.int64)
        if self.after_end == 'loop':
            return series[idx % series.size]
        inside = idx < series.size
        out = np.where(inside, series[np.minimum(idx, series.size - 1)], 0.0)
        if self.after_end == 'hold':
            out[~inside] = series[-1]
        return out

    def duration_s(self) -> float:
        """Length of the record (s)."""
        return self.values_rad.size / self.source_rate_hz

    def describe(self):
        return {'mode': 'playback', 'label': self.label, 'source_rate_hz': self.source_rate_hz,
                'n_samples': int(self.values_rad.size), 'duration_s': self.duration_s(),
                'after_end': self.after_end,
                'rms_angle_rad': float(math.sqrt(np.mean(self.values_rad ** 2)))}
