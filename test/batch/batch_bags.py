"""Recordings generated for the batch tests: CSVs and bags with Imu, NavSatFix and Odometry.

Everything is made in tmp_path at test time. Positions are serialized with the rosbags type
store (not with our code) and written with ``ImuBagWriter.write_serialized``.
"""

import numpy as np
from rosbags.typesys import Stores, get_typestore

from ride_comfort_ros.io import bags

TYPESTORE = get_typestore(Stores.ROS2_JAZZY)
T = TYPESTORE.types
NS = 1_000_000_000
START_NS = 1_700_000_000 * NS  # an epoch time, so absolute times are exercised


def accelerations(seconds: float, rate_hz: float, seed: int, scale: float = 0.4):
    count = round(seconds * rate_hz)
    rng = np.random.default_rng(seed)
    accel = rng.normal(0.0, scale, (count, 3))
    accel[:, 2] += 9.81
    return np.arange(count) / rate_hz, accel


def write_csv(path, seconds=70.0, rate_hz=100.0, seed=1, scale=0.4):
    t, accel = accelerations(seconds, rate_hz, seed, scale)
    rows = np.column_stack([t, accel])
    np.savetxt(path, rows, delimiter=',', header='t,ax,ay,az', comments='', fmt='%.6f')
    return path


def header(stamp_ns: int, frame: str = 'gps'):
    return T['std_msgs/msg/Header'](
        stamp=T['builtin_interfaces/msg/Time'](sec=stamp_ns // NS, nanosec=stamp_ns % NS),
        frame_id=frame)


def navsatfix_cdr(stamp_ns: int, latitude: float, longitude: float, status: int = 0) -> bytes:
    message = T['sensor_msgs/msg/NavSatFix'](
        header=header(stamp_ns), status=T['sensor_msgs/msg/NavSatStatus'](status=status,
                                                                           service=1),
        latitude=latitude, longitude=longitude, altitude=150.0,
        position_covariance=np.zeros(9), position_covariance_type=0)
    return bytes(TYPESTORE.serialize_cdr(message, 'sensor_msgs/msg/NavSatFix'))


def odometry_cdr(stamp_ns: int, x: float, y: float) -> bytes:
    point = T['geometry_msgs/msg/Point'](x=x, y=y, z=0.0)
    pose = T['geometry_msgs/msg/Pose'](
        position=point, orientation=T['geometry_msgs/msg/Quaternion'](x=0.0, y=0.0, z=0.0,
                                                                      w=1.0))
    twist = T['geometry_msgs/msg/Twist'](linear=T['geometry_msgs/msg/Vector3'](x=0.0, y=0.0,
                                                                               z=0.0),
                                         angular=T['geometry_msgs/msg/Vector3'](x=0.0, y=0.0,
                                                                                z=0.0))
    message = T['nav_msgs/msg/Odometry'](
        header=header(stamp_ns, 'odom'), child_frame_id='base_link',
        pose=T['geometry_msgs/msg/PoseWithCovariance'](pose=pose, covariance=np.zeros(36)),
        twist=T['geometry_msgs/msg/TwistWithCovariance'](twist=twist, covariance=np.zeros(36)))
    return bytes(TYPESTORE.serialize_cdr(message, 'nav_msgs/msg/Odometry'))


def write_bag(path, *, storage='mcap', seconds=70.0, rate_hz=200.0, seed=2,
              imu_topics=('/imu',), fix=None, odometry=None):
    """A bag of Imu topics; ``fix=(lat0, lon0, dlat_per_s)`` adds /fix at 1 Hz moving north,
    ``odometry=speed_mps`` adds /odom at 10 Hz moving along x."""
    topics = dict.fromkeys(imu_topics, bags.IMU_TYPE)
    if fix is not None:
        topics['/fix'] = 'sensor_msgs/msg/NavSatFix'
    if odometry is not None:
        topics['/odom'] = 'nav_msgs/msg/Odometry'
    with bags.ImuBagWriter(path, topics=topics, storage=storage) as writer:
        for number, topic in enumerate(imu_topics):
            t, accel = accelerations(seconds, rate_hz, seed + number)
            stamps = START_NS + np.round(t * NS).astype(np.int64)
            writer.write_imu_batch(topic, stamps, accel)
        if fix is not None:
            lat0, lon0, rate = fix
            for second in range(int(seconds) + 1):
                stamp = START_NS + second * NS
                writer.write_serialized('/fix', stamp,
                                        navsatfix_cdr(stamp, lat0 + rate * second, lon0))
        if odometry is not None:
            for tenth in range(int(seconds * 10) + 1):
                stamp = START_NS + tenth * NS // 10
                writer.write_serialized('/odom', stamp, odometry_cdr(stamp, odometry * tenth
                                                                     / 10, 0.0))
    return path
