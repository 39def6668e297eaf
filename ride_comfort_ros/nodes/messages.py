"""The one place where ROS messages become numpy arrays and back.

Roughness chunks travel as ``trajectory_msgs/JointTrajectory`` (a time series of positions and
velocities of named channels, exactly what contact inputs are):

- ``header.stamp``: simulation time of the chunk's first sample (t = 0 at the start of the ride);
  ``header.frame_id``: the vehicle frame the contact positions refer to;
- ``joint_names[0] == 'travel'``: position = distance travelled s (m), velocity = speed V (m/s);
- ``joint_names[1:]``: the contact channels of the vehicle model, in its order;
  position = irregularity u (m), velocity = its time derivative u̇ (m/s);
- ``points[k].time_from_start = k / sample_rate``.

A subscriber finds a lost chunk from the stamps alone: sample ``i`` of the ride is stamped
``round(i * 1e9 / rate)`` ns, so the next chunk must start at the index after this one's last.

Imu messages follow REP-145: ``linear_acceleration`` is the specific force (what an
accelerometer measures, gravity included unless the publisher says otherwise), orientation is
marked unknown (``orientation_covariance[0] = -1``).
"""

from dataclasses import dataclass

from builtin_interfaces.msg import Duration, Time
import numpy as np
from sensor_msgs.msg import Imu
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

from ride_comfort_ros.errors import RideComfortError

TRAVEL_CHANNEL = 'travel'
NANOSECONDS_PER_SECOND = 1_000_000_000


def seconds_to_time(seconds: float) -> Time:
    nanoseconds = round(seconds * NANOSECONDS_PER_SECOND)
    return Time(sec=nanoseconds // NANOSECONDS_PER_SECOND,
                nanosec=nanoseconds % NANOSECONDS_PER_SECOND)


def time_to_nanoseconds(stamp) -> int:
    return int(stamp.sec) * NANOSECONDS_PER_SECOND + int(stamp.nanosec)


def sample_stamp_ns(sample_index: int, sample_rate_hz: float) -> int:
    """Stamp of sample ``sample_index`` of a uniformly sampled ride, ns (exact, no drift)."""
    return round(sample_index * NANOSECONDS_PER_SECOND / sample_rate_hz)


def sample_index_of(stamp_ns: int, sample_rate_hz: float) -> int:
    return round(stamp_ns * sample_rate_hz / NANOSECONDS_PER_SECOND)


@dataclass
class RoughnessChunk:
    """Contact inputs for consecutive samples, as numpy arrays (SI units)."""

    first_index: int
    sample_rate_hz: float
    channel_names: list[str]
    distance_m: np.ndarray  # (n,)
    speed_mps: np.ndarray  # (n,)
    u: np.ndarray  # (n, n_channels), m
    u_dot: np.ndarray  # (n, n_channels), m/s

    def __len__(self) -> int:
        return len(self.distance_m)


def roughness_chunk_to_message(chunk: RoughnessChunk, frame_id: str) -> JointTrajectory:
    message = JointTrajectory()
    message.header.stamp = seconds_to_time(chunk.first_index / chunk.sample_rate_hz)
    message.header.frame_id = frame_id
    message.joint_names = [TRAVEL_CHANNEL, *chunk.channel_names]
    positions = np.column_stack([chunk.distance_m, chunk.u]).tolist()
    velocities = np.column_stack([chunk.speed_mps, chunk.u_dot]).tolist()
    points = []
    for k, (position, velocity) in enumerate(zip(positions, velocities, strict=True)):
        offset_ns = sample_stamp_ns(k, chunk.sample_rate_hz)
        points.append(JointTrajectoryPoint(
            positions=position, velocities=velocity,
            time_from_start=Duration(sec=offset_ns // NANOSECONDS_PER_SECOND,
                                     nanosec=offset_ns % NANOSECONDS_PER_SECOND)))
    message.points = points
    return message


class MessageLayoutError(RideComfortError, ValueError):
    """A message that does not have the documented layout."""


def roughness_chunk_from_message(message: JointTrajectory) -> RoughnessChunk:
    names = list(message.joint_names)
    if not names or names[0] != TRAVEL_CHANNEL:
        raise MessageLayoutError(
            f'roughness message: joint_names[0] must be {TRAVEL_CHANNEL!r}, got {names[:1]}')
    if len(message.points) < 2:
        raise MessageLayoutError(
            f'roughness message: needs at least 2 points to carry its rate, got '
            f'{len(message.points)}')
    positions = np.array([point.positions for point in message.points], dtype=float)
    velocities = np.array([point.velocities for point in message.points], dtype=float)
    if positions.shape != (len(message.points), len(names)) or positions.shape != velocities.shape:
        raise MessageLayoutError(
            f'roughness message: every point needs {len(names)} positions and velocities')
    last = message.points[-1].time_from_start
    span_s = last.sec + last.nanosec * 1e-9
    if not span_s > 0.0:
        raise MessageLayoutError('roughness message: time_from_start does not increase')
    sample_rate_hz = (len(message.points) - 1) / span_s
    return RoughnessChunk(
        first_index=sample_index_of(time_to_nanoseconds(message.header.stamp), sample_rate_hz),
        sample_rate_hz=sample_rate_hz, channel_names=names[1:],
        distance_m=positions[:, 0], speed_mps=velocities[:, 0],
        u=positions[:, 1:], u_dot=velocities[:, 1:])


def imu_message(stamp_ns: int, frame_id: str, specific_force, angular_velocity, *,
                acceleration_variance: float, angular_velocity_variance: float) -> Imu:
    """An Imu without orientation (REP-145), with diagonal covariances of the given variances."""
    message = Imu()
    message.header.stamp = Time(sec=stamp_ns // NANOSECONDS_PER_SECOND,
                                nanosec=stamp_ns % NANOSECONDS_PER_SECOND)
    message.header.frame_id = frame_id
    message.orientation_covariance[0] = -1.0
    force = message.linear_acceleration
    force.x, force.y, force.z = (float(value) for value in specific_force)
    rate = message.angular_velocity
    rate.x, rate.y, rate.z = (float(value) for value in angular_velocity)
    message.linear_acceleration_covariance[0::4] = [acceleration_variance] * 3
    message.angular_velocity_covariance[0::4] = [angular_velocity_variance] * 3
    return message
