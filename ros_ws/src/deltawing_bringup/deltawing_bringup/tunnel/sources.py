"""Where DAQ samples come from besides UDP frames (no ROS): a CSV file a DAQ program is still
writing, and per-channel sample streams (std_msgs topics) combined into blocks.

Both hand out what the assembler hands out: (first sample index, volts (n, C), NaN where lost).
"""
from __future__ import annotations

import os

import numpy as np


class CsvTail:
    """Follow a growing CSV file: comment/vendor lines ('#'), a header of column names, rows.

    A row's sample index is its time column times the declared rate, snapped to the nearest
    sample (never estimated from rounded stamps); a row off the grid by more than 1 % of a sample,
    or going back in time, is named in ``problems`` and dropped; missing rows are NaN at their own
    indices and counted in ``lost``. A partial last line waits for the writer to finish it."""

    def __init__(self, path, columns, time_column, sample_rate_hz, n_channels):
        self.path, self.columns, self.time_column = os.fspath(path), dict(columns), time_column
        self.fs, self.n_channels = float(sample_rate_hz), int(n_channels)
        self.offset = 0           # bytes consumed
        self.partial = ''
        self.header = None
        self.next_index = None
        self.rows = self.lost = 0
        self.problems = []

    def _problem(self, text):
        if text not in self.problems and len(self.problems) < 50:
            self.problems.append(text)

    def poll(self):
        try:
            with open(self.path, 'r', newline='') as f:
                f.seek(self.offset)
                text = f.read()
                self.offset = f.tell()
        except FileNotFoundError:
            return []
        if not text:
            return []
        text = self.partial + text
        lines = text.split('\n')
        self.partial = lines.pop()   # '' when the text ended with a newline
        rows = []
        for line in lines:
            line = line.strip().rstrip('\r')
            if not line or line.startswith('#'):
                continue
            cells = [c.strip() for c in line.split(',')]
            if self.header is None:
                self.header = cells
                missing = [c for c in [self.time_column, *self.columns.values()] if c not in cells]
                if missing:
                    raise ValueError(f'{self.path}: header has no column(s) {", ".join(missing)} (found: '
                                     f'{", ".join(cells)})')
                self._cols = [cells.index(self.time_column)] + [cells.index(c) for c in self.columns.values()]
                continue
            try:
                vals = [float(cells[i]) if cells[i] != '' else float('nan') for i in self._cols]
            except (ValueError, IndexError):
                self._problem(f'{self.path}: row {line[:60]!r} is not numbers; dropped')
                continue
            rows.append(vals)
        if not rows:
            return []
        data = np.array(rows, float)
        k_float = data[:, 0] * self.fs
        bad_time = ~np.isfinite(k_float)
        k = np.rint(np.where(bad_time, 0.0, k_float)).astype(np.int64)
        if bad_time.any():
            self._problem(f'{self.path}: {int(bad_time.sum())} row(s) without a time; dropped')
        off_grid = ~bad_time & (np.abs(k_float - k) > 0.01)
        if off_grid.any():
            self._problem(f'{self.path}: {int(off_grid.sum())} row(s) off the {self.fs:g} Hz sample grid by more than '
                          '1 % of a sample; dropped')
        off = bad_time | off_grid
        keep = ~off
        if self.next_index is None and keep.any():
            self.next_index = int(k[keep][0])
        back = keep & (k < self.next_index if self.next_index is not None else False)
        if back.any():
            self._problem(f'{self.path}: {int(back.sum())} row(s) repeat or go back in time; dropped')
        keep &= ~back
        if not keep.any():
            return []
        k, data = k[keep], data[keep]
        if np.any(np.diff(k) <= 0):
            order = np.unique(k, return_index=True)[1]
            k, data = k[order], data[order]
        n = int(k[-1] - self.next_index + 1)
        block = np.full((n, self.n_channels), np.nan)
        for j, ch_index in enumerate(self.columns):
            block[k - self.next_index, ch_index] = data[:, 1 + j]
        first = self.next_index
        self.lost += n - k.size
        self.rows += k.size
        self.next_index = int(k[-1]) + 1
        return [(first, block)]


class ChannelStreams:
    """Per-channel sample streams (one std_msgs topic each) combined into blocks of every channel:
    a block goes out when every channel has samples for it. DDS topics carry no sample index, so
    samples are counted in arrival order per channel (reliable QoS loses none)."""

    def __init__(self, n_channels, channels):
        self.n_channels = int(n_channels)
        self.channels = list(channels)           # column indices that have a topic
        self.parts = {c: [] for c in self.channels}
        self.next_index = 0
        self.received = 0

    def add(self, column, values):
        self.received += 1
        self.parts[column].append(np.atleast_1d(np.asarray(values, float)))

    def pop(self):
        have = {c: sum(p.size for p in self.parts[c]) for c in self.channels}
        n = min(have.values()) if have else 0
        if n == 0:
            return []
        block = np.full((n, self.n_channels), np.nan)
        for c in self.channels:
            data = np.concatenate(self.parts[c])
            block[:, c] = data[:n]
            self.parts[c] = [data[n:]] if data.size > n else []
        first = self.next_index
        self.next_index += n
        return [(first, block)]
