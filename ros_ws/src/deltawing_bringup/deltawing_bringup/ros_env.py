"""The ROS 2 environment the rig runs in: a private DDS domain with discovery kept on localhost.

Every launcher run and every test picks its own ROS_DOMAIN_ID, so concurrent runs never see each
other, and ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST keeps DDS traffic on the loopback interface.
"""
import os
import random

# Domain IDs 0..101 are safe for Fast DDS' default port mapping on Linux (ROS 2 docs, "The
# ROS_DOMAIN_ID": larger ones collide with the ephemeral ports or exceed the port range).
DOMAIN_ID_MAX = 101
DOMAIN_ID_RANGE = (1, DOMAIN_ID_MAX)   # where a free one is picked (0 is everybody's default)


def domain_error(value) -> str:
    """'' if value is a domain id the rig uses, else why not (one line)."""
    try:
        n = int(str(value).strip())
    except ValueError:
        return f'a ROS domain id is a whole number in 0..{DOMAIN_ID_MAX}, got {value!r}'
    if not 0 <= n <= DOMAIN_ID_MAX:
        return (f'a ROS domain id must be in 0..{DOMAIN_ID_MAX} (the ids whose DDS ports are valid on Linux), '
                f'got {n}')
    return ''


def requested_domain_id(option=None, environ=None):
    """The domain a command was asked for: --domain-id, else $ROS_DOMAIN_ID, else None (pick one).

    ValueError (one line) when the value is not a valid domain id."""
    environ = os.environ if environ is None else environ
    for value, what in ((option, '--domain-id'), (environ.get('ROS_DOMAIN_ID') or None, 'ROS_DOMAIN_ID')):
        if value is not None:
            if domain_error(value):
                raise ValueError(f'{what} {value}: {domain_error(value)}')
            return int(value)
    return None


def pick_domain_id(rng=None) -> int:
    """Pick a domain id at random from the safe range (the caller owns it for its run).

    $RIG_DOMAIN_RANGE ('LO-HI') narrows it, so runs side by side (test workers) never pick alike."""
    rng = rng or random.SystemRandom()
    lo, hi = DOMAIN_ID_RANGE
    if os.environ.get('RIG_DOMAIN_RANGE'):
        a, _, b = os.environ['RIG_DOMAIN_RANGE'].partition('-')
        lo, hi = max(lo, int(a)), min(hi, int(b))
    return rng.randint(lo, hi)


def private_env(domain_id=None, base=None) -> dict:
    """Environment for a child process: the given (or a fresh) domain, localhost-only discovery."""
    env = dict(os.environ if base is None else base)
    env['ROS_DOMAIN_ID'] = str(pick_domain_id() if domain_id is None else int(domain_id))
    env['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    env.setdefault('RMW_IMPLEMENTATION', 'rmw_fastrtps_cpp')
    env['PYTHONUNBUFFERED'] = '1'
    return env


LOCK_DIR = os.path.join('/tmp', 'deltawing-rig-domains')   # fixed: every user's runs on this host see it


class DomainLock:
    """A run's claim on its domain on this host: an flock the kernel drops when the launcher dies.

    DDS discovery alone can miss a run that has just started on a loaded machine (seen in CI: a
    second run joined a domain 1.5 s of probing had found empty); the lock cannot be missed."""

    def __init__(self, domain_id: int, lock_dir: str = LOCK_DIR):
        self.domain_id = int(domain_id)
        self.path = os.path.join(lock_dir, f'{self.domain_id}.lock')
        self.fd = None

    def acquire(self) -> str:
        """'' if this process now holds the domain, else who holds it ('launcher pid N')."""
        import fcntl
        os.makedirs(os.path.dirname(self.path), exist_ok=True)
        try:
            os.chmod(os.path.dirname(self.path), 0o1777)
        except OSError:
            pass   # made by another user: already shared
        fd = os.open(self.path, os.O_RDWR | os.O_CREAT | os.O_CLOEXEC, 0o666)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            holder = os.read(fd, 64).decode(errors='replace').strip() or '?'
            os.close(fd)
            return f'launcher pid {holder}'
        os.ftruncate(fd, 0)
        os.write(fd, str(os.getpid()).encode())
        self.fd = fd
        return ''

    def release(self):
        if self.fd is not None:
            os.close(self.fd)
            self.fd = None
