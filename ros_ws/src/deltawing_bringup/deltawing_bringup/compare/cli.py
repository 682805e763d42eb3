"""`./rig compare BAG_A BAG_B --out DIR`: the command line (arguments, console summary, exit code).

Exit codes: 0 compared; 1 a bag cannot be read; 2 a refused option; 3 nothing comparable (no
common topic kind with data, no matched scan point): what each bag holds is printed instead.
"""
from __future__ import annotations

import argparse
import os
import sys

from deltawing_contract import cli_types as T

from ..bag.reader import BagError, exit_status
from . import compare
from .frf import MATCH_TOLERANCE_M

NOTHING_COMPARABLE = 3


def _frequencies(text):
    """--ods-hz 10.5,21: positive frequencies in Hz, comma separated."""
    parts = [t for t in str(text).split(',') if t.strip()]
    if not parts:
        raise T.OptionError(f'frequencies in Hz expected (e.g. 10.5,21), got {text!r}')
    return [T.number(t, 'Hz', 0.0, True) for t in parts]

PRINTED_PEAKS = ('response_psd_peak_hz', 'resonance_frequency_hz', 'vibrometer_psd_peak_hz')


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument('bag_a', type=T.existing_path, help='run A: a rig bag directory (rosbag2/MCAP), the reference')
    parser.add_argument('bag_b', type=T.existing_path, help='run B: a rig bag directory, compared against A (differences are B - A)')
    parser.add_argument('--out', required=True, type=T.output_dir, help='directory for report.md, PNGs and metrics.json')
    from ..tunnel.channel_map import option as channel_map_option
    parser.add_argument('--map', metavar='MAP.yaml', type=channel_map_option,
                        help='channel map to read a foreign bag (std_msgs DAQ topics, no rig topics) through '
                             '(docs/tunnel.md); rig bags are read as they are, but a map given is checked (default: none)')
    parser.add_argument('--labels', nargs=2, default=['A', 'B'], metavar=('A', 'B'),
                        help='names of the two runs in the plots and report (default: A B)')
    parser.add_argument('--match-tolerance-mm', type=T.float_in('mm', minimum=0.0, name='distance in mm'),
                        default=MATCH_TOLERANCE_M * 1e3,
                        help='scan points of A and B without a common scan_point_id are the same point when '
                             f'their positions are within this distance [mm] (default {MATCH_TOLERANCE_M * 1e3:g})')
    parser.add_argument('--ods-hz', type=_frequencies, default=None, metavar='F1,F2,...',
                        help='frequencies of the operating deflection shapes [Hz], comma separated '
                             '(default: the response peaks of A)')
    parser.add_argument('--frf-segment', type=T.int_in(16, None, 'samples', name='segment in samples'), default=None,
                        help='FRF segment of the vibrometer records [samples] (default: one whole record, '
                             'Hann; shorter: 50 %% overlapping Hann segments within each record)')


def _print_holds(m) -> None:
    print('nothing comparable: the two bags hold no common data (gust, plant response or a matched scan point)')
    for side in ('a', 'b'):
        holds = m['holds'][side]
        what = ', '.join(f'{t} ({h["type"].split("/")[-1]}, {h["messages"]} messages)' for t, h in holds.items())
        print(f'{side.upper()} ({m[side]["bag"]}) holds: {what or "nothing"}')
        pts = [p['id'] for p in m['frf']['points'][side] if p['id'] != '/wing_state']
        if pts:
            print(f'  {side.upper()} scan points: {", ".join(pts)}')
    if m['frf']['unmatched']['a'] or m['frf']['unmatched']['b']:
        print(f'unmatched points (tolerance {m["frf"]["tolerance_m"] * 1e3:g} mm): A {m["frf"]["unmatched"]["a"]}, '
              f'B {m["frf"]["unmatched"]["b"]}')


def _print_frf(m) -> None:
    s = m['frf']
    print(f'FRF resolution [Hz]: A {", ".join(f"{r:.4g}" for r in s["resolution_hz"]["a"]) or "-"}; '
          f'B {", ".join(f"{r:.4g}" for r in s["resolution_hz"]["b"]) or "-"}')
    for r in s['matched'][:6]:
        pa, pb = r['peak_a'], r['peak_b']
        def pk(p):
            if not p:
                return '-'
            return (f'{p["frequency_hz"]:.3f} Hz, zeta half-power {_g(p["half_power"]["damping_ratio"])}, '
                    f'circle {_g(p["circle_fit"]["damping_ratio"])}')
        print(f'point {r["a"]} ~ {r["b"]} ({r["matched_by"]}): peak A {pk(pa)}; B {pk(pb)}')
    if len(s['matched']) > 6:
        print(f'... {len(s["matched"]) - 6} more matched points in metrics.json')
    if s['unmatched']['a'] or s['unmatched']['b']:
        print(f'unmatched points (tolerance {s["tolerance_m"] * 1e3:g} mm): A {s["unmatched"]["a"] or "none"}, '
              f'B {s["unmatched"]["b"] or "none"}')
    if s['ods']['frequencies_hz']:
        print(f'operating deflection shapes at {", ".join(f"{f:.3f}" for f in s["ods"]["frequencies_hz"])} Hz '
              f'({s["ods"]["source"]})')


def _g(v):
    return '-' if v is None else f'{v:.4g}'


def _print_warnings(m) -> None:
    """One line per damage problem and per other problem of each bag (stderr)."""
    for side in ('a', 'b'):
        damage = m.get('damage', {}).get(side, [])
        for p in damage:
            print(f'rig compare: warning: {side.upper()} is damaged: {p}', file=sys.stderr)
        for p in m.get('problems', {}).get(side, []):
            if p not in damage:
                print(f'rig compare: warning ({side.upper()}): {p}', file=sys.stderr)


def _print_summary(m, out_dir) -> None:
    d = m['differences']
    for side in ('a', 'b'):
        if m['missing_topics'][side]:
            print(f'{side.upper()} lacks {", ".join(m["missing_topics"][side])}')
    for key in PRINTED_PEAKS:
        x = d[key]
        if x:
            print(f'{key}: A {x["a"]:.4f}, B {x["b"]:.4f}, B - A {x["difference"]:+.4g} '
                  f'(resolution A {_g(x["resolution_a_hz"])}, B {_g(x["resolution_b_hz"])})')
    print('rms ratios B/A: ' + ', '.join(f'{k} {v:.8g}' for k, v in d['rms_ratio_b_over_a'].items() if v is not None))
    _print_frf(m)
    print(f'identical: {m["identical"]}; report.md, {", ".join(m["figures"])}, metrics.json in {out_dir}')


def run(args) -> int:
    import tempfile

    from ..tunnel.foreign import rig_bag
    with tempfile.TemporaryDirectory(prefix='rig-compare-') as work:
        try:
            a = rig_bag(args.bag_a, args.map, os.path.join(work, 'a'))
            b = rig_bag(args.bag_b, args.map, os.path.join(work, 'b'))
            m = compare(a, b, args.out, tuple(args.labels), args.match_tolerance_mm / 1e3, args.ods_hz,
                        args.frf_segment)
        except BagError as exc:
            print(f'rig compare: {exc}', file=sys.stderr)
            return exit_status(exc)
    _print_warnings(m)   # a damaged bag is named whatever comes of the comparison
    if not m['comparable']:
        _print_holds(m)
        print(f'report.md and metrics.json (with "holds") in {args.out}')
        return NOTHING_COMPARABLE
    _print_summary(m, args.out)
    return 0
