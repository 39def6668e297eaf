"""Arithmetic in vehicle files: bounded in time, every error naming its key."""

import pytest

from ride_comfort_ros.vehicles import VehicleModelError, load_vehicle
from ride_comfort_ros.vehicles.expressions import evaluate_number


@pytest.mark.parametrize(('text', 'message'), [
    ('10 ** 10 ** 10', 'overflows'),        # in integers: minutes and gigabytes
    ('9.0 ** 9 ** 9', 'overflows'),
    ('sqrt(-1)', 'sqrt(-1) is not defined'),
    ('(-8) ** 0.5', 'no real value'),
    ('1e308 * 10', 'not finite'),
    ('1 / 0', 'division by zero'),
    ('-' * 600 + '1', 'at most 500'),
])
def test_a_bad_expression_is_refused_at_once_naming_its_key(text, message):
    # in integer arithmetic the first case would run for minutes: pytest-timeout would fail it
    with pytest.raises(VehicleModelError, match=r'^parameters\.h_cg: ') as error:
        evaluate_number(text, {}, where='parameters.h_cg')
    assert message in str(error.value)


@pytest.mark.parametrize('value', [10 ** 400, float('nan'), float('inf')])
def test_a_number_that_is_not_a_finite_float_is_refused(value):
    with pytest.raises(VehicleModelError, match=r'parameters\.m'):
        evaluate_number(value, {}, where='parameters.m')


def test_arithmetic_on_parameters_still_works():
    assert evaluate_number('2 ** 0.5 * a + sqrt(b)', {'a': 2.0, 'b': 9.0}, where='x') \
        == pytest.approx(2 * 2 ** 0.5 + 3.0)


def test_a_vehicle_file_with_a_runaway_power_is_refused_naming_the_key():
    with pytest.raises(VehicleModelError, match=r'parameters\.h_cg: .*overflows'):
        load_vehicle('three_wheeler', overrides={'parameters.h_cg': '10 ** 10 ** 10'})
