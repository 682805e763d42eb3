"""The ``./rig`` command line: one subcommand per tool, each a module with add_arguments/run.

Subcommand modules are imported only when their command runs, so ``./rig --help`` is instant and a
broken tool cannot take the others down.

A refused command line is one line on stderr, ``rig CMD: ...``, and exit code 2, never a usage dump
or a traceback: argparse's errors (the ``type=`` checks of deltawing_contract/cli_types.py name the
option and the reason) and any ValueError or OSError a command's run() raises (a bad value found
later, a path that cannot be written). RIG_TRACEBACK=1 lets those through with their traceback.
Ctrl-C (KeyboardInterrupt) is the line ``rig CMD: interrupted`` and exit code 130; an unknown
command is one line with the closest command name, if one is close.
"""
import argparse
import importlib
import os
import sys

# name -> (module, one-line help). Each module defines add_arguments(parser) and run(args) -> int.
COMMANDS = {
    'doctor': ('deltawing_bringup.doctor', 'check the environment: Python, rclpy, RMW, messages, domain'),
    'modes': ('delta_wing_sim.analyses.modes_report', 'plate natural frequencies, calibrated E, stiffening'),
    'aero': ('delta_wing_sim.analyses.aero_report', 'vortex-lattice lift slope, aero eigenvalues, ROM error'),
    'flutter': ('delta_wing_sim.analyses.flutter', 'linear flutter speed and frequency, V-g / V-f'),
    'lco': ('delta_wing_sim.analyses.lco', 'limit-cycle oscillation above flutter (no gust)'),
    'harmonic': ('delta_wing_sim.analyses.harmonic', 'harmonic-gust frequency response, up and down'),
    'sweep': ('delta_wing_sim.analyses.sweep', 'sweep-gust response, envelopes, envelope frequency response'),
    'rms-vs-speed': ('delta_wing_sim.analyses.rms_map', 'rms w/h versus airspeed for several gust frequencies (Dask)'),
    'paper': ('delta_wing_sim.analyses.paper', "every theoretical figure of the paper: PNG + CSV + index.md"),
    'calibrate': ('deltawing_bringup.calibrate_cli', 'fit damping, stiffening scale, gust gain to a measured bag; '
                                                     'plant.yaml overlay'),
    'gust': ('gust_generator.cli', 'generate a gust record: time history, PSD, summary'),
    'launch': ('deltawing_bringup.launch.launcher', 'run a scenario: every node its own process, private domain'),
    'report': ('deltawing_bringup.report', 'numbers and PNGs of one run: PSDs over sweep periods, resonance'),
    'record': ('deltawing_bringup.recorder', 'record topics to a rosbag2/MCAP bag (like ros2 bag record)'),
    'bag': ('deltawing_bringup.bag_cli', 'bag info (topics, counts, QoS, gaps) and bag repair'),
    'replay': ('deltawing_bringup.replay', 'publish a bag on the rig topics with its timing and QoS (like ros2 bag play)'),
    'modal': ('deltawing_bringup.modal', 'experimental modal analysis of a grid scan: H1, LSCF/LSFD, MAC vs the model'),
    'compare': ('deltawing_bringup.compare.cli', 'compare two runs: PSDs, peaks, rms ratios, coherence, shapes'),
    'import': ('deltawing_bringup.interchange.import_cli', 'CSV or UFF (dataset 58) vibrometer data -> a rig bag'),
    'export': ('deltawing_bringup.interchange.export_cli', 'a bag\'s vibrometer records -> UFF (datasets 2411 + 58)'),
    'dashboard': ('deltawing_bringup.rerun_bridge', 'live Rerun dashboard of a running rig: --serve, --spawn, --save FILE.rrd'),
    'bag2rrd': ('deltawing_bringup.bag2rrd', 'a bag as the Rerun dashboard: plate mesh, series, spectra, scan map (.rrd)'),
    'ingest': ('deltawing_bringup.ingest_node', 'tunnel data in: a DAQ stream (UDP, topics, CSV) -> rig topics'),
    'daq-sim': ('deltawing_bringup.daq_sim', 'DAQ stream emulator: a bag or sines as a tunnel DAQ sends them'),
    'publish-test': ('deltawing_bringup.tools.test_publisher', 'publish every rig message type (for tests)'),
}


#: Commands that join a ROS graph and have no --domain-id of their own: main() adds it.
DDS_COMMANDS = ('record', 'replay', 'publish-test', 'doctor')


def _usage() -> str:
    width = max(len(n) for n in COMMANDS)
    lines = ['usage: rig COMMAND [options]', '', 'deltawing-rig: wind-tunnel aeroelastic rig emulation.',
             '', 'commands:']
    lines += [f'  {name:<{width}}  {text}' for name, (_, text) in COMMANDS.items()]
    lines += ['', "'rig COMMAND --help' shows a command's options."]
    return '\n'.join(lines)


class UsageError(Exception):
    """A refused command line (argparse's error), one line."""


class _Help(argparse.ArgumentDefaultsHelpFormatter):
    """Every option's default in its help: argparse's '(default: X)' unless the help says it."""

    def _get_help_string(self, action):
        text = action.help or ''
        if '(default' in text or action.required or action.default is argparse.SUPPRESS:
            return text
        if action.default is None or action.default == []:
            return text if not action.option_strings else f'{text} (default: none)'
        return super()._get_help_string(action)


class _Parser(argparse.ArgumentParser):
    """argparse that raises UsageError instead of printing its usage and exiting (subparsers too)."""

    def error(self, message):
        raise UsageError(f'{self.prog}: {message}')


def one_line(text) -> str:
    """text on one line (a message never spans lines on stderr)."""
    return '; '.join(part.strip() for part in str(text).splitlines() if part.strip()) or type(text).__name__


def _domain(args):
    """--domain-id (or $ROS_DOMAIN_ID), validated, into this process's environment (ValueError if bad)."""
    if not hasattr(args, 'domain_id'):
        return
    from .ros_env import requested_domain_id
    domain = requested_domain_id(args.domain_id)
    if domain is not None:
        os.environ['ROS_DOMAIN_ID'] = str(domain)
        args.domain_id = domain


def main(argv=None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    try:
        return _main(argv)
    except KeyboardInterrupt:   # Ctrl-C (loading, parsing or running): one line, 128 + SIGINT
        name = argv[0] if argv and argv[0] in COMMANDS else ''
        print(f"rig{' ' + name if name else ''}: interrupted", file=sys.stderr)
        return 130


def _main(argv) -> int:
    if not argv or argv[0] in ('-h', '--help', 'help'):
        print(_usage())
        return 0
    name, rest = argv[0], argv[1:]
    if name not in COMMANDS:
        import difflib
        close = difflib.get_close_matches(name, COMMANDS, n=1)
        hint = f"; did you mean '{close[0]}'?" if close else ''
        print(f"rig: unknown command '{name}'{hint} (rig --help lists the commands)", file=sys.stderr)
        return 2
    module_name, text = COMMANDS[name]
    try:
        module = importlib.import_module(module_name)
    except ImportError as exc:
        print(f"rig {name}: cannot load {module_name}: {exc}", file=sys.stderr)
        return 1
    parser = _Parser(prog=f'rig {name}', description=text, formatter_class=_Help)
    module.add_arguments(parser)
    if name in DDS_COMMANDS:
        parser.add_argument('--domain-id', metavar='N', help='ROS_DOMAIN_ID, 0..101 (default: $ROS_DOMAIN_ID, else 0)')
    try:
        args = parser.parse_args(rest)
        _domain(args)
    except (UsageError, ValueError) as exc:
        print(one_line(exc if isinstance(exc, UsageError) else f'rig {name}: {exc}'), file=sys.stderr)
        return 2
    if os.environ.get('RIG_TRACEBACK') == '1':
        return int(module.run(args) or 0)
    try:
        return int(module.run(args) or 0)
    except (ValueError, OSError) as exc:   # a refused value or path found after parsing: one line, exit 2
        text = str(exc) if isinstance(exc, ValueError) or not getattr(exc, 'strerror', None) else \
            (f'{exc.filename}: {exc.strerror}' if exc.filename else exc.strerror)
        print(f'rig {name}: {one_line(text)}', file=sys.stderr)
        return 2


if __name__ == '__main__':
    sys.exit(main())
