"""``ride-comfort vehicle``: the model as assembled, as a table and as JSON."""

import json
import shutil

import pytest

from ride_comfort_ros.cli import main
from ride_comfort_ros.resources import resolve_config


def run_command(argv, capsys):
    code = main(argv)
    captured = capsys.readouterr()
    return code, captured.out, captured.err


@pytest.mark.parametrize('name', ['icf_coach', 'three_wheeler', 'four_wheeler'])
def test_json_has_the_documented_keys(name, capsys):
    code, out, _ = run_command(['vehicle', name, '--json'], capsys)
    assert code == 0
    summary = json.loads(out)
    assert {'name', 'kind', 'n_dofs', 'total_mass_kg', 'bodies', 'connections',
            'static_deflection_m', 'parameters'} <= set(summary)
    assert summary['name'] == name
    assert summary['n_dofs'] == (37 if name == 'icf_coach' else 9)
    body = summary['bodies'][0]
    assert {'name', 'mass_kg', 'inertia_kg_m2', 'dofs'} <= set(body)
    assert len(body['inertia_kg_m2']) == 3
    connection = summary['connections'][0]
    assert {'name', 'between', 'direction', 'stiffness', 'damping', 'unit'} <= set(connection)
    assert connection['unit'] == {'stiffness': 'N/m', 'damping': 'N s/m'}
    assert all({'name', 'value', 'unit', 'source'} <= set(p) for p in summary['parameters'])
    assert summary['total_mass_kg'] == pytest.approx(sum(b['mass_kg'] for b in summary['bodies']))


def test_the_table_names_the_bodies_stages_and_sources(capsys):
    code, out, _ = run_command(['vehicle', 'icf_coach'], capsys)
    assert code == 0
    for text in ('car_body', 'primary_vertical', 'static deflection', 'seed Table 4',
                 'car_body_cg'):
        assert text in out


def test_a_path_and_an_override_reach_the_summary(tmp_path, capsys):
    path = tmp_path / 'car.yaml'
    shutil.copy(resolve_config('vehicles', 'four_wheeler'), path)
    _, out, _ = run_command(['vehicle', str(path), '--json', '--set', 'parameters.k_sf=1e5'],
                            capsys)
    summary = json.loads(out)
    k_sf = next(p for p in summary['parameters'] if p['name'] == 'k_sf')
    assert k_sf['value'] == 1e5 and k_sf['source'] == 'override' and k_sf['unit'] == 'N/m'
    front = next(c for c in summary['connections'] if c['group'] == 'front_suspension')
    assert front['stiffness'] == 1e5


def test_an_unknown_vehicle_is_one_line_and_exit_status_2(capsys):
    code, _, err = run_command(['vehicle', 'no_such_vehicle'], capsys)
    assert code == 2
    assert len(err.strip().splitlines()) == 1
