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
- sqlite3: one query per storage file, fetched in large batches.

The messages come in the order ``rosbags`` yields them (MCAP: by log time, ties in file order;
sqlite3: ``ORDER BY timestamp``), so that what the readers count (backward steps, repeats) is
the same on either path. Anything unexpected -- no summary, a record that does not match its
index, a CRC mismatch, per-message compression, an SQL error -- raises
:class:`BulkReadUnavailableError` before anything is returned, and the caller reads the bag the
ordinary way, which also handles damage.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path
import sqlite3
import struct
import zlib

import numpy as np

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


def bulk_batches(layout: _BagLayout, topic: str, *, rows_per_batch: int) -> list[MessageBatch]:
    """Every message of ``topic`` as batches, in rosbags' order across the whole bag: one
    per MCAP chunk, or per ``rows_per_batch`` rows of an sqlite3 file.

    Raises
    ------
    BulkReadUnavailableError
        When the bag is not an intact, indexed bag that this reader understands.
    """
    if layout.open_error is not None or layout.compression_mode:
        raise BulkReadUnavailableError('damaged or compressed bag')
    if not all(file.is_file() for file in layout.files):
        raise BulkReadUnavailableError('a storage file is missing')
    batches = []
    for file in layout.files:
        batches += (_mcap_batches(file, topic) if layout.storage == 'mcap'
                    else _sqlite_batches(file, topic, rows_per_batch))
    for batch in batches:
        if batch.count and (batch.receive_ns.min() < 0 or batch.receive_ns.max() > MAX_RECEIVE_NS):
            raise BulkReadUnavailableError('impossible receive times')
    return batches


# -- sqlite3 ---------------------------------------------------------------------------------

def _sqlite_batches(file: Path, topic: str, rows_per_batch: int) -> list[MessageBatch]:
    # rosbags' own query (same plan, hence the same order of equal timestamps).
    query = ('SELECT messages.timestamp, messages.data FROM messages JOIN topics ON '
             'messages.topic_id=topics.id WHERE topics.name = ? ORDER BY timestamp')
    batches = []
    try:
        connection = sqlite3.connect(f'{file.resolve().as_uri()}?mode=ro', uri=True)
    except sqlite3.Error as error:
        raise BulkReadUnavailableError(str(error)) from None
    try:
        cursor = connection.execute(query, (topic,))
        while rows := cursor.fetchmany(rows_per_batch):
            stamps, datas = zip(*rows, strict=True)
            if not all(isinstance(data, bytes) for data in datas):
                raise BulkReadUnavailableError('a message without data')
            lengths = np.fromiter(map(len, datas), np.int64, len(datas))
            offsets = np.zeros(len(datas), np.int64)
            np.cumsum(lengths[:-1], out=offsets[1:])
            batches.append(MessageBatch(np.array(stamps, np.int64),
                                        np.frombuffer(b''.join(datas), np.uint8),
                                        offsets, lengths))
    except (sqlite3.Error, OverflowError, TypeError) as error:
        raise BulkReadUnavailableError(str(error)) from None
    finally:
        connection.close()
    return batches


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


def _chunk_records(data: np.ndarray, chunk: _ChunkIndex) -> np.ndarray:
    """The uncompressed records of a chunk: a view of the map, or the decompressed bytes."""
    if data[chunk.start_offset] != _OP_CHUNK:
        raise BulkReadUnavailableError('a chunk index points at no chunk')
    body = _Cursor(data, chunk.start_offset + 9)
    _start, _end, uncompressed_size, crc = body.take('<QQQI')
    compression = body.string()
    records_length = body.take('<Q')
    if compression != chunk.compression or uncompressed_size != chunk.uncompressed_size \
            or body.position + records_length > data.size:
        raise BulkReadUnavailableError('a chunk does not match its index')
    stored = data[body.position:body.position + records_length]
    if compression:
        try:
            records = np.frombuffer(_DECOMPRESSORS[compression](stored.tobytes()), np.uint8)
        except Exception as error:  # KeyError or the codec's own error type
            raise BulkReadUnavailableError(f'chunk not decodable ({error})') from None
    else:
        records = stored
    if records.size != uncompressed_size or (crc and zlib.crc32(records) != crc):
        raise BulkReadUnavailableError('a chunk fails its size or CRC check')
    return records


def _gather(records: np.ndarray, starts: np.ndarray, offset: int, dtype: str) -> np.ndarray:
    """The number of type ``dtype`` at ``starts + offset`` in ``records``, for every start."""
    width = np.dtype(dtype).itemsize
    return records[(starts + offset)[:, None] + np.arange(width)].view(dtype)[:, 0]


def _chunk_messages(data: np.ndarray, chunk: _ChunkIndex, channel: int,
                    records: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Record starts (in ``records``) and log times of the channel's messages, file order."""
    index_at = chunk.index_offsets[channel]
    if data[index_at] != _OP_MESSAGE_INDEX \
            or struct.unpack_from('<H', data, index_at + 9)[0] != channel:
        raise BulkReadUnavailableError('a message index is not where its chunk index says')
    count_bytes = struct.unpack_from('<I', data, index_at + 11)[0]
    entries = np.frombuffer(data[index_at + 15:index_at + 15 + count_bytes],
                            np.dtype([('time', '<u8'), ('offset', '<u8')]))
    starts = np.sort(entries['offset'].astype(np.int64))
    if starts.size == 0:
        return starts, starts
    if starts[-1] + _MESSAGE_HEAD > records.size:
        raise BulkReadUnavailableError('a message index points past its chunk')
    lengths = _gather(records, starts, 1, '<u8')
    if np.any(records[starts] != _OP_MESSAGE) or np.any(lengths < _MESSAGE_HEAD - 9) \
            or np.any(starts + 9 + lengths.astype(np.int64) > records.size) \
            or np.any(_gather(records, starts, 9, '<u2') != channel):
        raise BulkReadUnavailableError('a message record does not match its index')
    return starts, _gather(records, starts, 15, '<u8')


def _mcap_batches(file: Path, topic: str) -> list[MessageBatch]:
    try:
        data = np.memmap(file, np.uint8, mode='r')
    except (OSError, ValueError) as error:
        raise BulkReadUnavailableError(str(error)) from None
    try:
        channels, chunks = _mcap_summary(data)
    except (struct.error, UnicodeDecodeError, IndexError) as error:
        raise BulkReadUnavailableError(f'unreadable summary ({error})') from None
    wanted = [identifier for identifier, name in channels.items() if name == topic]
    parts, keys = [], []
    try:
        for chunk in sorted(chunks, key=lambda c: c.start_offset):
            present = [c for c in wanted if c in chunk.index_offsets]
            if not present:
                continue
            records = _chunk_records(data, chunk)
            for channel in present:
                starts, times = _chunk_messages(data, chunk, channel, records)
                if not starts.size:
                    continue
                lengths = _gather(records, starts, 1, '<u8').astype(np.int64) - 22
                parts.append((times, records, starts + _MESSAGE_HEAD, lengths))
                keys.append((times, chunk.start_offset, starts))
    except (struct.error, UnicodeDecodeError, IndexError, KeyError) as error:
        raise BulkReadUnavailableError(f'unreadable chunk ({error})') from None
    if len(wanted) > 1 or _out_of_order(keys):
        return [_reordered(parts, keys)]
    return [MessageBatch(times.astype(np.int64), records, starts, lengths)
            for times, records, starts, lengths in parts]


def _out_of_order(keys) -> bool:
    """True unless log times rise (ties allowed) through every chunk and across chunks."""
    last = -1
    for times, _chunk, _starts in keys:
        if times.size and (times[0] < last or np.any(np.diff(times.astype(np.int64)) < 0)):
            return True
        last = int(times[-1]) if times.size else last
    return False


def _reordered(parts, keys) -> MessageBatch:
    """All messages in one batch, sorted as rosbags yields them: by log time, then chunk,
    then position in the chunk (its per-chunk sort is stable and chunks merge by offset)."""
    times = np.concatenate([k[0] for k in keys]).astype(np.int64)
    chunk_of = np.concatenate([np.full(k[0].size, k[1], np.int64) for k in keys])
    position = np.concatenate([k[2] for k in keys])
    order = np.lexsort((position, chunk_of, times))
    lengths = np.concatenate([p[3] for p in parts])
    pieces = [records[start:start + length] for _t, records, starts, lengths_part in parts
              for start, length in zip(starts.tolist(), lengths_part.tolist(), strict=True)]
    joined = np.frombuffer(b''.join(p.tobytes() for p in pieces), np.uint8)
    offsets = np.zeros(lengths.size, np.int64)
    np.cumsum(lengths[:-1], out=offsets[1:])
    return MessageBatch(times[order], joined, offsets[order], lengths[order])
