"""The gust source interface: gust angle samples at the apex station x = 0, chunk by chunk.

Why this shape: the plant consumes the gust in lockstep, the node publishes it in chunks with
sequence numbers, and the rig must be deterministic (rig brief, "How data flows"). So a source is
addressed by an integer sample index at a given sample rate, never by a running clock: sample k
is g(k / fs), and the same (source, seed, fs) give bit-identical samples however the record is
chunked. The gust field at other stations follows from the frozen-field delay
w_g(x, t) = U g(t - x / U) (physics brief section 5); that delay is the plant's business.
"""
from __future__ import annotations

import abc
import operator

import numpy as np

from gust_generator import validation


def check_request(start_index: int, n: int, sample_rate_hz: float) -> tuple[int, int, float]:
    """Validate a sample request; return (start_index, n, sample_rate_hz) as (int, int, float)."""
    try:
        start = operator.index(start_index)
        count = operator.index(n)
    except TypeError:
        raise ValueError(
            f'start_index and n must be integers, got {start_index!r} and {n!r}') from None
    if start < 0:
        raise ValueError(f'start_index must be >= 0 (the gust starts at t = 0), got {start}')
    if count < 0:
        raise ValueError(f'n must be >= 0, got {count}')
    fs = validation.positive('sample_rate_hz', sample_rate_hz)
    return start, count, fs


def sample_times(start_index: int, n: int, sample_rate_hz: float) -> np.ndarray:
    """Times (s) of samples start_index .. start_index + n - 1 at sample_rate_hz.

    Computed as integer index / rate element by element, so a sample's time does not depend on
    the chunk it falls in (no accumulated dt).
    """
    start, count, fs = check_request(start_index, n, sample_rate_hz)
    return (start + np.arange(count, dtype=np.int64)) / fs


class GustSource(abc.ABC):
    """A deterministic gust-angle signal g(t) (rad) at the apex station x = 0.

    Subclasses implement ``_samples`` (already validated arguments) and ``describe``; they may
    override ``instantaneous_frequency_hz`` and ``max_frequency_hz``.
    """

    def samples(self, start_index: int, n: int, sample_rate_hz: float) -> np.ndarray:
        """Gust angle (rad) of samples start_index .. start_index + n - 1 at sample_rate_hz.

        Returns a new float64 array of shape (n,). Raises ValueError for a bad request or if the
        source carries a frequency the sample rate cannot (see ``max_frequency_hz``).
        """
        start, count, fs = check_request(start_index, n, sample_rate_hz)
        self.check_sample_rate(fs)
        out = np.asarray(self._samples(start, count, fs), dtype=np.float64)
        if out.shape != (count,):
            raise RuntimeError(f'{type(self).__name__} returned shape {out.shape}, want ({count},)')
        return out

    def chunks(self, sample_rate_hz: float, chunk_size: int, start_index: int = 0,
               count: int | None = None):
        """Yield (start_index, samples) for consecutive chunks: the node's publishing loop.

        `count` chunks, or for ever if None. Same samples as one big ``samples`` call.
        """
        size = operator.index(chunk_size)
        if size < 1:
            raise ValueError(f'chunk_size must be >= 1, got {size}')
        start, produced = operator.index(start_index), 0
        while count is None or produced < count:
            yield start, self.samples(start, size, sample_rate_hz)
            start += size
            produced += 1

    def instantaneous_frequency_hz(self, t_s) -> np.ndarray:
        """Instantaneous (fundamental) gust frequency in Hz at times t_s; NaN where not meaningful.

        The default is NaN everywhere (broadband or measured signals have no single frequency).
        """
        return np.full(np.shape(t_s), np.nan)

    def max_frequency_hz(self) -> float | None:
        """Highest frequency (Hz) the source deliberately puts in the signal, or None if broadband.

        Broadband sources (turbulence, 1-cosine, playback) return None: they are sampled or
        resampled so that any rate is valid.
        """
        return None

    def check_sample_rate(self, sample_rate_hz: float) -> None:
        """Raise ValueError if sample_rate_hz cannot carry ``max_frequency_hz()``."""
        f_max = self.max_frequency_hz()
        if f_max is not None:
            validation.below_nyquist(f'{self.describe()["mode"]} highest gust frequency',
                                     f_max, sample_rate_hz)

    #: True where g is a function of continuous time (``angles_at``): such a source keeps its
    #: phase exactly across a change of sample rate (an airspeed change, rate = U / dx).
    continuous_time = False

    def angles_at(self, t_s) -> np.ndarray:
        """Gust angle (rad) at source times t_s (s); only where ``continuous_time``."""
        raise NotImplementedError(f'{type(self).__name__} is defined on its samples, not in continuous time')

    @abc.abstractmethod
    def _samples(self, start_index: int, n: int, sample_rate_hz: float) -> np.ndarray:
        """Gust angle (rad) for an already validated request."""

    @abc.abstractmethod
    def describe(self) -> dict:
        """JSON-serialisable description: 'mode' plus the parameters in SI units."""


class ContinuousTimeSource(GustSource):
    """A gust defined in continuous time: subclasses give ``angles_at``; samples are g(k / fs)."""

    continuous_time = True

    @abc.abstractmethod
    def angles_at(self, t_s) -> np.ndarray:
        """Gust angle (rad) at source times t_s (s)."""

    def _samples(self, start_index, n, sample_rate_hz):
        return self.angles_at(sample_times(start_index, n, sample_rate_hz))
