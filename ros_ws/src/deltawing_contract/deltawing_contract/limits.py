"""Limits and geometry shared by the plant, the gust generator, the vibrometer and the tools.

Physical parameters of the model live in delta_wing_sim/config (structure.yaml, plant.yaml); what
is here is the handful of facts several packages must agree on without reading those files.
"""

#: Rig brief: the tunnel reaches about 45 m/s; the plant (and so the graph) refuses more than this.
MAX_AIRSPEED_MPS = 60.0

#: Physics brief s.1: root chord c = 15 in and span L = c.
ROOT_CHORD_M = 0.381
SPAN_M = 0.381

#: Physics brief s.3: km = kn = 15 lattice boxes per chord and per span; dx = c / 15.
LATTICE_BOXES = 15
BOX_LENGTH_M = ROOT_CHORD_M / LATTICE_BOXES

#: Scanning vibrometer: the largest scan a request may set (a 64 x 64 grid; the mode values at the
#: points are computed in the node's executor, so this also bounds how long a request may block
#: it) and the longest dwell (2**20 samples = 68 min at 256 Hz, 8 MB per record).
MAX_SCAN_POINTS = 4096
MAX_GRID_SIDE = 64
MAX_DWELL_SAMPLES = 2 ** 20

#: End of a stream: how long a source waits for its readers' acknowledgements before it says so.
ACK_TIMEOUT_S = 30.0

#: Fast DDS 2.14's shared-memory segment per participant (SharedMemTransport shm_default_segment_size,
#: 512 KiB; seen here as a 549408-byte /dev/shm file). rmw_fastrtps sets the transports itself under
#: ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST, so an XML profile cannot enlarge it (checked here). A burst
#: of messages larger than this cannot be in the segment at once: the samples that do not fit are
#: resent at the writer's next heartbeat, 100 ms later (bench/bench_ingest.py: 696 KiB bursts, a tail in
#: 100 ms steps; 348 KiB bursts, none).
SHM_SEGMENT_BYTES = 512 * 1024


def airspeed_error(U) -> str:
    """'' if U [m/s] is an airspeed the rig runs at, else why not (one line)."""
    try:
        U = float(U)
    except (TypeError, ValueError):
        return f'airspeed must be a number in m/s, got {U!r}'
    if not 0.0 < U <= MAX_AIRSPEED_MPS:   # also refuses NaN
        return f'airspeed must be finite and in (0, {MAX_AIRSPEED_MPS:g}] m/s, got {U:g}'
    return ''
