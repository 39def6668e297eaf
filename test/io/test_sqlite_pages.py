"""The messages table read from the SQLite pages, row for row against SQLite itself.

Reference: SQLite (through apsw) reading the same file, ``SELECT topic_id, timestamp, data
FROM messages ORDER BY id``. The files are made with SQLite in the rosbag2 schema and bent
where the page reader has to be right: page sizes from 512 B to 64 KiB (b-trees of 1 to 4
levels), every width of integer SQLite stores (0 to 8 bytes, negative ones too), rows deleted
(free blocks on the pages), messages that spill to overflow pages, a database in WAL mode.
"""

import sqlite3

import apsw
import numpy as np
import pytest

from ride_comfort_ros.io.bags import bulk, read_imu_bag, sqlite_pages, write_imu_bag
from ride_comfort_ros.io.bags.sqlite_pages import (
    SqlitePagesUnavailableError,
    read_messages_table,
)

SCHEMA = '''
CREATE TABLE topics(id INTEGER PRIMARY KEY, name TEXT NOT NULL, type TEXT NOT NULL,
                    serialization_format TEXT NOT NULL, offered_qos_profiles TEXT NOT NULL);
CREATE TABLE messages(id INTEGER PRIMARY KEY, topic_id INTEGER NOT NULL,
                      timestamp INTEGER NOT NULL, data BLOB NOT NULL);
CREATE INDEX timestamp_idx ON messages (timestamp ASC);
'''
# Integers of every stored width: 0 and 1 (no bytes), 1, 2, 3, 4, 6 and 8 bytes, both signs.
WIDTHS = [0, 1, -1, 127, -128, 300, -30000, 70000, -8_000_000, 2**31 - 1, -(2**31),
          2**40, -(2**47), 2**62, -(2**63), 2**63 - 1]


def make_table(path, rows, *, page_size=4096, wal=False):
    connection = sqlite3.connect(path)
    connection.execute(f'PRAGMA page_size={page_size}')
    if wal:
        connection.execute('PRAGMA journal_mode=WAL')
    connection.executescript(SCHEMA)
    connection.executemany('INSERT INTO topics VALUES (?, ?, ?, ?, ?)',
                           [(1, '/imu', 'sensor_msgs/msg/Imu', 'cdr', ''),
                            (2, '/speed', 'std_msgs/msg/Float64', 'cdr', '')])
    connection.executemany('INSERT INTO messages (topic_id, timestamp, data) VALUES (?, ?, ?)',
                           rows)
    connection.commit()
    return connection


def random_rows(count, seed, *, longest=600):
    rng = np.random.default_rng(seed)
    rows = []
    for i in range(count):
        size = int(rng.integers(0, longest))
        stamp = WIDTHS[i % len(WIDTHS)] if i < 3 * len(WIDTHS) else int(rng.integers(0, 2**62))
        rows.append((1 + i % 2, stamp, rng.bytes(size)))
    return rows


def reference(path):
    connection = apsw.Connection(str(path), flags=apsw.SQLITE_OPEN_READONLY)
    try:
        return connection.execute(
            'SELECT topic_id, timestamp, data FROM messages ORDER BY id').fetchall()
    finally:
        connection.close()


def from_pages(path):
    connection = apsw.Connection(str(path), flags=apsw.SQLITE_OPEN_READONLY)
    root = connection.execute("SELECT rootpage FROM sqlite_schema WHERE name = 'messages'")
    root = root.fetchall()[0][0]
    columns = [row[1] for row in connection.execute('PRAGMA table_info(messages)')]
    connection.close()
    table = read_messages_table(path, root, columns)
    return [(int(topic), int(stamp), table.data[at:at + size].tobytes()) for topic, stamp, at, size
            in zip(table.topic_ids, table.timestamps, table.offsets, table.lengths, strict=True)]


def leaf_cells_of(path, root: int):
    """(file bytes, cell offsets, cell ends, usable page size) of the table whose b-tree
    starts at page ``root``: the reader's own page walk, for the tests of its cell decoders."""
    data = np.memmap(path, np.uint8, mode='r').view(np.ndarray)
    page_size, usable = sqlite_pages._page_sizes(data)
    cells, ends = sqlite_pages._leaf_cells(data, sqlite_pages._leaf_pages(data, root, page_size),
                                           page_size)
    return data, cells, ends, usable


@pytest.mark.parametrize('page_size', [512, 4096, 65536])
def test_rows_from_the_pages_equal_sqlites_rows(tmp_path, page_size):
    # 512-byte pages hold few cells: 3000 rows make a b-tree of several levels.
    longest = min(page_size // 4 - 40, 600)  # every payload stays on its page
    path = tmp_path / 'bag.db3'
    make_table(path, random_rows(3000, seed=page_size, longest=longest),
               page_size=page_size).close()
    assert from_pages(path) == reference(path)


def test_deleted_rows_leave_free_blocks_that_are_skipped(tmp_path):
    path = tmp_path / 'bag.db3'
    connection = make_table(path, random_rows(2000, seed=3, longest=300))
    connection.execute('DELETE FROM messages WHERE id % 3 = 0 OR id BETWEEN 500 AND 900')
    connection.commit()
    connection.close()
    assert from_pages(path) == reference(path)


def test_a_payload_on_overflow_pages_or_a_wal_database_goes_through_sqlite(tmp_path):
    spilled = tmp_path / 'spilled.db3'
    make_table(spilled, [*random_rows(50, seed=4, longest=300), (1, 99, b'x' * 5000)]).close()
    with pytest.raises(SqlitePagesUnavailableError, match='overflow'):
        from_pages(spilled)
    wal = tmp_path / 'wal.db3'
    open_connection = make_table(wal, random_rows(50, seed=5), wal=True)
    with pytest.raises(SqlitePagesUnavailableError, match=r'WAL mode|holds changes'):
        from_pages(wal)
    open_connection.close()


def test_a_bag_read_from_its_pages_equals_one_read_through_sqlite(tmp_path, monkeypatch):
    rng = np.random.default_rng(8)
    count = 5000
    t = np.sort(rng.uniform(0, 25, count))
    accel = rng.normal(0, 2, (count, 3))
    bag = write_imu_bag(tmp_path / 'bag', t, accel, storage='sqlite3',
                        extra_float64_topics={'/speed': (t[::7], t[::7] * 2.0)})
    file = next(bag.glob('*.db3'))
    assert bulk._sqlite_rows_from_pages(file, '/imu').offsets.size == count  # pages path taken
    from_pages = read_imu_bag(bag)

    def unavailable(*_args):
        raise SqlitePagesUnavailableError('for the test')

    monkeypatch.setattr(bulk, 'read_table_blocks', unavailable)  # neither page reader
    monkeypatch.setattr(bulk, 'read_messages_table', unavailable)
    through_sqlite = read_imu_bag(bag)
    assert np.array_equal(from_pages.stamp_ns, through_sqlite.stamp_ns)
    assert np.array_equal(from_pages.accel, through_sqlite.accel)
    assert np.array_equal(from_pages.receive_ns, through_sqlite.receive_ns)
    assert from_pages.problems == through_sqlite.problems


def test_rows_in_runs_of_equal_headers_equal_sqlites_rows(tmp_path):
    # A bag's rows: the timestamp's integer widens a few times and the messages of a topic have
    # one length, so the record headers come in a few runs, read per run rather than per row
    # (topic 1 is stored as the constant 1, topic 2 as a byte: runs of both).
    rows = []
    for run, stamp in enumerate(sorted(w for w in WIDTHS if 0 <= w < 2**62)):
        size = 40 + 8 * (run % 3)
        rows += [(1 + run % 2, stamp + i, bytes([run, i % 256]) * (size // 2)) for i in range(300)]
    path = tmp_path / 'bag.db3'
    make_table(path, rows).close()
    connection = apsw.Connection(str(path), flags=apsw.SQLITE_OPEN_READONLY)
    root = connection.execute("SELECT rootpage FROM sqlite_schema WHERE name = 'messages'")
    root = root.fetchall()[0][0]
    connection.close()
    data, cells, _ends, _usable = leaf_cells_of(path, root)
    _payload, size_1 = sqlite_pages._varints(data, cells)
    record = cells + size_1 + sqlite_pages._varints(data, cells + size_1)[1]
    sized = sqlite_pages._sized_header_keys(data, record)
    assert sized is not None and sqlite_pages._header_runs(*sized) is not None  # per-run path
    assert from_pages(path) == reference(path)


def test_the_leaves_found_level_by_level_are_those_found_page_by_page(tmp_path):
    # 512-byte pages: 3000 rows make a b-tree of several levels of interior pages.
    path = tmp_path / 'bag.db3'
    make_table(path, random_rows(3000, seed=9, longest=80), page_size=512).close()
    connection = apsw.Connection(str(path), flags=apsw.SQLITE_OPEN_READONLY)
    root = connection.execute("SELECT rootpage FROM sqlite_schema WHERE name = 'messages'")
    root = root.fetchall()[0][0]
    connection.close()
    data = np.memmap(path, np.uint8, mode='r').view(np.ndarray)
    by_level = sqlite_pages._leaf_pages_by_level(data, root, 512)
    one_by_one = sqlite_pages._leaf_pages_one_by_one(data, root, 512)
    assert one_by_one.size > 100  # many leaves under more than one level of interior pages
    assert by_level is not None and np.array_equal(by_level, one_by_one)


def sqlite_varint(value):
    """SQLite's encoding (https://www.sqlite.org/fileformat.html, "varint"), written out."""
    if value >> 56:  # nine bytes: 8 of 7 bits, then one of 8
        return bytes([(value >> (8 + 7 * (7 - k))) & 0x7F | 0x80 for k in range(8)]
                     + [value & 0xFF])
    groups = [value & 0x7F]
    while value := value >> 7:
        groups.append(value & 0x7F)
    groups.reverse()
    return bytes([g | 0x80 for g in groups[:-1]] + [groups[-1]])


@pytest.mark.parametrize('room_after', [0, 9])  # none: byte by byte; nine bytes: whole arrays
def test_varints_of_every_length_decode_to_their_values(room_after):
    rng = np.random.default_rng(10)
    values = [int(rng.integers(0, 2**62)) >> int(rng.integers(0, 63)) for _ in range(2000)]
    values += [0, 127, 128, 2**56 - 1, 2**56, 2**63 - 1, 2**63, 2**64 - 1, 5]  # 1 byte last
    encoded = [sqlite_varint(v) for v in values]
    at = np.cumsum([0] + [len(e) for e in encoded[:-1]])
    data = np.frombuffer(b''.join(encoded) + bytes(room_after), np.uint8)
    decoded, lengths = sqlite_pages._varints(data, at)
    assert decoded.tolist() == [v - 2**64 if v >= 2**63 else v for v in values]
    assert lengths.tolist() == [len(e) for e in encoded]


@pytest.mark.parametrize('head_bytes', [48, 12])  # 12: too few for most rows' first fields
def test_rows_from_copies_of_the_cells_heads_equal_sqlites_rows(tmp_path, monkeypatch,
                                                                 head_bytes):
    monkeypatch.setattr(sqlite_pages, '_CELL_HEAD_BYTES', head_bytes)
    path = tmp_path / 'bag.db3'
    make_table(path, random_rows(1500, seed=11, longest=300)).close()
    connection = apsw.Connection(str(path), flags=apsw.SQLITE_OPEN_READONLY)
    root = connection.execute("SELECT rootpage FROM sqlite_schema WHERE name = 'messages'")
    root = root.fetchall()[0][0]
    connection.close()
    data, cells, ends, usable = leaf_cells_of(path, root)
    from_heads = sqlite_pages._decoded_from_cell_heads(data, cells, ends, usable)
    assert (from_heads is None) == (head_bytes == 12)  # None: the file is read instead
    assert from_pages(path) == reference(path)
