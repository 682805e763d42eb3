"""argparse ``type=`` checks shared by every ``./rig`` command (no ROS): numbers with a unit and a
range, 'START:STOP:STEP' ranges, ports, bind addresses, input files, output files and directories.

A check returns the value the command uses or raises ``OptionError`` with one line saying what is
wrong (in the option's unit); argparse prefixes the option's name and ``rig``'s dispatcher
(deltawing_bringup/cli.py) prints ``rig CMD: argument --opt: reason`` and exits 2. ``OptionError`` is
also a ValueError, so the same checks serve library entry points (e.g. the analyses' parse_range).

Output paths are probed, not guessed: the directory (and the parents it needs) is created, a file
is written in it and removed, and whatever the probe created is removed again, so a refused path
is one that really cannot be written (root passes os.access on /proc) and an accepted one leaves
no trace until the command writes it.
"""
from __future__ import annotations

import argparse
import ipaddress
import math
import os
import socket
import tempfile

from .limits import MAX_AIRSPEED_MPS

#: Most points a START:STOP:STEP range may have (a typo such as a step of 1e-6 is refused, not run).
MAX_RANGE_POINTS = 10_000


class OptionError(argparse.ArgumentTypeError, ValueError):
    """A refused option value: one line, the reason."""


def _named(fn, name):
    fn.__name__ = name   # argparse names the type in some of its own messages
    return fn


def _unit(unit):
    return f' {unit}' if unit else ''


def number(text, unit='', minimum=None, exclusive=False, maximum=None, integer=False):
    """A finite number (an int if integer) within [minimum, maximum] (minimum excluded if exclusive)."""
    what = 'a whole number' if integer else 'a number'
    try:
        value = int(str(text).strip()) if integer else float(text)
    except (TypeError, ValueError):
        raise OptionError(f'{what}{_unit(unit) and " in" + _unit(unit)} expected, got {text!r}') from None
    if not math.isfinite(value):
        raise OptionError(f'a finite number expected, got {text!r}')
    if minimum is not None and (value <= minimum if exclusive else value < minimum):
        raise OptionError(f'must be {">" if exclusive else ">="} {minimum:g}{_unit(unit)}, got {text}{_unit(unit)}')
    if maximum is not None and value > maximum:
        raise OptionError(f'must be <= {maximum:g}{_unit(unit)}, got {text}{_unit(unit)}')
    return value


def float_in(unit='', minimum=None, exclusive=False, maximum=None, name='number'):
    """A type= for a float with a unit and a range."""
    return _named(lambda text: number(text, unit, minimum, exclusive, maximum), name)


def int_in(minimum=None, maximum=None, unit='', name='integer'):
    return _named(lambda text: number(text, unit, minimum, False, maximum, integer=True), name)


positive_float = float_in(minimum=0.0, exclusive=True, name='positive number')
non_negative_float = float_in(minimum=0.0, name='number >= 0')
finite_float = float_in(name='finite number')
amplitude_deg = float_in('deg', minimum=0.0, name='amplitude in deg')
seconds = float_in('s', minimum=0.0, exclusive=True, name='duration in s')
hertz = float_in('Hz', minimum=0.0, exclusive=True, name='frequency in Hz')
#: Slowest airspeed a command takes: at 0.1 m/s the plant's step dt = dx/U is 0.25 s, longer than
#: the period of every plate mode (the first is ~7.5 Hz), so slower runs mean nothing (and at
#: 1e-300 m/s the aerodynamic matrices overflow).
MIN_AIRSPEED_MPS = 0.1
#: an airspeed the plant runs at: [MIN_AIRSPEED_MPS, MAX_AIRSPEED_MPS] (deltawing_contract.limits)
airspeed = float_in('m/s', minimum=MIN_AIRSPEED_MPS, maximum=MAX_AIRSPEED_MPS, name='airspeed in m/s')
positive_int = int_in(minimum=1, name='positive integer')
non_negative_int = int_in(minimum=0, name='integer >= 0')
port = int_in(1, 65535, name='port')


def parse_range(text, unit='', minimum=None, exclusive=False, max_points=MAX_RANGE_POINTS,
                maximum=None, min_points=1, increasing=False):
    """Values of 'START:STOP:STEP' (STOP included within half a step; START < STOP, STEP > 0, at most
    max_points values) or of a list 'a,b,c'; each value finite and within [minimum, maximum].
    ``min_points``: fewest values (a grid to bracket on needs 2: a STEP longer than STOP - START
    leaves one); ``increasing``: a list must be strictly increasing (distinct values, in order)."""
    text = str(text).strip()
    if ':' in text:
        parts = text.split(':')
        if len(parts) != 3:
            raise OptionError(f'a range is START:STOP:STEP, got {text!r}')
        try:
            a, b, s = (float(v) for v in parts)
        except ValueError:
            raise OptionError(f'a range is START:STOP:STEP of numbers, got {text!r}') from None
        if not all(math.isfinite(v) for v in (a, b, s)):
            raise OptionError(f'a range needs finite numbers, got {text!r}')
        if s <= 0:
            raise OptionError(f'the STEP of {text} must be > 0')
        if not a < b:
            raise OptionError(f'START must be < STOP in {text}')
        n = int(math.floor((b - a) / s + 0.5)) + 1
        if n > max_points:
            raise OptionError(f'{text} has {n} points, more than {max_points}: take a larger STEP')
        values = [a + s * k for k in range(n)]
    else:
        items = [v for v in text.split(',') if v.strip()]
        if not items:
            raise OptionError(f'START:STOP:STEP or a list a,b,c expected, got {text!r}')
        try:
            values = [float(v) for v in items]
        except ValueError:
            raise OptionError(f'START:STOP:STEP or a list a,b,c of numbers expected, got {text!r}') from None
        if not all(math.isfinite(v) for v in values):
            raise OptionError(f'a list needs finite numbers, got {text!r}')
        if len(values) > max_points:
            raise OptionError(f'{len(values)} values, more than {max_points}')
    if minimum is not None:
        bad = [v for v in values if (v <= minimum if exclusive else v < minimum)]
        if bad:
            raise OptionError(f'values must be {">" if exclusive else ">="} {minimum:g}{_unit(unit)}, '
                              f'{text} has {bad[0]:g}')
    if maximum is not None:
        bad = [v for v in values if v > maximum]
        if bad:
            raise OptionError(f'values must be <= {maximum:g}{_unit(unit)}, {text} has {bad[0]:g}')
    if increasing and any(b <= a for a, b in zip(values, values[1:])):
        raise OptionError(f'values must be distinct and increasing, got {text}')
    if len(values) < min_points:
        hint = ': take STEP <= STOP - START' if ':' in text else ''
        raise OptionError(f'{text} gives {len(values)} value{"s" if len(values) != 1 else ""}, '
                          f'at least {min_points} distinct increasing values needed{hint}')
    return values


def range_of(unit='', minimum=None, exclusive=False, name='range', maximum=None, min_points=1,
             increasing=False):
    """A type= for 'START:STOP:STEP' or 'a,b,c': checked, returned as the text (the command parses it)."""
    def check(text):
        parse_range(text, unit, minimum, exclusive, maximum=maximum, min_points=min_points,
                    increasing=increasing)
        return text
    return _named(check, name)


#: an airspeed grid to bracket on (flutter's V-g search): 2 or more increasing airspeeds the plant runs at
speed_grid = range_of('m/s', MIN_AIRSPEED_MPS, name='airspeed grid', maximum=MAX_AIRSPEED_MPS, min_points=2,
                      increasing=True)
#: airspeeds of a map (one or more, distinct, increasing), each one the plant runs at
speed_list = range_of('m/s', MIN_AIRSPEED_MPS, name='airspeeds', maximum=MAX_AIRSPEED_MPS, increasing=True)


def available_memory_bytes():
    """Memory this machine can give a process now (the kernel's /proc/meminfo MemAvailable, else
    free pages), or None if unknown."""
    try:
        with open('/proc/meminfo') as fh:
            for line in fh:
                if line.startswith('MemAvailable:'):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    try:
        return int(os.sysconf('SC_AVPHYS_PAGES') * os.sysconf('SC_PAGE_SIZE'))
    except (ValueError, OSError, AttributeError):
        return None


def _size(n):
    for unit in ('B', 'KiB', 'MiB', 'GiB', 'TiB', 'PiB'):
        if n < 1024 or unit == 'PiB':
            return f'{n:.3g} {unit}'
        n /= 1024.0


def check_fits_memory(option, n_samples, bytes_per_sample, what='samples'):
    """Refuse (OptionError naming ``option``) a run of ``n_samples`` x ``bytes_per_sample`` bytes that
    needs more memory than the machine has available now."""
    need = float(n_samples) * float(bytes_per_sample)
    have = available_memory_bytes()
    if have is not None and need > have:
        raise OptionError(f'{option}: {n_samples:.4g} {what} need about {_size(need)}, more than the '
                          f'{_size(have)} of memory available: give a shorter one')


def existing_file(text):
    """An input file that exists and can be read."""
    if not os.path.exists(text):
        raise OptionError(f'{text}: no such file')
    if os.path.isdir(text):
        raise OptionError(f'{text}: is a directory, a file expected')
    if not os.access(text, os.R_OK):
        raise OptionError(f'{text}: cannot be read')
    return text


def existing_path(text):
    """An input file or directory that exists (a bag: a directory or one .mcap file)."""
    if not os.path.exists(text):
        raise OptionError(f'{text}: no such file or directory')
    return text


def _probe_dir(path):
    """Reason path cannot be a directory we write into ('' if it can); leaves the disk as it was."""
    path = os.path.abspath(path)
    if os.path.exists(path) and not os.path.isdir(path):
        return 'exists and is not a directory'
    missing, p = [], path
    while not os.path.exists(p):
        missing.append(p)
        p = os.path.dirname(p)
    if not os.path.isdir(p):
        return f'{p} is a file, not a directory'
    try:
        for d in reversed(missing):
            os.mkdir(d)
        fd, probe = tempfile.mkstemp(prefix='.rig-write-probe-', dir=path)
        os.close(fd)
        os.unlink(probe)
        return ''
    except OSError as exc:
        return f'cannot write there ({exc.strerror or exc})'
    finally:
        for d in missing:   # innermost first: only what the probe created
            try:
                os.rmdir(d)
            except OSError:
                pass


def output_dir(text):
    """A directory to write into: it exists or can be created, and a file can be written in it."""
    why = _probe_dir(text)
    if why:
        raise OptionError(f'{text}: {why}')
    return text


def output_file(suffix=None, name='output file'):
    """A type= for a file to write: its directory writable, not an existing directory, with suffix."""
    def check(text):
        if suffix and not str(text).endswith(suffix):
            raise OptionError(f'{text}: the file name must end in {suffix}')
        if os.path.isdir(text):
            raise OptionError(f'{text}: is a directory, a file name expected')
        return _writable_parent(text)
    return _named(check, name)


def _writable_parent(text):
    why = _probe_dir(os.path.dirname(os.path.abspath(text)))
    if why:
        raise OptionError(f'{text}: {why}')
    return text


def new_output_dir(text):
    """A directory the command creates (a bag): it must not exist yet, its parent must be writable."""
    if os.path.exists(text):
        raise OptionError(f'{text}: exists already (give a new path)')
    return _writable_parent(text)


def bind_address(text):
    """An IP address of this machine (or 0.0.0.0 / :: for every interface) a server can bind."""
    try:
        ip = ipaddress.ip_address(str(text).strip())
    except ValueError:
        raise OptionError(f"{text!r} is not an IP address (e.g. 127.0.0.1, or this machine's "
                          f"lab-network address)") from None
    family = socket.AF_INET6 if ip.version == 6 else socket.AF_INET
    try:
        with socket.socket(family, socket.SOCK_STREAM) as s:
            s.bind((str(ip), 0))
    except OSError as exc:
        raise OptionError(f'{text} is not an address of this machine ({exc.strerror or exc})') from None
    return str(ip)


def from_error(error_of, convert, name='value'):
    """A type= from a function giving '' for a good value and the reason otherwise."""
    def check(text):
        why = error_of(text)
        if why:
            raise OptionError(why)
        return convert(text)
    return _named(check, name)
