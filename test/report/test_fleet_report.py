"""``ride-comfort report BATCH_DIR``: the fleet page drawn from a batch's tables."""

from pathlib import Path
import sys

import pyarrow.parquet as pq

from ride_comfort_ros.cli import main

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / 'batch'))
from batch_bags import write_bag, write_csv


def test_fleet_report_draws_streams_route_and_failures(tmp_path, capsys):
    inputs = tmp_path / 'inputs'
    inputs.mkdir()
    write_csv(inputs / 'a.csv', seconds=45.0, seed=1)
    write_bag(inputs / 'gps_bag', storage='mcap', seconds=50.0, fix=(48.1, 17.1, 1e-5))
    (inputs / 'broken.mcap').write_bytes(b'not an mcap file')
    assert main(['batch', str(inputs), '--out', str(tmp_path / 'batch'), '--workers', '1',
                 '--window', '20', '--hop', '10']) == 1
    capsys.readouterr()
    assert main(['report', str(tmp_path / 'batch'), '--out', str(tmp_path / 'page')]) == 0
    printed = capsys.readouterr().out
    page = (tmp_path / 'page' / 'index.html').read_text(encoding='utf-8')
    for name in ('fleet_distributions.png', 'fleet_route.png'):
        assert (tmp_path / 'page' / name).stat().st_size > 10_000
        assert f'src="{name}"' in page and name in printed
    records = pq.read_table(tmp_path / 'batch' / 'records.parquet').to_pylist()
    ok = [row for row in records if row['status'] == 'ok']
    assert f'{len(ok)} streams evaluated' in page and '1 failed' in page
    for row in ok:
        assert f"{row['iso2631.av']:.4g}" in page
    assert 'broken.mcap' in page and 'not readable' in page


def test_fleet_report_without_positions_has_no_route(tmp_path, capsys):
    write_csv(tmp_path / 'only.csv', seconds=45.0)
    assert main(['batch', str(tmp_path / 'only.csv'), '--out', str(tmp_path / 'batch'),
                 '--workers', '1']) == 0
    assert main(['report', str(tmp_path / 'batch'), '--out', str(tmp_path / 'page')]) == 0
    assert not (tmp_path / 'page' / 'fleet_route.png').exists()
    assert (tmp_path / 'page' / 'fleet_distributions.png').is_file()
