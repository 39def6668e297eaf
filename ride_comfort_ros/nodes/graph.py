"""The whole node graph in one process, on simulated time, as fast as it can run.

roughness_publisher → vehicle_dynamics → one comfort_evaluator per measurement point, the same
node classes that run as separate processes. The roughness publisher is paced by hand: the next
chunk is published only when every Imu of the previous one has been evaluated, so nothing is
ever dropped and the result does not depend on the machine's speed.
"""

from contextlib import contextmanager
from dataclasses import dataclass
import os
import time

import rclpy
from rclpy.context import Context
from rclpy.experimental import EventsExecutor
from rclpy.parameter import Parameter

from ride_comfort_ros.nodes.comfort_evaluator import ComfortEvaluator
from ride_comfort_ros.nodes.recorder import BagRecorder
from ride_comfort_ros.nodes.roughness_publisher import RoughnessPublisher
from ride_comfort_ros.nodes.vehicle_dynamics import VehicleDynamics
from ride_comfort_ros.roughness.units import kmh_from_mps, mps_from_kmh

STALL_TIMEOUT_S = 20.0  # wall time without progress before the run is declared stuck


class GraphStalledError(RuntimeError):
    """Messages stopped flowing through the graph (lost, or a node failed)."""


@dataclass(frozen=True)
class SimulationSettings:
    """One simulated ride; speeds in m/s, times in s, rates in Hz."""

    vehicle: str = 'icf_coach'
    speed_mps: float = mps_from_kmh(100.0)
    duration_s: float = 120.0
    profile: str = ''
    sample_rate_hz: float = 200.0
    chunk_duration_s: float = 0.1
    seed: int = 0
    window_s: float = 20.0
    hop_s: float = 1.0
    visible: bool = False
    record_dir: str | None = None
    record_storage: str = 'mcap'

    def __post_init__(self):
        checks = [('speed_mps', self.speed_mps >= 0.0, '>= 0 m/s'),
                  ('duration_s', self.duration_s > 0.0, '> 0 s'),
                  ('sample_rate_hz', self.sample_rate_hz > 0.0, '> 0 Hz'),
                  ('window_s', self.window_s > 0.0, '> 0 s'),
                  ('hop_s', 0.0 < self.hop_s <= self.window_s, '> 0 s and <= window_s')]
        for name, valid, expected in checks:
            if not valid:  # also catches NaN, which fails every comparison
                raise ValueError(f'{name} must be {expected}, got {getattr(self, name)}')


@contextmanager
def _environment(**variables):
    """Set the given environment variables (None: leave as is) for the duration of a block."""
    saved = {name: os.environ.get(name) for name in variables}
    try:
        for name, value in variables.items():
            if value is not None:
                os.environ[name] = value
        yield
    finally:
        for name, value in saved.items():
            if value is None:
                os.environ.pop(name, None)
            else:
                os.environ[name] = value


def _parameters(**values) -> list[Parameter]:
    return [Parameter(name, value=value) for name, value in values.items()]


class SimulatedRide:
    """Builds the graph in its own rclpy context; :meth:`run` returns the comfort results."""

    def __init__(self, settings: SimulationSettings):
        self.settings = settings
        self.context = Context()
        # Unless asked to be visible, nodes in this process see each other and nothing outside
        # sees them (the variable is read when the context starts; the caller's is restored).
        with _environment(ROS_AUTOMATIC_DISCOVERY_RANGE=None if settings.visible else 'OFF'):
            rclpy.init(context=self.context, args=[])
        try:
            self._build()
        except BaseException:
            rclpy.try_shutdown(context=self.context)
            raise

    def _build(self) -> None:
        s = self.settings
        common = {'context': self.context}
        self.roughness = RoughnessPublisher(parameter_overrides=_parameters(
            vehicle=s.vehicle, profile=s.profile, speed_mps=float(s.speed_mps),
            sample_rate_hz=float(s.sample_rate_hz), chunk_duration_s=float(s.chunk_duration_s),
            pacing='manual', duration_s=float(s.duration_s), seed=int(s.seed)), **common)
        self.dynamics = VehicleDynamics(
            parameter_overrides=_parameters(vehicle=s.vehicle), **common)
        vehicle = self.dynamics.vehicle
        self.evaluators = {}
        for point in vehicle.points:
            topic = self.dynamics.imu_topic(point.name)
            remaps = ['--ros-args', '-r', f'imu:=/{topic}']
            if point.name != vehicle.default_point:
                remaps += ['-r', f'__ns:=/{point.name}']
            self.evaluators[point.name] = ComfortEvaluator(
                cli_args=remaps, parameter_overrides=_parameters(
                    window_s=float(s.window_s), hop_s=float(s.hop_s), reliable=True,
                    keep_record=True, nominal_rate_hz=float(s.sample_rate_hz)), **common)
        self.recorder = None
        if s.record_dir:
            self.recorder = BagRecorder(
                s.record_dir, storage=s.record_storage,
                imu_topics=[self._absolute(self.dynamics.imu_topic(p.name)) for p in
                            vehicle.points],
                float64_topics=[publisher.topic_name for evaluator in self.evaluators.values()
                                for publisher in evaluator.comfort_publishers.values()],
                **common)
        self.executor = EventsExecutor(context=self.context)
        for node in self._nodes():
            self.executor.add_node(node)

    @staticmethod
    def _absolute(topic: str) -> str:
        return topic if topic.startswith('/') else '/' + topic

    def _nodes(self) -> list:
        nodes = [self.roughness, self.dynamics, *self.evaluators.values()]
        return nodes + ([self.recorder] if self.recorder is not None else [])

    def _all_consumed(self) -> bool:
        published = self.roughness.next_index
        if self.dynamics.samples_done < published:
            return False
        if self.recorder is not None and (
                self.recorder.imu_received < published * len(self.evaluators)):
            return False
        return all(evaluator.received_messages >= published
                   for evaluator in self.evaluators.values())

    def _wait_until_consumed(self) -> None:
        last_progress = time.monotonic()
        seen = -1
        while not self._all_consumed():
            self.executor.spin_once(timeout_sec=0.05)
            progress = self.dynamics.samples_done + sum(
                evaluator.received_messages for evaluator in self.evaluators.values())
            if progress != seen:
                seen, last_progress = progress, time.monotonic()
            elif time.monotonic() - last_progress > STALL_TIMEOUT_S:
                raise GraphStalledError(
                    f'no message moved for {STALL_TIMEOUT_S:.0f} s at sample '
                    f'{self.roughness.next_index}')

    def run(self) -> dict:
        """Simulate the whole ride; return the whole-ride result of every point."""
        started = time.perf_counter()
        while self.roughness.publish_chunk():
            self._wait_until_consumed()
        for evaluator in self.evaluators.values():
            evaluator.flush()
        if self.recorder is not None:  # the last comfort values are still on their way
            deadline = time.monotonic() + 0.5
            while time.monotonic() < deadline:
                self.executor.spin_once(timeout_sec=0.01)
        wall_s = time.perf_counter() - started
        return self._result(wall_s)

    def _result(self, wall_s: float) -> dict:
        s = self.settings
        vehicle = self.dynamics.vehicle
        points = {name: evaluator.whole_record_result()
                  for name, evaluator in self.evaluators.items()}
        # The default point's result laid out flat (typed; JSON at the command's edge).
        result = points[vehicle.default_point].fields()
        result.update({
            'vehicle': vehicle.name, 'speed_kmh': kmh_from_mps(s.speed_mps),
            'profile': self.roughness.profile.name, 'default_point': vehicle.default_point,
            'simulated_s': self.roughness.published_time_s, 'wall_s': wall_s,
            'realtime_factor': self.roughness.published_time_s / wall_s if wall_s else None,
            'points': points,
            'graph': {'lost_roughness_samples': self.dynamics.lost_samples,
                      'rejected_roughness_chunks': self.dynamics.rejected_chunks},
        })
        if self.recorder is not None:
            result['recorded'] = {'path': str(s.record_dir),
                                  'messages': self.recorder.close()}
        return result

    def close(self) -> None:
        self.executor.shutdown()
        if self.recorder is not None:
            self.recorder.close()  # a second close is harmless; a failed run keeps its data
        for node in self._nodes():
            node.destroy_node()
        rclpy.try_shutdown(context=self.context)

    def __enter__(self):
        return self

    def __exit__(self, *exc_info):
        self.close()


def simulate_ride(settings: SimulationSettings) -> dict:
    """Run one simulated ride end to end and return its comfort result."""
    with SimulatedRide(settings) as ride:
        return ride.run()
