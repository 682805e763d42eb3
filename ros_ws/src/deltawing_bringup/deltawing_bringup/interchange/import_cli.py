"""`./rig import --csv FILE [--csv FILE2] | --uff FILE  -o BAG [--mapping YAML] [--column K=NAME] [--unit K=U]
[--calibration K=FACTOR]`.

Writes a rig bag (/vibrometer/records, and /gust where the input has one) with BagWriter: the
same rosbag2/MCAP format as recorded bags, so report, compare and replay take it as they take a
run. Units come from the file (mapping.resolve: --unit only fills what the file does not say and
may not contradict it); the bag's metadata (custom_data) says where each unit and rate came from:
`units_and_rates` (one line per quantity: the file's dataset/header, or the option), `options`
(the --unit/--column/--calibration/--sample-rate given) and `mapping` (the YAML, or none).
An input it refuses (units, rate, columns, layout: MappingError) is one line and exit 2; an
output it cannot write, exit 1.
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
                        help='unit the file does not state (one it states and this contradicts is refused): time (s, ms), '
                             'velocity (m/s, mm/s, um/s, in/s, V), reference/gust (rad, deg, V), length (m, mm, in)')
    parser.add_argument('--calibration', action='append', default=[], metavar='KEY=FACTOR',
                        help='calibration of a channel in volts: reference=2.0deg/V, gust=0.5deg/V, velocity=5mm/s/V')
    parser.add_argument('--sample-rate', type=T.hertz,
                        help='exact sample rate [Hz] when the file declares none (checked against its time stamps)')
    parser.add_argument('--record-samples', type=T.positive_int,
                        help='split records every N samples (default: 600 for one continuous point, else per point)')
    parser.add_argument('--airspeed', type=T.airspeed, help='airspeed of the gust record [m/s]')


def run(args) -> int:
    from ..bag.reader import BagError
    from .rigdata import to_bag
    try:   # the mapping is the command line's (columns, units, rates): a refusal is exit 2
        m = build(args.mapping, args.column, args.unit, args.calibration, sample_rate_hz=args.sample_rate,
                  record_samples=args.record_samples, airspeed_mps=args.airspeed)
    except MappingError as exc:
        print(f'rig import: {exc}', file=sys.stderr)
        return 2
    try:
        if os.path.exists(args.output):
            raise FileExistsError(f'{args.output} exists already; not overwriting')
        records, gust, sources, notes = [], None, [], []
        if args.uff:
            from .uff_io import read_uff
            records, gust = read_uff(args.uff, m, notes)
            sources = [args.uff]
        else:
            from .csv_import import read_csv
            for path in args.csv:
                mine = []
                r, g = read_csv(path, m, mine)
                notes += [f'{os.path.basename(path)}: {n}' for n in mine]
                records += r
                if g is not None:
                    if gust is not None:
                        raise MappingError(f'{path}: a second gust record (one is already in {sources[-1]})')
                    gust = g
                sources.append(path)
            lost = [k for (sec, k) in m['given'] if sec == 'columns' and k not in m.get('found_columns', set())]
            if lost:
                raise MappingError(f'{", ".join(sources)}: no file has the column{"s" if len(lost) > 1 else ""} '
                                   + ', '.join(f'{m["columns"][k]!r} ({k}, {m["given"][("columns", k)]})' for k in lost))
        if not records and gust is None:
            raise MappingError(f'{", ".join(sources)}: nothing to import')
        options = ' '.join([*(f'--unit {u}' for u in args.unit), *(f'--column {c}' for c in args.column),
                            *(f'--calibration {c}' for c in args.calibration),
                            *([f'--sample-rate {args.sample_rate!r}'] if args.sample_rate else [])])
        counts = to_bag(args.output, records, gust, custom_data={
            'imported_from': ', '.join(os.path.abspath(s) for s in sources), 'recorded_by': 'rig import',
            'mapping': os.path.abspath(args.mapping) if args.mapping else 'none',
            'options': options or 'none', 'units_and_rates': '; '.join(notes)})
    except MappingError as exc:   # the input refused (units, rates, columns, layout; UnitError too): exit 2
        print(f'rig import: {exc}', file=sys.stderr)
        return 2
    except (BagError, FileExistsError) as exc:   # the output could not be written
        print(f'rig import: {exc}', file=sys.stderr)
        return 1
    print(f'imported {", ".join(f"{n} messages on {t}" for t, n in counts.items())} into {args.output}')
    for n in notes:
        print(f'  {n}')
    return 0
