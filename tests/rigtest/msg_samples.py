"""Every rig message type, filled with distinct deterministic values, and a plain-dict view of it.

The values are derived from the field name and position so that two fields never hold the same
value by accident: a decoder that swaps or drops fields fails the comparison.
"""
import importlib
import math
import zlib

MESSAGE_TYPES = ['GustChunk', 'WingStateChunk', 'ModeShapes', 'VibrometerRecord',
                 'ScanPointResult', 'RigStatus', 'PlantProgress', 'ChannelChunk', 'IngestStatus', 'TwinResidual',
                 'FlutterMargin']

_INT_LIMITS = {'uint8': 255, 'octet': 255, 'uint32': 2**32 - 1, 'uint64': 2**64 - 1,
               'int32': 2**31 - 1, 'int64': 2**63 - 1}


def message_class(full_name: str):
    """'delta_wing_msgs/GustChunk' (or 'std_msgs/Header') -> the Python class."""
    pkg, name = full_name.split('/')
    return getattr(importlib.import_module(f'{pkg}.msg'), name)


def _seed(path: str) -> int:
    return zlib.crc32(path.encode()) % 1000 + 1


def _scalar(kind: str, path: str):
    s = _seed(path)
    if kind in ('double', 'float'):
        return s * 0.125 + math.pi  # exactly representable offsets of pi, distinct per field
    if kind == 'boolean':
        return bool(s % 2)
    if kind == 'string':
        return f'{path}-{s}'
    if kind in _INT_LIMITS:
        return s % (_INT_LIMITS[kind] + 1)
    raise ValueError(f'no sample for field type {kind!r} at {path}')


def populated(cls, path=''):
    """An instance of cls with every field set (sequences of 5 elements, nested types recursed)."""
    msg = cls()
    for name, kind in msg.get_fields_and_field_types().items():
        fpath = f'{path}.{name}' if path else name
        if kind.startswith('sequence<'):
            inner = kind[len('sequence<'):-1]
            value = [_scalar(inner, f'{fpath}[{i}]') for i in range(5)]
        elif '/' in kind:
            value = populated(message_class(kind), fpath)
        else:
            value = _scalar(kind, fpath)
        setattr(msg, name, value)
    return msg


def to_dict(msg):
    """Nested dict of plain Python values (lists for sequences) for comparison."""
    out = {}
    for name in msg.get_fields_and_field_types():
        value = getattr(msg, name)
        if hasattr(value, 'get_fields_and_field_types'):
            out[name] = to_dict(value)
        elif isinstance(value, (str, bytes, bool, int, float)):
            out[name] = value
        else:
            out[name] = [v.item() if hasattr(v, 'item') else v for v in value]
    return out


def all_samples():
    """{type name: populated instance} for every rig message type."""
    return {name: populated(message_class(f'delta_wing_msgs/{name}')) for name in MESSAGE_TYPES}
