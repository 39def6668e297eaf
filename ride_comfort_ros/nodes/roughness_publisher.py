"""roughness_publisher: track or road irregularities at every wheel contact of a vehicle, streamed.

Publishes ``roughness`` (``trajectory_msgs/JointTrajectory``, layout in
:mod:`ride_comfort_ros.nodes.messages`) in chunks of the simulation time, from the seeded
generator of :mod:`ride_comfort_ros.roughness.generator`. Pacing:

- ``realtime``: one chunk per ``chunk_duration_s / realtime_factor`` of wall time;
- ``consumer``: as fast as the vehicle model keeps up: never more than ``max_chunks_ahead``
  chunks ahead of the newest Imu stamp seen on ``progress`` (remap it to the dynamics' ``imu``);
- ``manual``: no timer; the owner calls :meth:`RoughnessPublisher.publish_chunk` (the one-process
  simulation does this).

The speed is the ``speed_mps`` parameter, and can be changed while running by setting it or by
publishing ``std_msgs/Float64`` (m/s) on ``speed``.
"""

import numpy as np
from rcl_interfaces.msg import SetParametersResult
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import QoSProfile, ReliabilityPolicy, qos_profile_sensor_data
from sensor_msgs.msg import Imu
from std_msgs.msg import Float64
from trajectory_msgs.msg import JointTrajectory

from ride_comfort_ros.analysis.speed import check_speed_representable
from ride_comfort_ros.nodes.messages import RoughnessChunk, roughness_chunk_to_message
from ride_comfort_ros.nodes.parameters import ParameterSpec, declare_parameters, validate_change
from ride_comfort_ros.nodes.runner import run_node
from ride_comfort_ros.roughness.generator import RoughnessGenerator
from ride_comfort_ros.roughness.spectra import load_profile
from ride_comfort_ros.roughness.validation import check_sample_rate
from ride_comfort_ros.vehicles import load_vehicle

PARAMETERS = [
    ParameterSpec('vehicle', 'icf_coach', 'Built-in vehicle name or path of a vehicle YAML',
                  read_only=True),
    ParameterSpec('profile', '', 'Roughness profile name or YAML path; empty: the vehicle default',
                  read_only=True),
    ParameterSpec('speed_mps', 27.7778, 'Vehicle speed', 'm/s', 0.0, 150.0),
    ParameterSpec('sample_rate_hz', 200.0, 'Sample rate of the contact inputs', 'Hz',
                  20.0, 20000.0, read_only=True),
    ParameterSpec('chunk_duration_s', 0.1, 'Simulation time per published chunk', 's',
                  0.005, 10.0, read_only=True),
    ParameterSpec('pacing', 'realtime', 'How chunks are paced',
                  choices=('realtime', 'consumer', 'manual'), read_only=True),
    ParameterSpec('realtime_factor', 1.0, 'Simulation seconds per wall second (realtime pacing)',
                  '', 0.01, 1000.0),
    ParameterSpec('max_chunks_ahead', 4, 'Chunks published beyond the consumer (consumer pacing)',
                  'chunks', 1, 1000),
    ParameterSpec('duration_s', 0.0, 'Simulation time after which publishing stops; 0: never',
                  's', 0.0, 1.0e7, read_only=True),
    ParameterSpec('seed', 0, 'Seed of the random profile (same seed, same track)', '',
                  0, 2**31 - 1, read_only=True),
    ParameterSpec('frame_id', 'base_link', 'Vehicle frame of the contact positions',
                  read_only=True),
]


class RoughnessPublisher(Node):
    """Streams the contact inputs of one vehicle on one profile."""

    def __init__(self, node_name: str = 'roughness_publisher', **kwargs):
        super().__init__(node_name, **kwargs)
        self.values = declare_parameters(self, PARAMETERS)
        self.vehicle = load_vehicle(self.values['vehicle'])
        profile_name = self.values['profile'] or self.vehicle.default_profile
        self.profile = load_profile(profile_name)
        # A speed at which the model is unstable or the band misses every frequency of
        # interest is refused, as by analyze and report (SpeedNotRepresentableError).
        check_speed_representable(self.vehicle, self.profile, self.values['speed_mps'],
                                  allow_zero=True)
        self.sample_rate_hz = self.values['sample_rate_hz']
        self.chunk_samples = max(2, round(self.values['chunk_duration_s'] * self.sample_rate_hz))
        self.generator = RoughnessGenerator(
            self.profile, self.vehicle.contacts, sample_rate_hz=self.sample_rate_hz,
            speed_mps=self.values['speed_mps'], seed=self.values['seed'])
        total = self.values['duration_s'] * self.sample_rate_hz
        self.total_samples = round(total) if total > 0 else None
        self.next_index = 0
        self.rejected_speeds = 0
        self.consumed_time_s = -1.0
        self.publisher = self.create_publisher(
            JointTrajectory, 'roughness',
            QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE))
        self.create_subscription(Float64, 'speed', self._on_speed, 10)
        self.add_on_set_parameters_callback(self._check_change)
        self.add_post_set_parameters_callback(self._apply_change)
        pacing = self.values['pacing']
        self.timer = None
        if pacing == 'realtime':
            self._start_realtime_timer()
        elif pacing == 'consumer':
            self.create_subscription(Imu, 'progress', self._on_progress, qos_profile_sensor_data)
            self.timer = self.create_timer(0.001, self._publish_if_consumer_keeps_up)
        self.get_logger().info(
            f'{self.vehicle.name} on {self.profile.name} at {self.values["speed_mps"]:.2f} m/s: '
            f'{len(self.vehicle.contacts)} contact channels at {self.sample_rate_hz:g} Hz, '
            f'pacing {pacing}')

    def _start_realtime_timer(self) -> None:
        if self.timer is not None:
            self.destroy_timer(self.timer)
        period = self.values['chunk_duration_s'] / self.values['realtime_factor']
        self.timer = self.create_timer(period, self.publish_chunk)

    @property
    def finished(self) -> bool:
        return self.total_samples is not None and self.next_index >= self.total_samples

    @property
    def published_time_s(self) -> float:
        return self.next_index / self.sample_rate_hz

    def publish_chunk(self) -> bool:
        """Generate and publish the next chunk; False once ``duration_s`` is reached."""
        if self.finished:
            return False
        count = self.chunk_samples
        if self.total_samples is not None:
            count = min(count, self.total_samples - self.next_index)
        count = max(count, 2)  # a chunk carries its rate in its time offsets
        speed = self.generator.speed_mps
        distance_start = self.generator.distance_m
        u, u_dot = self.generator.generate(count)
        chunk = RoughnessChunk(
            first_index=self.next_index, sample_rate_hz=self.sample_rate_hz,
            channel_names=list(self.generator.channel_names),
            distance_m=distance_start + speed * np.arange(count) / self.sample_rate_hz,
            speed_mps=np.full(count, speed), u=u, u_dot=u_dot)
        self.publisher.publish(roughness_chunk_to_message(chunk, self.values['frame_id']))
        self.next_index += count
        return True

    def _publish_if_consumer_keeps_up(self) -> None:
        ahead_s = self.published_time_s - max(self.consumed_time_s, 0.0)
        limit_s = self.values['max_chunks_ahead'] * self.chunk_samples / self.sample_rate_hz
        if ahead_s < limit_s:
            self.publish_chunk()

    def _on_progress(self, message: Imu) -> None:
        stamp = message.header.stamp
        self.consumed_time_s = max(self.consumed_time_s, stamp.sec + stamp.nanosec * 1e-9)

    def _on_speed(self, message: Float64) -> None:
        result = self.set_parameters([Parameter('speed_mps', value=float(message.data))])[0]
        if not result.successful:
            self.rejected_speeds += 1
            self.get_logger().warning(f'speed topic: {result.reason}; keeping '
                                      f'{self.generator.speed_mps:.3f} m/s')

    def _check_change(self, parameters) -> SetParametersResult:
        result = validate_change(PARAMETERS, parameters)
        for parameter in parameters:
            if result.successful and parameter.name == 'speed_mps':
                try:  # the profile's band must stay below the Nyquist frequency
                    check_sample_rate(self.profile, self.sample_rate_hz, parameter.value)
                    check_speed_representable(self.vehicle, self.profile, parameter.value,
                                              allow_zero=True)
                except ValueError as error:
                    result = SetParametersResult(successful=False, reason=str(error))
        return result

    def _apply_change(self, parameters) -> None:
        for parameter in parameters:
            if parameter.name not in self.values:
                continue
            self.values[parameter.name] = parameter.value
            if parameter.name == 'speed_mps':
                self.generator.set_speed(parameter.value)
            elif parameter.name == 'realtime_factor' and self.values['pacing'] == 'realtime':
                self._start_realtime_timer()


def main(args=None) -> int:
    return run_node(RoughnessPublisher, args)
