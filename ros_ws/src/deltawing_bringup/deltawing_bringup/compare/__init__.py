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

Modal-test view (frf.py): per point H1, H2 and coherence (reference -> velocity), peaks with
damping by half-power bandwidth and by circle fit, operating deflection shapes with phase at
chosen frequencies, both runs' resolutions, points matched by scan_point_id then by position
within a tolerance, unmatched points named. Nothing comparable (no common data, no matched
point): metrics['comparable'] is empty, identical is False, and `rig compare` exits 3.

Modules: metrics (the numbers, no plotting), frf (FRFs, damping, shapes, point matching), figures (the PNGs), report (report.md text), cli
(add_arguments/run of the command). compare() below ties them together.
"""
from __future__ import annotations

import json
import os

from ..bag.reader import bag_damage
from ..run_analysis import analyse_run, read_run
from . import figures, frf, report
from .frf import MATCH_TOLERANCE_M
from .metrics import COHERENCE_BAND_HZ, SAME_GUST_RTOL, compare_runs, identical, jsonable

__all__ = ['COHERENCE_BAND_HZ', 'MATCH_TOLERANCE_M', 'SAME_GUST_RTOL', 'compare', 'compare_runs', 'identical', 'jsonable']


def compare(bag_a, bag_b, out_dir, labels=('A', 'B'), tolerance_m=MATCH_TOLERANCE_M, ods_hz=None,
            segment=None) -> dict:
    """Read, analyse and compare two bags; write report.md, PNGs, metrics.json into out_dir.
    tolerance_m: points of A and B without a common scan_point_id within this distance are the
    same point; ods_hz: frequencies of the operating deflection shapes (default: the response
    peaks); segment: FRF segment length of the vibrometer records in samples (default: a record).
    metrics['comparable'] lists what both bags hold with data; empty: nothing comparable (the
    command exits 3) and metrics['holds'] lists each bag's topics."""
    ra, rb = read_run(bag_a), read_run(bag_b)
    A, B = analyse_run(ra), analyse_run(rb)
    pa, pb = frf.point_frfs(ra, A, segment), frf.point_frfs(rb, B, segment)
    metrics, curves = compare_runs(A, B, pa, pb, tolerance_m, ods_hz)
    metrics['holds'] = {'a': ra['holds'], 'b': rb['holds']}
    metrics['damage'] = {'a': bag_damage(bag_a), 'b': bag_damage(bag_b)}
    os.makedirs(out_dir, exist_ok=True)
    files = figures.write_figures(A, B, curves, out_dir, labels, pa, pb, metrics['frf']) if metrics['comparable'] else []
    metrics['figures'] = [f for f, _ in files]
    metrics = jsonable(metrics)
    with open(os.path.join(out_dir, 'metrics.json'), 'w') as f:
        json.dump(metrics, f, indent=2)
    with open(os.path.join(out_dir, 'report.md'), 'w') as f:
        f.write(report.markdown(metrics, files, labels))
    return metrics
