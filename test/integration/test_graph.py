"""The whole graph in one process: every seed vehicle gives finite, plausible comfort values."""

import math

import pytest

from ride_comfort_ros.nodes.graph import SimulatedRide, SimulationSettings

pytestmark = pytest.mark.ros

# Plausible ranges, wide on purpose: they catch unit and sign slips (a factor 100, a NaN, an
# unstable model), not the model's quality. Ride values of real vehicles: a_w of 0.05 to 1.5 m/s²
# (ISO 2631-1 Annex C spans 0.315 to 2 m/s²), Sperling Wz of 1 to 4.5 (seed Tables 1 and 2);
# the seed's four-wheeler, its dampers above critical, rides at a_w z 3-4 m/s² and Wz 5 on an
# ISO 8608 class C road (README, Vehicle models), so the upper bounds are higher.
AW_RANGE = (0.005, 8.0)
SPERLING_RANGE = (0.5, 6.0)


@pytest.mark.parametrize(('vehicle', 'speed_kmh'), [
    ('icf_coach', 100.0), ('three_wheeler', 40.0), ('four_wheeler', 60.0)])
def test_each_seed_vehicle_rides_through_the_graph_with_plausible_values(vehicle, speed_kmh):
    settings = SimulationSettings(vehicle=vehicle, speed_mps=speed_kmh / 3.6, duration_s=30.0,
                                  window_s=10.0)
    with SimulatedRide(settings) as ride:
        result = ride.run()
    assert result['graph']['lost_roughness_samples'] == 0
    assert set(result['points']) == {point.name for point in ride.dynamics.vehicle.points}
    for name, point in result['points'].items():
        stream = point.stream
        assert stream['dropped'] == 0 and stream['breaks'] == 0, name
        assert stream['used'] == round(30.0 * settings.sample_rate_hz), name
        for axis in 'xyz':
            assert point.iso2631.axis(axis).aw is not None
        aw_z = point.iso2631.z.aw
        assert AW_RANGE[0] < aw_z < AW_RANGE[1], (name, aw_z)
        for direction in ('vertical', 'lateral'):
            wz = getattr(point.sperling, direction)
            assert math.isfinite(wz) and SPERLING_RANGE[0] < wz < SPERLING_RANGE[1], (name, wz)
