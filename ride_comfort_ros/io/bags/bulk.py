"""Reading one topic of an intact bag in bulk: many messages per numpy operation.

``rosbags`` hands out one message at a time, and at 200 Hz the Python work per message (a
tuple, a bytes object, a generator step) costs more than decoding it. For an intact storage
file this module finds where the messages of a topic lie and gives them as
:class:`MessageBatch` es (one byte buffer, the offset and length of every message in it), which
:func:`~ride_comfort_ros.io.bags.codec.decode_imu_buffer` decodes without a Python object per
message:

- MCAP with a summary: the chunk indexes and message indexes say where every message of a
  channel sits in its chunk; an uncompressed chunk is read into one reused buffer, a
  compressed one is decompressed once. Message records are checked against the index
  (opcode, channel, log time, bounds) and the chunk's CRC is verified as ``rosbags`` does.
  Damage inside a chunk is not a reason to give up the rest of the file: a chunk that
  fails its CRC, size or decompression, or a message record that does not match its index,
  is left out message by message (``MessageBatch.intact``) and written down as a
  :class:`DamageFound` with its log times, and the next chunk is read as usual. Without a
  CRC, a record is trusted only when a valid record follows it (see
  :func:`_followed_by_a_record`); a plain chunk whose head or message index is damaged is
  still read where the chunk index puts it.
- sqlite3: the ``messages`` table from the file's pages
  (:mod:`~ride_comfort_ros.io.bags.sqlite_pages`), else one query per storage file through
  apsw, fetched in large batches.

The messages come in the order ``rosbags`` yields them (MCAP: by log time, ties in file order;
sqlite3: ``ORDER BY timestamp``), so that what the readers count (backward steps, repeats) is
the same on either path. Anything else unexpected -- no summary, an unreadable chunk index,
per-message compression, an SQL error -- raises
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

try:  # ISA-L's CRC-32 (the same checksum as zlib's, about 3x as fast), when it is installed
    from isal.isal_zlib import crc32 as _crc32
except ImportError:  # pragma: no cover - depends on the environment
    _crc32 = zlib.crc32

from ride_comfort_ros.io.bags.codec import MessageGrid, _column, _fixed_step, _rows_of, _strided
from ride_comfort_ros.io.bags.common import MAX_RECEIVE_NS
from ride_comfort_ros.io.bags.layout import _BagLayout
from ride_comfort_ros.io.bags.recovery import _DECOMPRESSORS, _MCAP_MAGIC
from ride_comfort_ros.io.bags.sqlite_pages import (
    SqlitePagesUnavailableError,
    read_messages_table,
    read_table_blocks,
)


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
    intact: np.ndarray | None = None  # bool (n,): False for bytes that are damaged; None: all
    step: int | None = None  # when known: message i starts at offsets[0] + i * step
    grid: MessageGrid | None = None  # when known: the messages lie in that grid, in order

    @property
    def count(self) -> int:
        return int(self.offsets.size)


@dataclasses.dataclass(frozen=True)
class DamageFound:
    """Messages of the topic left out because the bytes that hold them are damaged.

    ``start_ns`` / ``end_ns`` are the log (receive) times of the first and last message left
    out, from the file's index, which lies elsewhere in the file than the damage.
    """

    start_ns: int
    end_ns: int
    messages: int
    reason: str


@dataclasses.dataclass
class BulkRead:
    """A topic read in bulk: ``batches`` in storage order and, when that is not the order
    rosbags yields, the permutation ``order`` of the concatenated messages that gives it.

    A batch's buffer may be reused by the next batch: decode each before taking the next.
    ``batches`` may still raise :class:`BulkReadUnavailableError` (an index that points at
    no chunk); the caller then drops what it has and reads the other way. ``damage`` fills
    while ``batches`` is iterated: one span per damaged chunk or run of damaged records.
    """

    batches: Iterator[MessageBatch]
    order: np.ndarray | None
    damage: list[DamageFound] = dataclasses.field(default_factory=list)
    count: int | None = None  # messages the batches hold together, when known beforehand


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
        bulk = BulkRead(iter(()), None)
        bulk.batches = _checked([_sqlite_batches(layout.files, topic, rows_per_batch, bulk)])
        return bulk
    plans = [_mcap_plan(file, topic) for file in layout.files]
    orders, count = [], 0
    for plan in plans:
        orders.append(count + plan.order if plan.order is not None
                      else np.arange(count, count + plan.count))
        count += plan.count
    needs_order = any(plan.order is not None for plan in plans)
    damage: list[DamageFound] = []
    return BulkRead(_checked(_mcap_batches(plan, damage) for plan in plans),
                    np.concatenate(orders) if needs_order else None, damage, count)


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
    batches = [MessageBatch(b.receive_ns, b.buffer.copy(), b.offsets, b.lengths, b.intact)
               for b in bulk.batches]
    if bulk.order is None:
        return batches
    buffers = [b.buffer[o:o + n].tobytes() for b in batches
               for o, n in zip(b.offsets.tolist(), b.lengths.tolist(), strict=True)]
    lengths = np.concatenate([b.lengths for b in batches])[bulk.order]
    intact = None if all(b.intact is None for b in batches) else np.concatenate(
        [np.ones(b.count, bool) if b.intact is None else b.intact for b in batches])[bulk.order]
    offsets = np.zeros(lengths.size, np.int64)
    np.cumsum(lengths[:-1], out=offsets[1:])
    receive = np.concatenate([b.receive_ns for b in batches])[bulk.order]
    joined = b''.join(buffers[i] for i in bulk.order.tolist())
    return [MessageBatch(receive, np.frombuffer(joined, np.uint8), offsets, lengths, intact)]


# -- sqlite3 ---------------------------------------------------------------------------------

def _sqlite_batches(files, topic: str, rows_per_batch: int,
                    bulk: BulkRead) -> Iterator[MessageBatch]:
    """The batches of every storage file, one after the other; when those of a file came in
    rowid order and its timestamps do not rise throughout, ``bulk.order`` is set (once all
    are given) to what puts them in rosbags' order."""
    orders, count, needs_order = [], 0, False
    for file in files:
        order, found = yield from _sqlite_file_batches(file, topic, rows_per_batch)
        orders.append(count + (np.arange(found) if order is None else order))
        needs_order |= order is not None
        count += found
    if needs_order:
        bulk.order = np.concatenate(orders)


def _sqlite_file_batches(file: Path, topic: str, rows_per_batch: int):
    """Batches of one file in rosbags' order (``ORDER BY timestamp``; equal timestamps in row
    order, as its index scan gives them), or in rowid order with the stable sort that gives
    rosbags' order returned: ``(order or None, messages)``.

    The pages are read block by block (:func:`read_table_blocks`) when the table's leaves
    lie in file order, else all at once from a memory map (:func:`read_messages_table`),
    else the rows come through apsw. Rows that a block's pages do not give as expected (a
    message on overflow pages, say, of a topic that began later) come through apsw from
    there on, still in rowid order."""
    given = 0
    stamps = []
    try:
        root, columns, ids = _sqlite_messages_table(file, topic)
        for rows in read_table_blocks(file, root, columns, ids):
            if rows.timestamps.size:
                stamps.append(rows.timestamps)
                given += rows.timestamps.size
                yield MessageBatch(rows.timestamps, rows.data, rows.offsets, rows.lengths,
                                   grid=rows.grid)
    except SqlitePagesUnavailableError:
        if given:
            for batch in _sqlite_batches_through_apsw(file, topic, rows_per_batch,
                                                      in_rowid_order_after=given):
                stamps.append(batch.receive_ns)
                given += batch.count
                yield batch
            return _stable_order(stamps), given
    else:
        return _stable_order(stamps), given
    try:
        rows = _sqlite_rows_from_pages(file, topic)
    except SqlitePagesUnavailableError:
        found = 0
        for batch in _sqlite_batches_through_apsw(file, topic, rows_per_batch):
            found += batch.count
            yield batch
        return None, found
    for start in range(0, rows.timestamps.size, rows_per_batch):
        part = slice(start, start + rows_per_batch)
        yield MessageBatch(rows.timestamps[part], rows.data, rows.offsets[part],
                           rows.lengths[part])
    return None, int(rows.timestamps.size)


def _stable_order(stamps: list[np.ndarray]) -> np.ndarray | None:
    """The stable sort of the concatenated timestamps; None when they are in order already
    (what the sort would keep)."""
    times = np.concatenate(stamps) if stamps else np.zeros(0, np.int64)
    return None if np.all(times[1:] >= times[:-1]) else np.argsort(times, kind='stable')


def _sqlite_messages_table(file: Path, topic: str) -> tuple[int, list[str], list[int]]:
    """The messages table's root page and columns, and the ids of ``topic`` (through apsw)."""
    import apsw

    try:
        connection = apsw.Connection(str(file), flags=apsw.SQLITE_OPEN_READONLY)
    except apsw.Error as error:
        raise BulkReadUnavailableError(str(error)) from None
    try:
        roots = connection.execute("SELECT rootpage FROM sqlite_schema WHERE type = 'table' "
                                   "AND name = 'messages'").fetchall()
        columns = [row[1] for row in connection.execute('PRAGMA table_info(messages)')]
        ids = [row[0] for row in connection.execute('SELECT id FROM topics WHERE name = ?',
                                                    (topic,))]
    except apsw.Error as error:
        raise BulkReadUnavailableError(str(error)) from None
    finally:
        connection.close()
    if len(roots) != 1:
        raise SqlitePagesUnavailableError('no messages table')
    return int(roots[0][0]), columns, ids


def _sqlite_rows_from_pages(file: Path, topic: str):
    """The rows of ``topic`` from the file's memory-mapped pages in rosbags' order."""
    root, columns, ids = _sqlite_messages_table(file, topic)
    table = read_messages_table(file, root, columns)
    of_topic = np.isin(table.topic_ids, ids)
    every_row = bool(of_topic.all())
    wanted = None if every_row else np.flatnonzero(of_topic)
    stamps = table.timestamps if every_row else table.timestamps[wanted]
    if np.all(stamps[1:] >= stamps[:-1]):  # in order already: what the stable sort would keep
        if every_row:  # the usual bag of one topic: the rows as they are
            return table
        order = wanted
    else:
        order = (np.arange(stamps.size) if every_row else wanted)[
            np.argsort(stamps, kind='stable')]
    return dataclasses.replace(table, topic_ids=table.topic_ids[order],
                               timestamps=table.timestamps[order],
                               offsets=table.offsets[order], lengths=table.lengths[order])


def _sqlite_batches_through_apsw(file: Path, topic: str, rows_per_batch: int, *,
                                 in_rowid_order_after: int | None = None
                                 ) -> Iterator[MessageBatch]:
    """Batches of rows through apsw (about twice as fast per row as the sqlite3 module), in
    rosbags' order, or in rowid order from the row after the first ``in_rowid_order_after``
    of the topic."""
    import apsw

    # rosbags' own query (same plan, hence the same order of equal timestamps).
    query = ('SELECT messages.timestamp, messages.data FROM messages JOIN topics ON '
             'messages.topic_id=topics.id WHERE topics.name = ? ORDER BY timestamp')
    arguments: tuple = (topic,)
    if in_rowid_order_after is not None:
        query = ('SELECT messages.timestamp, messages.data FROM messages JOIN topics ON '
                 'messages.topic_id=topics.id WHERE topics.name = ? ORDER BY messages.id '
                 'LIMIT -1 OFFSET ?')
        arguments = (topic, in_rowid_order_after)
    try:
        connection = apsw.Connection(str(file), flags=apsw.SQLITE_OPEN_READONLY)
    except apsw.Error as error:
        raise BulkReadUnavailableError(str(error)) from None
    try:
        cursor = connection.execute(query, arguments)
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

_OP_FOOTER, _OP_SCHEMA, _OP_CHANNEL, _OP_MESSAGE, _OP_CHUNK = 0x02, 0x03, 0x04, 0x05, 0x06
_OP_MESSAGE_INDEX, _OP_CHUNK_INDEX = 0x07, 0x08
_FOOTER_BYTES = 1 + 8 + 20  # opcode, length, summary_start, summary_offset_start, crc
_MESSAGE_HEAD = 1 + 8 + 2 + 4 + 8 + 8  # opcode, length, channel, sequence, log and publish time


@dataclasses.dataclass(frozen=True)
class _ChunkIndex:
    start_time: int  # log time of the chunk's first and last message, ns
    end_time: int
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


def _mcap_summary(data: np.ndarray) -> tuple[dict[int, str], list[_ChunkIndex]]:
    """Channels (id -> topic) and chunk indexes from the summary section."""
    size = data.size
    # The magic at the start is not needed: the summary says where everything is, and a
    # damaged file head (magic, header, the first records) must not cost the whole file.
    if size < 8 + _FOOTER_BYTES + 8 or bytes(data[size - 8:]) != _MCAP_MAGIC:
        raise BulkReadUnavailableError('no MCAP magic at the end')
    footer = size - 8 - _FOOTER_BYTES
    if data[footer] != _OP_FOOTER:
        raise BulkReadUnavailableError('no footer')
    summary_start = struct.unpack_from('<Q', data, footer + 9)[0]
    if summary_start == 0 or summary_start >= footer:
        raise BulkReadUnavailableError('no summary section')
    # Parsed from a copy in bytes: struct and slicing on a memory map cost more per call.
    section = bytes(data[summary_start:footer])
    try:
        channels, chunks, end = _summary_records(section)
    except (struct.error, IndexError):
        raise BulkReadUnavailableError('the summary section is damaged') from None
    if end != len(section):
        raise BulkReadUnavailableError('the summary runs past the footer')
    return channels, chunks


def _summary_records(section: bytes) -> tuple[dict[int, str], list[_ChunkIndex], int]:
    """Channels and chunk indexes of the summary section's records, and where they end."""
    channels: dict[int, str] = {}
    chunks: list[_ChunkIndex] = []
    position = 0
    while position < len(section):
        opcode, length = section[position], struct.unpack_from('<Q', section, position + 1)[0]
        body = _Cursor(section, position + 9)
        if opcode == _OP_CHANNEL:
            identifier, _schema = body.take('<HH')
            channels[identifier] = body.string()
        elif opcode == _OP_CHUNK_INDEX:
            start_time, end_time, start_offset, _length = body.take('<QQQQ')
            map_end = body.position + 4 + body.take('<I')
            offsets = {}
            while body.position < map_end:
                channel, offset = body.take('<HQ')
                offsets[channel] = offset
            _index_length = body.take('<Q')
            compression = body.string()
            compressed, uncompressed = body.take('<QQ')
            chunks.append(_ChunkIndex(start_time, end_time, start_offset, offsets, compression,
                                      compressed, uncompressed))
        position += 9 + length
    return channels, chunks, position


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
    channel_ids: np.ndarray  # every channel of the file (a message record names one of them)


def _message_indexes(data: np.ndarray,
                     pairs: list[tuple[_ChunkIndex, int]]) -> list[tuple | None]:
    """The message indexes of many (chunk, channel) pairs, their entries checked and
    converted together (a few whole-file operations instead of a dozen per chunk): for each
    pair ``(record starts, log times)``, or None where its index is damaged."""
    raws: list[bytes | None] = []
    for chunk, channel in pairs:
        try:
            raws.append(_message_index_bytes(data, chunk, channel))
        except (BulkReadUnavailableError, ValueError, struct.error, IndexError):
            raws.append(None)
    sizes = np.array([0 if raw is None else len(raw) // 16 for raw in raws], np.int64)
    ends = np.cumsum(sizes)
    firsts = ends - sizes
    entries = np.frombuffer(b''.join(raw for raw in raws if raw is not None),
                            '<u8').reshape(-1, 2)
    columns = np.ascontiguousarray(entries.T)  # one pass: times, then offsets
    times, offsets = columns
    full = np.flatnonzero(sizes > 0)
    highest_offset = np.zeros(len(pairs), np.uint64)
    earliest = np.zeros(len(pairs), np.uint64)
    latest = np.zeros(len(pairs), np.uint64)
    if full.size:
        highest_offset[full] = np.maximum.reduceat(offsets, firsts[full])
        earliest[full] = np.minimum.reduceat(times, firsts[full])
        latest[full] = np.maximum.reduceat(times, firsts[full])
    # Backward steps of the offsets inside each pair's entries (not across two pairs).
    backward = np.zeros(offsets.size, bool)
    backward[1:] = offsets[1:] < offsets[:-1]
    backward[firsts[full]] = False
    unsorted = np.zeros(len(pairs), np.int64)
    if backward.any():  # as written, nearly never: record starts in file order
        backward_before = np.concatenate(([0], np.cumsum(backward)))
        unsorted = backward_before[ends] - backward_before[firsts]
    times_all, starts_all = columns.view(np.int64)  # the bits of astype(np.int64)
    found: list[tuple | None] = []
    for i, ((chunk, _channel), raw) in enumerate(zip(pairs, raws, strict=True)):
        if raw is None:
            found.append(None)
            continue
        if sizes[i] and (int(highest_offset[i]) > chunk.uncompressed_size - _MESSAGE_HEAD
                         or int(earliest[i]) < chunk.start_time
                         or int(latest[i]) > chunk.end_time):
            found.append(None)  # a damaged index would send the reader to wrong places
            continue
        part = slice(int(firsts[i]), int(ends[i]))
        if unsorted[i]:
            by_position = np.argsort(offsets[part], kind='stable')
            found.append((starts_all[part][by_position], times_all[part][by_position]))
        else:
            found.append((starts_all[part], times_all[part]))
    return found


def _message_index_bytes(data: np.ndarray, chunk: _ChunkIndex, channel: int) -> bytes:
    """The (log time, offset) entries of a channel's message index record, as bytes."""
    index_at = chunk.index_offsets[channel]
    head = bytes(data[index_at:index_at + 15])  # bytes: struct on a memory map is slow
    if len(head) < 15 or head[0] != _OP_MESSAGE_INDEX \
            or struct.unpack_from('<H', head, 9)[0] != channel:
        raise BulkReadUnavailableError('a message index is not where its chunk index says')
    record_length = struct.unpack_from('<Q', head, 1)[0]
    count_bytes = struct.unpack_from('<I', head, 11)[0]
    if record_length != 2 + 4 + count_bytes or count_bytes % 16:
        raise BulkReadUnavailableError('a message index is damaged')
    raw = bytes(data[index_at + 15:index_at + 15 + count_bytes])
    if len(raw) != count_bytes:
        raise BulkReadUnavailableError('a message index is cut short by the end of the file')
    return raw


def _walked_message_index(data: np.ndarray, chunk: _ChunkIndex, channels: list[int]):
    """``(channel, record starts, log times)`` found by walking a plain chunk's records, for
    a chunk whose message indexes are damaged (they follow the chunk: damage that ends a
    chunk often reaches them). The walk stops at the first record that makes no sense;
    messages beyond it are not found (pass 2 checks every record found either way)."""
    if chunk.compression:
        raise BulkReadUnavailableError('a message index of a compressed chunk is damaged')
    at = _plain_records_at(chunk)
    records = data[at:at + chunk.uncompressed_size]
    found: dict[int, tuple[list[int], list[int]]] = {c: ([], []) for c in channels}
    position = 0
    while position + _MESSAGE_HEAD <= records.size:
        opcode = records[position]
        end = position + 9 + struct.unpack_from('<Q', records, position + 1)[0]
        if opcode not in (_OP_SCHEMA, _OP_CHANNEL, _OP_MESSAGE) or end > records.size:
            break
        if opcode == _OP_MESSAGE:
            channel = struct.unpack_from('<H', records, position + 9)[0]
            if channel in found:
                found[channel][0].append(position)
                found[channel][1].append(struct.unpack_from('<Q', records, position + 15)[0])
        position = end
    return [(c, np.array(starts, np.int64), np.array(times, np.uint64).astype(np.int64))
            for c, (starts, times) in found.items()]


def _mcap_plan(file: Path, topic: str) -> _FilePlan:
    """Pass 1, from the summary and message indexes only: where every message is, and in
    which order rosbags yields them (by log time; ties by chunk, then place in the chunk)."""
    try:
        data = np.memmap(file, np.uint8, mode='r').view(np.ndarray)  # plain slicing: faster
        channels, chunks = _mcap_summary(data)
        wanted = [identifier for identifier, name in channels.items() if name == topic]
        plans, keys = [], []
        in_order = sorted(chunks, key=lambda c: c.start_offset)
        pairs = [(chunk, c) for chunk in in_order for c in wanted if c in chunk.index_offsets]
        indexes = iter(_message_indexes(data, pairs))
        for chunk in in_order:
            present = [c for c in wanted if c in chunk.index_offsets]
            found = [next(indexes) for _c in present]
            if any(index is None for index in found):
                entries = _walked_message_index(data, chunk, present)
            else:
                entries = [(c, *index) for c, index in zip(present, found, strict=True)]
            entries = [entry for entry in entries if entry[1].size]
            if entries:
                plans.append(_ChunkPlan(chunk, entries))
                keys += [(times, chunk.start_offset, starts) for _c, starts, times in entries]
    except (OSError, ValueError, struct.error, UnicodeDecodeError, IndexError) as error:
        raise BulkReadUnavailableError(f'unreadable summary or index ({error})') from None
    count = sum(times.size for times, _chunk, _starts in keys)
    every_channel = np.array(sorted(channels), np.int64)
    if len(wanted) <= 1 and not _out_of_order(keys):
        return _FilePlan(file, plans, count, None, every_channel)
    times = np.concatenate([k[0] for k in keys])
    chunk_of = np.concatenate([np.full(k[0].size, k[1], np.int64) for k in keys])
    position = np.concatenate([k[2] for k in keys])
    return _FilePlan(file, plans, count, np.lexsort((position, chunk_of, times)),
                     every_channel)


def _out_of_order(keys) -> bool:
    """True unless log times rise (ties allowed) through every chunk and across chunks."""
    if not keys:
        return False
    times = np.concatenate([k[0] for k in keys])
    return not bool((times[1:] >= times[:-1]).all())


def _plain_records_at(chunk: _ChunkIndex) -> int:
    """File offset of an uncompressed chunk's records: after opcode, length, start and end
    time, sizes, CRC, the empty compression string and the records' length."""
    return chunk.start_offset + 9 + 28 + 4 + 8


class _ChunkDamageError(Exception):
    """The bytes of a chunk are damaged: none of its messages can be trusted."""


def _read_chunk_records(handle, chunk: _ChunkIndex, buffer: np.ndarray) -> tuple[np.ndarray, bool]:
    """The uncompressed records of a chunk, and whether a CRC vouches for them.

    Plain records are read into ``buffer`` (one buffer for every chunk, so that it stays in
    the CPU caches), compressed ones decompressed. Raises :class:`_ChunkDamageError` when the
    chunk fails its size or CRC check, or is not where and what its index says -- unless it
    is stored plain: then its records are where the index puts them whatever its head says,
    and each message is checked on its own.
    """
    handle.seek(chunk.start_offset)
    head = handle.read(9 + 28)
    try:
        if len(head) < 37 or head[0] != _OP_CHUNK:
            raise _ChunkDamageError('is not where the chunk index says')
        _start, _end, uncompressed_size, crc = struct.unpack_from('<QQQI', head, 9)
        try:
            length = struct.unpack('<I', handle.read(4))[0]
            compression = handle.read(length).decode('utf-8')
            records_length = struct.unpack('<Q', handle.read(8))[0]
        except (struct.error, UnicodeDecodeError):
            raise _ChunkDamageError('has a damaged header') from None
        if compression != chunk.compression or uncompressed_size != chunk.uncompressed_size \
                or (not compression and records_length != uncompressed_size):
            raise _ChunkDamageError('does not match its index')
    except _ChunkDamageError:
        if chunk.compression:
            raise
        handle.seek(_plain_records_at(chunk))
        return _read_plain_records(handle, chunk.uncompressed_size, buffer), False
    if compression:
        try:
            stored = handle.read(records_length)
            records = np.frombuffer(_DECOMPRESSORS[compression](stored), np.uint8)
        except Exception as error:  # KeyError or the codec's own error type
            raise _ChunkDamageError(f'is not decodable ({error})') from None
    else:
        records = _read_plain_records(handle, records_length, buffer)
    if records.size != uncompressed_size:
        raise _ChunkDamageError('fails its size check')
    if crc and _crc32(records) != crc:
        raise _ChunkDamageError('fails its CRC check')
    return records, bool(crc)


def _read_plain_records(handle, length: int, buffer: np.ndarray) -> np.ndarray:
    if buffer.size < length:
        raise _ChunkDamageError('is larger than its index says')
    records = buffer[:length]
    if handle.readinto(memoryview(records)) != length:
        raise _ChunkDamageError('is cut short by the end of the file')
    return records


def _records_match_index(records: np.ndarray, starts: np.ndarray, times: np.ndarray,
                         channel: int) -> tuple[np.ndarray, np.ndarray]:
    """Per message: does its record hold what the message index says (opcode, channel, log
    time, a length that stays inside the chunk)? And the record's length (0 where not)."""
    inside = starts + _MESSAGE_HEAD <= records.size
    heads = _rows_of(records, starts[inside], _MESSAGE_HEAD)
    lengths = _column(heads, 1, '<u8').astype(np.int64)
    matches = np.zeros(starts.size, bool)
    matches[inside] = ((heads[:, 0] == _OP_MESSAGE) & (lengths >= 22)
                       & (starts[inside] + 9 + lengths <= records.size)
                       & (_column(heads, 9, '<u2') == channel)
                       & (_column(heads, 15, '<u8').astype(np.int64) == times[inside]))
    record_lengths = np.zeros(starts.size, np.int64)
    record_lengths[inside] = lengths
    return matches, np.where(matches, record_lengths, 0)


def _fixed_step_records(records: np.ndarray, starts: np.ndarray, times: np.ndarray,
                        channel: int) -> tuple[int, int] | None:
    """``(step, record length)`` for the usual chunk, where :func:`_records_match_index`
    would find every record matching, all of one length and at a fixed step -- checked on
    strided views of the records (no gather, a handful of whole-chunk comparisons); None for
    any other chunk, which the general check then takes."""
    step = _fixed_step(starts)
    count = starts.size
    if step is None or (count > 1 and step < _MESSAGE_HEAD):
        return None
    first, last = int(starts[0]), int(starts[-1])
    if first < 0 or last + _MESSAGE_HEAD > records.size:
        return None
    records = records.view(np.ndarray)
    length = int(records[first + 1:first + 9].view('<u8')[0])
    if length < 22 or last + 9 + length > records.size \
            or not (_strided(records, 'u1', first, count, step) == _OP_MESSAGE).all() \
            or not (_strided(records, '<u8', first + 1, count, step) == length).all() \
            or not (_strided(records, '<u2', first + 9, count, step) == channel).all() \
            or not (_strided(records, '<i8', first + 15, count, step) == times).all():
        return None
    return step, length


def _followed_by_a_record(records: np.ndarray, starts: np.ndarray, lengths: np.ndarray,
                         heads_match: np.ndarray, channel_ids: np.ndarray) -> np.ndarray:
    """Per message record: does the chunk end where it ends, or another valid record begin?

    Without a CRC, damage shows only where it hits a record's head; bytes overwritten from
    the middle of a record on leave that record's head whole and its payload wrong (how a
    sample of 1e-262 m/s² reached an evaluation). Damage is a run of bytes, so such a record
    is followed by a damaged head: a record that is not followed by a schema, channel or
    message record of a known channel, lying inside the chunk, is not trusted.
    """
    ends = starts + 9 + lengths
    at_end = ends == records.size
    # Most records are followed by the next one of the same channel, whose head was checked
    # against the index (``heads_match``); only the others need their follower read.
    next_is_ours = np.zeros(starts.size, bool)
    next_is_ours[:-1] = ends[:-1] == starts[1:]
    room = ~next_is_ours & (ends + _MESSAGE_HEAD <= records.size)
    follower = np.zeros(starts.size, bool)
    heads = _rows_of(records, ends[room], _MESSAGE_HEAD)
    opcodes = heads[:, 0]
    next_ends = ends[room] + 9 + _column(heads, 1, '<u8').astype(np.int64)
    named = (opcodes != _OP_MESSAGE) | np.isin(_column(heads, 9, '<u2'), channel_ids)
    follower[room] = (np.isin(opcodes, (_OP_SCHEMA, _OP_CHANNEL, _OP_MESSAGE))
                      & (next_ends > ends[room]) & (next_ends <= records.size) & named)
    next_ok = np.zeros(starts.size, bool)
    next_ok[:-1] = next_is_ours[:-1] & heads_match[1:]
    return at_end | follower | next_ok


def _runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """(first, last) index of every run of True in ``mask``."""
    edges = np.diff(np.concatenate(([0], mask.astype(np.int8), [0])))
    return list(zip(np.flatnonzero(edges == 1).tolist(),
                    (np.flatnonzero(edges == -1) - 1).tolist(), strict=True))


def _damaged_batch(times: np.ndarray) -> MessageBatch:
    count = times.size
    return MessageBatch(times, np.zeros(0, np.uint8), np.zeros(count, np.int64),
                        np.zeros(count, np.int64), np.zeros(count, bool))


def _mcap_batches(plan: _FilePlan, damage: list[DamageFound]) -> Iterator[MessageBatch]:
    """Pass 2: each planned chunk read once, its records checked against the index; what is
    damaged is left out (``intact``) and written to ``damage``, and reading goes on."""
    largest = max((c.chunk.uncompressed_size for c in plan.chunks if not c.chunk.compression),
                  default=0)
    buffer = np.empty(largest, np.uint8)
    with plan.file.open('rb') as handle:
        for chunk_plan in plan.chunks:
            where = f'{plan.file.name}: chunk at byte {chunk_plan.chunk.start_offset}'
            try:
                records, has_crc = _read_chunk_records(handle, chunk_plan.chunk, buffer)
            except _ChunkDamageError as error:
                for _channel, _starts, times in chunk_plan.channels:
                    damage.append(DamageFound(int(times.min()), int(times.max()), times.size,
                                              f'{where} {error}'))
                    yield _damaged_batch(times)
                continue
            for channel, starts, times in chunk_plan.channels:
                fixed = _fixed_step_records(records, starts, times, channel)
                if fixed is not None and has_crc:  # the usual chunk: nothing more to check
                    yield MessageBatch(times, records, starts + _MESSAGE_HEAD,
                                       np.full(starts.size, fixed[1] - 22), step=fixed[0])
                    continue
                if fixed is not None:  # every record matches: one length, a fixed step
                    intact, lengths = np.ones(starts.size, bool), np.full(starts.size, fixed[1])
                else:
                    intact, lengths = _records_match_index(records, starts, times, channel)
                if not has_crc:
                    intact = intact & _followed_by_a_record(records, starts, lengths, intact,
                                                            plan.channel_ids)
                if intact.all():
                    yield MessageBatch(times, records, starts + _MESSAGE_HEAD, lengths - 22,
                                       step=None if fixed is None else fixed[0])
                    continue
                reason = f'{where}: message records do not match the index' if has_crc else \
                    f'{where}: message records damaged (no CRC: checked against the index)'
                for first, last in _runs(~intact):
                    damage.append(DamageFound(int(times[first]), int(times[last]),
                                              last - first + 1, reason))
                yield MessageBatch(times, records, np.where(intact, starts + _MESSAGE_HEAD, 0),
                                   np.where(intact, lengths - 22, 0), intact)
