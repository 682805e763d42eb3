"""Node states and record status: the constants of RigStatus.msg and VibrometerRecord.msg, ROS-free.

tests/unit/test_contract.py checks that these equal the generated message constants.
"""
import enum


class State(enum.IntEnum):
    """RigStatus.state."""
    IDLE = 0
    RUNNING = 1
    SWEEPING = 2
    DIVERGED = 3
    FAULT = 4
    HOLDING = 5   # a source waits on purpose (batch timeline hold): not a stall, not finished
    WARNING = 6   # working, but something is off (the twin disagrees with the tunnel, the follower lags)


#: States in which a node is still working on its stream.
ACTIVE = frozenset({State.RUNNING, State.SWEEPING, State.HOLDING, State.WARNING})
#: States that end a run (with the node's reason).
FAILED = frozenset({State.DIVERGED, State.FAULT})


class RecordStatus(enum.IntEnum):
    """VibrometerRecord.status / ScanPointResult.status."""
    VALID = 0
    OVERRANGE = 1
    INVALIDATED = 2


RECORD_STATUS_NAMES = {s: s.name.lower() for s in RecordStatus}
