"""Colour maps for the dashboard: matplotlib's, sampled once into 256-entry RGB tables."""
import numpy as np


def lut(name: str) -> np.ndarray:
    """(256, 3) uint8 table of a matplotlib colour map."""
    from matplotlib import colormaps
    return (colormaps[name](np.linspace(0.0, 1.0, 256))[:, :3] * 255).round().astype(np.uint8)


def map_values(values, lo: float, hi: float, table: np.ndarray) -> np.ndarray:
    """Values -> colours, clipped to [lo, hi]; NaN maps to grey."""
    v = np.asarray(values, dtype=np.float64)
    span = hi - lo if hi > lo else 1.0
    idx = np.clip(((v - lo) / span * 255).round(), 0, 255)
    out = table[np.nan_to_num(idx, nan=0).astype(np.int64)]
    out[~np.isfinite(v)] = 128
    return out


#: Measured versus model overlays, and the two modes of the flutter-margin monitor (RGB).
MEASURED = (31, 119, 180)    # matplotlib tab:blue
MODEL = (255, 127, 14)       # tab:orange
BOUND = (150, 150, 150)      # a configured limit
WARNING = (214, 39, 40)      # tab:red
MODES = ((44, 160, 44), (148, 103, 189))   # tab:green, tab:purple (lower-frequency mode first)
AXES = (170, 170, 170)       # plot frame and ticks
