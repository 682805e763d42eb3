"""A bag's messages in log-time order, raw or decoded, for replay, compare, export (no ROS).

Built on reader.scan (every chunk that validates is kept, damaged ones skipped) and
reader.bag_damage: every damage kind (torn or damaged files with each lost chunk, metadata.yaml
missing, unreadable or inconsistent, listed files missing, holes recorded by `bag repair`) is
named in `damage` and, first, in `problems`. Decoding uses rosbags' CDR deserializer with the types registered from the
bag's own `ros2msg` schemas, so bags written by other tools (or other versions of our messages)
decode without our workspace. Raises BagError when nothing usable is there (not MCAP, no files,
no messages), with a message naming the file.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import yaml
from rosbags.typesys import Stores, get_types_from_msg, get_typestore

from .reader import BagError, bag_damage, scan


@dataclass
class TopicInfo:
    name: str
    type: str                                  # 'pkg/msg/Type'
    offered_qos_profiles: list = field(default_factory=list)   # rosbag2 v9 QoS dicts
    type_hash: str = ''
    count: int = 0


@dataclass
class RawMessage:
    log_time_ns: int
    publish_time_ns: int
    topic: str
    data: bytes


@dataclass
class BagContents:
    path: str
    topics: dict                  # name -> TopicInfo
    messages: list                # RawMessage, sorted by log time (stable: file order on ties)
    problems: list                # human-readable damage reports ('' when whole)
    custom_data: dict
    schemas: dict                 # msgtype -> ros2msg text
    damage: list = field(default_factory=list)   # one line per damage problem (also in problems)

    @property
    def start_ns(self):
        return self.messages[0].log_time_ns if self.messages else 0

    @property
    def end_ns(self):
        return self.messages[-1].log_time_ns if self.messages else 0

    def decoder(self):
        """A callable (data, msgtype) -> decoded message (rosbags dataclasses, numpy arrays)."""
        store = get_typestore(Stores.ROS2_JAZZY)
        for msgtype, text in self.schemas.items():
            try:
                store.register(get_types_from_msg(text, msgtype))
            except Exception as exc:  # noqa: BLE001 (rosbags raises several kinds on bad text)
                raise BagError(f'{self.path}: cannot parse the schema of {msgtype}: {exc}') from None
        return lambda data, msgtype: store.deserialize_cdr(data, msgtype)

    def decoded(self, topic):
        """[(log_time_ns, message)] of one topic, decoded; [] when the topic is absent."""
        if topic not in self.topics:
            return []
        decode = self.decoder()
        msgtype = self.topics[topic].type
        out = []
        for m in self.messages:
            if m.topic == topic:
                try:
                    out.append((m.log_time_ns, decode(m.data, msgtype)))
                except Exception as exc:  # noqa: BLE001
                    raise BagError(f'{self.path}: a {topic} message at log time {m.log_time_ns} ns does not '
                                   f'decode as {msgtype}: {type(exc).__name__}: {exc}') from None
        return out


def load(bag_path, topics=None, require_messages=True) -> BagContents:
    """Every message of the bag (only `topics` if given) with topic metadata and damage reports."""
    scans = scan(bag_path)
    wanted = None if not topics else set(topics)
    infos, schemas, messages, custom = {}, {}, [], {}
    damage = bag_damage(bag_path, scans)
    problems = list(damage)
    for fs in scans:
        custom.update(fs.metadata.get('deltawing_rig', {}))
        for ch in fs.channels.values():
            if wanted is not None and ch.topic not in wanted:
                continue
            schema = fs.schemas.get(ch.schema_id)
            if schema is None:
                problems.append(f'{fs.path}: channel {ch.topic} has no schema; skipped')
                continue
            schemas.setdefault(schema.name, schema.data.decode('utf-8', 'replace'))
            if ch.topic not in infos:
                try:
                    qos = yaml.safe_load(ch.metadata.get('offered_qos_profiles') or '[]') or []
                except yaml.YAMLError:
                    qos = []
                    problems.append(f'{fs.path}: unreadable QoS metadata of {ch.topic}; using defaults')
                infos[ch.topic] = TopicInfo(ch.topic, schema.name, qos if isinstance(qos, list) else [],
                                            ch.metadata.get('topic_type_hash', ''))
        for m in fs.messages:
            ch = fs.channels.get(m.channel_id)
            if ch is None or ch.topic not in infos:
                continue
            infos[ch.topic].count += 1
            messages.append(RawMessage(m.log_time, m.publish_time, ch.topic, m.data))
    messages.sort(key=lambda r: r.log_time_ns)
    if require_messages and not messages:
        what = f' on {", ".join(sorted(wanted))}' if wanted else ''
        detail = f' ({"; ".join(problems)})' if problems else ''
        raise BagError(f'{bag_path}: no messages{what}{detail}')
    return BagContents(str(bag_path), infos, messages, problems, custom, schemas, damage)


def sequence_gaps(seqs):
    """[(after, before)] for every jump in the sorted sequence numbers; and the duplicate count."""
    s = sorted(int(x) for x in seqs)
    return [(a, b) for a, b in zip(s, s[1:]) if b > a + 1], len(s) - len(set(s))
