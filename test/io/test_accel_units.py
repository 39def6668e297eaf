"""Acceleration units at the edge: named conversion factors and the gravity that betrays g/mg."""

import numpy as np
import pytest

from ride_comfort_ros.io.accel_units import (
    STANDARD_GRAVITY_MPS2,
    AccelerationUnitError,
    mean_gravity,
    to_mps2,
    unit_mismatch,
)


def riding(gravity: float, vibration: float, n: int = 2000) -> np.ndarray:
    """Samples at rest on a tilted mount plus a 5 Hz vibration on every axis (n, 3)."""
    t = np.arange(n) / 200.0
    tilt = np.radians(10.0)
    static = gravity * np.array([np.sin(tilt), 0.0, np.cos(tilt)])
    return static + vibration * np.sin(2 * np.pi * 5.0 * t)[:, None]


def test_conversions_use_standard_gravity():
    # 1 g = 9.80665 m/s² exactly (ISO 80000-3); 1000 mg = 1 g.
    assert to_mps2([[0.0, 0.0, 1.0]], 'g')[0, 2] == STANDARD_GRAVITY_MPS2
    assert to_mps2([[0.0, 0.0, 1000.0]], 'mg')[0, 2] == pytest.approx(STANDARD_GRAVITY_MPS2,
                                                                       rel=1e-15)
    assert to_mps2([[0.0, 0.0, 9.81]], 'm/s2')[0, 2] == 9.81
    with pytest.raises(AccelerationUnitError, match='one of'):
        to_mps2([[1.0, 2.0, 3.0]], 'ft/s2')


def test_the_mean_gravity_of_a_tilted_vibrating_sensor_is_its_gravity():
    # Whole periods of the 5 Hz sine: the vibration averages out exactly (to round-off).
    assert mean_gravity(riding(9.81, 2.0)) == pytest.approx(9.81, rel=1e-9)


@pytest.mark.parametrize(('gravity', 'vibration', 'unit'), [
    (9.81, 3.0, None),       # m/s², gravity included
    (0.0, 0.5, None),        # m/s², gravity removed
    (1.0, 0.05, 'g'),        # a phone app's log
    (1000.0, 50.0, 'mg'),    # a logger in mg
])
def test_the_unit_is_recognised_from_gravity(gravity, vibration, unit):
    assert unit_mismatch(riding(gravity, vibration)) == unit


def test_non_finite_rows_do_not_hide_the_gravity():
    samples = riding(1.0, 0.05)
    samples[10] = np.nan
    assert unit_mismatch(samples) == 'g'
