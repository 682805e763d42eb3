"""BagWriter: serialized messages into a rosbag2 bag directory with MCAP files, no ROS needed.

Uses the `mcap` library's Writer (zstd chunk compression, chunk indexes, summary, statistics) and
adds what rosbag2's MCAP storage plugin adds: profile `ros2`, `ros2msg` schemas, channel metadata
`offered_qos_profiles` + `topic_type_hash`, and the `rosbag2` metadata record. Split by size or
duration starts a new `<bag>_<i>.mcap` (schemas and channels repeated, so each file stands alone).
Crash safety: a chunk is closed when it reaches chunk_size or chunk_messages or flush_interval_s has
passed, so a kill -9 (or a damaged chunk) loses at most that much; `bag repair` rebuilds summary, indexes and metadata.yaml.
"""
import os
import time

import yaml
from mcap.writer import CompressionType, Writer

from . import metadata as md
from .typesupport import TypeSupport

LIBRARY = 'deltawing-rig bag writer (mcap-python)'

#: Uncompressed bytes per MCAP chunk. A damaged chunk (CRC mismatch) is lost whole, so this bounds
#: what one flipped bit costs: about 1/40 of the 34 s demo bag (rosbag2's MCAP plugin uses 768 KiB,
#: which made a demo bag of 12 chunks where a flip cost 17 % of the messages).
CHUNK_SIZE = 128 * 1024
#: Messages per MCAP chunk at most: a chunk of small messages (a batch run's burst of gust chunks,
#: clock and progress ticks) held up to 46 of a demo bag's 482 messages at 128 KiB, so one flip
#: there cost 9.5 %; at most 16 bounds it to 16 messages (3 % of the demo bag).
CHUNK_MESSAGES = 16


class BagWriter:
    """Write a rosbag2/MCAP bag. Call add_topic once per topic, write() per message, close()."""

    def __init__(self, bag_dir, *, compression='zstd', chunk_size=CHUNK_SIZE, chunk_messages=CHUNK_MESSAGES,
                 flush_interval_s=1.0,
                 split_size_bytes=None, split_duration_s=None, custom_data=None, typesupport=None):
        if os.path.exists(bag_dir):
            raise FileExistsError(f'bag {bag_dir} exists already; not overwriting')
        if compression not in ('zstd', 'lz4', 'none', ''):
            raise ValueError(f"compression must be 'zstd', 'lz4' or 'none', not {compression!r}")
        os.makedirs(bag_dir)
        self.bag_dir = bag_dir
        self.name = os.path.basename(os.path.normpath(bag_dir))
        self.compression = {'zstd': CompressionType.ZSTD, 'lz4': CompressionType.LZ4}.get(
            compression, CompressionType.NONE)
        self.chunk_size = int(chunk_size)
        self.chunk_messages = int(chunk_messages)
        self._in_chunk = 0    # messages since the last chunk this writer closed itself
        self.flush_interval_s = flush_interval_s
        self.split_size_bytes = split_size_bytes
        self.split_duration_ns = None if split_duration_s is None else int(split_duration_s * 1e9)
        self.custom_data = dict(custom_data or {})
        self.types = typesupport or TypeSupport()
        self.topics = {}      # name -> topic dict (name, type, qos, hash)
        self.counts = {}      # name -> messages written in the whole bag
        self.files = []       # closed + current file statistics
        self._file = None
        self._writer = None
        self._channels = {}   # topic -> channel id in the current file
        self._schemas = {}    # msgtype -> schema id in the current file
        self._last_flush = time.monotonic()
        self._open_file()

    # --- files ------------------------------------------------------------------------------
    def _open_file(self):
        path = f'{self.name}_{len(self.files)}.mcap'
        self._file = open(os.path.join(self.bag_dir, path), 'xb')
        self._writer = Writer(self._file, chunk_size=self.chunk_size, compression=self.compression)
        self._writer.start(profile='ros2', library=LIBRARY)
        if self.custom_data:  # also at the start of every file, so repair after a crash recovers it
            self._writer.add_metadata('deltawing_rig', {str(k): str(v) for k, v in self.custom_data.items()})
        self._channels, self._schemas = {}, {}
        self.files.append({'path': path, 'start_ns': 0, 'end_ns': 0, 'message_count': 0})
        for topic in self.topics.values():
            self._register(topic)

    def _close_file(self):
        meta = md.bag_metadata(self.files, self._topic_counts(), self.custom_data)
        self._writer.add_metadata('deltawing_rig', {str(k): str(v) for k, v in self.custom_data.items()})
        self._writer.add_metadata('rosbag2', {'serialized_metadata': md.serialized(meta)})
        self._writer.finish()
        self._file.flush()
        os.fsync(self._file.fileno())
        self._file.close()
        self._writer = None

    def _register(self, topic):
        msgtype = topic['type']
        if msgtype not in self._schemas:
            text, _ = self.types.definition(msgtype)
            self._schemas[msgtype] = self._writer.register_schema(msgtype, 'ros2msg', text.encode())
        metadata = {'offered_qos_profiles': yaml.safe_dump(topic['offered_qos_profiles'], sort_keys=False)
                    if topic['offered_qos_profiles'] else '',
                    'topic_type_hash': topic['type_description_hash']}
        self._channels[topic['name']] = self._writer.register_channel(
            topic['name'], 'cdr', self._schemas[msgtype], metadata)

    def _topic_counts(self):
        return [(t, self.counts[n]) for n, t in self.topics.items()]

    # --- public -----------------------------------------------------------------------------
    def add_topic(self, name, msgtype, offered_qos_profiles=(), type_hash=None):
        """Declare a topic. msgtype 'pkg/msg/Type'; QoS as rosbag2 v9 dicts (see qos_dict)."""
        if name in self.topics:
            if self.topics[name]['type'] != msgtype:
                raise ValueError(f'topic {name} already recorded as {self.topics[name]["type"]}, '
                                 f'not {msgtype}')
            return
        _, rihs01 = self.types.definition(msgtype)
        topic = {'name': name, 'type': msgtype, 'offered_qos_profiles': list(offered_qos_profiles),
                 'type_description_hash': type_hash or rihs01}
        self.topics[name] = topic
        self.counts[name] = 0
        self._register(topic)

    def write(self, topic, data, log_time_ns, publish_time_ns=None, sequence=0):
        """Append one serialized (CDR) message. log time = receive time, publish = send time."""
        log_time_ns = int(log_time_ns)
        current = self.files[-1]
        if current['message_count'] and self._should_split(current, log_time_ns):
            self._close_file()
            self._open_file()
            current = self.files[-1]
        self._writer.add_message(self._channels[topic], log_time_ns, bytes(data),
                                 int(log_time_ns if publish_time_ns is None else publish_time_ns),
                                 sequence=int(sequence) & 0xFFFFFFFF)
        if current['message_count'] == 0:
            current['start_ns'] = log_time_ns
        current['start_ns'] = min(current['start_ns'], log_time_ns)
        current['end_ns'] = max(current['end_ns'], log_time_ns)
        current['message_count'] += 1
        self.counts[topic] += 1
        self._in_chunk += 1
        now = time.monotonic()
        if self.flush_interval_s is not None and now - self._last_flush >= self.flush_interval_s:
            self.flush()
        elif self._in_chunk >= self.chunk_messages:
            self._writer.flush()   # closes the chunk (no fsync: that is flush_interval_s's)
            self._in_chunk = 0

    def _should_split(self, current, log_time_ns):
        if self.split_duration_ns is not None and log_time_ns - current['start_ns'] >= self.split_duration_ns:
            return True
        if self.split_size_bytes is not None and self._file.tell() >= self.split_size_bytes:
            return True
        return False

    def flush(self):
        """Close the open chunk and push it to the disk, so a crash after this loses nothing."""
        self._writer.flush()
        os.fsync(self._file.fileno())
        self._last_flush = time.monotonic()
        self._in_chunk = 0

    def set_custom_data(self, key, value):
        self.custom_data[str(key)] = str(value)

    def close(self):
        """Finish the current file (summary, indexes, rosbag2 record) and write metadata.yaml."""
        if self._writer is None:
            return
        self._close_file()
        md.write_metadata(self.bag_dir, md.bag_metadata(self.files, self._topic_counts(), self.custom_data))

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
