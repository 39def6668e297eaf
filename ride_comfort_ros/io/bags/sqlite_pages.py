"""The rows of a rosbag2 ``messages`` table read from the SQLite file's pages with numpy.

Stepping through rows with SQLite costs about 1 µs a row even in C (0.35-0.45 s for the
360 000 rows of a 30-min, 200 Hz Imu bag, measured through apsw and through Arrow's ADBC
driver), which alone is more than the whole evaluation of the ride. The rows themselves are
plain: a table b-tree whose leaf cells hold ``(NULL id, topic_id, timestamp, data)``. This
module walks the b-tree's interior pages in Python (a few per thousand rows), then decodes
every leaf cell of every leaf page at once with numpy (https://www.sqlite.org/fileformat.html:
varints, record headers, serial types), and hands out where each message's bytes lie in a
memory map of the file.

Anything it does not expect -- a WAL file or a hot journal beside the database, a page that is
not a table b-tree page, a payload that spills to overflow pages, a record that is not the four
columns above -- raises :class:`SqlitePagesUnavailableError`, and the caller reads the table
through SQLite instead. SQLite itself is still used for the two small lookups (the table's root
page, the topic ids), and is the reference the tests compare with, row for row.
"""

from __future__ import annotations

from collections.abc import Iterator
import dataclasses
from pathlib import Path

import numpy as np

from ride_comfort_ros.io.bags.codec import MessageGrid

_HEADER_BYTES = 100
_TABLE_INTERIOR, _TABLE_LEAF = 0x05, 0x0D
_COLUMNS = ('id', 'topic_id', 'timestamp', 'data')  # rosbag2's messages table, in order
# Bytes of the value of each serial type below 12 (10 and 11 are reserved: -1).
_FIXED_SIZES = np.array([0, 1, 2, 3, 4, 6, 8, 8, 0, 0, -1, -1], np.int64)


class SqlitePagesUnavailableError(Exception):
    """The file is not laid out as this reader expects; read it through SQLite instead."""


@dataclasses.dataclass(frozen=True, eq=False)
class TableRows:
    """Rows of the ``messages`` table in rowid order: message i is
    ``data[offsets[i]:offsets[i] + lengths[i]]``, of topic ``topic_ids[i]``."""

    data: np.ndarray  # uint8 memory map of the whole file
    topic_ids: np.ndarray  # int64 (n,)
    timestamps: np.ndarray  # int64 (n,)
    offsets: np.ndarray  # int64 (n,)
    lengths: np.ndarray  # int64 (n,)
    grid: MessageGrid | None = None  # when known: where the messages lie, as a grid


def read_messages_table(file: Path, root_page: int, columns: list[str]) -> TableRows:
    """Every row of the messages table whose b-tree starts at ``root_page``.

    ``columns`` are the table's column names in order (``PRAGMA table_info``), checked to be
    rosbag2's.
    """
    _check_readable_as_pages(file, columns)
    try:
        data = np.memmap(file, np.uint8, mode='r').view(np.ndarray)  # plain indexing: faster
        page_size, usable = _page_sizes(data)
        leaves = _leaf_pages(data, root_page, page_size)
        cells, page_ends = _leaf_cells(data, leaves, page_size)
        return _decode_cells(data, cells, page_ends, usable)
    except (OSError, ValueError, IndexError, OverflowError) as error:
        # Damaged pages can send any index anywhere; SQLite then says what is wrong.
        raise SqlitePagesUnavailableError(f'unreadable pages ({error})') from None


BLOCK_BYTES = 4 * 1024 * 1024  # pages read at once by read_table_blocks: stays in the L3 cache


def read_table_blocks(file: Path, root_page: int, columns: list[str],
                      topic_ids) -> Iterator[TableRows]:
    """The rows of topics ``topic_ids`` of the messages table, in rowid order, a block of
    leaf pages at a time: each block's leaves are read one after the other into one reused
    buffer (``data`` of the rows given, valid until the next block) and decoded there.

    The same rows as :func:`read_messages_table`, for a b-tree whose leaves lie in rowid
    order in the file (a table written by appending, as rosbag2 and rosbags write it). Reading
    ``BLOCK_BYTES`` into a buffer that stays in the CPU caches costs less than touching the
    pages of a memory map: every cell is then near its neighbours in the cache, and no page
    of the map has to be faulted in. Raises :class:`SqlitePagesUnavailableError` (also from
    the middle of the iteration, for a block whose pages are not as expected) where
    :func:`read_messages_table` would, and for leaves out of file order.
    """
    _check_readable_as_pages(file, columns)
    try:
        data = np.memmap(file, np.uint8, mode='r').view(np.ndarray)
        page_size, usable = _page_sizes(data)
        leaves = _leaf_pages_unverified(data, root_page, page_size)
        file_pages = data.size // page_size
        del data  # the leaves are read below into the buffer, not through the map
    except (OSError, ValueError, IndexError, OverflowError) as error:
        raise SqlitePagesUnavailableError(f'unreadable pages ({error})') from None
    if leaves.size == 0 or int(leaves.min()) < 2 or int(leaves.max()) > file_pages \
            or not np.all(leaves[1:] > leaves[:-1]):
        raise SqlitePagesUnavailableError('the leaves are not in file order')
    block_pages = max(1, BLOCK_BYTES // page_size)
    buffer = np.empty(block_pages * page_size, np.uint8)
    wanted = np.asarray(list(topic_ids), np.int64)
    with file.open('rb') as handle:
        for start in range(0, leaves.size, block_pages):
            block_leaves = leaves[start:start + block_pages]
            # The leaves one after the other in the buffer, whatever pages lie between them
            # in the file (the index's, interior ones): one read per run of adjacent pages.
            breaks = (np.flatnonzero(np.diff(block_leaves) != 1) + 1).tolist()
            for first, end in zip([0, *breaks], [*breaks, block_leaves.size], strict=True):
                run = buffer[first * page_size:end * page_size]
                handle.seek((int(block_leaves[first]) - 1) * page_size)
                if handle.readinto(memoryview(run)) != run.size:
                    raise SqlitePagesUnavailableError('the file ends inside the table')
            yield _rows_of_block(buffer[:block_leaves.size * page_size],
                                 np.arange(block_leaves.size, dtype=np.int64) * page_size,
                                 page_size, usable, wanted)


def _rows_of_block(block: np.ndarray, bases: np.ndarray, page_size: int, usable: int,
                   wanted: np.ndarray) -> TableRows:
    """The rows of topics ``wanted`` in the leaf pages starting at ``bases`` of ``block``."""
    try:
        if not np.all(block[bases] == _TABLE_LEAF):
            raise SqlitePagesUnavailableError('a leaf is not a table leaf page')
        regular = _rows_of_regular_pages(block, bases, page_size, usable, wanted)
        if regular is not None:
            return regular
        cells, page_ends = _cells_of_pages(block, bases, bases, page_size)
        rows = _decode_cells_by_shape(block, cells, page_ends, usable)
        if rows is None:
            rows = _decode_cells(block, cells, page_ends, usable)
    except (ValueError, IndexError, OverflowError) as error:
        raise SqlitePagesUnavailableError(f'unreadable pages ({error})') from None
    keep = np.isin(rows.topic_ids, wanted)
    if keep.all():
        return rows
    keep = np.flatnonzero(keep)
    return TableRows(block, rows.topic_ids[keep], rows.timestamps[keep], rows.offsets[keep],
                     rows.lengths[keep])


def _rows_of_regular_pages(block: np.ndarray, bases: np.ndarray, page_size: int, usable: int,
                           wanted: np.ndarray) -> TableRows | None:
    """The rows of a block whose leaf pages are all alike, as a table written by appending
    rows of one size leaves them: every page holds ``m`` cells at the same places, ``c``
    bytes apart from the same first one down, every cell of one shape (one topic, one width
    of rowid and timestamp). Checked and read on strided views over the block's pages
    (:class:`~ride_comfort_ros.io.bags.codec.MessageGrid`, which the rows carry on to the
    Imu decoder), with the outcome of :func:`_decode_cells_by_shape` for these cells; None
    for any other block."""
    counts = _be_u16(block, bases + 3)
    per_page = int(counts[0])
    if per_page < 2 or not (counts == per_page).all():
        return None
    first_base = int(bases[0])
    pages = (bases - first_base) // page_size
    span = int(pages[-1]) + 1
    if first_base + span * page_size > block.size:
        return None

    def field(dtype, at: int, step: int) -> np.ndarray:
        table = np.ndarray((span, per_page), dtype, block, first_base + at, (page_size, step))
        return table.reshape(-1) if span == pages.size else table[pages].reshape(-1)

    pointers = field('>u2', 8, 2).reshape(-1, per_page).astype(np.int64)
    top = int(pointers[0, 0])
    spacing = top - int(pointers[0, 1])
    lowest = top - (per_page - 1) * spacing
    if spacing <= 0 or lowest < 8 + 2 * per_page or top + 40 > page_size \
            or not (pointers == top - spacing * np.arange(per_page)).all():
        return None
    shape = _cell_shape(block, first_base + top, usable)
    if shape is None:
        return None
    _payload, rowid_bytes = _one_varint(bytes(block[first_base + top:first_base + top + 16]),
                                        shape.payload_bytes)
    record = shape.payload_bytes + rowid_bytes
    topic_at = record + shape.header_bytes
    stamp_at = topic_at + shape.topic_size
    data_at = stamp_at + shape.stamp_size
    if rowid_bytes == 9 or top + data_at + shape.data_size > page_size:
        return None

    def cells(dtype, at: int) -> np.ndarray:
        return field(dtype, top + at, -spacing)

    if not ((_low_bytes(cells('<u8', 0), shape.payload_bytes) == shape.payload_key).all()
            and (_low_bytes(cells('<u8', shape.payload_bytes), rowid_bytes)
                 & np.uint64(_rowid_mask(rowid_bytes))
                 == np.uint64(_rowid_stops(rowid_bytes))).all()
            and (_low_bytes(cells('<u8', record), shape.header_bytes)
                 == shape.header_key).all()):
        return None
    count = pages.size * per_page
    topic_ids = _grid_be_values(cells, topic_at, shape.topic_size, shape.topic_constant,
                                count)
    if not np.isin(topic_ids, wanted).all():
        return None
    timestamps = _grid_be_values(cells, stamp_at, shape.stamp_size, shape.stamp_constant,
                                 count)
    offsets = ((bases + top + data_at)[:, None]
               - spacing * np.arange(per_page)).reshape(-1)
    return TableRows(block, topic_ids, timestamps, offsets,
                     np.full(count, shape.data_size, np.int64),
                     MessageGrid(first_base + top + data_at, pages, page_size, per_page,
                                 -spacing))


def _rowid_mask(length: int) -> int:
    """The high bits of a varint's ``length`` bytes, as a little-endian integer."""
    return int.from_bytes(b'\x80' * length, 'little')


def _rowid_stops(length: int) -> int:
    """The high bits a varint of ``length`` bytes (up to 8) has: set in all but its last."""
    return int.from_bytes(b'\x80' * (length - 1) + b'\x00', 'little')


def _grid_be_values(cells, at: int, size: int, constant: int, count: int) -> np.ndarray:
    """:func:`_be_values` of every cell of a grid (``cells(dtype, at)``)."""
    if size == 0:
        return np.full(count, constant, np.int64)
    values = cells('>i8', at + size - 8).astype(np.int64)
    shift = 64 - 8 * size
    return (values << shift) >> shift if shift else values


def _leaf_pages_unverified(data: np.ndarray, root: int, page_size: int) -> np.ndarray:
    """:func:`_leaf_pages_by_level` that reads the kind of only the first page of the last
    level (a b-tree is balanced: its children are all leaves or all interior pages); the
    kinds of the others are checked where their pages are read."""
    level = np.array([root], np.int64)
    total = 0
    while True:
        if _page_kind(data, level[:1], page_size)[0] == _TABLE_LEAF:
            return level
        total += level.size
        if not np.all(_page_kind(data, level, page_size) == _TABLE_INTERIOR) \
                or total > data.size // page_size:
            raise SqlitePagesUnavailableError('the b-tree is not plain')
        level = _children(data, level, page_size)


def _check_readable_as_pages(file: Path, columns: list[str]) -> None:
    if columns != list(_COLUMNS):
        raise SqlitePagesUnavailableError(f'messages table has columns {columns}')
    for suffix in ('-wal', '-journal'):
        side = file.with_name(file.name + suffix)
        if side.exists() and side.stat().st_size > 0:
            raise SqlitePagesUnavailableError(f'{side.name} holds changes not in the file')


def _page_sizes(data: np.ndarray) -> tuple[int, int]:
    if data.size < _HEADER_BYTES or bytes(data[:16]) != b'SQLite format 3\x00':
        raise SqlitePagesUnavailableError('no SQLite header')
    page_size = int(data[16]) << 8 | int(data[17])
    page_size = 65536 if page_size == 1 else page_size
    if page_size < 512 or page_size & (page_size - 1) or data.size % page_size:
        raise SqlitePagesUnavailableError('the file is not whole pages')
    if data[18] == 2 or data[19] == 2:  # WAL mode: the newest rows may be in the -wal file
        raise SqlitePagesUnavailableError('database in WAL mode')
    return page_size, page_size - int(data[20])


def _page_heads(data: np.ndarray, pages: np.ndarray, page_size: int) -> np.ndarray:
    """File offsets of the pages' b-tree headers (page 1's follows the database header)."""
    if np.any(pages < 1) or np.any(pages > data.size // page_size):
        raise SqlitePagesUnavailableError('a page number outside the file')
    return (pages - 1) * page_size + np.where(pages == 1, _HEADER_BYTES, 0)


def _leaf_pages(data: np.ndarray, root: int, page_size: int) -> np.ndarray:
    """Leaf page numbers of a table b-tree in key (rowid) order: one level of interior pages
    at a time, each level in one set of numpy operations; a tree that is not plain (children
    of mixed kinds, a cycle, a page out of place) goes page by page, which says what is
    wrong."""
    try:
        leaves = _leaf_pages_by_level(data, root, page_size)
    except (SqlitePagesUnavailableError, IndexError, ValueError):
        leaves = None
    return _leaf_pages_one_by_one(data, root, page_size) if leaves is None else leaves


def _leaf_pages_by_level(data: np.ndarray, root: int, page_size: int) -> np.ndarray | None:
    """The leaves of a balanced tree whose pages are what they should be, else None."""
    level = np.array([root], np.int64)
    total = 0
    while True:
        kinds = _page_kind(data, level, page_size)
        if np.all(kinds == _TABLE_LEAF):
            return level
        total += level.size
        if not np.all(kinds == _TABLE_INTERIOR) or total > data.size // page_size:
            return None
        level = _children(data, level, page_size)


def _children(data: np.ndarray, pages: np.ndarray, page_size: int) -> np.ndarray:
    """The child pages of interior pages, in key order: each page's cells, then its right-most
    pointer."""
    heads = _page_heads(data, pages, page_size)
    counts = _be_u16(data, heads + 3)
    bases = heads - np.where(pages == 1, _HEADER_BYTES, 0)
    first = np.repeat(np.cumsum(counts) - counts, counts)
    slot = np.arange(first.size) - first
    pointers = _be_u16(data, np.repeat(heads + 12, counts) + 2 * slot) + np.repeat(bases, counts)
    right_most = np.cumsum(counts + 1) - 1  # where each page's right-most child goes
    children = np.empty(first.size + pages.size, np.int64)
    in_cells = np.ones(children.size, bool)
    in_cells[right_most] = False
    children[in_cells] = _be_u32(data, pointers)
    children[right_most] = _be_u32(data, heads + 8)
    return children


def _leaf_pages_one_by_one(data: np.ndarray, root: int, page_size: int) -> np.ndarray:
    """Leaf page numbers of a table b-tree in key (rowid) order.

    Interior pages are few (each points at hundreds of children), so they are read one by
    one; the children of one page are in key order, its right-most pointer last. A b-tree is
    balanced: the children of one interior page are all leaves or all interior pages.
    """
    if _page_kind(data, np.array([root]), page_size)[0] == _TABLE_LEAF:
        return np.array([root], np.int64)
    leaves: list[np.ndarray] = []
    stack = [root]
    visited = 0
    while stack:
        page = stack.pop()
        visited += 1
        if visited > data.size // page_size:
            raise SqlitePagesUnavailableError('the b-tree has a cycle')
        at = int(_page_heads(data, np.array([page]), page_size)[0])
        if data[at] != _TABLE_INTERIOR:
            raise SqlitePagesUnavailableError(f'page {page} is not a table interior page')
        count = int(data[at + 3]) << 8 | int(data[at + 4])
        base = at - (_HEADER_BYTES if page == 1 else 0)
        pointers = _be_u16(data, at + 12 + 2 * np.arange(count)) + base
        children = np.append(_be_u32(data, pointers), _be_u32(data, np.array([at + 8])))
        kinds = _page_kind(data, children, page_size)
        if np.all(kinds == _TABLE_LEAF):
            leaves.append(children)
        elif np.all(kinds == _TABLE_INTERIOR):
            stack.extend(reversed(children.tolist()))  # popped in key order
        else:
            raise SqlitePagesUnavailableError(f'page {page} has children of other kinds')
    return np.concatenate(leaves)


def _page_kind(data: np.ndarray, pages: np.ndarray, page_size: int) -> np.ndarray:
    return data[_page_heads(data, pages, page_size)]


def _leaf_cells(data: np.ndarray, leaves: np.ndarray,
                page_size: int) -> tuple[np.ndarray, np.ndarray]:
    """File offsets of every cell of the leaf pages, in key order, and of their pages' ends."""
    return _cells_of_pages(data, (leaves - 1) * page_size, _page_heads(data, leaves, page_size),
                           page_size)


def _cells_of_pages(data: np.ndarray, bases: np.ndarray, heads: np.ndarray,
                    page_size: int) -> tuple[np.ndarray, np.ndarray]:
    """Offsets in ``data`` of every cell of the leaf pages starting at ``bases`` (b-tree
    headers at ``heads``), in key order, and of their pages' ends."""
    counts = _be_u16(data, heads + 3)
    first = np.repeat(np.cumsum(counts) - counts, counts)
    slot = np.arange(first.size) - first
    pointer_at = np.repeat(heads + 8, counts) + 2 * slot
    cells = np.repeat(bases, counts) + _be_u16(data, pointer_at)
    page_ends = np.repeat(bases + page_size, counts)
    if np.any(cells >= page_ends):
        raise SqlitePagesUnavailableError('a cell pointer points outside its page')
    return cells, page_ends


def _decode_cells(data: np.ndarray, cells: np.ndarray, page_ends: np.ndarray,
                  usable: int) -> TableRows:
    """The rows of the cells: from a copy of each cell's first bytes when all that precedes
    each message lies in them (one pass over the scattered cells instead of one per field),
    else, and whenever that copy does not give a row, from the file itself."""
    rows = _decoded_from_cell_heads(data, cells, page_ends, usable)
    return _decode_cells_in(data, cells, page_ends, usable) if rows is None else rows


_TEMPLATES = 4  # cell shapes tried per block before the general decoder takes the rest
_HIGH_BITS = np.uint64(0x8080808080808080)


@dataclasses.dataclass(frozen=True)
class _CellShape:
    """Where the fields of a cell lie, from one cell: the payload's varint (its bytes taken
    as they are), the rowid's varint length aside, and the record header, equal in every
    cell of this shape; the topic id, timestamp and message follow at fixed places."""

    payload_bytes: int  # length of the payload's varint
    payload_key: int  # those bytes as a little-endian integer
    header_bytes: int  # record header, with its own size byte
    header_key: int
    topic_size: int  # bytes of the topic id's integer (0: the constant of its serial type)
    topic_constant: int
    stamp_size: int
    stamp_constant: int
    data_size: int


def _cell_shape(data: np.ndarray, cell: int, usable: int) -> _CellShape | None:
    """The shape of the cell at ``cell`` when it is a row the general decoder takes (a
    header of at most 8 bytes, rosbag2's four columns, the payload on the page), else None."""
    head = bytes(data[cell:cell + 32])
    payload, payload_bytes = _one_varint(head, 0)
    _rowid, rowid_bytes = _one_varint(head, payload_bytes)
    record = payload_bytes + rowid_bytes
    if record >= len(head) or payload > usable - 35:
        return None
    header_size = head[record]
    if not 0 < header_size <= 8 or record + header_size > len(head):
        return None
    serials = _one_header(head[record:record + header_size])
    if min(serials) < 0:
        return None
    sizes = _value_sizes(np.array(serials, np.int64)).tolist()
    id_type, topic_type, stamp_type, data_type = serials
    integer = (1, 2, 3, 4, 5, 6, 8, 9)
    if id_type != 0 or data_type < 12 or data_type % 2 or topic_type not in integer \
            or stamp_type not in integer or header_size + sum(sizes) != payload:
        return None
    return _CellShape(payload_bytes, int.from_bytes(head[:payload_bytes], 'little'),
                      header_size,
                      int.from_bytes(head[record:record + header_size], 'little'),
                      sizes[1], int(topic_type == 9), sizes[2], int(stamp_type == 9),
                      sizes[3])


def _one_varint(head: bytes, at: int) -> tuple[int, int]:
    """An SQLite varint of ``head`` at ``at``: (value, bytes); bytes past the end read as 0."""
    value = 0
    for i in range(9):
        byte = head[at + i] if at + i < len(head) else 0
        if i == 8:
            return value << 8 | byte, 9
        value = value << 7 | byte & 0x7F
        if byte < 0x80:
            return value, i + 1
    raise AssertionError('unreachable')  # pragma: no cover


def _low_bytes(words: np.ndarray, count: int) -> np.ndarray:
    return words & np.uint64((1 << (8 * count)) - 1) if count < 8 else words


def _decode_cells_by_shape(data: np.ndarray, cells: np.ndarray, page_ends: np.ndarray,
                           usable: int) -> TableRows | None:
    """:func:`_decode_cells` for cells that come in a few shapes (a bag's rows: one per
    topic, and another when the timestamps' or rowids' integers grow longer), each shape
    checked and read with a handful of whole-array operations instead of a varint at a
    time; cells of no shape found go through the general decoder. None when the cells do
    not leave room for the words read (the general decoder then takes all)."""
    count = cells.size
    if count == 0 or int(cells.min()) < 8 or int(cells.max()) + 40 > data.size:
        return None
    words = np.ndarray((data.size - 7,), '<u8', data, 0, (1,))
    big_endian = np.ndarray((data.size - 7,), '>i8', data, 0, (1,))
    topic_ids = np.empty(count, np.int64)
    timestamps = np.empty(count, np.int64)
    offsets = np.empty(count, np.int64)
    lengths = np.empty(count, np.int64)
    left = np.arange(count)
    for _ in range(_TEMPLATES):
        if left.size == 0:
            break
        shape = _cell_shape(data, int(cells[left[0]]), usable)
        if shape is None:
            break
        at = cells[left]
        fits = _low_bytes(words[at], shape.payload_bytes) == shape.payload_key
        # The rowid's varint: its length is where the first byte without the high bit is.
        rowid = words[at + shape.payload_bytes]
        stops = ~rowid & _HIGH_BITS
        rowid_bytes = (np.bitwise_count((stops & (~stops + np.uint64(1))) - np.uint64(1))
                       .astype(np.int64) + 1) // 8
        fits &= stops != 0  # a 9-byte rowid: the general decoder's
        record = at + shape.payload_bytes + rowid_bytes
        fits &= _low_bytes(words[record], shape.header_bytes) == shape.header_key
        topic_at = record + shape.header_bytes
        stamp_at = topic_at + shape.topic_size
        data_at = stamp_at + shape.stamp_size
        fits &= data_at + shape.data_size <= page_ends[left]
        chosen = left if fits.all() else left[fits]
        if chosen.size == 0:
            break
        if chosen.size != left.size:
            topic_at, stamp_at, data_at = topic_at[fits], stamp_at[fits], data_at[fits]
        topic_ids[chosen] = _be_values(big_endian, topic_at, shape.topic_size,
                                       shape.topic_constant)
        timestamps[chosen] = _be_values(big_endian, stamp_at, shape.stamp_size,
                                        shape.stamp_constant)
        offsets[chosen] = data_at
        lengths[chosen] = shape.data_size
        left = left[~fits]
    if left.size:
        rest = _decode_cells(data, cells[left], page_ends[left], usable)
        topic_ids[left], timestamps[left] = rest.topic_ids, rest.timestamps
        offsets[left], lengths[left] = rest.offsets, rest.lengths
    return TableRows(data, topic_ids, timestamps, offsets, lengths)


def _be_values(big_endian: np.ndarray, at: np.ndarray, size: int, constant: int) -> np.ndarray:
    """Big-endian two's-complement integers of ``size`` bytes at ``at`` (0 bytes: the
    constant 0 or 1 of serial types 8 and 9), read as the 8-byte words ending with them."""
    if size == 0:
        return np.full(at.size, constant, np.int64)
    values = big_endian[at + size - 8]
    shift = 64 - 8 * size
    return (values << shift) >> shift if shift else values


_CELL_HEAD_BYTES = 48  # holds two varints, a record header of 8 and two 8-byte integers


def _decoded_from_cell_heads(data: np.ndarray, cells: np.ndarray, page_ends: np.ndarray,
                             usable: int) -> TableRows | None:
    """:func:`_decode_cells_in` of the cells' first bytes, gathered as items of one array;
    None when a row's message does not start inside them (bytes beyond them would be those
    of the next cell's copy) or anything fails (the file is then read as it is)."""
    width = _CELL_HEAD_BYTES
    if cells.size == 0 or int(cells.min()) < 0 or int(cells.max()) + width > data.size:
        return None
    items = np.ndarray((data.size - width + 1,), np.dtype((np.void, width)), data, 0, (1,))
    heads = items[cells].view(np.uint8)
    at = np.arange(cells.size, dtype=np.int64) * width  # each cell in the copy
    shift = cells - at
    try:
        rows = _decode_cells_in(heads, at, page_ends - shift, usable)
    except (SqlitePagesUnavailableError, IndexError, ValueError, OverflowError):
        return None
    if np.any(rows.offsets - at > width):
        return None
    return TableRows(data, rows.topic_ids, rows.timestamps, rows.offsets + shift, rows.lengths)


def _decode_cells_in(data: np.ndarray, cells: np.ndarray, page_ends: np.ndarray,
                     usable: int) -> TableRows:
    payload, size_1 = _varints(data, cells)
    _rowid, size_2 = _varints(data, cells + size_1)
    record = cells + size_1 + size_2
    if np.any(payload > usable - 35):  # the most a table leaf keeps on its page
        raise SqlitePagesUnavailableError('a row spills to overflow pages')
    sized = _sized_header_keys(data, record)
    runs = None if sized is None else _header_runs(*sized)
    if runs is not None:
        return _decode_cells_in_header_runs(data, record, payload, page_ends, *runs)
    header_size, serial_types, header_end = _record_headers(data, record, sized)
    sizes = [_value_sizes(serial) for serial in serial_types]
    if np.any(header_end != record + header_size) \
            or np.any(header_size + sum(sizes) != payload):
        raise SqlitePagesUnavailableError('a row is not (id, topic_id, timestamp, data)')
    id_type, topic_type, stamp_type, data_type = serial_types
    if np.any(id_type != 0) or np.any(data_type < 12) or np.any(data_type % 2) \
            or not _integers(topic_type) or not _integers(stamp_type):
        raise SqlitePagesUnavailableError('a row holds values of unexpected types')
    topic_at = record + header_size
    stamp_at = topic_at + sizes[1]
    data_at = stamp_at + sizes[2]
    if np.any(data_at + sizes[3] > page_ends):
        raise SqlitePagesUnavailableError('a row runs past the end of its page')
    return TableRows(data, _be_int(data, topic_at, topic_type, sizes[1]),
                     _be_int(data, stamp_at, stamp_type, sizes[2]), data_at, sizes[3])


def _decode_cells_in_header_runs(data: np.ndarray, record: np.ndarray, payload: np.ndarray,
                                 page_ends: np.ndarray, header_size: int, run_lengths: np.ndarray,
                                 run_serials: np.ndarray) -> TableRows:
    """:func:`_decode_cells` for rows whose record headers come in a few runs of equal headers
    (nearly every bag: the timestamps' integers grow longer a few times, the messages of a
    topic have one length), with the checks made on each run's numbers instead of each row's,
    in the same order and with the same outcome."""
    run_sizes = np.stack([_value_sizes(run_serials[:, c]) for c in range(len(_COLUMNS))], 1)
    if np.any(header_size + np.repeat(run_sizes.sum(axis=1), run_lengths) != payload):
        raise SqlitePagesUnavailableError('a row is not (id, topic_id, timestamp, data)')
    id_type, topic_type, stamp_type, data_type = run_serials.T
    if np.any(id_type != 0) or np.any(data_type < 12) or np.any(data_type % 2) \
            or not _integers(topic_type) or not _integers(stamp_type):
        raise SqlitePagesUnavailableError('a row holds values of unexpected types')
    sizes = [np.repeat(run_sizes[:, c], run_lengths) for c in range(len(_COLUMNS))]
    topic_at = record + header_size
    stamp_at = topic_at + sizes[1]
    data_at = stamp_at + sizes[2]
    if np.any(data_at + sizes[3] > page_ends):
        raise SqlitePagesUnavailableError('a row runs past the end of its page')
    return TableRows(data, _be_int_in_runs(data, topic_at, topic_type, run_sizes[:, 1],
                                           run_lengths),
                     _be_int_in_runs(data, stamp_at, stamp_type, run_sizes[:, 2], run_lengths),
                     data_at, sizes[3])


def _be_int_in_runs(data: np.ndarray, at: np.ndarray, run_serials: np.ndarray,
                    run_sizes: np.ndarray, run_lengths: np.ndarray) -> np.ndarray:
    """:func:`_be_int` of a column whose serial type is constant over runs of rows: each run
    a slice, without finding and scattering the rows of each size."""
    values = np.empty(at.size, np.int64)
    start = 0
    for serial, size, length in zip(run_serials.tolist(), run_sizes.tolist(),
                                    run_lengths.tolist(), strict=True):
        part = slice(start, start + length)
        start += length
        values[part] = _be_int(data, at[part], np.full(length, serial), np.full(length, size))
    return values


def _sized_header_keys(data: np.ndarray, record: np.ndarray):
    """``(size, keys)``: when every record header is equally long and at most 8 bytes, that
    size and each header's bytes as one little-endian integer; else None."""
    if record.size == 0 or int(record.max()) + 8 > data.size:
        return None
    first = data[record]
    if not np.all(first == first[0]) or not 0 < first[0] <= 8:
        return None
    size = int(first[0])
    return size, _header_keys(data, record, size)


def _header_runs(size: int, keys: np.ndarray):
    """``(header size, run lengths, serial types per run)`` of headers that come in at most
    64 runs of equal bytes, each a varint per column; else None."""
    starts = np.concatenate(([0], np.flatnonzero(keys[1:] != keys[:-1]) + 1))
    if starts.size > 64:
        return None
    serials = np.array([_one_header(int(key).to_bytes(8, 'little')[:size])
                        for key in keys[starts].tolist()], np.int64)
    if np.any(serials < 0):
        return None
    return size, np.diff(np.append(starts, keys.size)), serials


def _header_keys(data: np.ndarray, record: np.ndarray, size: int) -> np.ndarray:
    """The ``size`` header bytes of every record as one little-endian integer each."""
    # Every byte offset as the start of a (possibly unaligned) 8-byte word: a 1-D gather.
    words = np.ndarray((data.size - 7,), '<u8', data, 0, (1,))
    keys = words[record]
    return keys & np.uint64((1 << (8 * size)) - 1) if size < 8 else keys


def _record_headers(data: np.ndarray, record: np.ndarray, sized=None):
    """Header size, the serial type of each column and where the header ends, per record.

    The rows of a bag have a handful of distinct headers (they differ with the length of the
    timestamp's integer and of the message), so when every header is equally long and at most
    8 bytes, each is read as one integer, the distinct ones are decoded one by one and spread
    back; otherwise every varint is decoded for every row. ``sized``: what
    :func:`_sized_header_keys` gave.
    """
    if sized is not None:
        size, keys = sized
        distinct, inverse = np.unique(keys, return_inverse=True)
        if distinct.size <= 64:
            columns = np.array([_one_header(int(key).to_bytes(8, 'little')[:size])
                                for key in distinct.tolist()], np.int64)
            serials = [columns[inverse, c] for c in range(len(_COLUMNS))]
            return np.full(record.size, size), serials, record + size
    header_size, at = _varints(data, record)
    position = record + at
    serials = []
    for _column in _COLUMNS:
        serial, length = _varints(data, position)
        position = position + length
        serials.append(serial)
    return header_size, serials, position


def _one_header(header: bytes) -> list[int]:
    """The serial types of a record header (its size varint first); -1 for a header that does
    not hold exactly one varint per column."""
    values, value, position = [], 0, 1
    while position < len(header) and len(values) <= len(_COLUMNS):
        for i in range(9):
            byte = header[position] if position < len(header) else 0
            position += 1
            value = (value << 8 | byte) if i == 8 else (value << 7 | byte & 0x7F)
            if i == 8 or byte < 0x80:
                break
        values.append(value)
        value = 0
    return values if len(values) == len(_COLUMNS) and position == len(header) \
        else [-1] * len(_COLUMNS)


def _varints(data: np.ndarray, at: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """SQLite varints at ``at``: (values as int64, lengths in bytes).

    Big-endian, 7 bits a byte while the high bit is set; a ninth byte gives all its 8 bits.
    Byte i is read only for the varints still going on after byte i - 1 (most are 1-2 bytes).
    """
    if at.size and int(at.min()) >= 0 and int(at.max()) + 8 < data.size:
        return _varints_with_masks(data, at)
    first = data[at].astype(np.uint64)
    value = first & np.uint64(0x7F)
    length = np.ones(at.size, np.int64)
    going = np.flatnonzero(first >= 0x80)
    for i in range(1, 9):
        if going.size == 0:
            break
        if going[-1] >= at.size or int(at[going].max()) + i >= data.size:
            raise SqlitePagesUnavailableError('a varint runs past the end of the file')
        byte = data[at[going] + i].astype(np.uint64)
        if i < 8:
            value[going] = (value[going] << np.uint64(7)) | (byte & np.uint64(0x7F))
        else:
            value[going] = (value[going] << np.uint64(8)) | byte
        length[going] += 1
        going = going[byte >= 0x80] if i < 8 else going[:0]
    return value.view(np.int64), length


def _varints_with_masks(data: np.ndarray, at: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """:func:`_varints` where all nine bytes of every varint lie in the file: byte i of every
    row is read and kept where its varint goes on (whole-array operations instead of
    gathering and scattering the rows still going on, most of them)."""
    first = data[at]
    value = (first & 0x7F).astype(np.uint64)
    length = np.ones(at.size, np.int64)
    going = first >= 0x80
    for i in range(1, 9):
        if not going.any():
            break
        byte = data[at + i]
        if i < 8:
            value = np.where(going, (value << np.uint64(7)) | (byte & 0x7F), value)
        else:
            value = np.where(going, (value << np.uint64(8)) | byte, value)
        length += going
        going &= byte >= 0x80
    return value.view(np.int64), length


def _value_sizes(serial: np.ndarray) -> np.ndarray:
    fixed = _FIXED_SIZES[np.clip(serial, 0, 11)]
    if np.any(fixed[serial < 12] < 0):
        raise SqlitePagesUnavailableError('a reserved or unreadable serial type')
    return np.where(serial < 12, fixed, (serial - 12) // 2)


def _integers(serial: np.ndarray) -> bool:
    return bool(np.all(((serial >= 1) & (serial <= 6)) | (serial == 8) | (serial == 9)))


def _be_int(data: np.ndarray, at: np.ndarray, serial: np.ndarray,
            sizes: np.ndarray) -> np.ndarray:
    """Big-endian two's-complement integers of 0 to 8 bytes (serial types 1-6, 8, 9), one
    numpy view per size present (a column usually has one or two)."""
    values = np.where(serial == 9, 1, 0).astype(np.int64)  # 8 and 9: the constants 0 and 1
    for size in _sizes_present(sizes):
        rows = np.flatnonzero(sizes == size)
        ends = at[rows] + size
        if int(ends.min()) >= 8 and int(ends.max()) <= data.size:
            # The 8 bytes ending where each value ends, as one big-endian word: its low
            # ``size`` bytes are the value, sign-extended by shifting them up and back.
            words = np.ndarray((data.size - 7,), '>i8', data, 0, (1,))[ends - 8]
            shift = 64 - 8 * size
            values[rows] = (words << shift) >> shift if shift else words
            continue
        block = data[at[rows][:, None] + np.arange(size)]
        width = 4 if size <= 4 else 8
        if size < width:  # 3 or 6 bytes (or 1, 2): sign-extend to 4 or 8
            sign = np.where(block[:, :1] >= 0x80, 0xFF, 0).astype(np.uint8)
            block = np.hstack([np.repeat(sign, width - size, axis=1), block])
        values[rows] = np.ascontiguousarray(block).view(f'>i{width}').ravel()
    return values


def _sizes_present(sizes: np.ndarray) -> list[int]:
    """The distinct sizes above 0, ascending (a count of each of 0 to 8 bytes, not a sort)."""
    if sizes.size and int(sizes.min()) >= 0 and int(sizes.max()) <= 8:
        return (np.flatnonzero(np.bincount(sizes, minlength=9)[1:]) + 1).tolist()
    return np.unique(sizes[sizes > 0]).tolist()


def _be_u16(data: np.ndarray, at: np.ndarray) -> np.ndarray:
    return data[at].astype(np.int64) << 8 | data[at + 1]


def _be_u32(data: np.ndarray, at: np.ndarray) -> np.ndarray:
    return (data[at].astype(np.int64) << 24 | data[at + 1].astype(np.int64) << 16
            | data[at + 2].astype(np.int64) << 8 | data[at + 3])
