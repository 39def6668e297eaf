"""``ride-comfort sweep``: comfort against speed, each speed equal to ``analyze``."""

import json

import numpy as np
import pytest

from ride_comfort_ros.analysis.sweep import speed_grid_kmh
from ride_comfort_ros.cli import main


def run_command(argv, capsys):
    code = main(argv)
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def test_each_speed_equals_analyze_at_that_speed(capsys):
    code, out, _ = run_command(['sweep', '--vehicle', 'four_wheeler', '--speeds', '30:50:20',
                                '--json'], capsys)
    assert code == 0
    swept = json.loads(out)
    assert swept['vehicle'] == 'four_wheeler' and swept['speeds_kmh'] == [30.0, 50.0]
    assert swept['critical_speed_kmh'] is None
    _, single, _ = run_command(['analyze', '--vehicle', 'four_wheeler', '--speed', '50',
                                '--json'], capsys)
    assert swept['results'][1] == json.loads(single)
    # comfort worsens with speed on a rough road: a check that the speeds differ at all
    assert swept['results'][1]['iso2631']['av'] > swept['results'][0]['iso2631']['av']


def test_the_plot_is_written_and_a_rail_vehicle_has_its_hunting_speed(tmp_path, capsys):
    plot = tmp_path / 'sweep.png'
    code, out, _ = run_command(['sweep', '--vehicle', 'icf_coach', '--speeds', '80:120:40',
                                '--plot', str(plot)], capsys)
    assert code == 0
    assert plot.read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'
    assert 'car_body_cg' in out and 'hunting' in out


def test_the_speed_grid_includes_its_end():
    np.testing.assert_allclose(speed_grid_kmh(40, 160, 10), np.arange(40, 161, 10))
    np.testing.assert_allclose(speed_grid_kmh(10, 25, 10), [10, 20])


@pytest.mark.parametrize('speeds', ['40:20:10', '0:100:10', '40-100', '40:100:0', '1:1e6:0.1'])
def test_bad_speeds_are_one_line_and_exit_status_2(speeds, capsys):
    code, _, err = run_command(['sweep', '--vehicle', 'four_wheeler', '--speeds', speeds],
                               capsys)
    assert code == 2
    assert len(err.strip().splitlines()) == 1


def test_one_point_in_the_table_and_an_unknown_point_refused(capsys):
    code, out, _ = run_command(['sweep', '--vehicle', 'four_wheeler', '--speeds', '40:40:10',
                                '--point', 'rear_seat'], capsys)
    assert code == 0 and 'rear_seat' in out and 'driver_seat' not in out
    code, _, err = run_command(['sweep', '--vehicle', 'four_wheeler', '--speeds', '40:40:10',
                                '--point', 'roof'], capsys)
    assert code == 2 and 'rear_seat' in err
