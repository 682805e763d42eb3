"""Seconds <-> builtin_interfaces/Time, in one place (every node and tool used its own copy).

``seconds`` takes anything with ``sec`` and ``nanosec`` (a message, or rosbags' decoded one), so it
needs no ROS; ``stamp`` builds a builtin_interfaces/Time, imported when first called.
"""
NS_PER_S = 1_000_000_000


def seconds(stamp) -> float:
    """A header stamp (sec, nanosec) in seconds."""
    return stamp.sec + stamp.nanosec * 1e-9


def nanoseconds(stamp) -> int:
    return int(stamp.sec) * NS_PER_S + int(stamp.nanosec)


def split_ns(ns: int):
    """(sec, nanosec) of an integer time in ns, nanosec in [0, 1e9)."""
    return divmod(int(ns), NS_PER_S)


def split(t_s: float):
    """(sec, nanosec) of a time in seconds, rounded to the nearest ns, with carry into sec."""
    return split_ns(int(round(t_s * 1e9)))


def stamp(t_s: float):
    """builtin_interfaces/Time of t_s seconds (nearest ns)."""
    from builtin_interfaces.msg import Time
    sec, nanosec = split(t_s)
    return Time(sec=sec, nanosec=nanosec)


def stamp_ns(ns: int):
    from builtin_interfaces.msg import Time
    sec, nanosec = split_ns(ns)
    return Time(sec=sec, nanosec=nanosec)


def float_array(values) -> list:
    """A float64[] message field: the values as floats, [NaN] when there are none.

    Never empty: Fast-CDR 2.x (the wheels' DDS) pads an empty float64[] to 8 bytes, the CDR spec and
    rosbags do not, so a message with an empty float64[] before another field is unreadable by other
    tools (README, Interfaces). Readers treat a single NaN as "none"."""
    out = [float(v) for v in values]
    return out if out else [float('nan')]
