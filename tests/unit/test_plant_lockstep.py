"""Lockstep: in-order consumption, a lost chunk holds the plant with a fault, never interpolated."""
import numpy as np

from delta_wing_sim.lockstep import GustPiece, Lockstep, Refusal

DX = 0.381 / 15           # physics brief s.3: box length c / 15
U = 20.0
FS = U / DX               # 787.4 Hz
U_MAX = 60.0


def _piece(seq, first, n=64, fs=FS, u=U):
    return GustPiece(seq, first, fs, np.arange(first, first + n, dtype=float), u, first / fs)


def test_in_order_and_out_of_order_arrival():
    """Reference: the sample indices themselves; what is taken is 0, 1, 2, ... with no hole."""
    lock = Lockstep(DX, U_MAX)
    lock.offer(_piece(1, 64))
    assert lock.take() is None and 'gust samples 0..63 missing' in lock.fault
    lock.offer(_piece(0, 0))
    taken = [lock.take(), lock.take()]
    assert np.array_equal(np.concatenate([p.angle_rad for p in taken]), np.arange(128.0))
    assert lock.fault == '' and lock.next_index == 128 and lock.last_sequence == 1


def test_lost_chunk_holds_and_duplicates_are_dropped():
    lock = Lockstep(DX, U_MAX)
    lock.offer(_piece(0, 0))
    lock.take()
    assert lock.offer(_piece(0, 0)).refusal is Refusal.DUPLICATE
    lock.offer(_piece(2, 128))
    assert lock.take() is None and lock.next_index == 64
    assert 'gust samples 64..127 missing (chunk lost)' in lock.fault


def test_restart_with_other_chunking_resumes_exactly():
    """A restarted generator may resume from an earlier index with another chunk size: the plant
    takes only the samples it has not consumed."""
    lock = Lockstep(DX, U_MAX)
    lock.offer(_piece(0, 0, n=100))
    lock.take()
    lock.offer(_piece(0, 64, n=64))
    p = lock.take()
    assert p.first_sample_index == 100 and np.array_equal(p.angle_rad, np.arange(100.0, 128.0))


def test_wrong_rate_is_refused():
    lock = Lockstep(DX, U_MAX)
    assert lock.offer(_piece(0, 0, fs=2 * FS)).refusal is Refusal.WRONG_RATE
    assert lock.take() is None and lock.next_index == 0


def test_rate_is_checked_against_the_chunks_own_airspeed():
    """Reference: rate = U / dx for the U the chunk carries. A chunk at 30 m/s sampled at
    30 / dx is accepted (that is how an airspeed change arrives); at 20 / dx it is refused, and a U
    outside the plant's range is refused whatever its rate."""
    lock = Lockstep(DX, U_MAX)
    lock.offer(_piece(0, 0))
    lock.take()
    fast = GustPiece(1, 64, 30.0 / DX, np.zeros(64), 30.0, 64 / FS)
    assert not lock.offer(fast)
    p = lock.take()
    assert p.airspeed_mps == 30.0 and lock.next_index == 128
    assert abs(lock.next_time_s - (64 / FS + 64 * DX / 30.0)) < 1e-15
    assert lock.offer(GustPiece(2, 128, FS, np.zeros(64), 30.0, 0.2)).refusal is Refusal.WRONG_RATE
    assert lock.offer(GustPiece(2, 128, 70.0 / DX, np.zeros(64), 70.0, 0.2)).refusal is Refusal.OUT_OF_RANGE
    assert lock.offer(GustPiece(2, 128, FS, np.zeros(64), float('nan'), 0.2)).refusal.is_fault
