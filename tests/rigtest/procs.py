"""Start and stop node processes for multi-process tests (real processes, real DDS)."""
import os
import signal
import subprocess
import sys

TESTS_DIR = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def python_env(env):
    """env plus the tests directory on PYTHONPATH (so peer scripts can import rigtest)."""
    env = dict(env)
    env['PYTHONPATH'] = os.pathsep.join(p for p in (TESTS_DIR, env.get('PYTHONPATH')) if p)
    return env


_STARTED = []   # every process a test started, for reap()


def start(args, env, **kw):
    """Popen a Python module or script in its own process group, output captured as text."""
    p = subprocess.Popen([sys.executable, *args], env=python_env(env), stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True, start_new_session=True, **kw)
    _STARTED.append(p)
    return p


def reap():
    """Stop what a test left running (it failed or timed out before its own stop): SIGINT lets a
    launcher stop its nodes cleanly; without this an orphaned graph runs on and loads the machine
    for every later test. Returns the number of processes it had to stop."""
    left = [p for p in _STARTED if p.poll() is None]
    for p in left:
        stop(p, timeout=30.0)
    _STARTED.clear()
    return len(left)


def stop(proc, timeout=10.0):
    """SIGINT, then SIGKILL if it does not exit; returns (returncode, stdout, stderr)."""
    if proc.poll() is None:
        os.killpg(proc.pid, signal.SIGINT)
    try:
        out, err = proc.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        out, err = proc.communicate()
    return proc.returncode, out, err


def interrupt(argv, after_s, env=None, timeout=60.0):
    """Run a real `rig` command, send it SIGINT (Ctrl-C) after after_s, return (code, stdout, stderr).

    The child gets SIGINT back at its default: a pytest-xdist worker ignores SIGINT and a child
    inherits an ignored signal, so Python would install no KeyboardInterrupt handler and the
    Ctrl-C would be lost (seen in make test: the command ran to its end). Killed if it outlives
    the timeout."""
    import time
    p = subprocess.Popen([sys.executable, '-m', 'deltawing_bringup.cli', *argv], env=env, text=True,
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, stdin=subprocess.DEVNULL,
                         preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    time.sleep(after_s)
    p.send_signal(signal.SIGINT)
    try:
        out, err = p.communicate(timeout=timeout)
    finally:
        p.kill()
    return p.returncode, out, err

