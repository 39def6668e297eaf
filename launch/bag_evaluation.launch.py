"""Replay a recorded bag into the comfort evaluator: bag_replay -> comfort_evaluator.

    ros2 launch ride_comfort_ros bag_evaluation.launch.py bag:=/data/ride_2026_03_01 topic:=/imu

bag_replay publishes the bag's Imu topic on `imu`, where the evaluator listens; the replay
waits for the evaluator itself (not any subscriber: `wait_for_node`) to subscribe before its
first message and the evaluator subscribes reliably, so a replay loses nothing. The same
numbers without ROS: `ride-comfort evaluate BAG`.
"""

from launch import LaunchDescription

from ride_comfort_ros.launch_support import Argument, declarations, package_node

ARGUMENTS = {
    'bag': Argument('', str, 'rosbag2 directory (sqlite3 or MCAP) or its .db3 / .mcap file',
                    ('bag_replay',)),
    'topic': Argument('/imu', str, 'the Imu topic in the bag', ('bag_replay',)),
    'rate_factor': Argument('1.0', float, 'recorded seconds per wall second', ('bag_replay',)),
    'window_s': Argument('20.0', float, 'sliding window of the comfort evaluator, s',
                         ('comfort_evaluator',)),
}


def generate_launch_description() -> LaunchDescription:
    return LaunchDescription([
        *declarations(ARGUMENTS),
        package_node('bag_replay', ARGUMENTS, fixed={'wait_for_node': 'comfort_evaluator'}),
        package_node('comfort_evaluator', ARGUMENTS, fixed={'reliable': True}),
    ])
