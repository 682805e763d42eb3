"""What a recorder did not get: gaps in the publication sequence numbers of the recorded streams.

Every DDS writer numbers its samples 1, 2, 3, ... (RTPS); the middleware hands the number to the
reader with each message (rclpy MessageInfo 'publication_sequence_number'). On a stream topic (the
contract's keep-all streams) written by one writer, a first number above 1 means messages went out
before the recorder had matched (a latched stream replays only its last depth), and a jump means
messages lost on the way (a writer history overrun). Topics with more than one writer, a writer replaced (numbers start
again) or no numbers from the middleware (0) are not judged, and are said so.
"""
from dataclasses import dataclass, field

#: rig record's exit code with --require-complete when a stream lost messages (the bag is finalised).
INCOMPLETE = 3


@dataclass
class _Stream:
    first: int = 0
    last: int = 0
    gaps: int = 0
    lost: int = 0
    unjudged: str = ''      # why this topic's numbers cannot be judged


@dataclass
class StreamAudit:
    streams: frozenset                      # the topic names audited
    seen: dict = field(default_factory=dict)

    def publishers(self, topic: str, count: int):
        """The graph's publisher count of a topic now: more than one writer, not judged."""
        if topic in self.streams and count > 1:
            self._stream(topic).unjudged = f'{count} publishers'

    def message(self, topic: str, sequence: int):
        if topic not in self.streams:
            return
        s = self._stream(topic)
        if s.unjudged:
            return
        if not sequence:
            s.unjudged = 'no publication sequence numbers from the middleware'
        elif not s.first:
            s.first = s.last = sequence
        elif sequence <= s.last:
            s.unjudged = f'publication numbers started again ({s.last} then {sequence}: a new writer)'
        else:
            if sequence > s.last + 1:
                s.gaps += 1
                s.lost += sequence - s.last - 1
            s.last = sequence

    def _stream(self, topic):
        return self.seen.setdefault(topic, _Stream())

    def losses(self) -> list:
        """One line per stream that lost messages (empty: every audited stream is whole)."""
        out = []
        for topic, s in sorted(self.seen.items()):
            if not s.first:
                continue
            until = f' (counted until: {s.unjudged})' if s.unjudged else ''
            if s.first > 1:
                out.append(f'{topic}: the first {s.first - 1} messages were published before the recorder '
                           f'matched and are not in the bag{until}')
            if s.lost:
                out.append(f'{topic}: {s.lost} messages lost in {s.gaps} gaps of the publication sequence{until}')
        return out

    def unjudged(self) -> list:
        return [f'{t}: not checked for losses ({s.unjudged})' for t, s in sorted(self.seen.items()) if s.unjudged]
