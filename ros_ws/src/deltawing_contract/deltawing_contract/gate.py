"""The start gate of a source (gust generator, replay, plant): open once enough readers listen.

A source that started before its readers would lose the start of its stream; so it publishes
nothing until ``required`` readers are matched, then waits ``delay_s`` more (so a recorder matched
on this topic also matches the topics downstream). Once open it stays open. ROS-free: the node
passes its publisher's subscription count, the clock is injectable for tests.
"""
import time


class StartGate:
    def __init__(self, required: int = 0, delay_s: float = 0.0, clock=time.monotonic):
        if required < 0 or not delay_s >= 0:
            raise ValueError(f'start gate: need required >= 0 and delay_s >= 0, got {required}, {delay_s}')
        self.required, self.delay_s, self.clock = int(required), float(delay_s), clock
        self.opened_at = None   # when enough readers were first matched
        self._open = self.required == 0 and self.delay_s == 0

    def is_open(self, subscriber_count: int) -> bool:
        if self._open:
            return True
        if self.opened_at is None:
            if subscriber_count < self.required:
                return False
            self.opened_at = self.clock()
        self._open = self.clock() - self.opened_at >= self.delay_s
        return self._open

    def waiting_reason(self, subscriber_count: int, topic: str) -> str:
        if self.opened_at is None:
            return f'waiting for {self.required} subscribers on {topic} ({subscriber_count} now)'
        return f'start delay {self.delay_s:g} s'


def short_topics(counts, required: int) -> list:
    """The topics among (topic, matched readers) with fewer than ``required`` readers: a source that
    publishes several streams waits until the recorder (which reads every topic) is matched on each,
    not only on the one its gate counts. [] when every topic has them."""
    return [t for t, n in counts if n < required]
