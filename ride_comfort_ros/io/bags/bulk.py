"""Reading one topic of an intact bag in bulk: many messages per numpy operation.

``rosbags`` hands out one message at a time, and at 200 Hz the Python work per message (a
tuple, a bytes object, a generator step) costs more than decoding it. For an intact storage
file this module finds where the messages of a topic lie and gives them as
:class:`MessageBatch` es (one byte buffer, the offset and length of every message in it), which
:func:`~ride_comfort_ros.io.bags.codec.decode_imu_buffer` decodes without a Python object per
message:

- MCAP with a summary: the chunk indexes and message indexes say where every message of a
  channel sits in its chunk; an uncompressed chunk is read through a memory map of the file
  (no copy), a compressed one is decompressed once. Message records are checked against the
  index (opcode, channel, bounds) and the chunk's CRC is verified as ``rosbags`` does.
- sqlite3: one query per storage file (through apsw), fetched in large batches.

The messages come in the order ``rosbags`` yields them (MCAP: by log time, ties in file order;
sqlite3: ``ORDER BY timestamp``), so that what the readers count (backward steps, repeats) is
the same on either path. Anything unexpected -- no summary, a record that does not match its
index, a CRC mismatch, per-message compression, an SQL error -- raises
:class:`BulkReadUnavailableError` before anything is returned, and the caller reads the bag the
ordinary way, which also handles damage.
"""

from __future__ import annotations

from collections.abc import Iterator
import dataclasses
import itertools
from pathlib import Path
import struct
import zlib

import numpy as np

from ride_comfort_ros.io.bags.codec import _column, _rows_of
from ride_comfort_ros.io.bags.common import MAX_RECEIVE_NS
from ride_comfort_ros.io.bags.layout import _BagLayout
from ride_comfort_ros.io.bags.recovery import _DECOMPRESSORS, _MCAP_MAGIC


class BulkReadUnavailableError(Exception):
    """The bag cannot be read in bulk; read it message by message instead."""


@dataclasses.dataclass(frozen=True, eq=False)
class MessageBatch:
    """Serialized messages lying in one buffer: message i is
    ``buffer[offsets[i]:offsets[i] + lengths[i]]``, received at ``receive_ns[i]``."""

    receive_ns: np.ndarray  # int64 (n,)
    buffer: np.ndarray  # uint8
    offsets: np.ndarray  # int64 (n,)
    lengths: np.ndarray  # int64 (n,)

    @property
    def count(self) -> int:
        return int(self.offsets.size)


@dataclasses.dataclass
class BulkRead:
    """A topic read in bulk: ``batches`` in storage order and, when that is not the order
    rosbags yields, the permutation ``order`` of the concatenated messages that gives it.

    A batch's buffer may be reused by the next batch: decode each before taking the next.
    ``batches`` may still raise :class:`BulkReadUnavailableError` (a chunk that does not
    match its index); the caller then drops what it has and reads the other way.
    """

    batches: Iterator[MessageBatch]
    order: np.ndarray | None


def bulk_read(layout: _BagLayout, topic: str, *, rows_per_batch: int) -> BulkRead:
    """Every message of ``topic``: one batch per MCAP chunk, or per ``rows_per_batch`` rows
    of an sqlite3 file.

    Raises
    ------
    BulkReadUnavailableError
        When the bag is not an intact, indexed bag that this reader understands.
    """
    if layout.open_error is not None or layout.compression_mode:
        raise BulkReadUnavailableError('damaged or compressed bag')
    if not all(file.is_file() for file in layout.files):
        raise BulkReadUnavailableError('a storage file is missing')
    if layout.storage != 'mcap':
        return BulkRead(_checked(_sqlite_batches(file, topic, rows_per_batch)
                                 for file in layout.files), None)
    plans = [_mcap_plan(file, topic) for file in layout.files]
    orders, count = [], 0
    for plan in plans:
        orders.append(count + plan.order if plan.order is not None
                      else np.arange(count, count + plan.count))
        count += plan.count
    needs_order = any(plan.order is not None for plan in plans)
    return BulkRead(_checked(_mcap_batches(plan) for plan in plans),
                    np.concatenate(orders) if needs_order else None)


def _checked(sources) -> Iterator[MessageBatch]:
    for source in sources:
        for batch in source:
            if batch.count and (batch.receive_ns.min() < 0
                                or batch.receive_ns.max() > MAX_RECEIVE_NS):
                raise BulkReadUnavailableError('impossible receive times')
            yield batch


def bulk_batches(layout: _BagLayout, topic: str, *, rows_per_batch: int) -> list[MessageBatch]:
    """Every message of ``topic`` as batches (each with its own buffer), in rosbags' order."""
    bulk = bulk_read(layout, topic, rows_per_batch=rows_per_batch)
    batches = [MessageBatch(b.receive_ns, b.buffer.copy(), b.offsets, b.lengths)
               for b in bulk.batches]
    if bulk.order is None:
        return batches
    buffers = [b.buffer[o:o + n].tobytes() for b in batches
               for o, n in zip(b.offsets.tolist(), b.lengths.tolist(), strict=True)]
    lengths = np.concatenate([b.lengths for b in batches])[bulk.order]
    offsets = np.zeros(lengths.size, np.int64)
    np.cumsum(lengths[:-1], out=offsets[1:])
    receive = np.concatenate([b.receive_ns for b in batches])[bulk.order]
    joined = b''.join(buffers[i] for i in bulk.order.tolist())
    return [MessageBatch(receive, np.frombuffer(joined, np.uint8), offsets, lengths)]


# -- sqlite3 ---------------------------------------------------------------------------------

def _sqlite_batches(file: Path, topic: str, rows_per_batch: int) -> Iterator[MessageBatch]:
    """Batches of rows through apsw (about twice as fast per row as the sqlite3 module)."""
    import apsw

    # rosbags' own query (same plan, hence the same order of equal timestamps).
    query = ('SELECT messages.timestamp, messages.data FROM messages JOIN topics ON '
             'messages.topic_id=topics.id WHERE topics.name = ? ORDER BY timestamp')
    try:
        connection = apsw.Connection(str(file), flags=apsw.SQLITE_OPEN_READONLY)
    except apsw.Error as error:
        raise BulkReadUnavailableError(str(error)) from None
    try:
        cursor = connection.execute(query, (topic,))
        while rows := list(itertools.islice(cursor, rows_per_batch)):
            stamps, datas = zip(*rows, strict=True)
            joined = b''.join(datas)  # TypeError for a NULL or text value: not a message
            lengths = np.fromiter(map(len, datas), np.int64, len(datas))
            offsets = np.zeros(len(datas), np.int64)
            np.cumsum(lengths[:-1], out=offsets[1:])
            yield MessageBatch(np.array(stamps, np.int64), np.frombuffer(joined, np.uint8),
                               offsets, lengths)
    except (apsw.Error, OverflowError, TypeError) as error:
        raise BulkReadUnavailableError(str(error)) from None
    finally:
        connection.close()


# -- MCAP ------------------------------------------------------------------------------------

_OP_FOOTER, _OP_CHANNEL, _OP_MESSAGE, _OP_CHUNK = 0x02, 0x04, 0x05, 0x06
_OP_MESSAGE_INDEX, _OP_CHUNK_INDEX = 0x07, 0x08
_FOOTER_BYTES = 1 + 8 + 20  # opcode, length, summary_start, summary_offset_start, crc
_MESSAGE_HEAD = 1 + 8 + 2 + 4 + 8 + 8  # opcode, length, channel, sequence, log and publish time


@dataclasses.dataclass(frozen=True)
class _ChunkIndex:
    start_offset: int
    index_offsets: dict[int, int]  # channel id -> file offset of its message index
    compression: str
    compressed_size: int
    uncompressed_size: int


class _Cursor:
    """Little-endian fields read one after another from a bytes-like object."""

    def __init__(self, data, position: int = 0):
        self.data, self.position = data, position

    def take(self, fmt: str):
        values = struct.unpack_from(fmt, self.data, self.position)
        self.position += struct.calcsize(fmt)
        return values[0] if len(values) == 1 else values

    def string(self) -> str:
        length = self.take('<I')
        text = bytes(self.data[self.position:self.position + length]).decode('utf-8')
        self.position += length
        return text

    def skip_sized(self) -> None:
        self.position += 4 + self.take('<I')


def _mcap_summary(data: np.ndarray) -> tuple[dict[int, str], list[_ChunkIndex]]:
    """Channels (id -> topic) and chunk indexes from the summary section."""
    size = data.size
    if size < 8 + _FOOTER_BYTES + 8 or bytes(data[:8]) != _MCAP_MAGIC \
            or bytes(data[size - 8:]) != _MCAP_MAGIC:
        raise BulkReadUnavailableError('no MCAP magic at both ends')
    footer = size - 8 - _FOOTER_BYTES
    if data[footer] != _OP_FOOTER:
        raise BulkReadUnavailableError('no footer')
    summary_start = struct.unpack_from('<Q', data, footer + 9)[0]
    if summary_start == 0 or summary_start >= footer:
        raise BulkReadUnavailableError('no summary section')
    channels: dict[int, str] = {}
    chunks: list[_ChunkIndex] = []
    position = summary_start
    while position < footer:
        opcode, length = data[position], struct.unpack_from('<Q', data, position + 1)[0]
        body = _Cursor(data, position + 9)
        if opcode == _OP_CHANNEL:
            identifier, _schema = body.take('<HH')
            channels[identifier] = body.string()
        elif opcode == _OP_CHUNK_INDEX:
            _start, _end, start_offset, _length = body.take('<QQQQ')
            map_end = body.position + 4 + body.take('<I')
            offsets = {}
            while body.position < map_end:
                channel, offset = body.take('<HQ')
                offsets[channel] = offset
            _index_length = body.take('<Q')
            compression = body.string()
            compressed, uncompressed = body.take('<QQ')
            chunks.append(_ChunkIndex(start_offset, offsets, compression, compressed,
                                      uncompressed))
        position += 9 + length
    if position != footer:
        raise BulkReadUnavailableError('the summary runs past the footer')
    return channels, chunks


@dataclasses.dataclass
class _ChunkPlan:
    chunk: _ChunkIndex
    channels: list[tuple[int, np.ndarray, np.ndarray]]  # (channel, record starts, log times)


@dataclasses.dataclass
class _FilePlan:
    file: Path
    chunks: list[_ChunkPlan]
    count: int
    order: np.ndarray | None  # None: storage order is rosbags' order


def _message_index(data: np.ndarray, chunk: _ChunkIndex,
                   channel: int) -> tuple[np.ndarray, np.ndarray]:
    """Record starts (in the chunk's records, file order) and log times of a channel."""
    index_at = chunk.index_offsets[channel]
    if data[index_at] != _OP_MESSAGE_INDEX \
            or struct.unpack_from('<H', data, index_at + 9)[0] != channel:
        raise BulkReadUnavailableError('a message index is not where its chunk index says')
    count_bytes = struct.unpack_from('<I', data, index_at + 11)[0]
    entries = np.frombuffer(data[index_at + 15:index_at + 15 + count_bytes],
                            np.dtype([('time', '<u8'), ('offset', '<u8')]))
    by_position = np.argsort(entries['offset'], kind='stable')
    return (entries['offset'][by_position].astype(np.int64),
            entries['time'][by_position].astype(np.int64))


def _mcap_plan(file: Path, topic: str) -> _FilePlan:
    """Pass 1, from the summary and message indexes only: where every message is, and in
    which order rosbags yields them (by log time; ties by chunk, then place in the chunk)."""
    try:
        data = np.memmap(file, np.uint8, mode='r')
        channels, chunks = _mcap_summary(data)
        wanted = [identifier for identifier, name in channels.items() if name == topic]
        plans, keys = [], []
        for chunk in sorted(chunks, key=lambda c: c.start_offset):
            present = [c for c in wanted if c in chunk.index_offsets]
            entries = [(c, *_message_index(data, chunk, c)) for c in present]
            entries = [entry for entry in entries if entry[1].size]
            if entries:
                plans.append(_ChunkPlan(chunk, entries))
                keys += [(times, chunk.start_offset, starts) for _c, starts, times in entries]
    except (OSError, ValueError, struct.error, UnicodeDecodeError, IndexError) as error:
        raise BulkReadUnavailableError(f'unreadable summary or index ({error})') from None
    count = sum(times.size for times, _chunk, _starts in keys)
    if len(wanted) <= 1 and not _out_of_order(keys):
        return _FilePlan(file, plans, count, None)
    times = np.concatenate([k[0] for k in keys])
    chunk_of = np.concatenate([np.full(k[0].size, k[1], np.int64) for k in keys])
    position = np.concatenate([k[2] for k in keys])
    return _FilePlan(file, plans, count, np.lexsort((position, chunk_of, times)))


def _out_of_order(keys) -> bool:
    """True unless log times rise (ties allowed) through every chunk and across chunks."""
    last = -1
    for times, _chunk, _starts in keys:
        if times[0] < last or np.any(np.diff(times) < 0):
            return True
        last = int(times[-1])
    return False


def _read_chunk_records(handle, chunk: _ChunkIndex, buffer: np.ndarray) -> np.ndarray:
    """The uncompressed records of a chunk, read into ``buffer`` when they are stored plain
    (one buffer for every chunk, so that it stays in the CPU caches), else decompressed."""
    handle.seek(chunk.start_offset)
    head = handle.read(9 + 28)
    if len(head) < 37 or head[0] != _OP_CHUNK:
        raise BulkReadUnavailableError('a chunk index points at no chunk')
    _start, _end, uncompressed_size, crc = struct.unpack_from('<QQQI', head, 9)
    length = struct.unpack('<I', handle.read(4))[0]
    compression = handle.read(length).decode('utf-8')
    records_length = struct.unpack('<Q', handle.read(8))[0]
    if compression != chunk.compression or uncompressed_size != chunk.uncompressed_size:
        raise BulkReadUnavailableError('a chunk does not match its index')
    if compression:
        try:
            stored = handle.read(records_length)
            records = np.frombuffer(_DECOMPRESSORS[compression](stored), np.uint8)
        except Exception as error:  # KeyError or the codec's own error type
            raise BulkReadUnavailableError(f'chunk not decodable ({error})') from None
    else:
        if buffer.size < records_length:
            raise BulkReadUnavailableError('chunk larger than its buffer')
        records = buffer[:records_length]
        if handle.readinto(memoryview(records)) != records_length:
            raise BulkReadUnavailableError('the file ends inside a chunk')
    if records.size != uncompressed_size or (crc and zlib.crc32(records) != crc):
        raise BulkReadUnavailableError('a chunk fails its size or CRC check')
    return records


def _mcap_batches(plan: _FilePlan) -> Iterator[MessageBatch]:
    """Pass 2: each planned chunk read once, its records checked against the index."""
    largest = max((c.chunk.uncompressed_size for c in plan.chunks if not c.chunk.compression),
                  default=0)
    buffer = np.empty(largest, np.uint8)
    with plan.file.open('rb') as handle:
        for chunk_plan in plan.chunks:
            records = _read_chunk_records(handle, chunk_plan.chunk, buffer)
            for channel, starts, times in chunk_plan.channels:
                if starts[-1] + _MESSAGE_HEAD > records.size:
                    raise BulkReadUnavailableError('a message index points past its chunk')
                heads = _rows_of(records, starts, _MESSAGE_HEAD)
                lengths = _column(heads, 1, '<u8').astype(np.int64)
                if np.any(heads[:, 0] != _OP_MESSAGE) or np.any(lengths < 22) \
                        or np.any(starts + 9 + lengths > records.size) \
                        or np.any(_column(heads, 9, '<u2') != channel) \
                        or np.any(_column(heads, 15, '<u8').astype(np.int64) != times):
                    raise BulkReadUnavailableError('a message record does not match its index')
                yield MessageBatch(times, records, starts + _MESSAGE_HEAD, lengths - 22)
