"""`./rig bag info BAG [--json]` and `./rig bag repair BAG`."""
import json
import sys

from .bag.info import print_summary
from .bag.reader import BagError
from .bag.repair import format_result, repair


def add_arguments(parser):
    sub = parser.add_subparsers(dest='action', required=True)
    info = sub.add_parser('info', help='topics, types, counts, duration, QoS, sequence gaps')
    info.add_argument('bag')
    info.add_argument('--json', action='store_true')
    info.epilog = ('exit 0 only for a whole bag; 1 when it is incomplete or damaged (torn file, bad CRC, '
                   'metadata.yaml missing, unreadable or inconsistent, a listed file missing), one line '
                   'per problem on stderr')
    rep = sub.add_parser('repair', help='keep every chunk that validates, skip the damaged ones, rebuild '
                                        'summary, indexes and metadata.yaml; every hole recorded as a gap')
    rep.add_argument('bag')
    rep.add_argument('--json', action='store_true', help='the result as JSON')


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
        return 1
    return 0
