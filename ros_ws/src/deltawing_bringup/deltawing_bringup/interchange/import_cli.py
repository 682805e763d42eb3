"""`./rig import --csv FILE [--csv FILE2] | --uff FILE  -o BAG [--mapping YAML] [--column K=NAME] [--unit K=U]`.

Writes a rig bag (/vibrometer/records, and /gust where the input has one) with BagWriter: the
same rosbag2/MCAP format as recorded bags, so report, compare and replay take it as they take a
run. Column and unit mapping: interchange/mapping.py (defaults, YAML, then the command line).
"""
import os
import sys

from deltawing_contract import cli_types as T

from .mapping import MappingError, build


def add_arguments(parser):
    src = parser.add_mutually_exclusive_group(required=True)
    src.add_argument('--csv', action='append', metavar='FILE', type=T.existing_file, help='CSV file (repeat for a gust file)')
    src.add_argument('--uff', metavar='FILE', type=T.existing_file, help='UFF file: datasets 58 (+ 2411 or 15 geometry)')
    parser.add_argument('-o', '--output', required=True, type=T.new_output_dir, help='bag directory to create')
    parser.add_argument('--mapping', metavar='YAML', type=T.existing_file, help='column/unit mapping file (see docs/replay.md)')
    parser.add_argument('--column', action='append', default=[], metavar='KEY=NAME',
                        help='column of a quantity: time, velocity, reference, record, point, point_index, x, y, gust')
    parser.add_argument('--unit', action='append', default=[], metavar='KEY=UNIT',
                        help='unit of time (s, ms), velocity (m/s, mm/s, um/s, in/s), reference/gust (rad, deg), length (m, mm, in)')
    parser.add_argument('--sample-rate', type=T.hertz, help='sample rate [Hz] when there is no time column')
    parser.add_argument('--record-samples', type=T.positive_int, help='split continuous data into records of N samples')
    parser.add_argument('--airspeed', type=T.airspeed, help='airspeed of the gust record [m/s]')


def run(args) -> int:
    from ..bag.reader import BagError
    from .rigdata import to_bag
    try:   # the mapping is the command line's (columns, units, rates): a refusal is exit 2
        m = build(args.mapping, args.column, args.unit, sample_rate_hz=args.sample_rate,
                  record_samples=args.record_samples, airspeed_mps=args.airspeed)
    except MappingError as exc:
        print(f'rig import: {exc}', file=sys.stderr)
        return 2
    try:
        if os.path.exists(args.output):
            raise MappingError(f'{args.output} exists already; not overwriting')
        records, gust, sources = [], None, []
        if args.uff:
            from .uff_io import read_uff
            records, gust = read_uff(args.uff, m)
            sources = [args.uff]
        else:
            from .csv_import import read_csv
            for path in args.csv:
                r, g = read_csv(path, m)
                records += r
                if g is not None:
                    if gust is not None:
                        raise MappingError(f'{path}: a second gust record (one is already in {sources[-1]})')
                    gust = g
                sources.append(path)
        if not records and gust is None:
            raise MappingError(f'{", ".join(sources)}: nothing to import')
        counts = to_bag(args.output, records, gust, custom_data={
            'imported_from': ', '.join(os.path.abspath(s) for s in sources), 'recorded_by': 'rig import',
            'mapping': args.mapping or 'defaults'})
    except (MappingError, BagError, FileExistsError) as exc:
        print(f'rig import: {exc}', file=sys.stderr)
        return 1
    print(f'imported {", ".join(f"{n} messages on {t}" for t, n in counts.items())} into {args.output}')
    return 0
