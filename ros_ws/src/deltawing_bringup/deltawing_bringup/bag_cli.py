"""`./rig bag info BAG [--json]` and `./rig bag repair BAG`."""
import json
import sys

from .bag.info import print_summary
from .bag.reader import BagError, exit_status
from .bag.repair import format_result, repair


def add_arguments(parser):
    import argparse
    sub = parser.add_subparsers(dest='action', required=True, metavar='{info,repair}')
    fmt = getattr(parser, 'formatter_class', argparse.HelpFormatter)
    exits = ('exit 0 for a whole bag; 1 when it is incomplete or damaged (torn file, bad CRC, metadata.yaml '
             'missing, unreadable or inconsistent, a listed file missing), one line per problem on stderr; '
             '2 when the path is not a bag at all (missing, no .mcap files, not MCAP)')
    info = sub.add_parser('info', help='topics, types, counts, duration, QoS, sequence gaps', formatter_class=fmt,
                          description='What a bag holds: topics, types, message counts, duration, QoS, sequence '
                                      'gaps, and every damage problem; reads the bag, never changes it.',
                          epilog=exits)
    info.add_argument('bag', help='bag directory (rosbag2/MCAP) or one .mcap file')
    info.add_argument('--json', action='store_true', help='the summary as JSON on stdout (default: text)')
    rep = sub.add_parser('repair', formatter_class=fmt,
                         help='keep every chunk that validates, skip the damaged ones, rebuild summary, '
                              'indexes and metadata.yaml; every hole recorded as a gap',
                         description='Repair a bag directory in place: every chunk that validates is kept, the '
                                     'damaged ones are skipped, summary, indexes and metadata.yaml are rebuilt, '
                                     'and every hole is recorded as a gap (bag info then names it).',
                         epilog='exit 0 when repaired (or whole already); 1 when the bag cannot be read; 2 when '
                                'the path is not a bag directory')
    rep.add_argument('bag', help='bag directory (rosbag2/MCAP) to repair in place')
    rep.add_argument('--json', action='store_true', help='the result as JSON on stdout (default: text)')


def run(args) -> int:
    import os
    if not os.path.exists(args.bag):   # a bad path is a refused argument (exit 2), not a damaged bag (1)
        print(f'rig bag {args.action}: {args.bag}: no such bag directory or file', file=sys.stderr)
        return 2
    try:
        if args.action == 'info':
            return 0 if print_summary(args.bag, as_json=args.json)['complete'] else 1
        result = repair(args.bag)
        print(json.dumps(result, indent=2) if args.json else format_result(args.bag, result))
    except (BagError, OSError) as exc:
        print(f'rig bag {args.action}: {exc}', file=sys.stderr)
        return exit_status(exc)   # 2: not a bag at all; 1: a bag that cannot be read
    return 0
