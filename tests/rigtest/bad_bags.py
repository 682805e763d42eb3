"""Damaged bags for the bad-input corpus: written with the project's BagWriter, then damaged.

Bags: write_sample_bag (two rig topics, many small chunks, optionally split) and rechunk (any bag
re-written with small chunks, e.g. a library-plant bag from plant_bag.write_plant_bag, so that a
bit flip costs one chunk of many). Damage: truncate, flip (one bit), and the metadata.yaml edits.
Independent reference: recoverable() counts the messages of the chunks a damaged file still
holds byte for byte, with the mcap library's own reader on the undamaged original.
"""
import os
import shutil
import struct
from pathlib import Path

import yaml
from mcap.reader import make_reader
from mcap.records import Chunk
from mcap.stream_reader import StreamReader, breakup_chunk
from mcap.records import Message
from rclpy.serialization import serialize_message

from deltawing_bringup.bag.writer import BagWriter

from rigtest.msg_samples import all_samples

T0_NS = 1_000_000_000


def write_sample_bag(path, n=690, chunk_size=8000, **writer_kw):
    """n messages alternating /gust (GustChunk) and /wing_state (WingStateChunk), 10 ms apart,
    sequence = message number per topic; chunks of ~chunk_size bytes. Returns the bag path."""
    samples = all_samples()
    gust, wing = samples['GustChunk'], samples['WingStateChunk']
    with BagWriter(str(path), chunk_size=chunk_size, flush_interval_s=None, **writer_kw) as w:
        w.add_topic('/gust', 'delta_wing_msgs/msg/GustChunk')
        w.add_topic('/wing_state', 'delta_wing_msgs/msg/WingStateChunk')
        for i in range(n):
            m, topic = (gust, '/gust') if i % 2 == 0 else (wing, '/wing_state')
            m.sequence = i // 2
            if topic == '/gust':
                m.angle_rad = [float(i) + 0.5 * k for k in range(60)]
            w.write(topic, bytes(serialize_message(m)), T0_NS + i * 10_000_000, sequence=i // 2)
    return str(path)


def rechunk(src_bag, dst_bag, chunk_size=100_000):
    """The messages of src_bag (every file, in order) re-written with BagWriter in small chunks."""
    with BagWriter(str(dst_bag), chunk_size=chunk_size, flush_interval_s=None) as w:
        for f in mcap_files(src_bag):
            with open(f, 'rb') as fh:
                reader = make_reader(fh)
                for schema, channel, message in reader.iter_messages(log_time_order=False):
                    w.add_topic(channel.topic, schema.name)
                    w.write(channel.topic, message.data, message.log_time, message.publish_time, message.sequence)
    return str(dst_bag)


def mcap_files(bag):
    return sorted(str(p) for p in Path(bag).glob('*.mcap'))


def copy_bag(src, dst):
    shutil.copytree(src, dst)
    return str(dst)


def chunk_table(mcap_path, count=True):
    """[(offset, record length, messages)] of a whole file's chunks, by the mcap library (its
    summary's chunk index; messages None unless count)."""
    with open(mcap_path, 'rb') as f:
        index = sorted(make_reader(f).get_summary().chunk_indexes, key=lambda c: c.chunk_start_offset)
    if not count:
        return [(ci.chunk_start_offset, ci.chunk_length, None) for ci in index]
    out = []
    with open(mcap_path, 'rb') as f:
        for ci in index:
            f.seek(ci.chunk_start_offset)
            data = f.read(ci.chunk_length)
            opcode, length = data[0], struct.unpack_from('<Q', data, 1)[0]
            assert opcode == 0x06 and length + 9 == ci.chunk_length
            chunk = Chunk.read(_Stream(data[9:]))
            n = sum(isinstance(r, Message) for r in breakup_chunk(chunk, validate_crc=True))
            out.append((ci.chunk_start_offset, ci.chunk_length, n))
    return out


class _Stream:
    """The minimal ReadDataStream the mcap record readers need, over bytes."""

    def __init__(self, data):
        self.data, self.count = data, 0

    def read(self, n):
        out = self.data[self.count:self.count + n]
        self.count += n
        return out

    def read4(self):
        return struct.unpack('<I', self.read(4))[0]

    def read8(self):
        return struct.unpack('<Q', self.read(8))[0]


def recoverable(original, damaged):
    """Messages of the original's chunks that the damaged file still holds byte for byte."""
    a = Path(original).read_bytes()
    b = Path(damaged).read_bytes() if os.path.exists(damaged) else b''
    return sum(n for off, length, n in chunk_table(original)
               if off + length <= len(b) and a[off:off + length] == b[off:off + length])


def message_count(mcap_path):
    with open(mcap_path, 'rb') as f:
        return make_reader(f).get_summary().statistics.message_count


# --- damage ----------------------------------------------------------------------------------------
def truncate(path, size):
    data = Path(path).read_bytes()
    Path(path).write_bytes(data[:size])


def flip(path, offset, bit=3):
    data = bytearray(Path(path).read_bytes())
    data[offset] ^= 1 << bit
    Path(path).write_bytes(bytes(data))


def summary_start(path):
    data = Path(path).read_bytes()
    return struct.unpack_from('<Q', data, len(data) - 8 - 20)[0]


def edit_metadata(bag, edit):
    """edit(info dict) changes rosbag2_bagfile_information in place; written back as YAML."""
    p = Path(bag) / 'metadata.yaml'
    doc = yaml.safe_load(p.read_text())
    edit(doc['rosbag2_bagfile_information'])
    p.write_text(yaml.safe_dump(doc, sort_keys=False))
