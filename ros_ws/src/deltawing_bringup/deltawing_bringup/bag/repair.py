"""`./rig bag repair BAG`: make a crashed or damaged bag readable again, and say what is lost.

Each .mcap that is damaged anywhere (torn, no footer, a chunk that fails its CRC, decompression or
record parse, unreadable bytes between chunks, a damaged summary) is re-written from what
validates: schemas, channels, and every message of every valid chunk, into a proper file with
summary, chunk indexes, statistics and the rosbag2 record; the original is kept beside it as
<file>.damaged. Damaged chunks are skipped, never the rest of the file. Every hole becomes a gap
(file, chunk, byte range, messages lost, log-time range), recorded in the repaired file (MCAP
metadata record `deltawing_rig_repair`) and in metadata.yaml (custom_data
`deltawing_rig_repair.gaps`), so `bag info`, `report` and `compare` keep naming it. A file listed
in metadata.yaml but missing is a gap too (its message count from the old metadata.yaml).
Then metadata.yaml is rebuilt from all files, with QoS, type hashes and the custom data recovered
from the files themselves. Idempotent: a whole bag is left as it is (metadata.yaml refreshed,
gaps recorded earlier kept).
"""
import os

import yaml
from mcap.writer import CompressionType, Writer

from . import metadata as md
from .reader import (REPAIR_METADATA, BagError, NotABag, Gap, gaps_text, mcap_files, read_metadata, recorded_gaps,
                     scan_file)

GAPS_KEY = f'{REPAIR_METADATA}.gaps'


def _rewrite(fs, custom, gaps, out_path):
    kept = 0
    with open(out_path, 'xb') as f:
        w = Writer(f, compression=CompressionType.ZSTD)
        w.start(profile='ros2', library='deltawing-rig bag repair (mcap-python)')
        schema_ids = {sid: w.register_schema(s.name, s.encoding, s.data) for sid, s in fs.schemas.items()}
        channel_ids = {cid: w.register_channel(c.topic, c.message_encoding, schema_ids.get(c.schema_id, 0),
                                               dict(c.metadata)) for cid, c in fs.channels.items()}
        if custom:
            w.add_metadata('deltawing_rig', custom)
        if gaps:
            w.add_metadata(REPAIR_METADATA, {'gaps': gaps_text(gaps)})
        for m in fs.messages:
            if m.channel_id in channel_ids:
                w.add_message(channel_ids[m.channel_id], m.log_time, m.data, m.publish_time, m.sequence)
                kept += 1
        w.finish()
        f.flush()
        os.fsync(f.fileno())
    return kept


def _file_stats(fs, rel):
    times = [m.log_time for m in fs.messages if m.channel_id in fs.channels]
    return {'path': rel, 'start_ns': min(times) if times else 0, 'end_ns': max(times) if times else 0,
            'message_count': len(times)}


def _keep_aside(path):
    dest = path + '.damaged'
    i = 1
    while os.path.exists(dest):
        dest = f'{path}.damaged.{i}'
        i += 1
    os.replace(path, dest)
    return os.path.basename(dest)


def _missing_file_gaps(info, bag_dir):
    """Gaps for files metadata.yaml lists that are not there (counts and times from metadata.yaml)."""
    if info is None:
        return []
    per_file = {f.get('path'): f for f in info.get('files') or [] if isinstance(f, dict)}
    out = []
    for p in info.get('relative_file_paths') or []:
        if not isinstance(p, str) or os.path.exists(os.path.join(bag_dir, p)):
            continue
        f = per_file.get(p, {})
        count = f.get('message_count') if isinstance(f.get('message_count'), int) else None
        try:
            t0 = int(f['starting_time']['nanoseconds_since_epoch'])
            t1 = t0 + int(f['duration']['nanoseconds'])
        except (KeyError, TypeError, ValueError):
            t0 = t1 = None
        out.append(Gap(p, 'missing_file', 'listed in metadata.yaml but missing', None, None, None, count, t0, t1))
    return out


def repair(bag_dir) -> dict:
    """Repair the bag in place. Returns {'repaired': [files rewritten], 'kept_aside': [...],
    'messages': kept, 'messages_lost': known losses, 'unknown_losses': gaps of unknown size,
    'gaps': [gap dicts, this repair's and earlier ones], 'complete': bool, 'problems': {file: text}}."""
    if not os.path.isdir(bag_dir):
        raise NotABag(f'{bag_dir}: not a bag directory')
    old_info, _ = read_metadata(bag_dir)
    earlier = []
    if old_info is not None and isinstance(old_info.get('custom_data'), dict):
        earlier = recorded_gaps({'gaps': old_info['custom_data'].get(GAPS_KEY, '')})
    missing = _missing_file_gaps(old_info, bag_dir)
    files, topics, counts, custom, repaired, aside, problems, new_gaps = [], {}, {}, {}, [], [], {}, []
    all_gaps = list(missing)
    earlier = [g for g in earlier if g.kind != 'missing_file' or g.file not in {m.file for m in missing}]
    for path in mcap_files(bag_dir):
        fs = scan_file(path)
        name = os.path.basename(path)
        custom.update(fs.metadata.get('deltawing_rig', {}))
        file_gaps = [g for g in fs.gaps if g.loses_messages]
        for cid, k in sorted(fs.orphans.items()):
            file_gaps.append(Gap(name, 'unknown_channel', f'messages of channel {cid}, whose channel record '
                                 f'was lost', None, None, None, k))
        previous = fs.recorded_gaps
        if fs.damaged:
            problems[name] = fs.problem or 'no footer (the writer did not finish)'
            tmp = path + '.repaired'
            if os.path.exists(tmp):
                os.remove(tmp)
            _rewrite(fs, custom, previous + file_gaps, tmp)
            aside.append(_keep_aside(path))
            os.replace(tmp, path)
            repaired.append(name)
            new_gaps += file_gaps
        all_gaps += previous + (file_gaps if fs.damaged else [])
        for cid, ch in fs.channels.items():
            if ch.topic not in topics:
                schema = fs.schemas.get(ch.schema_id)
                try:
                    qos = yaml.safe_load(ch.metadata.get('offered_qos_profiles') or '[]') or []
                except yaml.YAMLError:
                    qos = []
                topics[ch.topic] = {'name': ch.topic, 'type': schema.name if schema else '',
                                    'offered_qos_profiles': qos if isinstance(qos, list) else [],
                                    'type_description_hash': ch.metadata.get('topic_type_hash', '')}
                counts[ch.topic] = 0
        for topic, k in fs.topic_counts().items():
            counts[topic] += k
        files.append(_file_stats(fs, name))
    seen = {(g.file, g.kind, g.byte_start) for g in all_gaps}
    all_gaps += [g for g in earlier if (g.file, g.kind, g.byte_start) not in seen]
    new_gaps = missing + new_gaps
    if all_gaps:
        custom[GAPS_KEY] = gaps_text(all_gaps)
    meta = md.bag_metadata(files, [(t, counts[n]) for n, t in topics.items()], custom)
    md.write_metadata(bag_dir, meta)
    return {'repaired': repaired, 'kept_aside': aside, 'messages': sum(f['message_count'] for f in files),
            'messages_lost': sum(g.messages_lost or 0 for g in all_gaps),
            'unknown_losses': sum(g.messages_lost is None for g in all_gaps),
            'gaps': [g.as_dict() for g in all_gaps], 'new_gaps': [g.as_dict() for g in new_gaps],
            'complete': not all_gaps, 'problems': problems}


def format_result(bag_dir, r) -> str:
    lines = []
    for name, aside in zip(r['repaired'], r['kept_aside']):
        lines.append(f'{name}: rewritten from what validates (damaged original kept as {aside})')
    for g in r['gaps']:
        lines.append(f'gap: {Gap.from_dict(g).describe()}')
    lost = f"{r['messages_lost']} messages lost"
    if r['unknown_losses']:
        lost += f" + an unknown number in {r['unknown_losses']} gap{'s' if r['unknown_losses'] > 1 else ''}"
    if r['complete']:
        state = 'nothing lost: the bag is whole' if r['repaired'] else 'the bag was whole: metadata.yaml refreshed'
        lines.append(f"{bag_dir}: {r['messages']} messages; {state}")
    else:
        lines.append(f"{bag_dir}: {r['messages']} messages kept, {lost}; the bag is NOT complete: "
                     f"{len(r['gaps'])} gap{'s' if len(r['gaps']) > 1 else ''} recorded (metadata.yaml custom_data "
                     f"{GAPS_KEY})")
    return '\n'.join(lines)
