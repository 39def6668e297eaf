"""The whole node graph in one process at 200 Hz Imu: simulated seconds per wall second.

``SimulatedRide(SimulationSettings(vehicle='icf_coach', duration_s=60))``: roughness publisher →
vehicle dynamics → 3 comfort evaluators (one per measurement point; window 20 s, hop 1 s),
EventsExecutor, 0.1 s roughness chunks, paced so that nothing is dropped. Figure: its
``realtime_factor``. Baseline: the same ride without ROS, ``simulate_outputs`` (same seed,
chunks of 20 samples) + ``evaluate_record`` of every point.
"""

import time

from bench._common import Row, at_least, isolate_ros, speed_ratio

DURATION_S = 60.0
GOAL = at_least(20.0, '≥ 20')


def _baseline(settings) -> float:
    from ride_comfort_ros.analysis.validation import simulate_outputs
    from ride_comfort_ros.comfort.evaluate import evaluate_record
    from ride_comfort_ros.roughness.spectra import load_profile
    from ride_comfort_ros.vehicles import load_vehicle

    model = load_vehicle(settings.vehicle)
    profile = load_profile(settings.profile or model.default_profile)
    started = time.perf_counter()
    outputs = simulate_outputs(model, profile, speed_mps=settings.speed_mps,
                               duration_s=settings.duration_s,
                               sample_rate_hz=settings.sample_rate_hz, seed=settings.seed)
    for index in range(outputs.shape[1]):
        evaluate_record(outputs[:, index, :3], settings.sample_rate_hz)
    return settings.duration_s / (time.perf_counter() - started)


def run() -> list[Row]:
    isolate_ros()
    from ride_comfort_ros.nodes.graph import SimulatedRide, SimulationSettings

    settings = SimulationSettings(vehicle='icf_coach', duration_s=DURATION_S)
    baseline = _baseline(settings)
    with SimulatedRide(settings) as ride:
        result = ride.run()
    figure = result['realtime_factor']
    points = len(result['points'])
    return [
        Row('graph 200 Hz baseline: simulate_outputs + evaluate_record', baseline,
            'sim s / wall s', note=f'baseline; the same ride without ROS, {points} points'),
        Row(f'graph in one process, 200 Hz Imu, {points} evaluators', figure, 'sim s / wall s',
            GOAL,
            baseline, speed_ratio(figure, baseline), 'of no-ROS',
            note=f'{DURATION_S:g} s of icf_coach at 100 km/h; wall {result["wall_s"]:.1f} s'),
    ]
