"""A recorded bag replayed into the evaluator gives what evaluating the bag offline gives.

The bag is test/data/four_wheeler_40kmh, made by the package's own simulation and recorder
(`ride-comfort simulate --vehicle four_wheeler --speed 40 --duration 20 --window 10 --record`).
"""

from pathlib import Path

import numpy as np
import pytest
from rclpy.executors import SingleThreadedExecutor
from rclpy.parameter import Parameter
from replay_loop import replay_whole_bag

from ride_comfort_ros.comfort.evaluate import EvaluationOptions, evaluate_record
from ride_comfort_ros.io.bags import read_imu_bag
from ride_comfort_ros.nodes.bag_replay import BagReplay
from ride_comfort_ros.nodes.comfort_evaluator import ComfortEvaluator

pytestmark = pytest.mark.ros

EXAMPLE_BAG = Path(__file__).resolve().parents[1] / 'data' / 'four_wheeler_40kmh'


def test_replaying_the_example_bag_through_the_evaluator_matches_the_offline_result(
        ros_context, spin_until):
    replay = BagReplay(context=ros_context, parameter_overrides=[
        Parameter('bag', value=str(EXAMPLE_BAG)), Parameter('pacing', value='manual')])
    evaluator = ComfortEvaluator(context=ros_context, parameter_overrides=[
        Parameter('reliable', value=True), Parameter('keep_record', value=True),
        Parameter('window_s', value=10.0)])
    executor = SingleThreadedExecutor(context=ros_context)
    for node in (replay, evaluator):
        executor.add_node(node)
    try:
        replay_whole_bag(executor, replay, evaluator, spin_until, burst=200)
        live = evaluator.whole_record_result()
    finally:
        executor.shutdown()
        replay.destroy_node()
        evaluator.destroy_node()
    record = read_imu_bag(EXAMPLE_BAG, topic='/imu')
    offline = evaluate_record(record.accel, record.sample_rate_hz,
                              options=EvaluationOptions(remove_gravity_tilt=True))
    assert live.stream['used'] == record.n_samples == 4000
    assert live.stream['dropped'] == 0
    for axis in 'xyz':
        assert live.iso2631.axis(axis).aw == pytest.approx(
            offline.iso2631.axis(axis).aw, rel=0.01), axis
    for direction in ('vertical', 'lateral'):
        assert getattr(live.sperling, direction) == pytest.approx(
            getattr(offline.sperling, direction), rel=0.01)


def test_replay_refuses_to_start_without_a_bag(ros_context):
    with pytest.raises(ValueError, match='bag'):
        BagReplay(context=ros_context)


def test_replay_names_the_missing_topic(ros_context):
    with pytest.raises(ValueError, match='/no_such_topic'):
        BagReplay(context=ros_context, parameter_overrides=[
            Parameter('bag', value=str(EXAMPLE_BAG)), Parameter('topic', value='/no_such_topic')])


def test_the_bag_replay_process_feeds_an_evaluator_with_every_recorded_sample(
        ros_context, spin_until, ros_environment):
    import shutil
    import subprocess
    import sys

    executable = shutil.which('bag_replay', path=str(Path(sys.executable).parent))
    if executable is None:
        pytest.skip('bag_replay is not installed (pip install -e .)')
    # A queue for the whole bag: this SingleThreadedExecutor on a loaded machine can take
    # fewer than the 2000 messages/s of a 10x replay, and an overflowing queue loses them.
    evaluator = ComfortEvaluator(context=ros_context, parameter_overrides=[
        Parameter('reliable', value=True), Parameter('keep_record', value=True),
        Parameter('window_s', value=10.0), Parameter('queue_depth', value=5000)])
    executor = SingleThreadedExecutor(context=ros_context)
    executor.add_node(evaluator)
    # 20 s of recording at 10x: 2 s, after the replay has waited for its subscriber.
    replay = subprocess.Popen(
        [executable, '--ros-args', '-p', f'bag:={EXAMPLE_BAG}', '-p', 'rate_factor:=10.0'],
        env=ros_environment, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        arrived = spin_until(executor, lambda: evaluator.received_messages >= 4000, 30.0)
        output, _ = replay.communicate(timeout=15)
        live = evaluator.whole_record_result()
    finally:
        replay.kill()
        executor.shutdown()
        evaluator.destroy_node()
    assert replay.returncode == 0, output
    assert arrived, f'{evaluator.received_messages} of 4000 messages arrived\n{output}'
    record = read_imu_bag(EXAMPLE_BAG, topic='/imu')
    offline = evaluate_record(record.accel, record.sample_rate_hz,
                              options=EvaluationOptions(remove_gravity_tilt=True))
    assert live.iso2631.z.aw == pytest.approx(offline.iso2631.z.aw, rel=0.01)


def _replay_process(ros_environment, *parameters):
    import subprocess

    return subprocess.Popen(_replay_process_arguments(EXAMPLE_BAG, *parameters),
                            env=ros_environment, stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True)


def test_fastest_pacing_keeps_one_burst_of_history(ros_context):
    # Fast DDS asks for an acknowledgement at once only when the writer's history is full:
    # with 200 messages in a history of 1000, every burst waited for the 3 s heartbeat.
    replay = BagReplay(context=ros_context, parameter_overrides=[
        Parameter('bag', value=str(EXAMPLE_BAG)), Parameter('pacing', value='fastest'),
        Parameter('burst_size', value=300)])
    try:
        assert replay.publisher.qos_profile.depth == 300
    finally:
        replay.destroy_node()


def test_a_fastest_replay_across_processes_is_not_held_by_acknowledgements(
        ros_context, spin_until, ros_environment):
    """20 bursts of 200: before the fix each waited ~3 s for an acknowledgement (57-99 s in
    all); the bound of 40 s is ten times what a loaded machine needs now, not a timing.

    An acknowledgement says a message is in the subscriber's queue, not that it was taken:
    this test's evaluator spins a SingleThreadedExecutor on a loaded machine, slower than the
    replay, so its queue holds the whole bag (the limit is in the README's Bags section)."""
    evaluator = ComfortEvaluator(context=ros_context, parameter_overrides=[
        Parameter('reliable', value=True), Parameter('window_s', value=10.0),
        Parameter('queue_depth', value=5000)])
    executor = SingleThreadedExecutor(context=ros_context)
    executor.add_node(evaluator)
    replay = _replay_process(ros_environment, 'pacing:=fastest')
    try:
        arrived = spin_until(executor, lambda: evaluator.received_messages >= 4000, 40.0)
        output, _ = replay.communicate(timeout=15)
    finally:
        replay.kill()
        executor.shutdown()
        evaluator.destroy_node()
    assert arrived, f'{evaluator.received_messages} of 4000 messages arrived\n{output}'
    assert evaluator.received_messages == 4000
    assert replay.returncode == 0, output


def _truncated_copy(tmp_path) -> Path:
    import shutil

    bag = tmp_path / 'cut'
    shutil.copytree(EXAMPLE_BAG, bag)
    storage = next(bag.glob('*.mcap'))
    data = storage.read_bytes()
    storage.write_bytes(data[:int(len(data) * 0.6)])
    return bag


def _manual_replay(ros_context, bag, *, allow_incomplete_bag: bool = False) -> BagReplay:
    """A BagReplay of ``bag`` that publishes only when told to (pacing manual)."""
    return BagReplay(context=ros_context, parameter_overrides=[
        Parameter('bag', value=str(bag)), Parameter('pacing', value='manual'),
        Parameter('allow_incomplete_bag', value=allow_incomplete_bag)])


def test_a_truncated_bag_is_refused_with_the_counts_unless_allowed(ros_context, tmp_path):
    from ride_comfort_ros.nodes.bag_replay import IncompleteBagError

    bag = _truncated_copy(tmp_path)
    readable = read_imu_bag(bag, topic='/imu').n_samples
    assert 0 < readable < 4000
    with pytest.raises(IncompleteBagError, match=f'of 4000 messages.*the {readable} readable'):
        _manual_replay(ros_context, bag)
    replay = _manual_replay(ros_context, bag, allow_incomplete_bag=True)
    try:
        assert replay.readable_messages == readable
        assert replay.damage and 'could not be read' in replay.damage[0]
        while replay.publish_burst(1000):
            pass
        assert replay.published == readable
    finally:
        replay.destroy_node()


def test_a_bag_with_overwritten_bytes_is_refused_and_never_replays_garbage(ros_context,
                                                                          tmp_path):
    import shutil

    from ride_comfort_ros.io.bags import iter_raw_messages
    from ride_comfort_ros.nodes.bag_replay import IncompleteBagError

    bag = tmp_path / 'overwritten'
    shutil.copytree(EXAMPLE_BAG, bag)
    storage = next(bag.glob('*.mcap'))
    with storage.open('r+b') as stream:  # 5000 bytes of noise in the middle of the file
        stream.seek(storage.stat().st_size // 2)
        stream.write(np.random.default_rng(5).bytes(5000))
    with pytest.raises(IncompleteBagError, match='messages lie in damaged bytes'):
        _manual_replay(ros_context, bag)
    replay = _manual_replay(ros_context, bag, allow_incomplete_bag=True)
    try:
        assert any('damaged bytes' in line for line in replay.damage)
    finally:
        replay.destroy_node()
    intact = {raw for _stamp, _type, raw in iter_raw_messages(EXAMPLE_BAG, '/imu')}
    replayed = [raw for _stamp, _type, raw in iter_raw_messages(bag, '/imu')]
    assert replayed and all(raw in intact for raw in replayed)  # no damaged message among them


def test_the_replay_process_refuses_a_truncated_bag_in_one_line(ros_environment, tmp_path):
    import subprocess

    bag = _truncated_copy(tmp_path)
    process = subprocess.Popen(
        _replay_process_arguments(bag, 'pacing:=fastest'), env=ros_environment,
        stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        output, _ = process.communicate(timeout=30)
    finally:
        process.kill()
    assert process.returncode == 2, output
    assert 'allow_incomplete_bag' in output and 'Traceback' not in output


def _replay_process_arguments(bag, *parameters) -> list[str]:
    import shutil
    import sys

    executable = shutil.which('bag_replay', path=str(Path(sys.executable).parent))
    if executable is None:
        pytest.skip('bag_replay is not installed (pip install -e .)')
    arguments = [executable, '--ros-args', '-p', f'bag:={bag}']
    for parameter in parameters:
        arguments += ['-p', parameter]
    return arguments


def _sink(node, on_message=None):
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from sensor_msgs.msg import Imu

    return node.create_subscription(
        Imu, 'imu', on_message or (lambda _raw: None),
        QoSProfile(depth=5000, reliability=ReliabilityPolicy.RELIABLE), raw=True)


def test_a_subscriber_that_leaves_pauses_the_replay_and_then_stops_it_with_an_error(
        ros_context, spin_until):
    from rclpy.node import Node

    replay = BagReplay(context=ros_context, parameter_overrides=[
        Parameter('bag', value=str(EXAMPLE_BAG)), Parameter('pacing', value='realtime'),
        Parameter('wait_timeout_s', value=1.0), Parameter('shutdown_when_done', value=False)])
    listener = Node('listener', context=ros_context)
    received = [0]
    subscription = _sink(listener, lambda _raw: received.__setitem__(0, received[0] + 1))
    executor = SingleThreadedExecutor(context=ros_context)
    for node in (replay, listener):
        executor.add_node(node)
    try:
        assert spin_until(executor, lambda: received[0] >= 100, 20.0)
        listener.destroy_subscription(subscription)
        assert spin_until(executor, lambda: replay.state == 'paused', 10.0), replay.state
        published_when_lost = replay.published
        assert spin_until(executor, lambda: replay.state == 'failed', 10.0), replay.state
        # Nothing more went out to nobody, and the process would exit with status 1.
        assert replay.published == published_when_lost < 4000
        assert replay.exit_status == 1 and replay.lost_subscribers == 1
    finally:
        executor.shutdown()
        replay.destroy_node()
        listener.destroy_node()


_KILLABLE_SUBSCRIBER = """
import rclpy
from rclpy.qos import QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import Imu
rclpy.init()
node = rclpy.create_node('killable_subscriber')
node.create_subscription(Imu, 'imu', lambda raw: None,
                         QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE), raw=True)
while True:
    rclpy.spin_once(node, timeout_sec=0.1)
"""


def test_a_killed_subscriber_stops_a_fastest_replay_with_an_error(private_ros_domain, spin_until):
    """SIGKILL: the subscriber stays in the graph for its lease (20 s) and acknowledges nothing;
    the replay used to stall for the lease, then publish the rest to nobody and report success.
    """
    import subprocess
    import sys

    from rclpy.node import Node
    from sensor_msgs.msg import Imu

    context, environment = private_ros_domain
    child = subprocess.Popen([sys.executable, '-c', _KILLABLE_SUBSCRIBER], env=environment)
    probe = Node('probe', context=context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(probe)
    # The child's start-up (imports, discovery) must not count against the replay's wait.
    probe_publisher = probe.create_publisher(Imu, 'imu', 10)
    assert spin_until(executor, lambda: probe_publisher.get_subscription_count() > 0, 30.0)
    replay = BagReplay(context=context, parameter_overrides=[
        Parameter('bag', value=str(EXAMPLE_BAG)), Parameter('pacing', value='fastest'),
        Parameter('burst_size', value=50), Parameter('wait_timeout_s', value=5.0),
        Parameter('shutdown_when_done', value=False)])
    executor.add_node(replay)
    try:
        assert spin_until(executor, lambda: replay.published >= 100, 30.0)
        assert replay.state == 'running', replay.state
        child.kill()
        child.wait(timeout=10)
        assert spin_until(executor, lambda: replay.state == 'failed', 15.0), replay.state
        assert replay.exit_status == 1
        assert replay.published < 4000
    finally:
        child.kill()
        executor.shutdown()
        replay.destroy_node()
        probe.destroy_node()


def test_the_replay_waits_for_the_named_node_not_for_any_subscriber(ros_context, spin_until):
    """A monitor subscribed first used to start the replay: the evaluator, started later, got
    2049 of 4000 messages."""
    from rclpy.node import Node

    monitor = Node('monitor', context=ros_context)
    _sink(monitor)
    replay = BagReplay(context=ros_context, parameter_overrides=[
        Parameter('bag', value=str(EXAMPLE_BAG)), Parameter('pacing', value='fastest'),
        Parameter('wait_for_node', value='comfort_evaluator'),
        Parameter('wait_timeout_s', value=60.0), Parameter('shutdown_when_done', value=False)])
    executor = SingleThreadedExecutor(context=ros_context)
    for node in (monitor, replay):
        executor.add_node(node)
    evaluator = None
    try:
        assert spin_until(executor, lambda: replay.publisher.get_subscription_count() > 0, 10.0)
        spin_until(executor, lambda: replay.published > 0, 1.5)
        assert replay.published == 0 and replay.state == 'waiting'
        evaluator = ComfortEvaluator(context=ros_context, parameter_overrides=[
            Parameter('reliable', value=True), Parameter('window_s', value=10.0),
            Parameter('queue_depth', value=5000)])
        executor.add_node(evaluator)
        assert spin_until(executor, lambda: evaluator.received_messages >= 4000, 30.0), \
            f'{evaluator.received_messages} of 4000'
        assert evaluator.received_messages == 4000
    finally:
        executor.shutdown()
        for node in (monitor, replay, evaluator):
            if node is not None:
                node.destroy_node()


@pytest.mark.parametrize(('wanted', 'namespace', 'name', 'matches'), [
    ('comfort_evaluator', '/', 'comfort_evaluator', True),
    ('comfort_evaluator', '/car1', 'comfort_evaluator', True),
    ('/car1/comfort_evaluator', '/car1', 'comfort_evaluator', True),
    ('car1/comfort_evaluator', '/car1', 'comfort_evaluator', True),
    ('/car2/comfort_evaluator', '/car1', 'comfort_evaluator', False),
    ('/comfort_evaluator', '/car1', 'comfort_evaluator', False),
    ('comfort_evaluator', '/', 'monitor', False),
])
def test_wait_for_node_takes_a_name_or_a_full_name(wanted, namespace, name, matches):
    from types import SimpleNamespace

    from ride_comfort_ros.nodes.bag_replay import _names_node

    endpoint = SimpleNamespace(node_namespace=namespace, node_name=name)
    assert _names_node(endpoint, wanted) is matches


def test_a_subscriber_back_within_the_timeout_resumes_the_replay(ros_context, spin_until):
    from rclpy.node import Node

    replay = BagReplay(context=ros_context, parameter_overrides=[
        Parameter('bag', value=str(EXAMPLE_BAG)), Parameter('pacing', value='fastest'),
        Parameter('wait_timeout_s', value=30.0), Parameter('shutdown_when_done', value=False)])
    listener = Node('listener', context=ros_context)
    first = _sink(listener)
    executor = SingleThreadedExecutor(context=ros_context)
    for node in (replay, listener):
        executor.add_node(node)
    try:
        assert spin_until(executor, lambda: replay.published > 0, 20.0)
        listener.destroy_subscription(first)
        assert spin_until(executor, lambda: replay.state == 'paused', 10.0), replay.state
        paused_at = replay.published
        received = [0]
        _sink(listener, lambda _raw: received.__setitem__(0, received[0] + 1))
        assert spin_until(executor, lambda: replay.state == 'done', 30.0), replay.state
        assert replay.exit_status == 0 and replay.lost_subscribers == 1
        # The newcomer gets every message from the pause on, nothing before it.
        spin_until(executor, lambda: received[0] >= 4000 - paused_at, 20.0)
        assert received[0] == 4000 - paused_at
    finally:
        executor.shutdown()
        replay.destroy_node()
        listener.destroy_node()
