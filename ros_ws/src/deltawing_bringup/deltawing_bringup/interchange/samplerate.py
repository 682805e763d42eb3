"""The exact sample rate of imported data: declared, or from time stamps within their rounding.

Time stamps printed with d decimals are each known only to +-0.5e-d; a rate estimated from their
differences is off (256.016 Hz for 256 Hz stamps at 4 decimals, which moves a 12 Hz line to
11.95 Hz). Instead, every rate whose sample grid passes within the rounding of every stamp is
kept: for samples k_i, k_j (k_j > k_i) the period T satisfies
    (t_j - t_i - h_i - h_j) / (k_j - k_i) <= T <= (t_j - t_i + h_i + h_j) / (k_j - k_i),
and the pairwise bounds are exactly the rates for which some grid start fits all stamps. The rate
is then the declared one (when the stamps allow it; a declared increment is known to its printed
digits, 'dt = 0.0039 s' is 253.16 to 259.74 Hz, and gives the one whole rate that interval and the
stamps allow, else its own value when they allow it), else the one whole number of Hz in the
interval, else the interval itself when it is narrower than 1e-9 (stamps at full precision);
anything wider is refused: the file does not say its rate exactly.
"""
from __future__ import annotations

import math

import numpy as np

from .mapping import MappingError

_EPS = 8 * np.finfo(float).eps
_EDGE = 64   # samples at each end used for the pairwise bounds (the long baselines decide them)


def rounding(text) -> float:
    """Half the last printed digit of a number's text ('0.0039' -> 5e-5, '1.5e-3' -> 5e-5)."""
    s = str(text).strip().lower()
    mant, _, exp = s.partition('e')
    try:
        e = int(exp) if exp else 0
    except ValueError:
        e = 0
    d = len(mant.split('.', 1)[1]) if '.' in mant else 0
    return 0.5 * 10.0 ** (e - d)


def stamp_bounds(t, half):
    """(lo, hi) Hz of the rates consistent with stamps t (each +-half), or None (< 2 stamps)."""
    t = np.asarray(t, float)
    if t.size < 2:
        return None
    h = np.maximum(np.asarray(half, float), _EPS * np.abs(t))
    d = np.diff(t)
    pos = d[d > 0]
    if pos.size == 0:
        return None
    T = float(np.median(pos))
    # sample numbers step by step (a rounded median step is off by up to 1e-3: summed over
    # thousands of samples it would miscount), then the period refined on them and counted again
    k = np.concatenate([[0.0], np.cumsum(np.maximum(0.0, np.rint(d / T)))])
    for _ in range(2):
        if np.ptp(k) > 0:
            T = float(np.polyfit(k, t, 1)[0])
            k = np.rint((t - t[0]) / T)
    n = t.size
    head = np.arange(min(_EDGE, n))
    tail = np.arange(max(0, n - _EDGE), n)
    dk = k[tail][None, :] - k[head][:, None]
    dt = t[tail][None, :] - t[head][:, None]
    hh = h[tail][None, :] + h[head][:, None]
    ok = dk > 0
    if not ok.any():
        return None
    t_lo = float(np.max((dt - hh)[ok] / dk[ok]))
    t_hi = float(np.min((dt + hh)[ok] / dk[ok]))
    if t_hi <= 0:
        return None
    return (1.0 / t_hi if t_hi > 0 else math.inf), (1.0 / t_lo if t_lo > 0 else math.inf)


def exact_rate(path, what, stamps=(), declared=None, loose=None, notes=None):
    """The sample rate [Hz] and how it was found.

    stamps: (t, half[, name]) per record (one rate for all); declared: (Hz, source) or None; loose: the
    (lo, hi) a rounded declaration (an increment) allows to its printed digits, or None (exact)."""
    lo, hi, q = 0.0, math.inf, 0.0
    for item in stamps:
        t, half = item[0], item[1]
        b = stamp_bounds(t, half)
        if b is not None and b[0] > b[1] * (1 + 1e-12):
            name = item[2] if len(item) > 2 else what
            raise MappingError(f'{path}: {name}: times are not evenly spaced (no sample rate puts every stamp on '
                               f'one sample grid within its rounding; a sample off the grid or repeated)')
        if b is not None:
            lo, hi = max(lo, b[0]), min(hi, b[1])
            q = max(q, float(np.max(half)) if np.size(half) else 0.0)
    have_stamps = hi < math.inf
    slack = 1e-12 * max(1.0, hi if have_stamps else 1.0)
    if have_stamps and lo > hi + slack:
        raise MappingError(f'{path}: {what}: the records\' time stamps are not on one sample grid '
                           f'(no single rate fits every record within the stamps\' rounding)')
    how = None
    if declared is not None:
        fs, src = float(declared[0]), declared[1]
        if loose is not None:   # a rounded increment: the rates its printed digits allow, and the stamps'
            if max(lo, loose[0]) > min(hi, loose[1]) + slack:
                raise MappingError(f'{path}: {what}: the time stamps (rounded to {2 * q:g} s) allow {lo:.6f} to '
                                   f'{hi:.6f} Hz, not the declared {fs:g} Hz ({src}: {loose[0]:.6f} to '
                                   f'{loose[1]:.6f} Hz to its printed digits)')
            lo, hi = max(lo, loose[0]), min(hi, loose[1])
            ints = range(math.ceil(lo - slack), math.floor(hi + slack) + 1)
            if len(ints) == 1:
                also = ', and the time stamps' if have_stamps else ''
                how = (float(ints[0]), f'{ints[0]} Hz (the one whole rate {src} allows to its printed digits, '
                                       f'{loose[0]:.6f} to {loose[1]:.6f} Hz{also})')
            elif lo - slack <= fs <= hi + slack:
                how = (fs, f'{fs!r} Hz ({src})')
        elif not have_stamps or lo - slack <= fs <= hi + slack:
            how = (fs, f'{fs!r} Hz ({src})')
        else:
            raise MappingError(f'{path}: {what}: the time stamps (rounded to {2 * q:g} s) allow {lo:.6f} to '
                               f'{hi:.6f} Hz, not the declared {fs:g} Hz ({src})')
    if how is None:
        if not have_stamps and declared is None:
            raise MappingError(f'{path}: {what}: no sample rate: no time stamps and none declared '
                               f'(a "sample rate: N Hz" or "dt = X s" header line, or --sample-rate)')
        ints = range(math.ceil(lo - slack), math.floor(hi + slack) + 1)
        if len(ints) == 1:
            how = (float(ints[0]), f'{ints[0]} Hz (the one whole rate the time stamps allow: {lo:.6f} to {hi:.6f} Hz)')
        elif hi - lo <= 1e-9 * hi:
            fs = 0.5 * (lo + hi)
            how = (fs, f'{fs!r} Hz (from the time stamps, to {hi - lo:.2g} Hz)')
        else:
            raise MappingError(f'{path}: {what}: the sample rate is not determined exactly: the time stamps '
                               f'(rounded to {2 * q:g} s) allow {lo:.6f} to {hi:.6f} Hz; declare it (a "sample '
                               f'rate: N Hz" or "dt = X s" header line, or --sample-rate)')
    if notes is not None:
        notes.append(f'sample rate {how[1]}')
    return how[0]
