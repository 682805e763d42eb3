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
