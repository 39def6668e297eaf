"""check_speed_representable: the one speed check of analyze, report, simulate and the
roughness publisher (issue 14, item 3)."""

import pytest

from ride_comfort_ros.analysis import analyze
from ride_comfort_ros.analysis.speed import SpeedNotRepresentableError, check_speed_representable
from ride_comfort_ros.roughness.errors import SpeedError
from ride_comfort_ros.roughness.spectra import load_profile
from ride_comfort_ros.vehicles import load_vehicle
from ride_comfort_ros.vehicles.modal import critical_speed

ROAD = load_profile('indian_road_ramji')   # band 0.011 to 2.83 cycles/m
TRACK = load_profile('indian_track_goel')  # band 1/304.8 to 1/1.524 cycles/m


@pytest.fixture(scope='module')
def car():
    return load_vehicle('four_wheeler')


@pytest.fixture(scope='module')
def coach():
    return load_vehicle('icf_coach')


def test_the_band_must_reach_below_the_top_of_the_analysis_grid(car):
    # n_min V <= 100 Hz  <=>  V <= 100 / 0.011 = 9090.9 m/s
    assert check_speed_representable(car, ROAD, 9000.0) == 9000.0
    with pytest.raises(SpeedNotRepresentableError, match='wholly above the 100 Hz top'):
        check_speed_representable(car, ROAD, 9200.0)


def test_the_band_must_reach_above_the_bottom_of_the_analysis_grid(coach):
    # n_max V >= 0.1 Hz  <=>  V >= 0.1 * 1.524 = 0.1524 m/s
    assert check_speed_representable(coach, TRACK, 0.16) == 0.16
    with pytest.raises(SpeedNotRepresentableError, match=r'wholly below the 0\.1 Hz bottom'):
        check_speed_representable(coach, TRACK, 0.14)


def test_a_rail_vehicle_above_its_hunting_speed_is_refused_and_the_speed_named(coach):
    critical = critical_speed(coach)   # 70.9 m/s, the figure `modes` prints
    assert check_speed_representable(coach, TRACK, critical - 0.5) == critical - 0.5
    with pytest.raises(SpeedNotRepresentableError, match='unstable') as raised:
        check_speed_representable(coach, TRACK, critical + 1.0)
    assert f'{critical * 3.6:.1f} km/h' in str(raised.value)


def test_a_standing_vehicle_only_where_allowed(car):
    assert check_speed_representable(car, ROAD, 0.0, allow_zero=True) == 0.0
    with pytest.raises(SpeedError):
        check_speed_representable(car, ROAD, 0.0)
    with pytest.raises(SpeedError):
        check_speed_representable(car, ROAD, float('nan'), allow_zero=True)


def test_analyze_refuses_instead_of_printing_zeros(car):
    # Before the check: every value 0.000 at 1e6 km/h (the band at 3 kHz and up).
    with pytest.raises(SpeedNotRepresentableError, match='cannot be represented'):
        analyze(car, speed_mps=1e6 / 3.6, profile=ROAD)
    # The grid given is the grid checked: 1e4 m/s puts the band at 110 Hz and up.
    result = analyze(car, speed_mps=1e4, profile=ROAD, f_hz=[100.0, 150.0, 200.0])
    assert result.default.iso2631.z.aw > 0.0
