"""Read a bag directory record by record, keeping every chunk that validates, naming every hole.

scan_file() walks each .mcap from the front, record by record, with the mcap library's record
parsers (mcap.records) on exact byte slices: a chunk is kept when its record parses, its data
decompresses, its CRC matches and every record inside parses; otherwise it is skipped and named
as a Gap (which chunk, byte range, messages lost, log-time range) and the walk goes on after it.
Where the walk cannot go on (a record header itself damaged), it resynchronises at the next
chunk: from the summary's chunk index when the footer and summary are readable, else by looking
for the next byte position where a chunk header is consistent (opcode, lengths, compression).
A file cut short (a crash, kill -9) ends in a Gap of kind 'torn'. Neither the summary nor
metadata.yaml is needed; when they are there they are checked too (summary CRC, data-section
CRC). FileScan.complete is True only for a file with footer and no damage at all.
"""
from __future__ import annotations

import glob
import io
import os
import struct
import zlib
from dataclasses import dataclass, field

import yaml
from mcap.data_stream import ReadDataStream
from mcap.opcode import Opcode
from mcap.records import (Channel, Chunk, ChunkIndex, DataEnd, Footer, Header, Message, MessageIndex,
                          Metadata, Schema, Statistics)

MAGIC = b'\x89MCAP0\r\n'
OPCODES = {int(o) for o in Opcode}
REPAIR_METADATA = 'deltawing_rig_repair'   # MCAP metadata record of a repaired file: its gaps


class BagError(Exception):
    """A bag or file that cannot be read at all (not MCAP, no files); the message says why."""


class NotABag(BagError, ValueError):
    """Input that is not a bag at all: missing, an empty directory, no .mcap files, not MCAP magic.
    Bad input (exit 2, one line, for every command), unlike a real bag that is damaged (a verdict:
    `bag info` exits 1, report/compare warn and go on). A ValueError, so rig's dispatcher prints it
    in one line with exit 2 where a command does not catch it; exit_status() says which is which."""


def exit_status(exc) -> int:
    """Exit code of a command that could not read a bag: 2 when it is not a bag (bad input), 1 when
    a real bag gave nothing usable."""
    return 2 if isinstance(exc, NotABag) else 1


class _Damaged(Exception):
    """A record that does not parse or validate (internal)."""


@dataclass
class Gap:
    """A hole in a bag: bytes that held (or may have held) messages that cannot be used."""
    file: str                        # base name of the .mcap
    kind: str                        # chunk | torn | unreadable | missing_file | index
    reason: str
    chunk: int | None = None         # chunk number in the file (0-based, file order)
    byte_start: int | None = None
    byte_end: int | None = None
    messages_lost: int | None = None     # None: not known
    log_start_ns: int | None = None
    log_end_ns: int | None = None

    def as_dict(self):
        return {k: getattr(self, k) for k in ('file', 'kind', 'reason', 'chunk', 'byte_start', 'byte_end',
                                              'messages_lost', 'log_start_ns', 'log_end_ns')}

    @classmethod
    def from_dict(cls, d):
        return cls(**{k: d.get(k) for k in ('file', 'kind', 'reason', 'chunk', 'byte_start', 'byte_end',
                                             'messages_lost', 'log_start_ns', 'log_end_ns')})

    @property
    def loses_messages(self):
        return self.messages_lost is None or self.messages_lost > 0

    def describe(self) -> str:
        if self.kind == 'missing_file':
            where = f'{self.file}: file missing'
        elif self.chunk is not None:
            where = f'{self.file}: chunk {self.chunk}'
        else:
            where = f'{self.file}: {"torn" if self.kind == "torn" else "damaged"}'
        if self.byte_start is not None:
            where += f' (bytes {self.byte_start}-{self.byte_end})'
        lost = 'unknown number of messages lost' if self.messages_lost is None else \
            f'{self.messages_lost} message{"" if self.messages_lost == 1 else "s"} lost'
        when = ''
        if self.log_start_ns is not None and self.log_end_ns is None:
            when = f', after log time {self.log_start_ns * 1e-9:.6f} s'
        elif self.log_start_ns is not None:
            when = f', log time {self.log_start_ns * 1e-9:.6f}-{self.log_end_ns * 1e-9:.6f} s'
        return f'{where}: {self.reason}; {lost}{when}'


@dataclass
class ChunkInfo:
    number: int
    offset: int
    length: int                      # whole record, opcode to end
    ok: bool
    messages: int | None = None      # messages inside (valid chunk) or from its message index
    start_ns: int | None = None
    end_ns: int | None = None
    reason: str = ''


@dataclass
class FileScan:
    path: str
    schemas: dict = field(default_factory=dict)     # id -> Schema
    channels: dict = field(default_factory=dict)    # id -> Channel
    metadata: dict = field(default_factory=dict)    # name -> dict
    messages: list = field(default_factory=list)    # Message records of valid chunks, file order
    complete: bool = False                          # footer reached and nothing damaged
    footer: bool = False                            # a valid footer closes the file
    problem: str = ''                               # all damage in one string ('' when whole)
    gaps: list = field(default_factory=list)        # Gap, file order
    chunks: list = field(default_factory=list)      # ChunkInfo, file order
    message_count: int = 0                          # messages recovered (also without keep_messages)
    channel_counts: dict = field(default_factory=dict)  # channel id -> messages recovered
    last_log_ns: int | None = None                  # latest log time recovered
    statistics: object = None                       # Statistics record of the summary, if read
    recorded_gaps: list = field(default_factory=list)   # Gap recorded by an earlier `bag repair`

    @property
    def name(self):
        return os.path.basename(self.path)

    @property
    def damaged(self):
        return bool(self.gaps) or not self.footer or bool(self.orphans)

    @property
    def orphans(self):
        """{channel id: messages} of messages whose channel record was lost (unusable)."""
        return {c: k for c, k in self.channel_counts.items() if c not in self.channels}

    def topic_counts(self):
        out = {}
        for cid, k in self.channel_counts.items():
            if cid in self.channels:
                out[self.channels[cid].topic] = out.get(self.channels[cid].topic, 0) + k
        return out


# --- strict record parsing --------------------------------------------------------------------
class _Strict(ReadDataStream):
    """ReadDataStream that refuses short reads (the library's returns what is there)."""

    def read(self, length):
        data = super().read(length)
        if len(data) != length:
            raise _Damaged(f'record ends {length - len(data)} bytes early')
        return data


def _parse(cls, body, *extra):
    s = _Strict(io.BytesIO(body))
    try:
        rec = cls.read(s, *extra)
    except _Damaged:
        raise
    except Exception as exc:  # noqa: BLE001 (UnicodeDecodeError, struct.error, ...)
        raise _Damaged(f'{cls.__name__} record does not parse ({type(exc).__name__})') from None
    if s.count > len(body):
        raise _Damaged(f'{cls.__name__} record overruns its length')
    return rec, s.count


def _decompress(chunk):
    if chunk.compression == 'zstd':
        import zstandard
        try:
            data = zstandard.ZstdDecompressor().decompress(chunk.data, max_output_size=chunk.uncompressed_size)
        except Exception as exc:  # noqa: BLE001
            raise _Damaged(f'zstd data does not decompress ({exc})') from None
    elif chunk.compression == 'lz4':
        import lz4.frame
        try:
            data = lz4.frame.decompress(chunk.data)
        except Exception as exc:  # noqa: BLE001
            raise _Damaged(f'lz4 data does not decompress ({exc})') from None
    elif chunk.compression == '':
        data = chunk.data
    else:
        raise _Damaged(f'unknown compression {chunk.compression!r}')
    if len(data) != chunk.uncompressed_size:
        raise _Damaged(f'decompressed to {len(data)} bytes, header says {chunk.uncompressed_size}')
    if chunk.uncompressed_crc and zlib.crc32(data) != chunk.uncompressed_crc:
        raise _Damaged('CRC mismatch')
    return data


def _chunk_records(chunk):
    """(schemas, channels, messages) inside a chunk; _Damaged if anything fails."""
    data = _decompress(chunk)
    schemas, channels, messages = [], [], []
    pos, n = 0, len(data)
    while pos < n:
        if pos + 9 > n:
            raise _Damaged('chunk records end inside a record header')
        opcode, length = data[pos], struct.unpack_from('<Q', data, pos + 1)[0]
        if pos + 9 + length > n:
            raise _Damaged('a record inside the chunk overruns it')
        body = data[pos + 9:pos + 9 + length]
        if opcode == Opcode.MESSAGE:
            messages.append(_parse(Message, body, length)[0])
        elif opcode == Opcode.SCHEMA:
            schemas.append(_parse(Schema, body)[0])
        elif opcode == Opcode.CHANNEL:
            channels.append(_parse(Channel, body)[0])
        elif opcode not in OPCODES:
            raise _Damaged(f'unknown record opcode 0x{opcode:02x} inside the chunk')
        pos += 9 + length
    return schemas, channels, messages


def _chunk_header_at(data, p, limit, times=True):
    """(record length, start_ns, end_ns) when a consistent chunk record header starts at p, else None."""
    if p + 9 + 40 > limit or data[p] != Opcode.CHUNK:
        return None
    length, t0, t1, usize, _crc, clen = struct.unpack_from('<QQQQII', data, p + 1)
    if clen not in (0, 3, 4) or p + 9 + 36 + clen + 8 > limit:
        return None
    comp = bytes(data[p + 9 + 32:p + 9 + 32 + clen])
    if comp not in (b'', b'lz4', b'zstd'):
        return None
    rlen = struct.unpack_from('<Q', data, p + 9 + 32 + clen)[0]
    if length != 40 + clen + rlen or (comp == b'' and usize != rlen) or (times and t1 < t0):
        return None
    return length, t0, t1


def _plausible_record(data, p, n):
    """A whole record header at p within n bytes (or p == n)."""
    return p == n or (p + 9 <= n and data[p] in OPCODES and p + 9 + struct.unpack_from('<Q', data, p + 1)[0] <= n)


def _plausible_next(data, p, n):
    """What may follow a record: the end, a cut header, or a header with a sane opcode and length
    (the record itself may be cut by the end of the file)."""
    return p + 9 > n or (data[p] in OPCODES and struct.unpack_from('<Q', data, p + 1)[0] < 1 << 40)


def _next_chunk(data, start, limit, known):
    """The offset of the next chunk header at or after start (from the chunk index, else searched)."""
    for off in known:
        if off >= start and _chunk_header_at(data, off, len(data)):
            return off
    p = start
    while True:
        p = data.find(b'\x06', p, limit)
        if p < 0:
            return None
        if _chunk_header_at(data, p, len(data)):
            return p
        p += 1


def _index_records(data, ci, limit):
    """The MessageIndex records a ChunkIndex points to ([] when any is unreadable)."""
    out = []
    for off in ci.message_index_offsets.values():
        if not (_plausible_record(data, off, limit) and data[off] == Opcode.MESSAGE_INDEX):
            return []
        length = struct.unpack_from('<Q', data, off + 1)[0]
        try:
            out.append(_parse(MessageIndex, data[off + 9:off + 9 + length])[0])
        except _Damaged:
            return []
    return out


def _read_summary(data):
    """(footer, summary records {opcode: [records]}, summary_start, problem) from the file's end."""
    n = len(data)
    fpos = n - 8 - 29
    if n < 8 + 29 + 8 or data[n - 8:] != MAGIC or data[fpos] != Opcode.FOOTER or \
            struct.unpack_from('<Q', data, fpos + 1)[0] != 20:
        return None, {}, None, ''
    footer = _parse(Footer, data[fpos + 9:fpos + 29])[0]
    recs = {}
    start = footer.summary_start
    if not start:
        return footer, recs, fpos, ''
    if not 8 <= start <= fpos:
        return footer, recs, None, f'footer points to a summary at byte {start}, outside the file'
    problem = ''
    if footer.summary_crc and zlib.crc32(data[start:fpos + 1 + 8 + 16]) != footer.summary_crc:
        problem = 'summary section CRC mismatch'
    p = start
    parsers = {Opcode.SCHEMA: Schema, Opcode.CHANNEL: Channel, Opcode.CHUNK_INDEX: ChunkIndex,
               Opcode.STATISTICS: Statistics}
    while p < fpos:
        if not _plausible_record(data, p, fpos):
            return footer, recs, start, problem or f'summary section unreadable at byte {p}'
        opcode, length = data[p], struct.unpack_from('<Q', data, p + 1)[0]
        if opcode in parsers:
            try:
                recs.setdefault(opcode, []).append(_parse(parsers[opcode], data[p + 9:p + 9 + length])[0])
            except _Damaged as exc:
                return footer, recs, start, problem or f'summary record at byte {p}: {exc}'
        p += 9 + length
    return footer, recs, start, problem


# --- the file walk ------------------------------------------------------------------------------
def scan_file(path, keep_messages=True) -> FileScan:
    """Every valid record of one .mcap file; damaged chunks and unreadable bytes become Gaps."""
    result = FileScan(path=path)
    name = result.name
    with open(path, 'rb') as f:
        data = f.read()
    _check_magic(path, data[:len(MAGIC)])
    n = len(data)
    footer, summary, summary_start, summary_problem = _read_summary(data)
    result.footer = footer is not None
    index = sorted(summary.get(Opcode.CHUNK_INDEX, []), key=lambda c: c.chunk_start_offset)
    known = [c.chunk_start_offset for c in index]
    if summary.get(Opcode.STATISTICS):
        result.statistics = summary[Opcode.STATISTICS][0]
    limit = summary_start if summary_start is not None else n
    chunks, msg_index = [], {}       # msg_index: chunk offset -> [MessageIndex]
    regions = []                     # (start, end, reason): unreadable bytes outside any chunk
    torn = None                      # (start, reason) where the file ends inside a record
    data_end_crc = None
    last_chunk = None
    pos = 8
    data_section_end = None

    def skip_to(start, reason):
        nxt = _next_chunk(data, start + 1, limit, known)
        if nxt is None:
            nxt = limit
        regions.append((start, nxt, reason))
        return nxt

    while pos < limit:
        if pos + 9 > n:
            torn = (pos, 'the file ends inside a record header')
            break
        opcode, length = data[pos], struct.unpack_from('<Q', data, pos + 1)[0]
        if opcode not in OPCODES:
            pos = skip_to(pos, f'no valid record at byte {pos} (opcode 0x{opcode:02x})')
            continue
        end = pos + 9 + length
        if end > limit:
            # a record cut by the end of the file, or a length field damaged
            nxt = _next_chunk(data, pos + 1, limit, known)
            t0 = t1 = None
            if opcode == Opcode.CHUNK and pos + 9 + 16 <= n:
                t0, t1 = struct.unpack_from('<QQ', data, pos + 9)
            if nxt is None and footer is None:
                torn = (pos, 'the file ends inside a chunk' if opcode == Opcode.CHUNK
                        else 'the file ends inside a record')
                if opcode == Opcode.CHUNK:
                    chunks.append(ChunkInfo(len(chunks), pos, n - pos, False, None, t0, t1,
                                            'cut by the end of the file'))
                break
            nxt = limit if nxt is None else nxt
            if opcode == Opcode.CHUNK:
                last_chunk = ChunkInfo(len(chunks), pos, nxt - pos, False, None, t0, t1,
                                       'chunk length field damaged (it runs past the data section)')
                chunks.append(last_chunk)
            else:
                regions.append((pos, nxt, f'record at byte {pos} runs past the end of the data'))
            pos = nxt
            continue
        body = data[pos + 9:end]
        if opcode == Opcode.CHUNK:
            info = ChunkInfo(len(chunks), pos, end - pos, False)
            hdr = _chunk_header_at(data, pos, n, times=False)
            if len(body) >= 16:
                info.start_ns, info.end_ns = struct.unpack_from('<QQ', body, 0)
            try:
                if hdr is None:
                    raise _Damaged('chunk header inconsistent (lengths or compression)')
                chunk = _parse(Chunk, body)[0]
                schemas, channels, messages = _chunk_records(chunk)
            except _Damaged as exc:
                info.reason = str(exc)
                chunks.append(info)
                last_chunk = info
                if hdr is None or not _plausible_next(data, end, n):
                    pos = _next_chunk(data, pos + 1, limit, known)
                    if pos is None:
                        pos = limit
                    info.length = pos - info.offset
                else:
                    pos = end
                continue
            info.ok, info.messages = True, len(messages)
            chunks.append(info)
            last_chunk = info
            for s in schemas:
                result.schemas.setdefault(s.id, s)
            for c in channels:
                result.channels.setdefault(c.id, c)
            result.message_count += len(messages)
            for m in messages:
                result.channel_counts[m.channel_id] = result.channel_counts.get(m.channel_id, 0) + 1
                if result.last_log_ns is None or m.log_time > result.last_log_ns:
                    result.last_log_ns = m.log_time
            if keep_messages:
                result.messages.extend(messages)
            pos = end
            continue
        if end != limit and not _plausible_next(data, end, n):
            pos = skip_to(pos, f'record at byte {pos} is followed by no valid record')
            continue
        try:
            if opcode == Opcode.MESSAGE_INDEX:
                mi = _parse(MessageIndex, body)[0]
                if last_chunk is not None:
                    msg_index.setdefault(last_chunk.offset, []).append(mi)
            elif opcode == Opcode.MESSAGE:
                m = _parse(Message, body, length)[0]
                result.message_count += 1
                result.channel_counts[m.channel_id] = result.channel_counts.get(m.channel_id, 0) + 1
                if keep_messages:
                    result.messages.append(m)
            elif opcode == Opcode.SCHEMA:
                s = _parse(Schema, body)[0]
                result.schemas.setdefault(s.id, s)
            elif opcode == Opcode.CHANNEL:
                c = _parse(Channel, body)[0]
                result.channels.setdefault(c.id, c)
            elif opcode == Opcode.METADATA:
                md = _parse(Metadata, body)[0]
                result.metadata[md.name] = dict(md.metadata)
            elif opcode == Opcode.HEADER:
                _parse(Header, body)
            elif opcode == Opcode.DATA_END:
                data_end_crc = _parse(DataEnd, body)[0].data_section_crc
                data_section_end = pos
                pos = end
                break
            elif opcode == Opcode.FOOTER:
                pos = end
                break
        except _Damaged as exc:
            pos = skip_to(pos, f'record at byte {pos}: {exc}')
            continue
        pos = end
    # schemas and channels the data section lost (a damaged first chunk): from a sound summary
    if not summary_problem:
        for sc in summary.get(Opcode.SCHEMA, []):
            result.schemas.setdefault(sc.id, sc)
        for c in summary.get(Opcode.CHANNEL, []):
            result.channels.setdefault(c.id, c)
    last_ns = result.last_log_ns
    if footer is None and data_section_end is None and torn is None:
        torn = (pos, 'the file ends without data end, summary and footer (the writer did not finish): '
                     'anything recorded after this point is not in the file')
    # --- the damage, as gaps ---------------------------------------------------------------
    by_offset = {c.chunk_start_offset: c for c in index}
    for ch in chunks:
        ci = by_offset.get(ch.offset)
        if ci is not None:
            ch.start_ns, ch.end_ns = ci.message_start_time, ci.message_end_time
            ch.length = ci.chunk_length
        mis = msg_index.get(ch.offset)
        if not ch.ok and not mis and ci is not None:
            mis = _index_records(data, ci, limit)
        if not ch.ok and mis:
            ch.messages = sum(len(mi.records) for mi in mis)
            times = [t for mi in mis for t, _ in mi.records]
            if times:
                ch.start_ns, ch.end_ns = min(times), max(times)
    found = {c.offset for c in chunks}
    for ci in index:                 # chunks the index knows that the walk did not find
        if ci.chunk_start_offset not in found:
            mis = _index_records(data, ci, limit)
            chunks.append(ChunkInfo(-1, ci.chunk_start_offset, ci.chunk_length, False,
                                    sum(len(mi.records) for mi in mis) if mis else None,
                                    ci.message_start_time, ci.message_end_time,
                                    'chunk header unreadable'))
    chunks.sort(key=lambda c: c.offset)
    for i, ch in enumerate(chunks):
        ch.number = i
    gaps = []
    for ch in chunks:
        if not ch.ok:
            kind = 'torn' if torn and ch.offset == torn[0] else 'chunk'
            gaps.append(Gap(name, kind, ch.reason, ch.number, ch.offset, ch.offset + ch.length, ch.messages,
                            ch.start_ns, ch.end_ns))
    for start, end, reason in regions:
        inside = [c for c in chunks if not c.ok and start <= c.offset < end]
        if inside:
            continue                 # the lost chunk in it is the gap already
        # bytes between chunks: indexes only, when the chunk index accounts for every chunk
        lost = 0 if index else None
        gaps.append(Gap(name, 'unreadable', reason, None, start, end, lost))
    if torn and not any(g.kind == 'torn' for g in gaps):
        # cut between chunks (or inside a message index): what came after is not known
        gaps.append(Gap(name, 'torn', torn[1], None, torn[0], n, None, last_ns, None))
    if summary_problem:
        gaps.append(Gap(name, 'index', summary_problem, None, summary_start, n, 0))
    if data_end_crc and data_section_end is not None and not gaps and not summary_problem:
        if zlib.crc32(data[:data_section_end]) != data_end_crc:
            gaps.append(Gap(name, 'index', 'data section CRC mismatch outside the chunks (indexes)',
                            None, 8, data_section_end, 0))
    gaps.sort(key=lambda g: (g.byte_start if g.byte_start is not None else n))
    result.gaps, result.chunks = gaps, chunks
    rec = result.metadata.get(REPAIR_METADATA)
    if rec:
        result.recorded_gaps = recorded_gaps(rec)
    problems = [g.describe() for g in gaps]
    if not result.footer:
        problems.insert(0, f'{name}: incomplete (no footer: the writer did not finish)')
    for cid, k in sorted(result.orphans.items()):
        problems.append(f'{name}: {k} messages of channel {cid}, whose channel record was lost, are unusable')
    result.problem = '; '.join(problems)
    result.complete = result.footer and not gaps and not result.orphans
    return result


def recorded_gaps(record: dict) -> list:
    """Gaps from a repair record {'gaps': yaml list} (MCAP metadata or metadata.yaml custom data)."""
    try:
        items = yaml.safe_load(record.get('gaps', '') or '[]') or []
        return [Gap.from_dict(d) for d in items if isinstance(d, dict)]
    except (yaml.YAMLError, TypeError):
        return []


def gaps_text(gaps) -> str:
    return yaml.safe_dump([g.as_dict() for g in gaps], sort_keys=False, default_flow_style=True, width=1 << 20)


# --- the bag directory ------------------------------------------------------------------------------
def read_metadata(bag_path):
    """(info dict or None, problems): metadata.yaml of a bag directory, checked for shape."""
    meta = os.path.join(bag_path, 'metadata.yaml')
    if not os.path.isfile(meta):
        return None, ['metadata.yaml missing (the recorder did not finish; `rig bag repair` writes it)']
    try:
        with open(meta) as f:
            doc = yaml.safe_load(f)
    except yaml.YAMLError as exc:
        mark = getattr(exc, 'problem_mark', None)
        at = f' at line {mark.line + 1}' if mark is not None else ''
        return None, [f'metadata.yaml: not YAML{at} ({getattr(exc, "problem", None) or type(exc).__name__})']
    except (OSError, UnicodeDecodeError) as exc:
        return None, [f'metadata.yaml: unreadable ({type(exc).__name__})']
    if not isinstance(doc, dict) or not isinstance(doc.get('rosbag2_bagfile_information'), dict):
        return None, ['metadata.yaml: no rosbag2_bagfile_information mapping']
    info = doc['rosbag2_bagfile_information']
    problems = []
    for key, typ in (('relative_file_paths', list), ('message_count', int), ('topics_with_message_count', list),
                     ('files', list), ('storage_identifier', str)):
        if key not in info:
            problems.append(f'metadata.yaml: key {key} missing')
        elif not isinstance(info[key], typ) or isinstance(info[key], bool):
            problems.append(f'metadata.yaml: {key} is not a {typ.__name__}')
    if isinstance(info.get('relative_file_paths'), list) and \
            not all(isinstance(p, str) for p in info['relative_file_paths']):
        problems.append('metadata.yaml: relative_file_paths holds a non-string')
        info['relative_file_paths'] = [p for p in info['relative_file_paths'] if isinstance(p, str)]
    return info, problems


def mcap_files(bag_path):
    """The .mcap files of a bag directory in order (or the one file given): those listed in
    metadata.yaml that exist, then any other .mcap of the directory; sorted by name without one."""
    if os.path.isfile(bag_path):
        return [bag_path]
    if not os.path.isdir(bag_path):
        raise NotABag(f'{bag_path}: no such bag directory or file')
    info, _ = read_metadata(bag_path)
    listed = []
    if info is not None and isinstance(info.get('relative_file_paths'), list):
        listed = [os.path.join(bag_path, p) for p in info['relative_file_paths']
                  if isinstance(p, str) and os.path.isfile(os.path.join(bag_path, p))]
    others = sorted((p for p in glob.glob(os.path.join(bag_path, '*.mcap')) if p not in listed),
                    key=lambda p: (len(p), p))
    files = listed + others
    if not files:
        raise NotABag(f'{bag_path}: no .mcap files in the bag directory')
    return files


def _check_magic(path, head: bytes) -> None:
    if head != MAGIC:
        raise NotABag(f'{path} is not an MCAP file (bad magic bytes {head!r})')


def check_is_bag(bag_path) -> list:
    """The bag's .mcap files after reading only their magic bytes: NotABag for a missing path, a
    directory without .mcap files or a file that is no MCAP (what a launch checks before any node
    starts; the whole walk, ``scan``, finds damage)."""
    files = mcap_files(bag_path)
    for name in files:
        try:
            with open(name, 'rb') as f:
                head = f.read(len(MAGIC))
        except OSError as exc:
            raise NotABag(f'{name}: cannot read: {exc.strerror or exc}') from None
        _check_magic(name, head)
    return files


def scan(bag_path, keep_messages=True):
    """FileScan of every file of a bag, in order."""
    return [scan_file(p, keep_messages) for p in mcap_files(bag_path)]


def bag_damage(bag_path, scans=None) -> list:
    """One line per damage problem of a bag ([] for a whole bag): damaged or torn files (every
    gap), metadata.yaml missing, unreadable or inconsistent with the files, listed files missing,
    and the holes an earlier `bag repair` recorded."""
    if scans is None:
        scans = scan(bag_path, keep_messages=False)
    lines = []
    for fs in scans:
        if not fs.footer:
            lines.append(f'{fs.name}: incomplete (no footer: the writer did not finish); '
                         f'{fs.message_count} messages readable (`rig bag repair` makes it whole)')
        lines += [g.describe() for g in fs.gaps]
        lines += [f'{fs.name}: {k} messages of channel {cid}, whose channel record was lost, are unusable'
                  for cid, k in sorted(fs.orphans.items())]
        lines += [f'repaired earlier: {g.describe()}' for g in fs.recorded_gaps if g.loses_messages]
    if os.path.isfile(bag_path):
        return lines
    info, problems = read_metadata(bag_path)
    lines += problems
    if info is None:
        return lines
    names = {fs.name: fs for fs in scans}
    listed = [p for p in info.get('relative_file_paths') or [] if isinstance(p, str)]
    per_file = {f.get('path'): f for f in info.get('files') or [] if isinstance(f, dict)}
    for p in listed:
        if p not in names:
            f = per_file.get(p, {})
            count = f.get('message_count')
            lines.append(f'{p}: listed in metadata.yaml but missing'
                         + (f' ({count} messages by metadata.yaml)' if isinstance(count, int) else ''))
    for name in names:
        if listed and name not in listed:
            lines.append(f'{name}: not listed in metadata.yaml')
    rec = (info.get('custom_data') or {}) if isinstance(info.get('custom_data'), dict) else {}
    seen = {(g.file, g.byte_start) for fs in scans for g in fs.recorded_gaps}
    for g in recorded_gaps({'gaps': rec.get(f'{REPAIR_METADATA}.gaps', '')}):
        if (g.file, g.byte_start) not in seen and g.loses_messages:
            lines.append(f'repaired earlier: {g.describe()}')
    # counts, where the files are whole (a damaged file's counts differ for a reason already named)
    for name, fs in names.items():
        f = per_file.get(name)
        if f is not None and fs.complete and isinstance(f.get('message_count'), int) \
                and f['message_count'] != fs.message_count:
            lines.append(f'metadata.yaml: {name} has {fs.message_count} messages, metadata.yaml says '
                         f'{f["message_count"]}')
    if all(fs.complete for fs in scans) and all(p in names for p in listed):
        total = sum(fs.message_count for fs in scans)
        if isinstance(info.get('message_count'), int) and info['message_count'] != total:
            lines.append(f'metadata.yaml: message_count {info["message_count"]}, the files hold {total}')
        counts = {}
        for fs in scans:
            for topic, k in fs.topic_counts().items():
                counts[topic] = counts.get(topic, 0) + k
        for t in info.get('topics_with_message_count') or []:
            try:
                topic, c = t['topic_metadata']['name'], t['message_count']
            except (KeyError, TypeError):
                lines.append('metadata.yaml: a topics_with_message_count entry lacks topic_metadata.name '
                             'or message_count')
                continue
            if counts.get(topic, 0) != c:
                lines.append(f'metadata.yaml: {topic} has {counts.get(topic, 0)} messages, metadata.yaml says {c}')
    return lines
