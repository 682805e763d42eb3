"""Parameter checks shared by the gust sources and the factory, with messages that name the value.

One job: turn a bad number into a ValueError that says which parameter, what value and why, so a
node can refuse a run-time change with a clear reason (project issue 6, part 2).
"""
from __future__ import annotations

import math

#: Largest gust angle accepted. Assumption: the paper's gust model is linear in the angle
#: (w_g = U * g); sin(g) and tan(g) differ from g by less than 1% up to about 10 deg.
SMALL_ANGLE_LIMIT_RAD = math.radians(10.0)


def _as_float(name: str, value, kind: str) -> float:
    """float(value), refusing booleans and non-numbers as not being `kind`."""
    if isinstance(value, bool):
        raise ValueError(f'{name} must be {kind}, got a boolean ({value!r})')
    try:
        return float(value)
    except (TypeError, ValueError):
        raise ValueError(f'{name} must be {kind}, got {value!r}') from None


def finite(name: str, value) -> float:
    """Return value as float, or raise ValueError if it is not a finite real number."""
    x = _as_float(name, value, 'a number')
    if not math.isfinite(x):
        raise ValueError(f'{name} must be finite, got {x!r}')
    return x


def non_negative(name: str, value) -> float:
    """A finite number >= 0 (frequencies, delays, intensities)."""
    x = finite(name, value)
    if x < 0.0:
        raise ValueError(f'{name} must be >= 0, got {x!r}')
    return x


def positive(name: str, value) -> float:
    """A finite number > 0 (durations, scale lengths, airspeeds, sample rates)."""
    x = finite(name, value)
    if x <= 0.0:
        raise ValueError(f'{name} must be > 0, got {x!r}')
    return x


def frequency(name: str, value) -> float:
    """A frequency in Hz: finite and >= 0 (a negative or NaN frequency is refused)."""
    return non_negative(name, value)


def small_angle(name: str, value_rad) -> float:
    """A gust angle amplitude in rad: finite, >= 0 and within SMALL_ANGLE_LIMIT_RAD (refusals say
    the angle in deg, the unit the options and files give it in, and in rad)."""
    x = finite(name, value_rad)
    if x < 0.0:
        raise ValueError(f'{name} must be >= 0, got {math.degrees(x):.6g} deg ({x:.6g} rad)')
    if x > SMALL_ANGLE_LIMIT_RAD:
        raise ValueError(
            f'{name} = {math.degrees(x):.3g} deg is beyond small-angle validity '
            f'(limit {math.degrees(SMALL_ANGLE_LIMIT_RAD):.3g} deg)')
    return x


def count(name: str, value, minimum: int = 0) -> int:
    """An integer >= minimum (repeat counts, seeds); floats with a fraction are refused."""
    as_float = _as_float(name, value, 'an integer')
    if not math.isfinite(as_float) or as_float != int(as_float):
        raise ValueError(f'{name} must be an integer, got {value!r}')
    n = int(as_float)
    if n < minimum:
        raise ValueError(f'{name} must be >= {minimum}, got {n}')
    return n


def below_nyquist(name: str, frequency_hz: float, sample_rate_hz: float) -> None:
    """Refuse a frequency the sample rate cannot carry (f >= fs / 2)."""
    nyquist = 0.5 * sample_rate_hz
    if frequency_hz >= nyquist:
        raise ValueError(
            f'{name} = {frequency_hz:.6g} Hz cannot be carried at {sample_rate_hz:.6g} samples/s '
            f'(Nyquist {nyquist:.6g} Hz)')
