"""``ride-comfort evaluate --units``: a record in g or mg is refused with a hint, or converted."""

import json

import numpy as np
import pytest

from ride_comfort_ros.cli import main
from ride_comfort_ros.comfort.weighting import analog_response
from ride_comfort_ros.io.accel_units import STANDARD_GRAVITY_MPS2
from ride_comfort_ros.io.bags import write_imu_bag

RATE_HZ = 200.0
AMPLITUDE_MPS2 = 0.5  # of the 5 Hz vertical sine


def ride_mps2(seconds: float = 30.0):
    """Stamps (s) and samples (n, 3) in m/s²: gravity and a 5 Hz sine on z."""
    t = np.arange(round(seconds * RATE_HZ)) / RATE_HZ
    accel = np.zeros((len(t), 3))
    accel[:, 2] = STANDARD_GRAVITY_MPS2 + AMPLITUDE_MPS2 * np.sin(2 * np.pi * 5.0 * t)
    return t, accel


def closed_form_aw_z() -> float:
    """a_w of the sine: A |Wk(5 Hz)| / sqrt(2)."""
    return AMPLITUDE_MPS2 * abs(analog_response('Wk', [5.0])[0]) / np.sqrt(2)


def write_csv(path, t, accel) -> str:
    np.savetxt(path, np.column_stack([t, accel]), delimiter=',', header='t,ax,ay,az',
               comments='', fmt='%.10g')
    return str(path)


@pytest.mark.parametrize(('unit', 'factor'), [('g', STANDARD_GRAVITY_MPS2),
                                              ('mg', STANDARD_GRAVITY_MPS2 / 1000.0)])
def test_a_csv_in_g_or_mg_is_refused_with_the_option_that_converts_it(
        tmp_path, capsys, unit, factor):
    t, accel = ride_mps2()
    path = write_csv(tmp_path / 'ride.csv', t, accel / factor)
    assert main(['evaluate', path]) == 2
    error = capsys.readouterr().err.strip()
    assert len(error.splitlines()) == 1
    assert f'looks like a record in {unit}' in error and f'--units {unit}' in error


@pytest.mark.parametrize(('unit', 'factor'), [('g', STANDARD_GRAVITY_MPS2),
                                              ('mg', STANDARD_GRAVITY_MPS2 / 1000.0),
                                              ('m/s2', 1.0)])
def test_units_converts_a_csv_to_the_closed_form(tmp_path, capsys, unit, factor):
    t, accel = ride_mps2()
    path = write_csv(tmp_path / 'ride.csv', t, accel / factor)
    assert main(['evaluate', path, '--units', unit, '--json']) == 0
    result = json.loads(capsys.readouterr().out)
    # 1 % : the digital Wk is within 2 % of the analog one, closer at 5 Hz (test/comfort).
    assert result['iso2631']['z']['aw'] == pytest.approx(closed_form_aw_z(), rel=0.01)


def test_a_bag_in_g_is_refused_and_converted_with_units(tmp_path, capsys):
    t, accel = ride_mps2()
    bag = write_imu_bag(tmp_path / 'ride_in_g', t + 1.0, accel / STANDARD_GRAVITY_MPS2)
    assert main(['evaluate', str(bag)]) == 2
    assert '--units g' in capsys.readouterr().err
    assert main(['evaluate', str(bag), '--units', 'g', '--json']) == 0
    result = json.loads(capsys.readouterr().out)
    assert result['iso2631']['z']['aw'] == pytest.approx(closed_form_aw_z(), rel=0.01)
