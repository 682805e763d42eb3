"""The test run's temp-file hygiene (tests/conftest.py): every launch gets a log dir in the run's
temp dir, TMPDIR points there, a test that leaves a rig-* dir behind fails, and a passing run
leaves nothing in the system temp dir."""
import os
import shutil
import subprocess
import sys
import tempfile
import textwrap

from rigtest import rig

TESTS = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def test_temp_dir_and_launch_log_dir_are_the_runs(tmp_path):
    """Reference: TMPDIR as conftest set it; tmp_path and every launch log dir inside it."""
    run_dir = os.environ['TMPDIR']
    assert os.path.basename(run_dir).startswith('rig-tests-') and tempfile.gettempdir() == run_dir
    assert str(tmp_path).startswith(run_dir + os.sep)
    args = rig.with_log_dir(['launch', 'scenario.yaml', '--record', 'bag'])
    log_dir = args[args.index('--log-dir') + 1]
    assert args[:4] == ['launch', 'scenario.yaml', '--record', 'bag']
    assert os.path.isdir(log_dir) and log_dir.startswith(os.path.join(run_dir, 'launch-logs') + os.sep)
    assert 'test_temp_dir_and_launch_log_dir_are_the_runs' in os.path.basename(log_dir)
    assert rig.with_log_dir(['launch', 's.yaml', '--log-dir', 'x']) == ['launch', 's.yaml', '--log-dir', 'x']
    assert rig.with_log_dir(['replay', 'bag']) == ['replay', 'bag']


def _inner_run(tmp_path, body, mkdir=True):
    """pytest in a subprocess on one test file, with this suite's conftest; TMPDIR = tmp_path/'sys'
    (the inner run's 'system temp dir')."""
    d = tmp_path / 'inner'
    d.mkdir()
    shutil.copy(os.path.join(TESTS, 'conftest.py'), d / 'conftest.py')
    (d / 'pytest.ini').write_text(f'[pytest]\npythonpath = {TESTS}\naddopts = -p no:cacheprovider\n')
    (d / 'test_inner.py').write_text(textwrap.dedent(body))
    system_tmp = tmp_path / 'sys'
    system_tmp.mkdir(exist_ok=not mkdir)
    env = dict(os.environ, TMPDIR=str(system_tmp))
    env.pop('PYTEST_CURRENT_TEST', None)
    out = subprocess.run([sys.executable, '-m', 'pytest', '-q', '-p', 'no:randomly', str(d)], cwd=d, env=env,
                         capture_output=True, text=True, timeout=120)
    return out, sorted(os.listdir(system_tmp))


def test_a_test_that_leaves_a_launch_dir_fails(tmp_path):
    """Reference: the inner run's outcome: the leaking test errors naming the dir; the failed run
    leaves nothing in the system temp dir."""
    out, left = _inner_run(tmp_path, """
        import tempfile

        def test_leaks():
            tempfile.mkdtemp(prefix='rig-launch-leaky-')

        def test_clean(tmp_path):
            (tmp_path / 'x').write_text('x')
        """)
    assert out.returncode == 1, out.stdout + out.stderr
    assert 'ERROR test_inner.py::test_leaks' in out.stdout and 'rig-launch-leaky-' in out.stdout
    assert ' 1 error' in out.stdout and 'failed' not in out.stdout   # test_clean passed
    assert left == [] and 'RIG_KEEP_TEST_TMP=1 keeps it' in out.stdout


def test_a_clean_run_leaves_nothing_in_the_system_temp_dir(tmp_path):
    """Reference: an empty system temp dir after a passing run whose tests wrote into tmp_path, a
    launch log dir and a third-party-style scratch dir in TMPDIR (listed, removed)."""
    out, left = _inner_run(tmp_path, """
        import os
        import tempfile

        from rigtest import rig

        def test_writes(tmp_path):
            (tmp_path / 'x').write_text('x')
            args = rig.with_log_dir(['launch', 's.yaml'])
            open(os.path.join(args[-1], 'node.log'), 'w').close()
            os.mkdir(os.path.join(tempfile.gettempdir(), 'scratch-space'))
        """)
    assert out.returncode == 0, out.stdout + out.stderr
    assert 'scratch-space' in out.stdout
    assert left == []


def test_a_killed_runs_dir_is_removed_by_the_next_run(tmp_path):
    """Reference: a rig-tests-* dir whose .pid names no running process (a run killed before its
    end) is gone after the next run; one whose process runs (this one's) stays."""
    stale = tmp_path / 'sys' / 'rig-tests-killed'
    live = tmp_path / 'sys' / 'rig-tests-live'
    for d, pid in ((stale, 2 ** 22 + 1), (live, os.getpid())):   # above Linux's pid_max: never running
        (d / 'pytest').mkdir(parents=True)
        (d / '.pid').write_text(str(pid))
    out, left = _inner_run(tmp_path, """
        def test_nothing():
            pass
        """, mkdir=False)
    assert out.returncode == 0, out.stdout + out.stderr
    assert left == ['rig-tests-live']
