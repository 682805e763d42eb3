"""`./rig compare BAG_A BAG_B --out DIR`: two runs side by side (report.md, PNGs, metrics.json).

Both bags go through run_analysis (the library of `rig report`): gust PSD, response PSD averaged
over the sweep periods found from each gust record, rms w/h versus the instantaneous gust
frequency, vibrometer rms, record-averaged vibrometer PSD and vibration shape. Compared: peak
frequencies and their difference against the PSD's frequency resolution (a shift smaller than one
line cannot be told from none), rms ratios B/A, the largest PSD difference relative to the PSD's
peak, the shapes point by point, and coherence: of each run's response with its gust, and, when
both runs had the same gust, of the two responses. Missing topics, sequence gaps and damaged files
are named in the report and metrics, never a failure; damage (bag.reader.bag_damage: torn or
damaged files, metadata.yaml problems, missing split files, holes recorded by `bag repair`) goes
into metrics.json as "damage": {"a": [...], "b": [...]}, one line per problem, and the command
prints one `warning:` line for each.

Modules: metrics (the numbers, no plotting), figures (the PNGs), report (report.md text), cli
(add_arguments/run of the command). compare() below ties them together.
"""
from __future__ import annotations

import json
import os

from ..bag.reader import bag_damage
from ..run_analysis import analyse_run, read_run
from . import figures, report
from .metrics import COHERENCE_BAND_HZ, SAME_GUST_RTOL, compare_runs, identical, jsonable

__all__ = ['COHERENCE_BAND_HZ', 'SAME_GUST_RTOL', 'compare', 'compare_runs', 'identical', 'jsonable']


def compare(bag_a, bag_b, out_dir, labels=('A', 'B')) -> dict:
    """Read, analyse and compare two bags; write report.md, PNGs, metrics.json into out_dir."""
    A, B = analyse_run(read_run(bag_a)), analyse_run(read_run(bag_b))
    metrics, curves = compare_runs(A, B)
    metrics['damage'] = {'a': bag_damage(bag_a), 'b': bag_damage(bag_b)}
    os.makedirs(out_dir, exist_ok=True)
    files = figures.write_figures(A, B, curves, out_dir, labels)
    metrics['figures'] = [f for f, _ in files]
    metrics = jsonable(metrics)
    with open(os.path.join(out_dir, 'metrics.json'), 'w') as f:
        json.dump(metrics, f, indent=2)
    with open(os.path.join(out_dir, 'report.md'), 'w') as f:
        f.write(report.markdown(metrics, files, labels))
    return metrics
