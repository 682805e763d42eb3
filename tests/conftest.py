"""Session-wide fixtures: one private ROS domain per test run, localhost-only discovery, and one
temp dir per run that nothing outlives.

Temp files: the run gets its own directory (rig-tests-XXXX in the system temp dir). TMPDIR points
into it for this process and every process a test starts, pytest's tmp_path lives in it, and every
`rig launch` a test starts through rigtest.rig gets a --log-dir in it. After each test, an entry the
test left directly in that directory (a launcher's rig-launch-* work dir, a rig-chromium-* profile:
the project's `rig-` names) fails the test; other leftovers (third-party scratch dirs) are removed
and listed in the summary. At the end the directory is removed, whatever the outcome (a failing
test's assertion carries the process output); RIG_KEEP_TEST_TMP=1 keeps it and names it. A run
that was killed before its end leaves its directory behind: the next run removes it (its .pid
names a process that no longer runs).
"""
import os
import shutil
import tempfile

import pytest

from deltawing_bringup.ros_env import pick_domain_id, private_env

PROJECT_PREFIX = 'rig-'   # temp names the project's code and test helpers create
_RUN = {'dir': None, 'others': []}


@pytest.hookimpl(tryfirst=True)
def pytest_configure(config):
    """Before pytest sets up tmp_path: this run's temp dir, TMPDIR and pytest's basetemp in it."""
    if _RUN['dir'] is not None:
        return
    _remove_stale_runs(tempfile.gettempdir())
    run_dir = tempfile.mkdtemp(prefix='rig-tests-')
    with open(os.path.join(run_dir, '.pid'), 'w') as f:
        f.write(str(os.getpid()))
    _RUN['dir'] = run_dir
    os.environ['TMPDIR'] = run_dir
    tempfile.tempdir = None          # gettempdir() reads TMPDIR again
    if not config.option.basetemp or os.environ.get('PYTEST_XDIST_WORKER'):
        # a pytest-xdist worker gets its own run dir inside the controller's, its tmp_path in it
        config.option.basetemp = os.path.join(run_dir, 'pytest')
    from rigtest import rig
    rig.LOG_ROOT = os.path.join(run_dir, 'launch-logs')


def _remove_stale_runs(system_tmp) -> None:
    """Remove the run dirs of killed runs: rig-tests-* whose .pid names no running process."""
    for name in os.listdir(system_tmp):
        path = os.path.join(system_tmp, name)
        if not name.startswith('rig-tests-') or not os.path.isfile(os.path.join(path, '.pid')):
            continue
        try:
            with open(os.path.join(path, '.pid')) as f:
                os.kill(int(f.read().strip()), 0)
        except ProcessLookupError:
            shutil.rmtree(path, ignore_errors=True)
        except (OSError, ValueError):
            pass


def _kept() -> set:
    """Entries of the run dir that are ours by design (pid, pytest's tmp_path root, launch logs)."""
    return {'.pid', 'pytest', 'launch-logs'}


def _new_entries(before: set) -> list:
    run_dir = _RUN['dir']
    return sorted(set(os.listdir(run_dir)) - before - _kept()) if run_dir and os.path.isdir(run_dir) else []


def _remove(names) -> None:
    for name in names:
        path = os.path.join(_RUN['dir'], name)
        if os.path.isdir(path) and not os.path.islink(path):
            shutil.rmtree(path, ignore_errors=True)
        else:
            try:
                os.unlink(path)
            except OSError:
                pass


def pytest_sessionfinish(session, exitstatus):
    run_dir = _RUN['dir']
    if not run_dir or not os.path.isdir(run_dir):
        return
    left = _new_entries(set())
    ours = [n for n in left if n.startswith(PROJECT_PREFIX)]
    if ours:   # left by a session- or module-scoped fixture's teardown
        _RUN['others'].append(f'(session end) {", ".join(ours)}: the project\'s temp dirs left behind')
        session.exitstatus = pytest.ExitCode.TESTS_FAILED
    if os.environ.get('RIG_KEEP_TEST_TMP') == '1':
        _RUN['kept'] = True
        _remove(['.pid'])   # kept on purpose: not a killed run's, later runs leave it alone
    else:
        shutil.rmtree(run_dir, ignore_errors=True)


def pytest_terminal_summary(terminalreporter):
    if _RUN['others']:
        terminalreporter.section('temp files left by tests (removed)')
        for line in _RUN['others']:
            terminalreporter.write_line(line)
    if _RUN.get('kept'):
        terminalreporter.write_line(f'test temp dir kept (launch logs, tmp_path): {_RUN["dir"]}')
    elif terminalreporter.stats.get('failed') or terminalreporter.stats.get('error'):
        terminalreporter.write_line('test temp dir removed; RIG_KEEP_TEST_TMP=1 keeps it (launch logs, tmp_path)')


def _worker_domains():
    """Under pytest-xdist each worker gets its own slice of domain ids (RIG_DOMAIN_RANGE, read by
    ros_env.pick_domain_id): launches of two workers running side by side never pick the same."""
    worker, count = os.environ.get('PYTEST_XDIST_WORKER'), int(os.environ.get('PYTEST_XDIST_WORKER_COUNT') or 1)
    if not worker or count < 2:
        return
    k, width = int(worker.lstrip('gw') or 0), 101 // count
    os.environ['RIG_DOMAIN_RANGE'] = f'{1 + k * width}-{(k + 1) * width}'


_worker_domains()


@pytest.fixture(scope='session')
def ros_domain_id():
    """A ROS_DOMAIN_ID owned by this test run (the same for every test of the run)."""
    return int(os.environ.get('RIG_TEST_DOMAIN_ID') or pick_domain_id())


@pytest.fixture
def ros_env(ros_domain_id):
    """Environment for node processes started by a test: private domain, localhost discovery."""
    return private_env(ros_domain_id)


@pytest.fixture(autouse=True)
def _reap_processes(request):
    """After each test: stop any process it started and left running (tests/rigtest/procs.py),
    then fail the test if it left one of the project's temp dirs (rig-launch-*, rig-chromium-*)
    in the run's temp dir; other leftovers are removed and listed in the summary."""
    run_dir = _RUN['dir']
    before = set(os.listdir(run_dir)) if run_dir and os.path.isdir(run_dir) else set()
    yield
    from rigtest.procs import reap
    reap()
    left = _new_entries(before)
    if not left:
        return
    _remove(left)
    ours = [n for n in left if n.startswith(PROJECT_PREFIX)]
    others = [n for n in left if not n.startswith(PROJECT_PREFIX)]
    if others:
        _RUN['others'].append(f'{request.node.nodeid}: {", ".join(others)}')
    if ours:
        pytest.fail(f'the test left {", ".join(ours)} in the temp dir {run_dir} (give launches a --log-dir '
                    'under tmp_path, remove what the test creates)', pytrace=False)
