"""The start gate of a source (gust generator, replay, plant, ingest): open once enough readers listen.

A source that started before its readers would lose the start of its stream; so it publishes
nothing until ``required`` readers are matched on its gate topic, then waits ``delay_s`` more, and
(``per_topic``) until every other topic it publishes has that many readers too (the recorder, which
reads every topic, matched on each), and (``readers``) until the nodes named there (the launcher:
'recorder') are among the readers of every stream it publishes: a count alone can be met by other
readers while the recorder is still unmatched (a flutter monitor also reads /gust). Once open it
stays open. ROS-free: the node passes its publishers' subscription counts and its streams' reader
names (node.stream_readers), the clock is injectable for tests.
"""
import time

#: A gate still shut this long while there is something to send: the node reports FAULT with the
#: gate's reason (our choice: the launcher's readers match within seconds; a gate that never opens
#: would hold everything, silently). Used by every gate (StartGate.overdue: the gust generator, the
#: plant, the replay), the ingest and the vibrometer's records.
GATE_TIMEOUT_S = 30.0
#: How often a shut gate asks the graph for its streams' reader names (a graph query per call would
#: slow a node that checks its gate per datagram).
NAMES_PERIOD_S = 0.1


class StartGate:
    def __init__(self, required: int = 0, delay_s: float = 0.0, per_topic: int = 0, readers=(),
                 clock=time.monotonic):
        if required < 0 or not delay_s >= 0 or per_topic < 0:
            raise ValueError(f'start gate: need required, per_topic >= 0 and delay_s >= 0, got {required}, '
                             f'{per_topic}, {delay_s}')
        self.required, self.delay_s, self.per_topic, self.clock = int(required), float(delay_s), int(per_topic), clock
        self.readers = tuple(readers or ())   # node names that must read every stream published
        self._names, self._names_at = (), None   # the last reader names asked for, and when
        self.opened_at = None   # when enough readers were first matched
        self.t_created = clock()
        self.timeout_s = GATE_TIMEOUT_S   # overdue after this (read when built: a test may shorten it)
        self._counted = self.required == 0 and self.delay_s == 0   # gate topic's readers and delay done
        self._open = self._counted and self.per_topic == 0 and not self.readers

    def is_open(self, subscriber_count: int, topic_counts=(), topic_readers=()) -> bool:
        """topic_counts: (topic, readers) of every topic the node publishes (per_topic's);
        topic_readers: (topic, names of its reader nodes) of every stream it publishes, or a function
        returning them (called only while the gate still waits on names, at most every NAMES_PERIOD_S:
        it is a graph query)."""
        if self._open:
            return True
        if not self._counted:
            if self.opened_at is None:
                if subscriber_count < self.required:
                    return False
                self.opened_at = self.clock()
            self._counted = self.clock() - self.opened_at >= self.delay_s
        self._open = (self._counted and not short_topics(topic_counts, self.per_topic)
                      and not self.missing(topic_readers))
        return self._open

    def overdue(self) -> bool:
        """Shut GATE_TIMEOUT_S after its count and delay were met: a reader that is waited for by
        name or on another topic (the recorder) is not coming. The count itself may be waited for
        as long as the user likes (a plant started by hand later)."""
        if self._open or not self._counted:
            return False
        since = self.opened_at if self.opened_at is not None else self.t_created
        return self.clock() - since > self.delay_s + self.timeout_s

    def rearm(self):
        """Start the timeout again from now (a replay paused before it played: the pause is not a
        reader that failed to come); a delay already served stays served."""
        now = self.clock()
        self.t_created = now
        if self.opened_at is not None:
            self.opened_at = max(self.opened_at, now - self.delay_s)

    def missing(self, topic_readers) -> list:
        """'recorder on /gust' for every named reader not yet reading a stream ([] = none missing)."""
        if not self.readers:
            return []
        pairs = topic_readers
        if callable(topic_readers):
            now = self.clock()
            if self._names_at is None or now - self._names_at >= NAMES_PERIOD_S:
                self._names, self._names_at = topic_readers(), now
            pairs = self._names
        return [f'{n} on {t}' for t, names in pairs for n in self.readers if n not in names]

    def waiting_reason(self, subscriber_count: int, topic: str, topic_counts=(), topic_readers=()) -> str:
        if self.opened_at is None and not self._counted:
            return f'waiting for {self.required} subscribers on {topic} ({subscriber_count} now)'
        if not self._counted:
            return f'start delay {self.delay_s:g} s'
        short = short_topics(topic_counts, self.per_topic)
        if short:
            return f'waiting for {self.per_topic} reader(s) on {", ".join(short)}'
        return f'waiting for {", ".join(self.missing(topic_readers))}'


def short_topics(counts, required: int) -> list:
    """The topics among (topic, matched readers) with fewer than ``required`` readers: a source that
    publishes several streams waits until the recorder (which reads every topic) is matched on each,
    not only on the one its gate counts. [] when every topic has them."""
    return [t for t, n in counts if n < required]
