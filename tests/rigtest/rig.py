"""Run ./rig subcommands as separate processes on the test's private ROS domain."""
import os
import re
import tempfile

from rigtest.procs import start

TOP = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

#: Where `rig launch` started here writes its node logs when the test gives no --log-dir: set by
#: tests/conftest.py to a directory of the test run's temp dir (removed with it); None: the
#: launcher's own default (a new rig-launch-* dir in the system temp dir, left there).
LOG_ROOT = None


def launch_log_dir() -> str:
    """A new directory under LOG_ROOT named after the running test (PYTEST_CURRENT_TEST)."""
    test = os.environ.get('PYTEST_CURRENT_TEST', 'launch').split(' ')[0].rsplit('::', 1)[-1]
    os.makedirs(LOG_ROOT, exist_ok=True)
    return tempfile.mkdtemp(prefix=re.sub(r'[^A-Za-z0-9_.-]+', '_', test)[:80] + '-', dir=LOG_ROOT)


def with_log_dir(args):
    """args of a `launch` with --log-dir added when it has none (and LOG_ROOT is set)."""
    args = list(args)
    if args and args[0] == 'launch' and LOG_ROOT and not any(a == '--log-dir' or a.startswith('--log-dir=')
                                                             for a in args):
        args += ['--log-dir', launch_log_dir()]
    return args


def rig(args, env, **kw):
    """Popen `python -m deltawing_bringup.cli ARGS` (what ./rig runs after its set-up check);
    a launch without --log-dir gets one in the test run's temp dir, and one without --domain-id
    picks its own free domain (the launcher honours $ROS_DOMAIN_ID, which would put every launch
    of the test run on the test run's domain)."""
    if args and args[0] == 'launch' and '--domain-id' not in args and 'ROS_DOMAIN_ID' in env:
        env = {k: v for k, v in env.items() if k != 'ROS_DOMAIN_ID'}
    return start(['-m', 'deltawing_bringup.cli', *with_log_dir(args)], env, **kw)
