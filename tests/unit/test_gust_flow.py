"""gust_generator.flow.FlowControl alone, on a fake clock: the rules the node used to hold inline.

Reference: the stream's own sample arithmetic (GustStream.index_at / time_of) and the brief's
lockstep rule (never more than the window beyond the plant's progress)."""
from deltawing_contract.gate import StartGate

from gust_generator.flow import NO_PLANT_WAIT_S, FlowControl
from gust_generator.stream import GustStream

HARMONIC = {'mode': 'harmonic', 'frequency_hz': 10.0, 'amplitude_deg': 0.75}
FS = 20.0 / (0.381 / 15)


def _flow(clock, **kw):
    stream = GustStream(HARMONIC, FS, 64, kw.pop('duration_s', None))
    return stream, FlowControl(stream, clock=lambda: clock[0], **kw)


def test_back_pressure_window_is_never_exceeded():
    clock = [0.0]
    stream, flow = _flow(clock, window=256, resume=False)
    out = []
    for step in range(50):
        while (c := flow.next_chunk(readers=1, plant_present=True)) is not None:
            out.append(c)
            assert stream.ahead_of(flow.consumed) <= 256
        flow.on_progress(out[-1]['first_sample_index'] + 64 - 128)   # the plant lags two chunks
    firsts = [c['first_sample_index'] for c in out]
    assert firsts == list(range(0, 64 * len(out), 64)) and len(out) > 40


def test_gate_then_resume_wait_then_start():
    clock = [0.0]
    _, flow = _flow(clock, gate=StartGate(2), resume=True, resume_wait_s=1.5)
    assert flow.next_chunk(readers=1, plant_present=True) is None      # gate closed
    assert flow.next_chunk(readers=2, plant_present=True) is None      # gate open, waiting for progress
    clock[0] = 1.4
    assert flow.next_chunk(readers=2, plant_present=True) is None
    clock[0] = 1.5
    assert flow.next_chunk(readers=2, plant_present=True)['first_sample_index'] == 0
    _, alone = _flow([0.0], resume=True)
    assert alone.next_chunk(0, plant_present=False) is None            # no plant at all: short wait
    alone.clock = lambda: NO_PLANT_WAIT_S
    assert alone.next_chunk(0, plant_present=False) is not None


def test_resume_only_before_the_first_chunk_and_only_forward():
    clock = [0.0]
    stream, flow = _flow(clock, resume=True)
    assert not flow.wants_resume(0)                     # the plant has consumed nothing
    assert flow.wants_resume(640)                       # a restarted generator: move on
    stream.seek(640, 11)
    assert flow.next_chunk(1, True)['first_sample_index'] == 640
    assert not flow.wants_resume(10_000)                # started: the stream is the stream
    _, off = _flow(clock, resume=False)
    assert not off.wants_resume(640)


def test_hold_stops_before_the_hold_sample_until_released():
    clock = [0.0]
    stream, flow = _flow(clock, window=0, holds=[0.1], resume=False)
    k = stream.index_at(0.1)
    got = []
    while (c := flow.next_chunk(1, False)) is not None:
        got.append(c)
    assert flow.holding and stream.next_index == k and flow.hold_time_s == 0.1
    assert sum(len(c['angle_rad']) for c in got) == k
    assert flow.release() == (True, 'released the hold at t = 0.1 s')
    assert flow.release() == (False, 'not holding')
    assert flow.next_chunk(1, False)['first_sample_index'] == k


def test_live_pacing_follows_the_clock():
    clock = [100.0]
    stream, flow = _flow(clock, pacing='live', resume=False)
    n = 0
    while flow.next_chunk(1, False) is not None:
        n += 1
    assert n == 1                                      # the first chunk at once
    clock[0] += 1.0                                    # one second later: one second of samples
    while flow.next_chunk(1, False) is not None:
        n += 1
    assert abs(stream.time_of(stream.next_index) - 1.0) <= 64 / FS + 1e-9
