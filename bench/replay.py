"""bag_replay with ``pacing:=fastest`` on its defaults: Imu messages per second into a subscriber.

The bag: ``write_imu_bag`` of 2 min of 200 Hz noise (24 000 Imu messages), sqlite3, in a
temporary folder. Both sides run as their own processes, as a user runs them; the subscriber
(reliable, KEEP_ALL so that the flood loses nothing to it, raw, EventsExecutor) lives in
this process and counts. The figure is messages / (last arrival - first arrival) of the
``bag_replay`` console script with only ``bag`` and ``pacing:=fastest`` set (burst 200).
Baseline: a child process that floods the same raw messages (``iter_raw_messages`` of the same
bag) with one reliable KEEP_ALL publisher, as fast as ``publish`` returns, timed the same way.
A flood has no flow control: it is the middleware's ceiling, not something a replay should do
(a reader with a bounded history can overflow; the notes say how many arrived).
"""

import os
from pathlib import Path
import signal
import subprocess
import sys
import tempfile
import time

import numpy as np

from bench._common import Row, at_least, isolate_ros, speed_ratio

SAMPLE_RATE_HZ = 200.0
DURATION_S = 120.0
ARRIVAL_TIMEOUT_S = 180.0  # the unfixed replay took ~3 s per burst: 120 bursts would be 6 min
RATIO_GOAL = at_least(0.3, '≥ 0.3')
REALTIME_GOAL = at_least(20.0, '≥ 20')

_FLOOD_CHILD = """
import sys, time
import rclpy
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import Imu
from ride_comfort_ros.io.bags import iter_raw_messages

messages = [raw for _stamp, _type, raw in iter_raw_messages(sys.argv[1], '/imu')]
rclpy.init(args=[])
node = rclpy.create_node('bench_flood_source')
publisher = node.create_publisher(Imu, 'imu', QoSProfile(
    history=HistoryPolicy.KEEP_ALL, depth=1000, reliability=ReliabilityPolicy.RELIABLE))
deadline = time.monotonic() + 20.0
while publisher.get_subscription_count() < 1 and time.monotonic() < deadline:
    time.sleep(0.01)
for raw in messages:
    publisher.publish(raw)
publisher.wait_for_all_acked(rclpy.duration.Duration(seconds=20.0))
node.destroy_node()
rclpy.try_shutdown()
"""


def _write_bag(folder: Path) -> Path:
    from ride_comfort_ros.io.bags import write_imu_bag

    n = round(DURATION_S * SAMPLE_RATE_HZ)
    rng = np.random.default_rng(5)
    accel = rng.standard_normal((n, 3)) * 0.3
    accel[:, 2] += 9.81
    return write_imu_bag(folder / 'ride', np.arange(n) / SAMPLE_RATE_HZ, accel)


class _Sink:
    """A reliable raw Imu subscriber that notes the first and last arrival times."""

    def __init__(self):
        import rclpy
        from rclpy.context import Context
        from rclpy.experimental import EventsExecutor
        from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
        from sensor_msgs.msg import Imu

        self.context = Context()
        rclpy.init(context=self.context, args=[])
        self.node = rclpy.create_node('bench_replay_sink', context=self.context)
        self.count, self.first, self.last = 0, None, None
        self.node.create_subscription(Imu, 'imu', self._on_imu, QoSProfile(
            history=HistoryPolicy.KEEP_ALL, reliability=ReliabilityPolicy.RELIABLE), raw=True)
        self.executor = EventsExecutor(context=self.context)
        self.executor.add_node(self.node)

    def _on_imu(self, _raw) -> None:
        now = time.perf_counter()
        self.first = now if self.first is None else self.first
        self.last = now
        self.count += 1

    def measure(self, command: list[str], environment: dict, expected: int) -> tuple[float, int]:
        """(messages/s from the first to the last arrival, messages received) of a child."""
        self.count, self.first, self.last = 0, None, None
        child = subprocess.Popen(command, env=environment, stdout=subprocess.DEVNULL,
                                 stderr=subprocess.DEVNULL, start_new_session=True)
        deadline = time.monotonic() + ARRIVAL_TIMEOUT_S
        try:
            while self.count < expected and time.monotonic() < deadline:
                self.executor.spin_once(timeout_sec=0.05)
                if child.poll() is not None and time.perf_counter() - (self.last or 0) > 2.0:
                    break  # it has exited and nothing more arrives: some were lost
        finally:
            _stop(child)
        if self.count < 2:
            return 0.0, self.count
        return (self.count - 1) / (self.last - self.first), self.count

    def close(self) -> None:
        import rclpy

        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.try_shutdown(context=self.context)


def _stop(child: subprocess.Popen) -> None:
    """SIGINT, so the child leaves the DDS graph (a SIGKILLed one stays for its lease)."""
    if child.poll() is None:
        os.killpg(child.pid, signal.SIGINT)
    try:
        child.wait(timeout=10)
    except subprocess.TimeoutExpired:
        os.killpg(child.pid, signal.SIGKILL)
        child.wait(timeout=10)


def run() -> list[Row]:
    environment = isolate_ros()
    replay_script = Path(sys.executable).with_name('bag_replay')
    expected = round(DURATION_S * SAMPLE_RATE_HZ)
    with tempfile.TemporaryDirectory(prefix='ride_comfort_bench_replay_') as folder:
        bag = _write_bag(Path(folder))
        sink = _Sink()
        try:
            flood, flood_count = sink.measure([sys.executable, '-c', _FLOOD_CHILD, str(bag)],
                                              environment, expected)
            replay, replay_count = sink.measure(
                [str(replay_script), '--ros-args', '-p', f'bag:={bag}', '-p', 'pacing:=fastest'],
                environment, expected)
        finally:
            sink.close()
    realtime = replay / SAMPLE_RATE_HZ
    return [
        Row('Imu flood of the bag, bare publisher across processes', flood, 'Imu/s',
            note=f'baseline; {flood_count} of {expected} arrived'),
        Row('bag_replay pacing:=fastest, defaults, across processes', replay, 'Imu/s', None,
            flood, speed_ratio(replay, flood), 'of flood', RATIO_GOAL,
            note=f'{replay_count} of {expected} arrived (burst 200, history of one burst)'),
        Row('  the same, as recorded seconds per wall second', realtime, 'bag s / wall s',
            REALTIME_GOAL, note=f'{DURATION_S:g} s of a 200 Hz bag'),
    ]
