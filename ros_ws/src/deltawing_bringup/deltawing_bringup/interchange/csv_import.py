"""CSV / ASCII table files (vibrometer software exports, DAQ logs) -> rig records and gust.

Layout, found from the file itself:
- delimiter: semicolon, tab, comma or whitespace (the one that splits the table's rows evenly);
  with semicolons, tabs or whitespace numbers may have decimal commas ('0,0039'), every one of
  them (a decimal point among them is refused);
- vendor lines before the column header (comment lines '#', '%', '//', ';', '!', 'key: value'
  lines, titles) are metadata: a declared rate 'sample rate: 256 Hz' / 'fs = 2.56 kHz' or
  increment 'dt = 0.00390625 s' is taken from them;
- the column header: names with their unit, 'velocity [mm/s]', 't (s)', or a name suffix
  ('time_s', 'v_mm_s', 'x_m', 'probe_deg'); or a units line right under the header ('s, mm/s, V');
- long format (one row per sample; a record, point or point id column groups the rows, time may
  restart per point) or wide format (one velocity column per point, e.g. 'P001 [mm/s]', point
  id = column name; used when no single velocity column is found or several are named).

Units: mapping.resolve (the file's, else the user's; a contradiction or no unit at all is
refused). A channel in volts needs its calibration (--calibration reference=2.0deg/V).

Records: by the record column, else each run of one point (split where its time restarts or
steps by more than 1.5 samples), else (one continuous point) also every record_samples (600).
The sample rate: samplerate.exact_rate (declared, else from the stamps within their rounding,
never estimated). Each sample goes to its own index rint(t * fs) - first of its record, so every
record keeps its own start time; indices no row gives are NaN, and times off the sample grid (or
repeated) are refused, naming the file and record. Rows with a gust value form one uniformly
sampled gust record. Unknown cells (empty, 'nan') are NaN (a velocity NaN is a dropout, kept in
place). Errors name the file, line and column.
"""
from __future__ import annotations

import csv
import re

import numpy as np

from .mapping import ALIASES, RECORD_SAMPLES, UNIT_TABLE, MappingError, parse_unit, resolve
from .rigdata import STATUS_INVALIDATED, STATUS_VALID, Gust, Record
from .samplerate import exact_rate, rounding

COMMENT = ('#', '%', '//', ';', '!')
_KV = re.compile(r'^\s*[A-Za-z][^:=,;\t]*[:=]')
_NUM = r'([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)(?![\d.,]*\d)'
_HZ, _S = r'(k?hz)', r'(s|ms|us|µs)'   # a unit also before the colon: 'Sample Rate [Hz]:', 'dt (ms) ='
_RATE = re.compile(r'(?:sampl\w*[ _-]*(?:rate|freq\w*)|\bfs\b)\s*(?:[\[(]\s*' + _HZ + r'\s*[\])])?\s*[:=]?\s*'
                   + _NUM + r'\s*' + _HZ + r'?\b', re.I)
_DT = re.compile(r'(?:\bdt\b|delta[ _-]*t\b|sampl\w*[ _-]*(?:interval|period|time)|time[ _-]*(?:step|increment|'
                 r'resolution|interval))\s*(?:[\[(]\s*' + _S + r'\s*[\])])?\s*[:=]?\s*' + _NUM + r'\s*' + _S + r'?\b',
                 re.I)
_DEC_COMMA = re.compile(r'^[-+]?\d*,\d+(?:[eE][-+]?\d+)?$')
_DEC_POINT = re.compile(r'^[-+]?\d*\.\d+(?:[eE][-+]?\d+)?$')
_CELL_UNIT = re.compile(r'^(.*?)\s*[\[(]\s*([^\])]*?)\s*[\])]\s*$')


def _number(text):
    try:
        float(text)
        return True
    except ValueError:
        return text.strip().lower() == 'nan'


def _float(text, path, line, col):
    text = (text or '').strip()
    if text == '' or text.lower() == 'nan':
        return np.nan
    try:
        return float(text)
    except ValueError:
        raise MappingError(f'{path}:{line}: column {col!r}: not a number: {text!r}') from None


def _split(line, delim):
    if delim is None:
        return line.split()
    return [c.strip() for c in next(csv.reader([line], delimiter=delim))]


def _read_lines(path):
    try:
        with open(path, 'rb') as f:
            raw = f.read()
    except OSError as exc:
        raise MappingError(f'{path}: cannot read: {exc.strerror}') from None
    for enc in ('utf-8-sig', 'latin-1'):
        try:
            return raw.decode(enc).splitlines()
        except UnicodeDecodeError:
            continue
    raise MappingError(f'{path}: not a text file')


def _layout(path, lines):
    """(metadata texts, header cells, units-line cells or None, [(line number, cells)], delimiter)."""
    body = [(i + 1, s) for i, s in enumerate(lines) if s.strip() and not s.lstrip().startswith(COMMENT)]
    if not body:
        raise MappingError(f'{path}: not a CSV file: no table (only comments or nothing)')
    tail = [s for _, s in body[-20:]]
    delim = None
    for d in (';', '\t', ',', None):   # ';' and tab first: their files may hold decimal commas
        try:
            counts = {len(_split(s, d)) for s in tail}
        except csv.Error as exc:
            raise MappingError(f'{path}: not a CSV file: {exc}') from None
        if len(counts) == 1 and counts.pop() > 1:
            delim = d if d is not None else ' '
            break
    if delim is None and all(len(_split(s, ',')) == 1 for s in tail):
        delim = ','   # one column
    if delim is None:
        raise MappingError(f'{path}: not a CSV file: its last rows do not split into the same columns '
                           f'(comma, tab, semicolon or whitespace)')
    d = None if delim == ' ' else delim
    n = len(_split(tail[-1], d))
    cells = [(ln, s, _split(s, d)) for ln, s in body]
    pairs = [c for _, s, c in cells if len(c) == 2]
    if delim == ',' and n == 2 and all(_DEC_COMMA.match(','.join(c)) for c in pairs) and any(
            len(c) == 1 and not _number(c[0]) and not _KV.match(s) for _, s, c in cells) and len(
            {len(re.match(r'\d+', c[1]).group()) for c in pairs}) == 1:
        # one column of decimal-comma numbers under a one-cell header ('velocity [mm/s]', '0,125'), printed
        # with a fixed number of decimals as exports do: not two columns (integer pairs of varying width are)
        cells = [(ln, s, [s.strip().replace(',', '.')] if len(c) == 2 else c) for ln, s, c in cells]
        lines = [re.sub(r'(\d),(\d)', r'\1.\2', s) for s in lines]
        n = 1
    comma = delim != ',' and any(_DEC_COMMA.match(x) for _, _, c in cells for x in c)
    if comma:   # a European export: decimal commas, all of them (a decimal point too would be ambiguous)
        for ln, s, c in cells:
            bad = [x for x in c if _DEC_POINT.match(x)]
            if bad:
                raise MappingError(f'{path}:{ln}: {bad[0]!r} has a decimal point where the file\'s numbers have '
                                   f'decimal commas; a file must use one or the other')
        cells = [(ln, s, [x.replace(',', '.') if _DEC_COMMA.match(x) else x for x in c]) for ln, s, c in cells]
        lines = [re.sub(r'(\d),(\d)', r'\1.\2', s) for s in lines]

    def is_data(c):
        return len(c) == n and any(_number(x) for x in c if x)

    def is_units(c):
        vals = [x for x in c if x]
        return len(c) == n and vals and all(parse_unit(x) for x in vals)

    head = None
    for j, (ln, s, c) in enumerate(cells):
        if len(c) != n or _KV.match(s) or any(_number(x) for x in c if x):
            continue
        nxt = cells[j + 1][2] if j + 1 < len(cells) else None
        if nxt is not None and is_data(nxt):
            head = (j, None)
            break
        if nxt is not None and is_units(nxt) and j + 2 < len(cells) and is_data(cells[j + 2][2]):
            head = (j, nxt)
            break
    if head is None:
        raise MappingError(f'{path}: not a CSV file: no column header line followed by data rows '
                           f'({n} columns)')
    j, units = head
    meta = [s.lstrip().lstrip('#%/;!').strip() for s in lines[:cells[j][0] - 1] if s.strip()]
    rows = []
    for ln, s, c in cells[j + (2 if units else 1):]:
        if len(c) != n:
            raise MappingError(f'{path}:{ln}: {len(c)} cells where the header has {n}')
        rows.append((ln, c))
    return meta, cells[j][2], units, rows, delim


def _declared_unit(path, s, mt):
    """The unit of a declaration: after the number or in brackets before the colon (both: must agree)."""
    units = {u.lower() for u in (mt.group(1), mt.group(3)) if u}
    if len(units) > 1:
        raise MappingError(f'{path}: file header {s.strip()!r}: the declaration gives two units, '
                           f'{" and ".join(sorted(units))}')
    return units.pop() if units else None


def _declared_rate(path, meta):
    """(Hz, source, loose interval or None) of the metadata lines, or None."""
    for s in meta:
        mt = _RATE.search(s)
        if mt:
            unit = _declared_unit(path, s, mt)
            fs = float(mt.group(2)) * (1e3 if unit == 'khz' else 1.0)
            if fs > 0:
                return fs, f'file header {s.strip()!r}', None
        mt = _DT.search(s)
        if mt:
            unit = {'s': 1.0, 'ms': 1e-3, 'us': 1e-6, 'µs': 1e-6}[_declared_unit(path, s, mt) or 's']
            dt, h = float(mt.group(2)) * unit, rounding(mt.group(2)) * unit
            if dt > 0:
                return 1.0 / dt, f'file header {s.strip()!r}', (1.0 / (dt + h), 1.0 / (dt - h) if dt > h else np.inf)
    return None


class _Columns:
    """The header: base names, the units each cell (or the units line / a suffix) states."""

    def __init__(self, path, header, units_line):
        self.path, self.header = path, header
        self.base, self.units = [], []
        for i, cell in enumerate(header):
            found = []
            mt = _CELL_UNIT.match(cell)
            base = cell
            if mt and mt.group(2):
                base = mt.group(1).strip()
                found.append((parse_unit(mt.group(2)) or ('?', mt.group(2)), f'header {cell!r}'))
            elif '_' in cell:   # a name suffix: 't_ms', 'v_mm_s' -> base 't', 'v' (found as 'time', 'velocity' are)
                parts = cell.split('_')
                u = parse_unit('/'.join(parts[-2:])) if len(parts) >= 3 else None
                base = '_'.join(parts[:-2]) if u else cell
                if not u and parse_unit(parts[-1]):
                    u, base = parse_unit(parts[-1]), '_'.join(parts[:-1])
                if u:
                    found.append((u, f'header {cell!r}'))
            if units_line is not None and units_line[i]:
                found.append((parse_unit(units_line[i]), f'units line {units_line[i]!r}'))
            self.base.append(base)
            self.units.append(found)

    def index(self, name):
        name = str(name).strip().lower()
        for i, (b, c) in enumerate(zip(self.base, self.header)):
            if name in (b.lower(), c.lower()):
                return i
        return None

    def found(self, i, key, what):
        out = []
        for unit, where in self.units[i]:
            if isinstance(unit, tuple):
                raise MappingError(f'{self.path}: {what}: unit {unit[1]!r} of column {self.header[i]!r} unknown')
            out.append((unit, where))
        return out

    def velocity_like(self, taken):
        return [i for i in range(len(self.header)) if i not in taken and self.units[i] and
                not isinstance(self.units[i][0][0], tuple) and UNIT_TABLE[self.units[i][0][0]][0] == 'velocity']


def _find(path, cols, m, key):
    """Header index (or list of indices for a wide velocity list) of a quantity, or None."""
    name = m['columns'][key]
    user = ('columns', key) in m['given']
    names = name if isinstance(name, list) else [name]
    if isinstance(name, list):
        idx = [cols.index(nm) for nm in names]
        missing = [nm for nm, i in zip(names, idx) if i is None]
        if missing:
            raise MappingError(f'{path}: column(s) {", ".join(map(repr, missing))} ({m["given"][("columns", key)]}) '
                               f'not in the header (columns: {", ".join(cols.header)})')
        m.setdefault('found_columns', set()).add(key)
        return idx
    i = cols.index(name)
    if i is None and not user:
        for alias in ALIASES.get(key, ()):
            i = cols.index(alias)
            if i is not None:
                break
    if i is not None and user:   # import_cli refuses a named column that no input file has
        m.setdefault('found_columns', set()).add(key)
    return i


def read_csv(path, m, notes=None):
    """(records, gust or None) of one CSV file; provenance lines (units, rate) appended to notes."""
    notes = [] if notes is None else notes
    meta, header, units_line, rows, _ = _layout(path, _read_lines(path))
    cols = _Columns(path, header, units_line)
    have = {}
    for key in m['columns']:
        i = _find(path, cols, m, key)
        if i is not None:
            have[key] = i
    wide = isinstance(have.get('velocity'), list)
    if 'velocity' not in have:
        taken = {i for k, i in have.items() if not isinstance(i, list)}
        vc = cols.velocity_like(taken)
        if vc:
            have['velocity'], wide = vc, True
    if 'velocity' not in have and 'gust' not in have:
        raise MappingError(f'{path}: no velocity column ({m["columns"]["velocity"]!r}, a velocity unit in the header) '
                           f'nor gust column {m["columns"]["gust"]!r} (columns: {", ".join(header) or "none"}); '
                           f'map them with --column velocity=NAME or a mapping YAML')
    decl = None
    if m['sample_rate_hz']:
        decl = (float(m['sample_rate_hz']), '--sample-rate / mapping sample_rate_hz', None)
    else:
        decl = _declared_rate(path, meta)
    if 'time' not in have and decl is None:
        raise MappingError(f'{path}: no time column ({m["columns"]["time"]!r}) and no sample rate declared '
                           f'(a "sample rate: N Hz" / "dt = X s" header line, or --sample-rate)')
    lines = [ln for ln, _ in rows]

    def column(i, factor=1.0):
        return np.array([_float(c[i], path, ln, header[i]) for ln, c in rows]) * factor

    def factor(key, i, what):
        return resolve(m, key, cols.found(i, key, what), path, what, notes)

    n = len(rows)
    if 'time' in have:
        i = have['time']
        ft = factor('time', i, f'column {header[i]!r}')
        t = column(i, ft)
        half = np.array([rounding(c[i]) for _, c in rows]) * ft
    else:
        t, half = None, np.zeros(n)
    records, gust = [], None
    if 'velocity' in have:
        vcols = have['velocity'] if wide else [have['velocity']]
        ref = (column(have['reference'], factor('reference', have['reference'], f'column {header[have["reference"]]!r}'))
               if 'reference' in have else np.full(n, np.nan))
        chans = [(header[i] if not wide else cols.base[i], column(i, factor('velocity', i, f'column {header[i]!r}')))
                 for i in vcols]
        records = _records(path, m, have, rows, lines, t, half, chans, ref, wide, cols, decl, notes, factor)
    if 'gust' in have:
        g = column(have['gust'], factor('gust', have['gust'], f'column {header[have["gust"]]!r}'))
        sel = np.isfinite(g)
        tg = t[sel] if t is not None else np.flatnonzero(sel) / decl[0]
        fs = exact_rate(path, 'gust', [(tg, half[sel])] if t is not None else (), decl and decl[:2],
                        decl and decl[2], notes)
        k = np.rint(tg * fs).astype(np.int64)
        if np.any(np.diff(k) != 1):
            raise MappingError(f'{path}: the gust column must be uniformly sampled without gaps '
                               f'(sample rate {fs:g} Hz)')
        gust = Gust(fs, int(k[0]), g[sel], None,
                    float(m['airspeed_mps']) if m['airspeed_mps'] is not None else float('nan'))
    return records, gust


def _grid(path, what, t, fs, half=0.0):
    """Index of each (sorted) time from the first at fs; refuses times off the grid (by more than
    0.1 sample beyond the stamps' rounding `half`) or repeated."""
    if not np.all(np.isfinite(t)):
        raise MappingError(f'{path}: {what}: a time cell is empty or not a number')
    u = (t - t[0]) * fs
    k = np.rint(u).astype(np.int64)
    tol = np.minimum(0.45, 0.1 + 2 * np.asarray(half) * fs)
    if np.any(np.abs(u - k) > tol) or np.any(np.diff(k) < 1):
        raise MappingError(f'{path}: {what}: times are not evenly spaced at {fs:g} Hz '
                           f'(each sample must fall on one sample grid, without repeats)')
    return k


def _records(path, m, have, rows, lines, t, half, chans, ref, wide, cols, decl, notes, factor):
    def cell(i, key):
        return rows[i][1][have[key]].strip() if key in have and not isinstance(have[key], list) else ''

    n = len(rows)
    pkey = 'point' if 'point' in have else ('point_index' if 'point_index' in have else None)
    stream = 'record' not in have and pkey is None
    rs = m['record_samples'] or (RECORD_SAMPLES if stream and not wide else None)
    plan = []   # (channel index, [row indices]) of each record, in record order
    seqs = None
    for c, (name, v) in enumerate(chans):
        sel = [i for i in range(n) if wide or cell(i, 'velocity') != '' or cell(i, 'record') != '' or
               'gust' not in have or cell(i, 'gust') == '']
        if 'record' in have and not wide:
            by_key = {}
            for i in sel:
                by_key.setdefault(cell(i, 'record'), []).append(i)
            plan += [(c, g) for g in by_key.values()]
            try:   # integer record numbers are the record sequence numbers
                seqs = [int(k) for k in by_key]
            except ValueError:
                seqs = None
            continue
        if t is not None:
            d = np.diff(t[sel]) if len(sel) > 1 else np.array([])
            pos = d[np.isfinite(d) & (d > 0)]
            step = float(np.median(pos)) if pos.size else np.inf
        else:
            step = 1.0 / decl[0]
        cur = []
        for i in sel:
            if cur and (cell(i, pkey) != cell(cur[-1], pkey) if pkey else False):
                plan.append((c, cur))
                cur = []
            elif cur and t is not None and (t[i] < t[cur[-1]] or t[i] - t[cur[-1]] > 1.5 * step):
                plan.append((c, cur))
                cur = []
            elif cur and rs and len(cur) >= int(rs):
                plan.append((c, cur))
                cur = []
            cur.append(i)
        if cur:
            plan.append((c, cur))
    # times: the file's, else the row position at the declared rate (restarting per record when
    # records are points or numbered, continuous for one stream)
    if t is None:
        tt = np.zeros(n)
        for c, g in plan:
            tt[g] = (np.arange(len(g)) if not stream else np.asarray(g)) / decl[0]
    else:
        tt = t
    plan = [(c, sorted(g, key=lambda i: tt[i])) for c, g in plan]
    names = [f'record {seqs[r] if seqs else r}' for r in range(len(plan))]
    fs = exact_rate(path, 'velocity records', [(tt[g], half[g], nm) for (_, g), nm in zip(plan, names)]
                    if t is not None else (),
                    decl and decl[:2], decl and decl[2], notes)
    L = None
    if 'x' in have or 'y' in have:
        i = have['x'] if 'x' in have else have['y']
        L = factor('length', i, f'column {cols.header[i]!r}')
    point_ids, out, placed = {}, [], set()
    for r, (c, g) in enumerate(plan):
        g = np.asarray(g)
        name, v = chans[c]
        first = g[0]
        pid = name if wide else (cell(first, 'point') if 'point' in have else str(m['point']['id']))
        if 'point_index' in have:
            pidx = int(_float(cell(first, 'point_index'), path, lines[first], cols.header[have['point_index']]))
        else:
            pidx = point_ids.setdefault(pid, len(point_ids))
        xy = m['points'].get(pid)
        x = (_float(cell(first, 'x'), path, lines[first], cols.header[have['x']]) * L if 'x' in have
             else float(xy[0]) if xy is not None else float(m['point']['x_m']))
        y = (_float(cell(first, 'y'), path, lines[first], cols.header[have['y']]) * L if 'y' in have
             else float(xy[1]) if xy is not None else float(m['point']['y_m']))
        given = m.get('given', {})
        if 'x' not in have and 'y' not in have and xy is None and ('point', 'x_m') not in given \
                and ('point', 'y_m') not in given and pid not in placed:   # said once per point: where its records go, and how to say otherwise
            placed.add(pid)
            notes.append(f'point {pid}: no x/y column and no mapping point: placed at x = {x:.5g} m, y = {y:.5g} m '
                         f'(the default measurement point near the tip, physics brief s.2; give the mapping '
                         f'point: or points:)')
        seq = seqs[r] if seqs else r
        k = _grid(path, f'record {seq}', tt[g], fs, half[g] if t is not None else 0.0)
        vel, refv = np.full(k[-1] + 1, np.nan), np.full(k[-1] + 1, np.nan)
        vel[k], refv[k] = v[g], ref[g]
        status = STATUS_INVALIDATED if not np.isfinite(vel).any() else STATUS_VALID
        out.append(Record(seq, pidx, pid, x, y, 0.0, tuple(float(d) for d in m['direction']), fs,
                          int(np.rint(tt[g[0]] * fs)), vel, refv, status, 'no valid sample' if status else ''))
    return out
