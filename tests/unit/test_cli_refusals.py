"""A corpus of bad `./rig` command lines (issue 14, item 5): bad ranges, units, numbers and paths are
refused with exit code 2 and exactly one line on stderr naming the option, and never a traceback.

Each runs through deltawing_bringup.cli.main in the test process (three also as real
`python -m deltawing_bringup.cli ...` processes, in the environment of tools/env.sh), and fails in argument checking (argparse ``type=`` checks of
deltawing_contract/cli_types.py, or a refusal before any model is built), so the corpus is fast.
The checks themselves are unit-tested below on their own.
"""
import math
import os
import socket
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor

import pytest

from deltawing_contract import cli_types as T

FILE = os.path.abspath(__file__)   # a file that exists (and is not a directory, nor a bag)
HERE = os.path.dirname(FILE)

# (command line, text the one line must contain: the option it names)
BAD = [
    # ranges
    ('flutter --speeds 60:5:1', '--speeds'),
    ('flutter --speeds 5:60:0', '--speeds'),
    ('flutter --speeds 5:60:-1', '--speeds'),
    ('flutter --speeds abc', '--speeds'),
    ('flutter --speeds 5:60', '--speeds'),
    ('flutter --speeds 5:60:1e-6', '--speeds'),     # 55 million points
    ('flutter --speeds 0:60:1', '--speeds'),        # an airspeed of 0
    ('flutter --speeds nan:60:1', '--speeds'),
    ('harmonic --freqs 40:0.5:0.5', '--freqs'),
    ('harmonic --freqs 1,x,3', '--freqs'),
    ('rms-vs-speed --speeds 50:5:1', '--speeds'),
    ('rms-vs-speed --freqs -1,10', '--freqs'),
    # a V-g grid needs 2 or more distinct increasing speeds (these ran and printed 'None m/s')
    ('flutter --speeds 20,20,20', '--speeds'),
    ('flutter --speeds 30,20,10', '--speeds'),
    ('flutter --speeds 20', '--speeds'),
    ('flutter --speeds 20:40:100', '--speeds'),     # a STEP longer than the range: one speed
    ('flutter --speeds 50:70:1', '--speeds'),       # beyond the plant's 60 m/s
    ('flutter --speeds 1e-300,1e-299', '--speeds'),  # below 0.1 m/s (overflow warnings, traceback)
    ('lco --speed 0.05', '--speed'),
    ('rms-vs-speed --speeds 5,5', '--speeds'),
    ('rms-vs-speed --speeds 70', '--speeds'),
    ('harmonic --freqs 0', '--freqs'),              # 0 Hz is skipped: nothing left (IndexError)
    ('harmonic --freqs 0,0', '--freqs'),
    ('harmonic --freqs 1,500', '--freqs'),          # above the plant rate's Nyquist at 20 m/s
    ('rms-vs-speed --speeds 0.1,1 --freqs 0,1e6', '--freqs'),   # was a Dask worker traceback
    ('sweep --f-high 1e6', '--f-high'),
    ('rms-vs-speed --freqs 10,1', '--freqs'),
    # numbers and units
    ('harmonic --amplitude-deg -1', '--amplitude-deg'),
    ('harmonic --amplitude-deg nan', '--amplitude-deg'),
    ('sweep --amplitude-deg -0.5', '--amplitude-deg'),
    ('rms-vs-speed --amplitude-deg inf', '--amplitude-deg'),
    ('harmonic --speed -20', '--speed'),
    ('lco --duration 0', '--duration'),
    # airspeeds within the plant's limit, runs that fit in memory (these were ArrayMemoryError
    # tracebacks or ran for ever), runs of at least a few time steps
    ('lco --speed 1e9', '--speed'),
    ('harmonic --speed 61', '--speed'),
    ('gust --airspeed 1e9', '--airspeed'),
    ('lco --duration 1e9', '--duration'),
    ('sweep --duration 1e9', '--duration'),
    ('harmonic --settle 1e9', '--settle'),
    ('harmonic --measure 1e9', '--measure'),
    ('rms-vs-speed --duration 1e9', '--duration'),
    ('lco --speed 0.1 --duration 0.5 --window 0.5', '--duration'),   # dt = dx/U = 0.25 s: 2 steps
    ('gust --duration 1e9', '--duration'),
    ('gust --rate 1e12', '--rate'),
    ('gust --duration 1e-9', '--duration'),
    # command-line values held to the file's cross-field rules
    ('lco --window 10 --duration 1', '--window'),
    ('lco --duration 1', '--window'),                # the file's 2 s window > 1 s
    ('rms-vs-speed --window 10 --duration 1 --speeds 5:6:1 --freqs 1', '--window'),
    ('sweep --f-low 50 --f-high 40', '--f-high'),
    # the initial disturbance: a few plate thicknesses at most (1e300 was an overflow warning and
    # 'argmax of an empty sequence')
    ('lco --disturbance 1e300', '--disturbance'),
    ('lco --disturbance -11', '--disturbance'),
    # zero where zero means nothing (was a RuntimeWarning and rc 0)
    ('gust --mode harmonic --frequency-hz 0', '--frequency-hz'),
    ('gust --set periods=[1', '--set'),             # was a 49-line YAML traceback
    ('gust --amplitude-deg 1', '--amplitude-deg'),  # rsc-sweep has an amplitude table, no amplitude_deg
    ('gust --mode dryden --frequency-hz 5', '--frequency-hz'),
    ('sweep --f-high 0', '--f-high'),
    ('rms-vs-speed --workers 0', '--workers'),
    ('aero --ra abc', '--ra'),
    ('gust --amplitude-deg -1', '--amplitude-deg'),
    ('gust --rate 0', '--rate'),
    ('gust --duration -3', '--duration'),
    ('gust --chunk 0', '--chunk'),
    ('gust --airspeed fast', '--airspeed'),
    ('replay {file} --rate 0', '--rate'),
    ('replay {file} --rate nan', '--rate'),
    ('replay {file} --start-offset -1', '--start-offset'),
    ('import --csv {file} -o {tmp}/new --sample-rate 0', '--sample-rate'),
    ('bag2rrd {file} --serve --web-port 70000', '--web-port'),
    ('bag2rrd {file} --serve --bind 10.255.255.1', '--bind'),   # not an address of this machine
    ('bag2rrd {file} --serve --bind localhost:80', '--bind'),
    ('dashboard --bind abc', '--bind'),
    ('flutter --load-point middle', '--load-point'),
    ('calibrate {file} --params dampin_ratio', 'dampin_ratio'),
    ('calibrate {file} --params damping_ratio', 'not an MCAP file'),
    ('calibrate {file} --params damping_ratio --vibrometer-config /no/such.yaml', '--vibrometer-config'),
    ('calibrate {file} --params damping_ratio --airspeed -3', '--airspeed'),
    ('calibrate {file} --params damping_ratio --out {tmp}/o.txt', '--out'),
    ('calibrate {file} --params damping_ratio --bin-hz 0', '--bin-hz'),
    ('dashboard --domain-id abc', '--domain-id'),
    ('dashboard --domain-id 500', '--domain-id'),
    ('dashboard --mesh-fps 0', '--mesh-fps'),
    # paths: unwritable output, missing input
    ('flutter --plot /proc/x', '--plot'),
    ('flutter --plot {file}/sub', '--plot'),         # a path under a file
    ('modes --plot /proc/x', '--plot'),
    ('paper --out /proc/x', '--out'),
    ('gust --plot /proc/x/gust.png', '--plot'),
    ('report {file} --out /proc/x', '--out'),
    ('report /no/such/bag --out {tmp}/r', 'bag'),
    ('compare /no/such/bag {file} --out {tmp}/c', 'bag_a'),
    ('compare {here} {here} --out {file}', '--out'),  # a file where the directory should be
    ('flutter --config /no/such/plant.yaml', '--config'),
    ('flutter --structure {here}', '--structure'),   # a directory, not a file
    ('modes --config /no/such/structure.yaml', '--config'),
    ('gust --config /no/such/gust.yaml', '--config'),
    ('gust --mode playback --csv /no/such.csv', '--csv'),
    ('import --csv /no/such.csv -o {tmp}/new', '--csv'),
    ('import --csv {file} -o {file}', '--output'),    # exists already
    ('import --uff {file} -o /proc/x/bag', '--output'),
    ('import --csv {file} -o {tmp}/new --mapping /no/such.yaml', '--mapping'),
    ('import --csv {file} -o {tmp}/new --unit velocity=furlong/s', 'velocity'),
    ('export --uff /no/such/bag {tmp}/out.uff', '--uff'),
    ('export --uff {here} /proc/x/out.uff', '--uff'),
    ('replay /no/such/bag', 'bag'),
    ('bag2rrd /no/such/bag {tmp}/out.rrd', 'bag'),
    ('bag2rrd {file} {tmp}/out.txt', 'out'),         # not an .rrd
    ('bag2rrd {file} /proc/x/out.rrd', 'out'),
    ('dashboard --save /proc/x/out.rrd', '--save'),
    ('bag info /no/such/bag', '/no/such/bag'),
    ('bag repair /no/such/bag', '/no/such/bag'),
    ('launch {file} --domain-id 500', '--domain-id'),
    # argparse's own refusals: one line too, not a usage dump
    ('flutter --no-such-option', '--no-such-option'),
    ('report', 'bag'),
    ('doctor extra', 'extra'),
    # --- data tools (audit items 9-27): publish-test, replay, record, report, bag -------------------
    ('publish-test --rate 0', '--rate'),
    ('publish-test --rate nan', '--rate'),
    ('publish-test --types Nope', '--types'),
    ('publish-test --count -1', '--count'),
    ('publish-test --count 0', '--count'),
    ('publish-test --payload -1', '--payload'),
    ('publish-test --wait-subscribers -1', '--wait-subscribers'),
    ('record -o {tmp}/new --all --meta garbage', '--meta'),
    ('record -o {tmp}/new --all --chunk-messages 0', '--chunk-messages'),
    ('report {file} --out {tmp}/r --map /nonexistent.yaml', '--map'),   # checked whatever the bag
    ('report {file} --out {tmp}/r --map {file}', '--map'),               # not a channel map
    ('report {file} --out {tmp}/r --map {here}', '--map'),               # a directory
    ('compare {here} {here} --out {tmp}/c --map /nonexistent.yaml', '--map'),
    ('export --uff {file} {tmp}/o.uff --map /nonexistent.yaml', '--map'),
    # not a bag at all (not MCAP magic) is bad input for every command: exit 2 (was 1 for most)
    ('report {file} --out {tmp}/r', 'not an MCAP file'),
    ('modal {file}', 'not an MCAP file'),
    ('compare {file} {file} --out {tmp}/c', 'not an MCAP file'),
    ('export --uff {file} {tmp}/o.uff', 'not an MCAP file'),
    ('bag2rrd {file} {tmp}/o.rrd', 'not an MCAP file'),
    ('replay {file}', 'not an MCAP file'),
    ('bag info {file}', 'not an MCAP file'),
    ('bag repair {file}', 'not a bag directory'),
    ('replay {file} --rate 1e12', '--rate'),
    # --- end of the data tools' block -----------------------------------------------------------
]


def _run(line, env, tmp_path):
    args = line.format(file=FILE, here=HERE, tmp=tmp_path).split()
    return subprocess.run([sys.executable, '-m', 'deltawing_bringup.cli', *args], env=env, capture_output=True,
                          text=True, timeout=120, stdin=subprocess.DEVNULL)


def _run_here(line, tmp_path):
    """The same command line through cli.main in this process (what `./rig` runs after its set-up),
    stdout and stderr captured: no Python start-up per line, so the whole corpus takes seconds."""
    import contextlib
    import io
    import types

    from deltawing_bringup import cli
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            code = cli.main(line.format(file=FILE, here=HERE, tmp=tmp_path).split())
        except SystemExit as exc:   # what a process would exit with
            code = exc.code
    return types.SimpleNamespace(returncode=code, stdout=out.getvalue(), stderr=err.getvalue())


#: These go through real processes too (the one-line contract is the process's stderr and exit code).
IN_PROCESSES = ('flutter --speeds 60:5:1', 'replay {file} --rate 0', 'flutter --no-such-option')
#: Commands that start ROS before they refuse: only as processes (never rclpy in the test process).
PROCESS_ONLY = [
    ('ingest --map /no/such/map.yaml', 'no such file'),
    ('ingest --map {file}', 'not valid YAML'),
    ('daq-sim --map channel_map_emulated.yaml --synthetic garbage --duration 1', 'ROLE=sine:F_HZ:AMPLITUDE'),
    ('daq-sim --map channel_map_emulated.yaml --synthetic ldv_velocity=sine:10:0.05 --duration 0.0001',
     'not one sample'),
    ('daq-sim --map channel_map_emulated.yaml --bag /no/such/bag', '/no/such/bag'),
    ('daq-sim --map channel_map_emulated.yaml --synthetic ldv_velocity=sine:10:0.05 --duration 1 --drop 2',
     'drop'),
    # --- data tools (audit items 10, 11, 15): daq-sim and ingest, refused before ROS starts ------------
    ('daq-sim --map channel_map_emulated.yaml --synthetic nosuchrole=sine:5:1 --duration 1', 'nosuchrole'),
    ('daq-sim --map channel_map_emulated.yaml --synthetic gust_angle=sine:-5:1 --duration 1', 'F_HZ'),
    ('daq-sim --map channel_map_emulated.yaml --synthetic gust_angle=sine:nan:1 --duration 1', 'F_HZ'),
    ('daq-sim --map channel_map_emulated.yaml --synthetic gust_angle=sine:2000:1 --duration 1', 'Nyquist'),
    ('daq-sim --map channel_map_emulated.yaml --synthetic gust_angle=sine:5:inf --duration 1', 'AMPLITUDE'),
    ('daq-sim --map channel_map_emulated.yaml --bag {file} --port 0', '--port'),
    ('ingest --map channel_map_emulated.yaml --csv /nonexistent/x.csv', '--csv'),
    ('ingest --map channel_map_emulated.yaml --csv {file}', 'daq.source udp'),
    ('ingest --map channel_map_emulated_topics.yaml --port 56001', 'daq.source topics'),
    ('ingest --map channel_map_emulated.yaml --bind 999.1.1.1', '--bind'),
    # --- end of the data tools' block -----------------------------------------------------------
]


@pytest.fixture(scope='module')
def corpus(ros_domain_id, tmp_path_factory):
    """Every command line of BAD run once in this process (and IN_PROCESSES also as processes),
    in one temp dir: line -> result with returncode, stdout, stderr."""
    from deltawing_bringup.ros_env import private_env
    env, tmp = private_env(ros_domain_id), tmp_path_factory.mktemp('refusals')
    done = {b[0]: _run_here(b[0], tmp) for b in BAD}
    done.update({f'process: {line}': _run(line, env, tmp) for line in IN_PROCESSES})
    done.update({f'process: {line}': _run(line, env, tmp) for line, _ in PROCESS_ONLY})
    done['tmp'] = tmp
    return done


CASES = BAD + [(f'process: {line}', dict((b[0], b[1]) for b in BAD)[line]) for line in IN_PROCESSES] + \
    [(f'process: {line}', words.format(file=FILE)) for line, words in PROCESS_ONLY]


@pytest.mark.parametrize('line,names', CASES, ids=[b[0] for b in CASES])
def test_refused_in_one_line_exit_2(line, names, corpus):
    p, tmp_path = corpus[line], corpus['tmp']
    err_lines = p.stderr.splitlines()
    assert p.returncode == 2, (p.returncode, p.stdout, p.stderr)
    assert 'Traceback' not in p.stderr + p.stdout
    assert len(err_lines) == 1, p.stderr
    assert err_lines[0].startswith('rig ') and names in err_lines[0], err_lines[0]
    assert not os.path.exists(tmp_path / 'new') and not os.path.exists('/proc/x')


def test_a_negative_gust_amplitude_is_said_in_degrees(ros_env, tmp_path):
    """Given in deg, refused in deg (the analyses' library path used to say -0.01745... rad)."""
    p = _run('harmonic --amplitude-deg -1', ros_env, tmp_path)
    assert '-1 deg' in p.stderr and 'rad' not in p.stderr, p.stderr
    from gust_generator.sources.factory import build_source
    with pytest.raises(ValueError, match=r'got -1 deg \(-0\.0174533 rad\)'):
        build_source({'mode': 'harmonic', 'amplitude_deg': -1.0, 'frequency_hz': 5.0})


def test_the_corpus_is_big_enough():
    assert len(BAD) >= 30
    assert len({b[0].split()[0] for b in BAD}) >= 12   # across the commands


# -- the checks on their own ----------------------------------------------------------------------

def test_parse_range_values_as_before():
    assert T.parse_range('5:60:1') == [5.0 + k for k in range(56)]
    assert T.parse_range('0.5:40:0.5')[-1] == 40.0 and len(T.parse_range('0.5:40:0.5')) == 80
    assert T.parse_range('1, 10,20') == [1.0, 10.0, 20.0]
    assert T.range_of('Hz', 0.0)('0,1,10,20') == '0,1,10,20'   # the text goes on to the command


@pytest.mark.parametrize('text,why', [
    ('60:5:1', 'START must be < STOP'), ('5:5:1', 'START must be < STOP'), ('5:60:0', 'STEP'),
    ('5:60:-1', 'STEP'), ('a:b:c', 'START:STOP:STEP'), ('1:2:3:4', 'START:STOP:STEP'), ('', 'expected'),
    ('inf:5:1', 'finite'), ('0:1e9:1', 'more than'), ('1,nan', 'finite')])
def test_parse_range_refusals(text, why):
    with pytest.raises(T.OptionError, match=why):
        T.parse_range(text)
    with pytest.raises(ValueError):   # OptionError is a ValueError: library callers catch it so
        T.parse_range(text)


def test_numbers():
    assert T.amplitude_deg('0.75') == 0.75 and T.amplitude_deg('0') == 0.0
    assert T.port('9090') == 9090 and T.positive_int('3') == 3
    for fn, text, why in ((T.amplitude_deg, '-1', '>= 0 deg'), (T.positive_float, '0', '> 0'),
                          (T.seconds, 'nan', 'finite'), (T.port, '0', '>= 1'), (T.port, '1.5', 'whole'),
                          (T.hertz, 'fast', 'number in Hz')):
        with pytest.raises(T.OptionError, match=why):
            fn(text)
    assert math.isfinite(T.finite_float('-3'))


def test_output_probes_leave_no_trace(tmp_path):
    target = tmp_path / 'a' / 'b' / 'c'
    assert T.output_dir(str(target)) == str(target)
    assert not (tmp_path / 'a').exists()                # the probe removed what it created
    assert T.output_file('.rrd')(str(target / 'x.rrd'))
    assert not (tmp_path / 'a').exists()
    (tmp_path / 'f').write_text('x')
    for bad in (str(tmp_path / 'f'), str(tmp_path / 'f' / 'sub'), '/proc/x', '/proc/x/y'):
        with pytest.raises(T.OptionError):
            T.output_dir(bad)
    with pytest.raises(T.OptionError, match='is a directory'):
        T.output_file()(str(tmp_path))
    with pytest.raises(T.OptionError, match='exists already'):
        T.new_output_dir(str(tmp_path))


def test_bind_address():
    assert T.bind_address('127.0.0.1') == '127.0.0.1' and T.bind_address('0.0.0.0') == '0.0.0.0'
    for bad in ('localhost', '127.0.0.1:80', '10.255.255.1', '999.1.1.1'):
        with pytest.raises(T.OptionError):
            T.bind_address(bad)
    with socket.socket() as s:
        s.bind(('127.0.0.1', 0))   # the check binds port 0: it never takes a port a server needs


# -- the dispatcher: unknown commands, Ctrl-C ------------------------------------------------------

def test_unknown_command_is_one_line_with_a_close_match(tmp_path):
    for line, hint in (('nosuchcmd', None), ('fluter', "did you mean 'flutter'?")):
        p = _run_here(line, tmp_path)
        assert p.returncode == 2 and len(p.stderr.splitlines()) == 1, p.stderr
        assert p.stderr.startswith(f"rig: unknown command '{line}'") and 'rig --help' in p.stderr
        assert (hint in p.stderr) if hint else 'did you mean' not in p.stderr


def test_keyboard_interrupt_is_one_line_exit_130(monkeypatch, tmp_path):
    from delta_wing_sim.analyses import flutter

    def interrupted(args):
        raise KeyboardInterrupt
    monkeypatch.setattr(flutter, 'run', interrupted)
    try:
        p = _run_here('flutter', tmp_path)
    except KeyboardInterrupt:   # let through by main (the old code): a failure, not pytest's stop
        pytest.fail('KeyboardInterrupt escaped cli.main')
    assert p.returncode == 130 and p.stderr == 'rig flutter: interrupted\n', p.stderr


def test_ctrl_c_on_a_running_command_is_one_line_exit_130(ros_env):
    """SIGINT to a real `rig gust` process (a long record) while it runs: one line, exit 130."""
    from rigtest.procs import interrupt
    code, out, err = interrupt(['gust', '--mode', 'dryden', '--duration', '200000'], 4.0, ros_env)
    assert code == 130 and err == 'rig gust: interrupted\n', (code, err[-2000:])


# -- the new checks on their own -------------------------------------------------------------------

@pytest.mark.parametrize('text,why', [
    ('20,20,20', 'distinct and increasing'), ('30,20,10', 'distinct and increasing'),
    ('20', 'at least 2'), ('20:40:100', 'STEP <= STOP - START'), ('50:70:1', '<= 60 m/s')])
def test_speed_grid_refusals(text, why):
    with pytest.raises(T.OptionError, match=why):
        T.speed_grid(text)


def test_speed_grid_and_list_accept():
    assert T.speed_grid('20,40') == '20,40' and T.speed_grid('5:60:1') == '5:60:1'
    assert T.speed_list('20') == '20'
    assert T.airspeed('60') == 60.0
    with pytest.raises(T.OptionError, match='<= 60 m/s'):
        T.airspeed('60.5')


def test_memory_check():
    have = T.available_memory_bytes()
    assert have is None or have > 0
    T.check_fits_memory('--duration', 1000, 8)          # 8 kB fits anywhere
    with pytest.raises(T.OptionError, match=r'^--duration: .* more than the .* available'):
        T.check_fits_memory('--duration', 1e18, 8)
