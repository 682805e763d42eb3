"""bag.audit.StreamAudit: what a recorder did not get, from publication sequence numbers.
Reference: the RTPS rule that a writer numbers its samples 1, 2, 3, ... (each case by hand)."""
from deltawing_bringup.bag.audit import StreamAudit


def _audit(seqs, topic='/gust', publishers=1):
    a = StreamAudit(frozenset({'/gust'}))
    a.publishers(topic, publishers)
    for s in seqs:
        a.message(topic, s)
    return a


def test_a_whole_stream_has_no_loss():
    assert _audit([1, 2, 3, 4]).losses() == [] and _audit([1, 2, 3, 4]).unjudged() == []


def test_a_late_start_and_gaps_are_counted():
    assert _audit([4, 5, 6]).losses() == [
        '/gust: the first 3 messages were published before the recorder matched and are not in the bag']
    assert _audit([1, 2, 5, 6, 9]).losses() == ['/gust: 4 messages lost in 2 gaps of the publication sequence']


def test_what_cannot_be_judged_is_said_and_not_counted():
    assert _audit([3, 4], publishers=2).losses() == []
    assert _audit([3, 4], publishers=2).unjudged() == ['/gust: not checked for losses (2 publishers)']
    assert _audit([0, 0]).unjudged() == ['/gust: not checked for losses (no publication sequence numbers from the '
                                         'middleware)']
    assert 'a new writer' in _audit([5, 6, 1, 2]).unjudged()[0]
    # what was counted before the new writer came is still a loss (review finding)
    assert _audit([5, 6, 1, 2]).losses() == [
        '/gust: the first 4 messages were published before the recorder matched and are not in the bag '
        '(counted until: publication numbers started again (6 then 1: a new writer))']


def test_other_topics_are_not_audited():
    a = _audit([7, 9], topic='/vibrometer/status')
    assert a.losses() == [] and a.unjudged() == []
