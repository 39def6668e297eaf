"""The ROS graph computes exactly the ROS-free chain that the validation compares.

Same vehicle, profile, seed, rate and chunking: the whole-ride result of the one-process graph
(roughness_publisher → vehicle_dynamics → comfort_evaluator, through DDS) equals the result of
generator → DiscreteSimulator → evaluate_record run directly, to round-off. With
test/analysis/test_validation.py (the chain agrees with the frequency-domain method) this
makes the graph's numbers the validated ones.
"""

import pytest

from ride_comfort_ros.analysis.validation import simulate_outputs
from ride_comfort_ros.comfort.evaluate import EvaluationOptions, evaluate_record
from ride_comfort_ros.nodes.graph import SimulatedRide, SimulationSettings
from ride_comfort_ros.roughness.spectra import load_profile
from ride_comfort_ros.vehicles import load_vehicle

pytestmark = pytest.mark.ros


@pytest.mark.parametrize('vehicle', ['icf_coach', 'four_wheeler'])
def test_graph_result_equals_the_core_chain_to_round_off(vehicle):
    settings = SimulationSettings(vehicle=vehicle, speed_mps=20.0, duration_s=20.0,
                                  window_s=10.0, seed=3)
    with SimulatedRide(settings) as ride:
        graph = ride.run()
    model = load_vehicle(vehicle)
    chunk = round(settings.chunk_duration_s * settings.sample_rate_hz)
    outputs = simulate_outputs(model, load_profile(model.default_profile),
                               speed_mps=settings.speed_mps, duration_s=settings.duration_s,
                               sample_rate_hz=settings.sample_rate_hz, seed=settings.seed,
                               chunk_samples=chunk)
    options = EvaluationOptions(remove_gravity_tilt=True)  # as the evaluator node does
    for index, point in enumerate(model.points):
        core = evaluate_record(outputs[:, index, :3], settings.sample_rate_hz, options=options)
        for axis in 'xyz':
            assert graph['points'][point.name].iso2631.axis(axis).aw == pytest.approx(
                core.iso2631.axis(axis).aw, rel=1e-9), (point.name, axis)
        for direction in ('vertical', 'lateral'):
            assert getattr(graph['points'][point.name].sperling, direction) == pytest.approx(
                getattr(core.sperling, direction), rel=1e-9)
