"""UFF (Universal File Format) vibrometer files via pyuff: import, and export of rig records.

Export (what modal-analysis tools read): dataset 164 (units: SI), dataset 2411 (the scan points:
node = scan point index + 1, coordinates in m), and per record one dataset 58 time response
(func_type 1): response node = the scan point, direction = the beam's axis (+/-X, Y, Z), ordinate
velocity (spec data type 11) in m/s, abscissa time from the record's first sample at 1/fs, load
case = the record sequence, id2 = 'point <id>', id3 = the exact sample rate, id4 = the exact
direction vector, id5 = 'status <code> <reason>' (the record's status and status_reason;
the reason cut to fit the 80-character ID line, line breaks as spaces). The reference
channel (gust probe) of a record is a second dataset 58 on the same node and load case with the
response entity 'REFERENCE'; the gust record, when the bag has one, a dataset 58 named 'GUST'.
Written in pyuff's binary 58 form with doubles, so the numbers round-trip exactly.

Import: geometry from 2411 or 15; every dataset 58 time response whose ordinate is a velocity
(type 11) becomes a record; entities named by the mapping's uff.reference_name / uff.gust_name
become the reference channel / the gust record. A record's status comes from id5 'status N reason'
when present, else it is invalidated when no sample is finite and valid otherwise.
"""
from __future__ import annotations

import os
import re

import numpy as np

from .mapping import UNIT_TABLE, MappingError, parse_unit, resolve
from .rigdata import STATUS_INVALIDATED, STATUS_VALID, Record

VELOCITY = 11            # UFF specific data type: velocity
TIME = 17                # UFF specific data type: time
UNKNOWN = 0


def _dir_code(d):
    d = np.asarray(d, float)
    k = int(np.argmax(np.abs(d)))
    return int(np.sign(d[k]) or 1) * (k + 1)


def _dir_vector(code):
    v = [0.0, 0.0, 0.0]
    if code and abs(int(code)) <= 3:
        v[abs(int(code)) - 1] = float(np.sign(code))
    else:
        v[2] = 1.0
    return tuple(v)


def _rate(s, time_factor=1.0, path='', notes=None):
    """The exact rate our export keeps in id3 when it agrees with abscissa_inc, else 1 / abscissa_inc
    snapped to the one whole rate within the increment's printed precision (E13.5: 6 digits,
    +-5e-6), else 1 / abscissa_inc as declared."""
    inc = float(s['abscissa_inc']) * time_factor
    if not inc > 0:
        raise MappingError(f'{path}: dataset 58 with abscissa increment {s["abscissa_inc"]!r}: no sample rate')
    fs = 1.0 / inc
    words = str(s.get('id3', '')).split()
    how = None
    if len(words) == 2 and words[0] == 'sample_rate_hz':
        try:
            exact = float(words[1])
        except ValueError:
            exact = None
        if exact is not None and abs(exact - fs) <= 1e-5 * fs:
            fs, how = exact, f'sample rate {exact!r} Hz (58 id3, agrees with the abscissa increment)'
    if how is None:
        lo, hi = fs * (1 - 5e-6), fs * (1 + 5e-6)
        ints = range(int(np.ceil(lo)), int(np.floor(hi)) + 1)
        if len(ints) == 1:
            fs, how = float(ints[0]), f'sample rate {ints[0]} Hz (58 abscissa increment {inc:.6g} s, 6 digits)'
        else:
            how = f'sample rate {fs!r} Hz (58 abscissa increment {inc:.6g} s as declared)'
    if notes is not None and how not in notes:
        notes.append(how)
    return fs


def _status_id(status, reason):
    """id5 text 'status N reason' within the 80 characters of a UFF ID line."""
    return f'status {int(status)} {" ".join(str(reason).split())}'.rstrip()[:80]


def _status(s, v):
    """(status, reason) from id5 'status N reason', else from the samples (none finite: invalidated)."""
    words = str(s.get('id5', '')).strip().split(maxsplit=2)
    if len(words) >= 2 and words[0] == 'status' and words[1].isdigit():
        return int(words[1]), words[2] if len(words) == 3 else ''
    status = STATUS_INVALIDATED if not np.isfinite(v).any() else STATUS_VALID
    return status, 'no valid sample' if status else ''


def _ds58(*, node, direction, ordinate_type, label, data, t0, dt, seq, name, id2, id4, ref_node=0, ref_dir=0, id5=''):
    from pyuff.datasets.dataset_58 import prepare_58
    return prepare_58(
        binary=1, func_type=1, ver_num=0, load_case_id=int(seq),
        id1='deltawing-rig vibrometer export', id2=id2, id3=f'sample_rate_hz {1.0 / dt!r}', id4=id4, id5=id5,
        rsp_ent_name=name, rsp_node=int(node), rsp_dir=int(direction),
        ref_ent_name='NONE', ref_node=int(ref_node), ref_dir=int(ref_dir),
        ord_data_type=4, num_pts=int(len(data)), abscissa_spacing=1, abscissa_min=float(t0), abscissa_inc=float(dt),
        z_axis_value=0.0, abscissa_spec_data_type=TIME, abscissa_len_unit_exp=0, abscissa_force_unit_exp=0,
        abscissa_temp_unit_exp=0, abscissa_axis_units_lab='s',
        ordinate_spec_data_type=ordinate_type, ordinate_len_unit_exp=1 if ordinate_type == VELOCITY else 0,
        ordinate_force_unit_exp=0, ordinate_temp_unit_exp=0, ordinate_axis_units_lab=label,
        orddenom_spec_data_type=0, orddenom_len_unit_exp=0, orddenom_force_unit_exp=0, orddenom_temp_unit_exp=0,
        orddenom_axis_units_lab='', z_axis_spec_data_type=0, z_axis_len_unit_exp=0, z_axis_force_unit_exp=0,
        z_axis_temp_unit_exp=0, z_axis_axis_units_lab='', data=np.asarray(data, float),
        x=float(t0) + np.arange(len(data)) * float(dt), return_full_dict=True)


def export_uff(records, gust, path):
    """Write records (and the gust) as datasets 164, 2411 and 58; returns the number of datasets."""
    import pyuff
    from pyuff.datasets.dataset_164 import prepare_164
    from pyuff.datasets.dataset_2411 import prepare_2411
    if not records:
        raise MappingError('no vibrometer records to export (the bag has no /vibrometer/records)')
    if os.path.exists(path):
        raise FileExistsError(f'{path} exists already; not overwriting')
    points = {}
    for r in records:
        points.setdefault(r.scan_point_index, (r.x_m, r.y_m, r.z_m))
    nodes = sorted(points)
    sets = [prepare_164(units_code=1, units_description='SI', temp_mode=2, length=1.0, force=1.0, temp=1.0,
                        temp_offset=273.15, return_full_dict=True),
            prepare_2411(node_nums=np.array([n + 1 for n in nodes]), def_cs=np.ones(len(nodes), int),
                         disp_cs=np.ones(len(nodes), int), color=np.ones(len(nodes), int),
                         x=np.array([points[n][0] for n in nodes]), y=np.array([points[n][1] for n in nodes]),
                         z=np.array([points[n][2] for n in nodes]), return_full_dict=True)]
    for r in records:
        dt = 1.0 / r.sample_rate_hz
        d = _dir_code(r.direction)
        id4 = 'direction ' + ' '.join(repr(float(c)) for c in r.direction)
        sets.append(_ds58(node=r.scan_point_index + 1, direction=d, ordinate_type=VELOCITY, label='m/s',
                          data=r.velocity_mps, t0=r.t_first_s, dt=dt, seq=r.sequence, name='VIBROMETER',
                          id2=f'point {r.scan_point_id}', id4=id4, id5=_status_id(r.status, r.status_reason)))
        if np.isfinite(r.reference_angle_rad).any():
            sets.append(_ds58(node=r.scan_point_index + 1, direction=0, ordinate_type=UNKNOWN, label='rad',
                              data=r.reference_angle_rad, t0=r.t_first_s, dt=dt, seq=r.sequence, name='REFERENCE',
                              id2=f'point {r.scan_point_id}', id4=id4))
    if gust is not None:
        sets.append(_ds58(node=0, direction=0, ordinate_type=UNKNOWN, label='rad', data=gust.angle_rad,
                          t0=gust.first_sample_index / gust.sample_rate_hz, dt=1.0 / gust.sample_rate_hz, seq=0,
                          name='GUST', id2=f'airspeed {gust.airspeed_mps!r} station {gust.reference_station_x_m!r}',
                          id4=''))
    uff = pyuff.UFF(path)
    uff.write_sets(sets, mode='overwrite')
    return len(sets)


#: dataset 164 units codes -> length unit (every system's time unit is the second)
UNITS_CODES = {1: ('m', 'SI'), 2: ('ft', 'BG'), 3: ('m', 'MG'), 4: ('ft', 'BA'), 5: ('mm', 'MM'), 6: ('cm', 'CM'),
               7: ('in', 'IN'), 8: ('mm', 'GM')}


def _text(s, key):
    text = str(s.get(key, '') or '').strip()
    return '' if text.upper() == 'NONE' else text


_AXIS_UNIT = re.compile(r'[\[(]\s*([^\])]*?)\s*[\])]\s*$')


def _stated(path, s, axis, what):
    """(unit, where) of every place a 58 states an axis's unit: its units label ('mm/s') and its
    axis label ('Velocity (mm/s)', 'Time [ms]', or a bare unit); a stated unit unknown is refused."""
    out = []
    lab = _text(s, f'{axis}_axis_units_lab')
    if lab:
        out.append((parse_unit(lab), f'58 {axis} units label {lab!r}', lab))
    name = _text(s, f'{axis}_axis_lab')
    mt = _AXIS_UNIT.search(name)
    if mt or parse_unit(name):
        unit = mt.group(1) if mt else name
        out.append((parse_unit(unit), f'58 {axis} axis label {name!r}', unit))
    for u, where, text in out:
        if u is None:
            raise MappingError(f'{path}: {what}: {where}: {text!r} is no unit this import knows')
    return [(u, where) for u, where, _ in out]


def _length_164(path, s):
    """(unit, where) pairs dataset 164 says for length: the units code's and its factor's.

    164's factors convert file units to SI by division (mm: 1000); the inverse (mm: 0.001) is read
    too, as writers differ. A user-defined system (code 9) is its factor alone."""
    code, f = int(s.get('units_code', 0) or 0), float(s.get('length', 0) or 0)
    where = f'dataset 164 units code {code}'
    by_factor = None
    if f > 0:
        for u, (kind, si) in UNIT_TABLE.items():
            if kind == 'length' and (abs(f * si - 1) < 1e-6 or abs(f - si) < 1e-9 * max(si, 1)):
                by_factor = u
                break
    out = []
    if code in UNITS_CODES:
        out.append((UNITS_CODES[code][0], f'{where} ({UNITS_CODES[code][1]})'))
        if by_factor is not None and by_factor != UNITS_CODES[code][0] and abs(f - 1) > 1e-12:
            out.append((by_factor, f'dataset 164 length factor {f:g}'))
    elif code == 9 and by_factor is not None:
        out.append((by_factor, f'dataset 164 user-defined, length factor {f:g}'))
    elif code == 9:
        raise MappingError(f'{path}: dataset 164 is user-defined with length factor {f:g}, which is no length unit '
                           f'this import knows (m, mm, cm, in, ft)')
    return out


def read_uff(path, m, notes=None):
    """(records, gust or None) of a UFF file: geometry from 2411 or 15, time responses from 58.

    Units from the file: dataset 164 for lengths (geometry; a velocity is also length/s), each
    dataset 58's ordinate and abscissa units labels and axis labels ('Velocity (mm/s)'), all of
    which must agree (else refused naming both); a unit the file does not give
    comes from the mapping (--unit) and one that contradicts the file is refused (mapping.resolve).
    Provenance lines (units, rates) are appended to notes."""
    import pyuff
    from .rigdata import Gust
    notes = [] if notes is None else notes
    if not os.path.isfile(path):
        raise MappingError(f'{path}: no such file')
    try:
        uff = pyuff.UFF(path)
        types = list(uff.get_set_types())
        sets = uff.read_sets() if types else []
    except Exception as exc:  # noqa: BLE001 (pyuff raises bare Exceptions on malformed files)
        raise MappingError(f'{path}: not a readable UFF file: {type(exc).__name__}: {exc}') from None
    if isinstance(sets, dict):
        sets = [sets]
    units164 = [s for s in sets if s.get('type') == 164]
    length_found = []
    for s in units164:
        length_found += _length_164(path, s)
    geometry = {}
    geo_sets = [s for s in sets if s.get('type') in (2411, 15)]
    if geo_sets:
        L = resolve(m, 'length', length_found, path, 'geometry (dataset 2411/15)', notes)
        for s in geo_sets:
            for n, x, y, z in zip(s['node_nums'], s['x'], s['y'], s['z']):
                geometry[int(n)] = (float(x) * L, float(y) * L, float(z) * L)
    vel, ref, gust = [], {}, None
    uname = m['uff']
    for s in sets:
        if s.get('type') != 58 or int(s.get('func_type', 0)) != 1:
            continue
        name = str(s.get('rsp_ent_name', '')).strip()
        kinds = {UNIT_TABLE[u][0] for u, _ in _stated(path, s, 'ordinate', f'dataset 58 {name!r}')}
        if name == uname['gust_name']:
            gust = s
        elif name == uname['reference_name']:
            ref[(int(s['rsp_node']), int(s['load_case_id']))] = s
        elif int(s.get('ordinate_spec_data_type', 0)) == VELOCITY or (
                int(s.get('ordinate_spec_data_type', 0)) in (0, 1) and 'velocity' in kinds):
            vel.append(s)
    if not vel and gust is None:
        raise MappingError(f'{path}: no dataset 58 time response with a velocity ordinate (type {VELOCITY}) '
                           f'or named {uname["gust_name"]!r}; dataset types in the file: {sorted(set(types)) or "none"}')

    def ordinate(s, key, what):
        found = _stated(path, s, 'ordinate', what)
        if key == 'velocity':
            for u, where in length_found:   # a velocity is in the file's length unit per second
                found.append((f'{u}/s', f'{where}, per second'))
        return resolve(m, key, found, path, what, notes)

    def abscissa(s, what):
        found = _stated(path, s, 'abscissa', what) or [('s', '58 abscissa: UFF time is in s')]
        for u, where in found:
            if UNIT_TABLE[u][0] != 'time':
                raise MappingError(f'{path}: {what}: {where} is not a time unit')
        return resolve(m, 'time', found, path, what, notes)

    cases = [int(s.get('load_case_id', 0)) for s in vel]
    use_case = len(set(cases)) == len(cases)
    records = []
    for k, s in enumerate(vel):
        what = f'dataset 58 #{k} (node {int(s["rsp_node"])})'
        node = int(s['rsp_node'])
        if node not in geometry:
            raise MappingError(f'{path}: dataset 58 #{k} is at node {node}, which no 2411/15 geometry defines')
        x, y, z = geometry[node]
        ft = abscissa(s, what)
        fs = _rate(s, ft, path, notes)
        id2, id4 = str(s.get('id2', '')).strip(), str(s.get('id4', '')).strip()
        pid = id2[len('point '):] if id2.startswith('point ') else f'N{node}'
        try:
            direction = tuple(float(c) for c in id4.split()[1:4]) if id4.startswith('direction ') else None
        except ValueError:
            direction = None
        direction = direction or _dir_vector(int(s.get('rsp_dir', 3)))
        v = np.asarray(s['data'], float).real * ordinate(s, 'velocity', what)
        r = ref.get((node, int(s.get('load_case_id', 0))))
        refv = (np.asarray(r['data'], float).real * ordinate(r, 'reference', f'{what} REFERENCE')
                if r is not None and len(r['data']) == v.size else None)
        status, reason = _status(s, v)
        records.append(Record(cases[k] if use_case else k, node - 1, pid, x, y, z, direction, fs,
                              int(np.rint(float(s['abscissa_min']) * ft * fs)), v, refv, status, reason))
    records.sort(key=lambda r: r.sequence)
    g = None
    if gust is not None:
        ft = abscissa(gust, 'GUST')
        fs = _rate(gust, ft, path, notes)
        words = str(gust.get('id2', '')).split()
        extra = dict(zip(words[::2], words[1::2]))
        try:
            U = float(extra.get('airspeed', 'nan'))
            station = float(extra.get('station', '0'))
        except ValueError:
            U, station = float('nan'), 0.0
        if m['airspeed_mps'] is not None:
            U = float(m['airspeed_mps'])
        g = Gust(fs, int(np.rint(float(gust['abscissa_min']) * ft * fs)),
                 np.asarray(gust['data'], float).real * ordinate(gust, 'gust', 'GUST'), None, U, station)
    return records, g
