"""`./rig bag2rrd BAG OUT.rrd`: a recorded (or imported) bag as the same Rerun dashboard as live.

Reads the bag with the rig's bag reader (bag/contents.py: message definitions from the bag itself,
so no ROS is needed; a damaged bag gives what it holds and names the damage), in log time order, and feeds every rig message to dashboard.Dashboard: the code of the live bridge, so a
bag looks exactly as the run did. Adds what rerun's own MCAP loader cannot: the deformed plate,
the spectra, the scan map, the blueprint, the twin's and the flutter monitor's views (the model's
/model/... topics have the rig's own types: they are told apart by name, TOPIC_HANDLERS). --serve / --spawn show it instead of (or besides)
writing the file.
"""
from __future__ import annotations

import sys
from pathlib import Path

from deltawing_contract import topics
from deltawing_contract.stamps import seconds

from .dashboard.logger import EXAGGERATION, MESH_FPS
from .dashboard.outputs import Outputs, open_recording

# topic type (last part) -> Dashboard method
HANDLERS = {'GustChunk': 'gust', 'WingStateChunk': 'wing_state', 'ModeShapes': 'mode_shapes',
            'VibrometerRecord': 'vibrometer_record', 'ScanPointResult': 'scan_result', 'RigStatus': 'status',
            'TwinResidual': 'twin_residual', 'FlutterMargin': 'flutter_margin'}
#: topics whose type alone does not say what they are: the digital twin's model streams carry the rig's
#: own types under /model (None: not shown; the model's mode shapes are not the measured plate's)
TOPIC_HANDLERS = {topics.MODEL_RECORDS.name: 'model_vibrometer_record',
                  topics.MODEL_WING_STATE.name: 'model_wing_state', topics.MODEL_MODE_SHAPES.name: None}


def _sim_time(msg):
    """Simulation time of a message: RigStatus says it in sim_time_s, the others in header.stamp."""
    if hasattr(msg, 'sim_time_s'):
        return msg.sim_time_s
    return seconds(msg.header.stamp)


def convert(bag, outputs: Outputs, progress=True, until_s=None, **dashboard_options):
    """Log every rig message of the bag (up to simulation time until_s, if given); returns the
    Dashboard (its counts say what was logged)."""
    from .bag.contents import load
    from .bag.reader import BagError, NotABag
    from .dashboard import Dashboard
    path = Path(bag)
    if not path.exists():
        raise FileNotFoundError(f'{bag}: no such bag')
    try:
        contents = load(path)
        decode = contents.decoder()
    except NotABag:
        raise
    except BagError as exc:
        raise ValueError(str(exc)) from None
    kinds = {name: info.type.rsplit('/', 1)[-1] for name, info in contents.topics.items()
             if info.type.startswith('delta_wing_msgs/') and info.type.rsplit('/', 1)[-1] in HANDLERS
             and TOPIC_HANDLERS.get(name, '') is not None}
    method = {name: TOPIC_HANDLERS.get(name) or HANDLERS[kind] for name, kind in kinds.items()}
    if not kinds:
        raise ValueError(f'{bag}: no delta_wing_msgs topics (found: {", ".join(sorted(contents.topics)) or "none"})')
    name = path.name if path.is_dir() else path.stem
    opened = open_recording(outputs, dashboard_options.get('exaggeration', EXAGGERATION), recording_id=name)
    dash = Dashboard(opened.recording, **dashboard_options)
    messages = [m for m in contents.messages if m.topic in kinds]
    bar = _progress(len(messages)) if progress else None
    dash.problems = list(contents.problems)   # a damaged bag: what could be read is shown, the damage named
    for raw in messages:
        kind = kinds[raw.topic]
        try:
            msg = decode(raw.data, contents.topics[raw.topic].type)
            if until_s is None or kind == 'ModeShapes' or (_sim_time(msg) or 0.0) <= until_s:
                getattr(dash, method[raw.topic])(msg)
        except Exception as exc:  # noqa: BLE001 - one bad message is named and skipped, the rest is shown
            dash.problems.append(f'{raw.topic} at log time {raw.log_time_ns * 1e-9:.6f} s: {type(exc).__name__}: {exc}')
        if bar:
            bar.advance()
    if bar:
        bar.close()
    dash.finish()
    dash.urls = opened.urls
    dash.notes = opened.notes
    return dash


class _progress:
    def __init__(self, total):
        from rich.progress import Progress
        self.p = Progress(transient=True)
        self.p.start()
        self.task = self.p.add_task('bag -> rrd', total=total)

    def advance(self):
        self.p.advance(self.task)

    def close(self):
        self.p.stop()


def add_arguments(parser):
    from deltawing_contract import cli_types as T
    parser.add_argument('bag', type=T.existing_path, help='rosbag2 bag directory (or one .mcap file)')
    parser.add_argument('out', nargs='?', type=T.output_file('.rrd'),
                        help='the .rrd file to write (default: none, nothing written: then --serve or --spawn)')
    parser.add_argument('--serve', action='store_true', help='also serve it: gRPC + web viewer on --bind')
    parser.add_argument('--spawn', action='store_true', help='also show it in the native viewer')
    parser.add_argument('--grpc-port', type=T.port, default=9876, help='gRPC port (a free one if taken)')
    parser.add_argument('--web-port', type=T.port, default=9090, help='web viewer port (a free one if taken)')
    parser.add_argument('--bind', type=T.bind_address, default='127.0.0.1', metavar='ADDR',
                        help='address the servers listen on: an explicit lab-network address (or 0.0.0.0) '
                             'to be reachable from other machines')
    parser.add_argument('--until', type=T.float_in('s', 0.0), metavar='SECONDS', help='only up to this simulation '
                        'time (the view then ends there: a snapshot of that moment)')
    parser.add_argument('--mesh-fps', type=T.positive_float, default=MESH_FPS,
                        help='plate frames per second of simulation time')
    parser.add_argument('--exaggeration', type=T.positive_float, default=EXAGGERATION,
                        help='deflection scale of the plate mesh')


def run(args) -> int:
    if not (args.out or args.serve or args.spawn):
        print('rig bag2rrd: give OUT.rrd, --serve or --spawn', file=sys.stderr)
        return 2
    if args.out and not args.out.endswith('.rrd'):
        print(f'rig bag2rrd: {args.out}: the output file must end in .rrd', file=sys.stderr)
        return 2
    outputs = Outputs(save=args.out, serve=args.serve, spawn=args.spawn, grpc_port=args.grpc_port,
                      web_port=args.web_port, bind=args.bind)
    try:
        dash = convert(args.bag, outputs, until_s=args.until, mesh_fps=args.mesh_fps,
                       exaggeration=args.exaggeration)
    except (FileNotFoundError, ValueError) as exc:
        from .bag.reader import exit_status
        print(f'rig bag2rrd: {exc}', file=sys.stderr)
        return exit_status(exc)
    for problem in dash.problems:
        print(f'rig bag2rrd: warning: {problem}', file=sys.stderr)
    c = dash.counts
    print(f'{c["wing_state"]} wing-state chunks, {c["gust"]} gust chunks, {c["vibrometer_record"]} vibrometer '
          f'records, {c["scan_result"]} scan results, {c["status"]} status reports -> {c["mesh_frames"]} plate '
          f'frames at {dash.decimator.fps if dash.decimator else float("nan"):.2f} fps, '
          f'{c["spectra_updates"]} spectra updates, {dash.sim_time_s:.2f} s of simulation time'
          + ''.join(f', {c[k]} {what}' for k, what in (('model_record', 'model records'),
                                                       ('twin_residual', 'twin residuals'),
                                                       ('flutter_margin', 'flutter-margin estimates')) if c[k]))
    if args.out:
        print(f'wrote {args.out} (open with: rerun {args.out})')
    if args.serve or args.spawn:
        for note in dash.notes:
            print(f'rig bag2rrd: {note}', file=sys.stderr)
        for k, v in dash.urls.items():
            print(f'{k}: {v}')
        print('serving; Ctrl-C to stop', flush=True)
        try:
            import time
            while True:
                time.sleep(3600)
        except KeyboardInterrupt:
            pass
    return 0
