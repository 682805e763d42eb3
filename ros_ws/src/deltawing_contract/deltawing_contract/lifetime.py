"""A rig process dies with the launcher that started it, whatever kills the launcher (no ROS).

The launcher puts every child in its own process group (so it can signal a node and its children)
and names itself in RIG_LAUNCHER_PID. Each node calls ``die_with_parent()`` first thing: Linux then
sends SIGTERM to the node when the launcher dies, even by SIGKILL, so no graph is left orphaned
(a node stops cleanly on SIGTERM; the recorder finalises its bag).
"""
import ctypes
import os
import signal

ENV = 'RIG_LAUNCHER_PID'
PR_SET_PDEATHSIG = 1   # linux/prctl.h


def die_with_parent(sig: int = signal.SIGTERM) -> bool:
    """Arm the parent-death signal when started by the launcher; True if armed."""
    parent = os.environ.get(ENV)
    if not parent:
        return False
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        if libc.prctl(PR_SET_PDEATHSIG, int(sig), 0, 0, 0) != 0:
            return False
    except (OSError, AttributeError):   # not Linux: the launcher's own cleanup still runs
        return False
    if os.getppid() != int(parent):      # the launcher died before we armed it
        os.kill(os.getpid(), sig)
    return True
