"""`./rig export --uff BAG OUT.uff`: a bag's vibrometer records (and gust) as UFF datasets 164, 2411, 58."""
import sys

from deltawing_contract import cli_types as T


def add_arguments(parser):
    parser.add_argument('--uff', nargs=2, required=True, metavar=('BAG', 'OUT_UFF'),
                        help='bag to read and the UFF file to write')
    from ..tunnel.channel_map import option as channel_map_option
    parser.add_argument('--map', metavar='MAP.yaml', type=channel_map_option,
                        help='channel map to read a foreign bag (std_msgs DAQ topics) through (docs/tunnel.md); '
                             'checked whatever the bag (default: none)')


def run(args) -> int:
    from ..bag.reader import BagError, exit_status
    from .mapping import MappingError
    from .rigdata import from_bag
    from .uff_io import export_uff
    bag, out = args.uff
    try:   # nargs=2 takes one type= for both: the bag and the output file are checked here
        T.existing_path(bag)
        T.output_file()(out)
    except T.OptionError as exc:
        print(f'rig export: argument --uff: {exc}', file=sys.stderr)
        return 2
    import tempfile

    from ..tunnel.foreign import rig_bag
    work = tempfile.TemporaryDirectory(prefix='rig-export-')
    try:
        bag = rig_bag(bag, args.map, work.name)
        records, gust, contents = from_bag(bag)
        for p in contents.problems:
            print(f'rig export: warning: {p}', file=sys.stderr)
        n = export_uff(records, gust, out)
    except (BagError, MappingError, FileExistsError) as exc:
        print(f'rig export: {exc}', file=sys.stderr)
        return exit_status(exc)
    finally:
        work.cleanup()
    print(f'wrote {n} datasets ({len(records)} records{", gust" if gust is not None else ""}) to {out}')
    return 0
