"""roughness_publisher and vehicle_dynamics under an executor: message layout, time, speed."""

import numpy as np
import pytest
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.parameter import Parameter
from rclpy.qos import QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import Imu
from std_msgs.msg import Float64
from trajectory_msgs.msg import JointTrajectory

from ride_comfort_ros.nodes.messages import (
    TRAVEL_CHANNEL,
    RoughnessChunk,
    roughness_chunk_from_message,
    roughness_chunk_to_message,
    time_to_nanoseconds,
)
from ride_comfort_ros.nodes.roughness_publisher import RoughnessPublisher
from ride_comfort_ros.nodes.vehicle_dynamics import VehicleDynamics

pytestmark = pytest.mark.ros

RELIABLE = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)


def overrides(**values):
    return [Parameter(name, value=value) for name, value in values.items()]


@pytest.fixture
def graph(ros_context):
    """Nodes to spin together; everything is destroyed at the end."""
    executor = SingleThreadedExecutor(context=ros_context)
    nodes = []

    def add(node):
        nodes.append(node)
        executor.add_node(node)
        return node

    yield executor, add
    executor.shutdown()
    for node in nodes:
        node.destroy_node()


def test_roughness_chunks_carry_travel_and_every_contact_on_consecutive_stamps(
        ros_context, graph, spin_until):
    executor, add = graph
    publisher = add(RoughnessPublisher(context=ros_context, parameter_overrides=overrides(
        vehicle='four_wheeler', pacing='manual', speed_mps=10.0, sample_rate_hz=100.0,
        chunk_duration_s=0.2)))
    listener = add(rclpy.create_node('roughness_listener', context=ros_context))
    chunks = []
    listener.create_subscription(JointTrajectory, 'roughness', chunks.append, RELIABLE)
    assert spin_until(executor, lambda: publisher.publisher.get_subscription_count() > 0, 5.0)
    for _ in range(3):
        publisher.publish_chunk()
    assert spin_until(executor, lambda: len(chunks) == 3, 5.0)
    decoded = [roughness_chunk_from_message(message) for message in chunks]
    contacts = [contact.name for contact in publisher.vehicle.contacts]
    assert chunks[0].joint_names == [TRAVEL_CHANNEL, *contacts]
    assert [chunk.first_index for chunk in decoded] == [0, 20, 40]
    assert time_to_nanoseconds(chunks[1].header.stamp) == 200_000_000
    assert decoded[0].sample_rate_hz == pytest.approx(100.0)
    # Travel: distance grows by V / fs per sample across chunk boundaries; speed is V.
    distance = np.concatenate([chunk.distance_m for chunk in decoded])
    np.testing.assert_allclose(np.diff(distance), 10.0 / 100.0, rtol=1e-9)
    np.testing.assert_allclose(np.concatenate([c.speed_mps for c in decoded]), 10.0)
    assert np.all(np.isfinite(decoded[0].u)) and np.std(decoded[0].u) > 0.0


def test_speed_topic_changes_the_speed_and_an_impossible_speed_is_refused(
        ros_context, graph, spin_until):
    executor, add = graph
    publisher = add(RoughnessPublisher(context=ros_context, parameter_overrides=overrides(
        vehicle='four_wheeler', pacing='manual', speed_mps=10.0)))
    driver = add(rclpy.create_node('speed_driver', context=ros_context))
    speed = driver.create_publisher(Float64, 'speed', 10)
    assert spin_until(executor, lambda: speed.get_subscription_count() > 0, 5.0)
    speed.publish(Float64(data=15.0))
    assert spin_until(executor, lambda: publisher.generator.speed_mps == 15.0, 5.0)
    speed.publish(Float64(data=-3.0))
    assert spin_until(executor, lambda: publisher.rejected_speeds == 1, 5.0)
    assert publisher.generator.speed_mps == 15.0
    assert publisher.get_parameter('speed_mps').value == 15.0
    result = publisher.set_parameters([Parameter('speed_mps', value=500.0)])[0]
    assert not result.successful and 'speed_mps' in result.reason


def test_dynamics_publishes_one_imu_per_sample_at_every_point_in_simulation_time(
        ros_context, graph, spin_until):
    executor, add = graph
    rate_hz, chunk_s, chunks = 100.0, 0.1, 5
    publisher = add(RoughnessPublisher(context=ros_context, parameter_overrides=overrides(
        vehicle='four_wheeler', pacing='manual', speed_mps=15.0, sample_rate_hz=rate_hz,
        chunk_duration_s=chunk_s)))
    dynamics = add(VehicleDynamics(context=ros_context,
                                   parameter_overrides=overrides(vehicle='four_wheeler')))
    listener = add(rclpy.create_node('imu_listener', context=ros_context))
    received = {point.name: [] for point in dynamics.vehicle.points}
    for point in dynamics.vehicle.points:
        topic = 'imu' if point.name == dynamics.vehicle.default_point else f'imu/{point.name}'
        listener.create_subscription(Imu, topic, received[point.name].append, RELIABLE)
    assert spin_until(executor, lambda: publisher.publisher.get_subscription_count() > 0, 5.0)
    assert spin_until(executor, lambda: all(
        imu.get_subscription_count() > 0 for _, imu in dynamics.imu_publishers), 5.0)
    for _ in range(chunks):
        publisher.publish_chunk()
    expected = round(chunks * chunk_s * rate_hz)
    assert spin_until(executor, lambda: all(len(v) == expected for v in received.values()), 10.0)
    for name, messages in received.items():
        stamps = np.array([time_to_nanoseconds(m.header.stamp) for m in messages])
        np.testing.assert_array_equal(stamps, np.round(np.arange(expected) * 1e9 / rate_hz))
        assert {m.header.frame_id for m in messages} == {name}
        assert all(m.orientation_covariance[0] == -1.0 for m in messages)  # REP-145: unknown
        vertical = np.array([m.linear_acceleration.z for m in messages])
        # Gravity included by default: a road ride of 0.5 s moves the body by far less than g.
        assert abs(np.mean(vertical) - dynamics.vehicle.gravity) < 2.0
    assert dynamics.lost_samples == 0


def _manual_publisher_and_car_model(ros_context, add, publisher_vehicle):
    """A manually paced roughness publisher for ``publisher_vehicle`` (10 m/s, 100 Hz, 0.1-s
    chunks) and the four-wheeler's vehicle model, both added to the test's executor."""
    publisher = add(RoughnessPublisher(context=ros_context, parameter_overrides=overrides(
        vehicle=publisher_vehicle, pacing='manual', speed_mps=10.0, sample_rate_hz=100.0,
        chunk_duration_s=0.1)))
    dynamics = add(VehicleDynamics(context=ros_context,
                                   parameter_overrides=overrides(vehicle='four_wheeler')))
    return publisher, dynamics


def _hand_sender(ros_context, executor, add, spin_until):
    """A publisher on ``roughness`` for chunks made by hand, once the model has connected."""
    sender = add(rclpy.create_node('chunk_sender', context=ros_context))
    roughness = sender.create_publisher(JointTrajectory, 'roughness', RELIABLE)
    assert spin_until(executor, lambda: roughness.get_subscription_count() > 0, 5.0)
    return roughness


def test_dynamics_counts_a_lost_chunk_from_the_stamps(ros_context, graph, spin_until):
    executor, add = graph
    publisher, dynamics = _manual_publisher_and_car_model(ros_context, add, 'four_wheeler')
    roughness = _hand_sender(ros_context, executor, add, spin_until)
    messages = []
    count = publisher.chunk_samples
    for index in range(3):  # three consecutive chunks; the second one gets lost
        u, u_dot = publisher.generator.generate(count)
        messages.append(roughness_chunk_to_message(RoughnessChunk(
            first_index=index * count, sample_rate_hz=publisher.sample_rate_hz,
            channel_names=list(publisher.generator.channel_names),
            distance_m=np.zeros(count), speed_mps=np.full(count, 10.0), u=u, u_dot=u_dot),
            'base_link'))
    roughness.publish(messages[0])
    roughness.publish(messages[2])
    assert spin_until(executor, lambda: dynamics.samples_done == 20, 5.0)
    assert dynamics.lost_samples == 10



def test_consumer_pacing_stays_within_its_lead_of_the_vehicle_model(
        ros_context, graph, spin_until):
    executor, add = graph
    publisher = add(RoughnessPublisher(
        context=ros_context, cli_args=['--ros-args', '-r', 'progress:=imu'],
        parameter_overrides=overrides(vehicle='four_wheeler', pacing='consumer',
                                      speed_mps=10.0, chunk_duration_s=0.1,
                                      max_chunks_ahead=3)))
    dynamics = add(VehicleDynamics(context=ros_context,
                                   parameter_overrides=overrides(vehicle='four_wheeler')))
    lead_limit_s = 3 * 0.1
    worst_lead_s = 0.0

    def advanced() -> bool:
        nonlocal worst_lead_s
        done_s = dynamics.samples_done / publisher.sample_rate_hz
        worst_lead_s = max(worst_lead_s, publisher.published_time_s - done_s)
        return done_s >= 5.0

    assert spin_until(executor, advanced, 30.0), 'consumer pacing did not advance'
    # The publisher may be one chunk past its limit when it decides (the Imu it waits for
    # is the model's output of the chunk before).
    assert worst_lead_s <= lead_limit_s + 0.1 + 1e-9
    assert dynamics.lost_samples == 0


def test_a_chunk_received_again_is_dropped_not_integrated_twice(ros_context, graph, spin_until):
    executor, add = graph
    publisher, dynamics = _manual_publisher_and_car_model(ros_context, add, 'four_wheeler')
    assert spin_until(executor, lambda: publisher.publisher.get_subscription_count() > 0, 5.0)
    resent = []
    publisher.publisher.publish = _recording(publisher.publisher.publish, resent)
    for _ in range(2):
        publisher.publish_chunk()
    publisher.publisher.publish(resent[0])   # what a resend after a lost ack does
    publisher.publish_chunk()
    assert spin_until(executor, lambda: dynamics.repeated_chunks == 1
                      and dynamics.samples_done == 30, 5.0)
    assert dynamics.lost_samples == 0 and dynamics.expected_index == 30


def _recording(publish, sent):
    def record(message):
        sent.append(message)
        publish(message)
    return record


def test_consumer_pacing_resends_what_a_late_vehicle_model_missed(
        ros_context, graph, spin_until):
    """Chunks published before the model subscribed are lost to it: they are resent, so the
    model starts at sample 0 (issue 14, item 1: the publisher waited for ever)."""
    executor, add = graph
    publisher = add(RoughnessPublisher(
        context=ros_context, cli_args=['--ros-args', '-r', 'progress:=imu'],
        parameter_overrides=overrides(vehicle='four_wheeler', pacing='consumer',
                                      speed_mps=10.0, max_chunks_ahead=4, wait_timeout_s=0.2,
                                      resend_after_s=0.2, consumer_timeout_s=60.0)))
    # Alone: the wait times out, four chunks go to nobody, and they are resent to nobody.
    assert spin_until(executor, lambda: publisher.resent_chunks >= 4, 5.0)
    assert publisher.wait_timeouts == 1
    assert publisher.next_index == 4 * publisher.chunk_samples
    dynamics = add(VehicleDynamics(context=ros_context,
                                   parameter_overrides=overrides(vehicle='four_wheeler')))
    assert spin_until(executor, lambda: dynamics.samples_done >= 1000, 20.0)
    assert dynamics.lost_samples == 0
    assert dynamics.samples_done == dynamics.expected_index   # from sample 0, no hole
    assert publisher.consumer_timeouts == 0


def test_a_vehicle_mismatch_is_counted_per_chunk_but_logged_throttled(
        ros_context, graph, spin_until, capfd):
    # The publisher's channels are the coach's, the model is the car's: every chunk is
    # rejected. It used to log one ERROR per chunk (211 lines in 11 s).
    executor, add = graph
    publisher, dynamics = _manual_publisher_and_car_model(ros_context, add, 'icf_coach')
    roughness = _hand_sender(ros_context, executor, add, spin_until)
    count = publisher.chunk_samples
    for index in range(20):
        u, u_dot = publisher.generator.generate(count)
        roughness.publish(roughness_chunk_to_message(RoughnessChunk(
            first_index=index * count, sample_rate_hz=publisher.sample_rate_hz,
            channel_names=list(publisher.generator.channel_names),
            distance_m=np.zeros(count), speed_mps=np.full(count, 10.0), u=u, u_dot=u_dot),
            'base_link'))
    assert spin_until(executor, lambda: dynamics.rejected_chunks == 20, 10.0)
    logged = capfd.readouterr().err
    assert logged.count('roughness chunk rejected') == 1, logged
