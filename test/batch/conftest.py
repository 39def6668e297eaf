"""Shared recordings of the batch tests (generated once per module in a temporary folder)."""

from batch_bags import write_bag, write_csv
import pytest


@pytest.fixture(scope='module')
def fleet(tmp_path_factory):
    """A folder of two CSVs, an MCAP bag with two Imu topics and positions, a sqlite3 bag
    with odometry, a bare .mcap file and a CSV that is not a record (to be passed over)."""
    root = tmp_path_factory.mktemp('fleet')
    (root / 'csv').mkdir()
    write_csv(root / 'csv' / 'tram.csv', seconds=75.0, seed=1, scale=0.6)
    write_csv(root / 'csv' / 'bus.csv', seconds=65.0, seed=3, scale=0.3)
    (root / 'csv' / 'notes.csv').write_text('name,value\na,1\n')
    write_bag(root / 'bags' / 'two_imus', storage='mcap', seconds=80.0,
              imu_topics=('/imu', '/cabin/imu'), fix=(48.15, 17.11, 2e-5))
    write_bag(root / 'bags' / 'odometry', storage='sqlite3', seconds=70.0, seed=7,
              odometry=12.0)
    bare = write_bag(root / 'bare_source', storage='mcap', seconds=62.0, seed=9)
    (root / 'bags' / 'bare.mcap').write_bytes(next(bare.glob('*.mcap')).read_bytes())
    return root
