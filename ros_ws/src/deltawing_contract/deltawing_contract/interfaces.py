"""Message classes by type name, for tools that handle topics they do not know in advance."""
import importlib


def message_class(msgtype: str):
    """The Python class of 'pkg/msg/Name' (or 'pkg/srv/Name'); ImportError/AttributeError/ValueError if none."""
    parts = msgtype.split('/')
    if len(parts) != 3:
        raise ValueError(f'not a ROS 2 type name (pkg/msg/Name): {msgtype!r}')
    pkg, kind, name = parts
    return getattr(importlib.import_module(f'{pkg}.{kind}'), name)
