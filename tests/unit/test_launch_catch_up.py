"""The launcher waits for consumers that are behind the sources' end (supervisor.lagging_consumers)."""
from delta_wing_msgs.msg import RigStatus

from deltawing_bringup.launch.supervisor import CATCH_UP_TOL_S, STALL_S, lagging_consumers, unfinished_consumers


def _st(state, t, reason=''):
    m = RigStatus()
    m.state, m.sim_time_s, m.reason = state, t, reason
    return m


def test_lagging_consumer_is_waited_for_until_caught_up_idle_or_stalled():
    """Reference: the rule itself, case by case: the plant ended at 34 s; a running vibrometer at
    20 s is waited for; within CATCH_UP_TOL_S, idle (scan complete) or stalled for STALL_S it is not."""
    sources, watched = ['gust_generator', 'delta_wing_sim'], ['gust_generator', 'delta_wing_sim', 'vibrometer']
    status = {'gust_generator': _st(RigStatus.STATE_IDLE, 34.0), 'delta_wing_sim': _st(RigStatus.STATE_IDLE, 34.0),
              'vibrometer': _st(RigStatus.STATE_RUNNING, 20.0)}
    moved = {'vibrometer': 100.0}
    assert lagging_consumers(status, sources, watched, moved, now=101.0) == ['vibrometer']
    status['vibrometer'] = _st(RigStatus.STATE_RUNNING, 34.0 - CATCH_UP_TOL_S / 2)
    assert lagging_consumers(status, sources, watched, moved, now=101.0) == []
    status['vibrometer'] = _st(RigStatus.STATE_IDLE, 20.0)
    assert lagging_consumers(status, sources, watched, moved, now=101.0) == []
    status['vibrometer'] = _st(RigStatus.STATE_RUNNING, 20.0)
    assert lagging_consumers(status, sources, watched, moved, now=100.0 + STALL_S + 0.1) == []


def test_a_consumer_that_never_started_or_stalled_fails_the_run():
    """Reference: the rule, case by case (the replay-compare flake: a batch run said 'complete' with a
    vibrometer still 'waiting for mode shapes' and 0 records in its bag). The sources ended at 34 s
    (t = 100 s wall): a vibrometer that never left its waiting state, or never reported, is waited
    for STALL_S, then named as never started; one stalled behind the end is named as stalled;
    one caught up is neither."""
    sources = ['gust_generator', 'delta_wing_sim']
    watched = sources + ['vibrometer']
    status = {'gust_generator': _st(RigStatus.STATE_IDLE, 34.0), 'delta_wing_sim': _st(RigStatus.STATE_IDLE, 34.0),
              'vibrometer': _st(RigStatus.STATE_IDLE, 0.0, 'waiting for mode shapes')}
    active = set(sources)
    moved = {'vibrometer': 90.0}
    assert unfinished_consumers(status, sources, watched, active, moved, 100.0, 105.0) == (['vibrometer'], [])
    waiting, failed = unfinished_consumers(status, sources, watched, active, moved, 100.0, 100.0 + STALL_S + 0.1)
    assert waiting == [] and failed == [f"vibrometer never started (its status: 'waiting for mode shapes') by "
                                        f"{STALL_S:g} s after the stream ended"]
    del status['vibrometer']
    _, failed = unfinished_consumers(status, sources, watched, active, moved, 100.0, 100.0 + STALL_S + 0.1)
    assert failed == [f'vibrometer never started (no status from it) by {STALL_S:g} s after the stream ended']
    status['vibrometer'] = _st(RigStatus.STATE_RUNNING, 20.0, '1 scan points')
    active.add('vibrometer')
    moved['vibrometer'] = 100.0
    assert unfinished_consumers(status, sources, watched, active, moved, 100.0, 101.0) == (['vibrometer'], [])
    _, failed = unfinished_consumers(status, sources, watched, active, moved, 100.0, 100.0 + STALL_S + 0.1)
    assert failed == [f"vibrometer stalled at t = 20.000 s of 34.000 s for {STALL_S:g} s (its status: '1 scan points')"]
    status['vibrometer'] = _st(RigStatus.STATE_IDLE, 34.0, 'scan complete')
    assert unfinished_consumers(status, sources, watched, active, moved, 100.0, 200.0) == ([], [])


def test_the_dashboard_and_the_twin_monitors_are_never_failed_for_it():
    """Reference: the rule (supervisor.MUST_FINISH, review finding): a dashboard on an ingest run has
    no /wing_state and stays IDLE at t = 0, a twin monitor's time stops at its last pairing; neither
    fails the run, however long after the end; a lagging one is still waited for."""
    sources = ['ingest']
    watched = sources + ['rerun_bridge', 'twin_residuals']
    status = {'ingest': _st(RigStatus.STATE_IDLE, 30.0, 'stream ended'),
              'rerun_bridge': _st(RigStatus.STATE_IDLE, 0.0, '0 wing-state, 300 gust'),
              'twin_residuals': _st(RigStatus.STATE_RUNNING, 0.0, '0 pairs')}
    moved = {'rerun_bridge': 90.0, 'twin_residuals': 90.0}
    assert unfinished_consumers(status, sources, watched, {'ingest', 'twin_residuals'}, moved, 100.0,
                                100.0 + STALL_S + 0.1) == ([], [])
    moved['twin_residuals'] = 100.0
    assert unfinished_consumers(status, sources, watched, {'ingest', 'twin_residuals'}, moved, 100.0,
                                101.0) == (['twin_residuals'], [])
