"""`./rig compare BAG_A BAG_B --out DIR`: the command line (arguments, console summary, exit code)."""
from __future__ import annotations

import argparse
import sys

from deltawing_contract import cli_types as T

from ..bag.reader import BagError
from . import compare

PRINTED_PEAKS = ('response_psd_peak_hz', 'resonance_frequency_hz', 'vibrometer_psd_peak_hz')


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument('bag_a', type=T.existing_path, help='run A: a rig bag directory (rosbag2/MCAP), the reference')
    parser.add_argument('bag_b', type=T.existing_path, help='run B: a rig bag directory, compared against A (differences are B - A)')
    parser.add_argument('--out', required=True, type=T.output_dir, help='directory for report.md, PNGs and metrics.json')
    parser.add_argument('--labels', nargs=2, default=['A', 'B'], metavar=('A', 'B'),
                        help='names of the two runs in the plots and report (default: A B)')


def _print_summary(m, out_dir) -> None:
    d = m['differences']
    for side in ('a', 'b'):
        damage = m.get('damage', {}).get(side, [])
        for p in damage:
            print(f'rig compare: warning: {side.upper()} is damaged: {p}', file=sys.stderr)
        for p in m['problems'][side]:
            if p not in damage:
                print(f'rig compare: warning ({side.upper()}): {p}', file=sys.stderr)
        if m['missing_topics'][side]:
            print(f'{side.upper()} lacks {", ".join(m["missing_topics"][side])}')
    for key in PRINTED_PEAKS:
        x = d[key]
        if x:
            print(f'{key}: A {x["a"]:.4f}, B {x["b"]:.4f}, B - A {x["difference"]:+.4g} '
                  f'(resolution {x["resolution_hz"]:.3f})')
    print('rms ratios B/A: ' + ', '.join(f'{k} {v:.8g}' for k, v in d['rms_ratio_b_over_a'].items() if v is not None))
    print(f'identical: {m["identical"]}; report.md, {", ".join(m["figures"])}, metrics.json in {out_dir}')


def run(args) -> int:
    try:
        m = compare(args.bag_a, args.bag_b, args.out, tuple(args.labels))
    except BagError as exc:
        print(f'rig compare: {exc}', file=sys.stderr)
        return 1
    _print_summary(m, args.out)
    return 0
