"""The analysis commands at the edges of what their options accept (audit of issue 14): no Python
warning or traceback ever reaches the user, a search that finds nothing says so in words, a run
that cannot finish ends with its reason on one line and a non-zero exit.

Each case is a real `python -m deltawing_bringup.cli ...` process (a warning printed by numpy is
only visible on a process's stderr), two at a time.
"""
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor

import pytest

# (command line, exit code, text stdout must contain, text the one stderr line must contain or None
# for an empty stderr)
CASES = [
    # a grid below flutter: 'no flutter in 20-30 m/s', not 'flutter speed None m/s' (and --plot
    # formatted None with :.2f)
    ('flutter --speeds 20:30:5 --no-full --plot {tmp}/f', 0, 'no flutter in 20-30 m/s', None),
    # g0 = 0: zero response, no 0/0 ('invalid value encountered in scalar divide')
    ('harmonic --amplitude-deg 0 --freqs 5,10 --settle 0 --measure 0.1 --plot {tmp}/h', 0, 'up peak 0.0000', None),
    ('gust --mode harmonic --set frequency_hz=0', 0, 'harmonic:', None),
    # edges of the ranges
    ('lco --speed 60 --duration 0.002 --window 0.002', 0, 'U = 60', None),
    ('lco --speed 60 --disturbance 10 --duration 1 --window 1', 0, '(ok)', None),
    ('lco --disturbance 0 --duration 1 --window 0.5 --plot {tmp}/l', 0, 'no oscillation', None),
    ('harmonic --amplitude-deg 10 --freqs 5 --settle 0.2 --measure 0.1', 0, 'up peak', None),
    ('sweep --amplitude-deg 0 --duration 0.5 --plot {tmp}/s', 0, 'envelope peak 0.0000', None),
    ('gust --rate 1e6 --duration 0.01', 0, '10000 samples', None),
    ('gust --chunk 1000000000000', 0, 'rsc-sweep:', None),   # was ArrayMemoryError (7 TiB)
    # runs that cannot finish: their reason, exit 1 (harmonic was 'All-NaN slice encountered',
    # lco and sweep exit 0)
    ('lco --linear --speed 60 --duration 3 --window 1', 1, 'divergence bound', 'rig lco: the run stopped'),
    ('harmonic --linear --speed 60 --freqs 5,10', 1, 'none (stopped)', 'rig harmonic: the run stopped'),
    ('sweep --linear --speed 60', 1, 'divergence bound', 'rig sweep: the run stopped'),
    # more modes than the lattice has (was clipped to 525 and reported as R_a = 100000)
    ('aero --ra 100000', 2, '', 'rig aero: --ra: the lattice has 525'),
    ('aero --ra 525', 0, 'R_a = 525', None),
]


@pytest.fixture(scope='module')
def results(tmp_path_factory):
    tmp = tmp_path_factory.mktemp('edges')

    def run(line):
        return subprocess.run([sys.executable, '-m', 'deltawing_bringup.cli',
                               *line.format(tmp=tmp).split()], capture_output=True, text=True,
                              timeout=300, stdin=subprocess.DEVNULL)
    with ThreadPoolExecutor(2) as pool:
        return dict(zip((c[0] for c in CASES), pool.map(run, (c[0] for c in CASES))))


@pytest.mark.parametrize('line,code,out,err', CASES, ids=[c[0] for c in CASES])
def test_edges_without_warnings(line, code, out, err, results):
    p = results[line]
    assert 'Warning' not in p.stderr and 'Traceback' not in p.stderr, p.stderr[-3000:]
    assert p.returncode == code, (p.returncode, p.stdout[-500:], p.stderr[-2000:])
    assert out in p.stdout, p.stdout[-1000:]
    if err is None:
        assert p.stderr == '', p.stderr[-2000:]
    else:
        assert len(p.stderr.splitlines()) == 1 and err in p.stderr, p.stderr[-2000:]


def test_ctrl_c_stops_a_long_run_at_once():
    """A long lco run (one compiled plant call used to hold Ctrl-C for the whole run, ~1 min here,
    then a KeyboardInterrupt traceback): SIGINT while it runs ends it within seconds, one line, 130."""
    import time
    from rigtest.procs import interrupt
    t0 = time.monotonic()
    code, out, err = interrupt(['lco', '--duration', '20000', '--window', '1'], 6.0)
    assert code == 130 and err == 'rig lco: interrupted\n', (code, err[-2000:])
    assert time.monotonic() - t0 < 16.0      # 6 s before the Ctrl-C, then within 10 s
