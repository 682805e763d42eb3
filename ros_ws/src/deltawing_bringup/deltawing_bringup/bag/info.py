"""`./rig bag info BAG`: topics, types, counts, duration, QoS, sequence-number gaps and damage.

Gaps are found from the messages' own `sequence` field (every rig stream carries one), decoded
with mcap-ros2-support's decoder from the schema stored in the bag. Damage (reader.bag_damage:
torn or damaged files, metadata.yaml missing, unreadable or inconsistent, listed files missing,
holes recorded by an earlier repair) is listed under 'damage', one line per problem; the bag is
'complete' only without any.
"""
import json
import sys

import yaml
from mcap_ros2.decoder import DecoderFactory

from .reader import bag_damage, scan


def _sequence_gaps(seqs):
    """[(after, before)] for every jump in a sorted list of sequence numbers."""
    return [(a, b) for a, b in zip(seqs, seqs[1:]) if b != a + 1]


def bag_summary(bag_path) -> dict:
    """A dict of what `bag info` prints."""
    scans = scan(bag_path)
    decoders = DecoderFactory()
    topics = {}
    t_min, t_max, total = None, None, 0
    undecodable = {}
    for fs in scans:
        for msg in fs.messages:
            ch = fs.channels.get(msg.channel_id)
            schema = fs.schemas.get(ch.schema_id) if ch is not None else None
            if schema is None:
                continue             # named by bag_damage (channel record lost) or below
            if ch.topic not in topics:
                try:
                    qos = yaml.safe_load(ch.metadata.get('offered_qos_profiles') or '[]')
                except yaml.YAMLError:
                    qos = []
                try:
                    decode = decoders.decoder_for('cdr', schema)
                except Exception:  # noqa: BLE001 (a schema text mcap_ros2 cannot parse)
                    decode = None
                topics[ch.topic] = {'type': schema.name, 'count': 0,
                                    'offered_qos_profiles': qos if isinstance(qos, list) else [],
                                    'topic_type_hash': ch.metadata.get('topic_type_hash', ''), 'sequences': [],
                                    '_decode': decode}
            entry = topics[ch.topic]
            entry['count'] += 1
            total += 1
            t_min = msg.log_time if t_min is None else min(t_min, msg.log_time)
            t_max = msg.log_time if t_max is None else max(t_max, msg.log_time)
            if entry['_decode'] is not None:
                try:
                    decoded = entry['_decode'](msg.data)
                except Exception:  # noqa: BLE001 (a message whose bytes do not fit its schema)
                    undecodable[ch.topic] = undecodable.get(ch.topic, 0) + 1
                    continue
                seq = getattr(decoded, 'sequence', None)
                if isinstance(seq, int):
                    entry['sequences'].append(seq)
    out_topics = {}
    for name, e in sorted(topics.items()):
        seqs = sorted(e['sequences'])
        out_topics[name] = {'type': e['type'], 'count': e['count'],
                            'offered_qos_profiles': e['offered_qos_profiles'],
                            'topic_type_hash': e['topic_type_hash'],
                            'sequence_first_last': [seqs[0], seqs[-1]] if seqs else None,
                            'sequence_gaps': _sequence_gaps(seqs),
                            'sequence_duplicates': len(seqs) - len(set(seqs))}
    custom = {}
    for fs in scans:
        custom.update(fs.metadata.get('deltawing_rig', {}))
    damage = bag_damage(bag_path, scans)
    damage += [f'{t}: {k} messages do not decode with their schema' for t, k in sorted(undecodable.items())]
    return {'bag': str(bag_path), 'complete': not damage, 'damage': damage,
            'files': [{'path': fs.path, 'complete': fs.complete, 'footer': fs.footer, 'messages': len(fs.messages),
                       'chunks': len(fs.chunks), 'damaged_chunks': sum(not c.ok for c in fs.chunks),
                       'problem': fs.problem, 'gaps': [g.as_dict() for g in fs.gaps]}
                      for fs in scans],
            'message_count': total,
            'duration_s': 0.0 if t_min is None else (t_max - t_min) * 1e-9,
            'start_time_ns': t_min, 'topics': out_topics, 'custom_data': custom}


def format_summary(s: dict) -> str:
    lines = [f"bag:       {s['bag']}" + ('' if s['complete'] else f"  (DAMAGED: {len(s['damage'])} problems)"),
             f"files:     {len(s['files'])}",
             f"messages:  {s['message_count']}", f"duration:  {s['duration_s']:.3f} s"]
    for f in s['files']:
        state = 'complete' if f['complete'] else 'DAMAGED' if f['footer'] else 'INCOMPLETE (no footer)'
        dmg = f", {f['damaged_chunks']} of {f['chunks']} chunks damaged" if f['damaged_chunks'] else ''
        lines.append(f"  {f['path']}: {f['messages']} messages, {state}{dmg}")
    if s['custom_data']:
        lines.append('custom data:')
        lines += [f'  {k}: {v}' for k, v in s['custom_data'].items()]
    lines.append('topics:')
    for name, t in s['topics'].items():
        qos = t['offered_qos_profiles'][0] if t['offered_qos_profiles'] else {}
        q = f"{qos.get('reliability', '?')}/{qos.get('durability', '?')}/depth {qos.get('depth', '?')}"
        gaps = t['sequence_gaps']
        g = 'no sequence gaps' if not gaps else f'{len(gaps)} sequence gaps: {gaps[:5]}'
        lines.append(f"  {name}  [{t['type']}]  {t['count']} msgs  qos {q}  {g}")
    if s['damage']:
        lines.append('damage:')
        lines += [f'  {d}' for d in s['damage']]
    return '\n'.join(lines)


def print_summary(bag_path, as_json=False):
    """Print the summary (stdout) and one line per damage problem (stderr); returns the dict."""
    s = bag_summary(bag_path)
    print(json.dumps(s, indent=2) if as_json else format_summary(s))
    for d in s['damage']:
        print(f'rig bag info: damaged: {d}', file=sys.stderr)
    return s
