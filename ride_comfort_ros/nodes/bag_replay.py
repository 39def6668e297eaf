"""bag_replay: a recorded bag's Imu topic published into the graph, with its recorded stamps.

Reads the bag with :mod:`ride_comfort_ros.io.bags` (rosbags; no rosbag2 install needed) and
publishes the raw recorded messages unchanged on ``imu``, in stamp order, so that a
comfort_evaluator sees exactly what it would have seen live. Pacing:

- ``realtime``: the recorded timing, scaled by ``rate_factor`` (2.0 = twice as fast);
- ``fastest``: bursts of ``burst_size`` messages, the next only when every reliable subscriber
  has acknowledged the last (a best-effort subscriber acknowledges nothing, so for it this is
  a flood: make the evaluator ``reliable`` for a fast replay). The publisher then keeps exactly
  one burst of history: Fast DDS asks its readers for an acknowledgement at once only when the
  history is full, and otherwise on its periodic heartbeat (every 3 s), which made each burst
  of 200 in a history of 1000 wait about 3 s (57-99 s for a 20 s bag; 0.3 s now). A history of
  one burst also means that nothing unacknowledged is ever overwritten;
- ``manual``: no timer; the owner calls :meth:`BagReplay.publish_burst` (tests do).

The timed pacings first wait (up to ``wait_timeout_s``) for ``wait_for_subscribers``
subscribers, so that discovery does not cost the first seconds of the recording.

When the bag is exhausted the node logs a summary and, with ``shutdown_when_done``, stops.
"""

import time

from rclpy.duration import Duration
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import Imu

from ride_comfort_ros.io.bags import iter_raw_messages
from ride_comfort_ros.nodes.messages import NANOSECONDS_PER_SECOND
from ride_comfort_ros.nodes.parameters import (
    ParameterSpec,
    ParameterValueError,
    declare_parameters,
)
from ride_comfort_ros.nodes.runner import run_node

PARAMETERS = [
    ParameterSpec('bag', '', 'rosbag2 directory (sqlite3 or MCAP) or its storage file',
                  read_only=True),
    ParameterSpec('topic', '/imu', 'Imu topic in the bag', read_only=True),
    ParameterSpec('pacing', 'realtime', 'How messages are paced',
                  choices=('realtime', 'fastest', 'manual'), read_only=True),
    ParameterSpec('rate_factor', 1.0, 'Recorded seconds per wall second (realtime pacing)', '',
                  0.01, 10000.0, read_only=True),
    ParameterSpec('burst_size', 200, 'Messages per burst (fastest pacing)', 'messages',
                  1, 100000, read_only=True),
    ParameterSpec('queue_depth', 1000,
                  'History depth of the publisher (realtime and manual pacing; fastest keeps '
                  'one burst)', 'messages', 1, 100000, read_only=True),
    ParameterSpec('shutdown_when_done', True, 'Stop the process when the bag is exhausted',
                  read_only=True),
    ParameterSpec('wait_for_subscribers', 1,
                  'Subscribers to wait for before the first message (0: start at once)',
                  'subscribers', 0, 1000, read_only=True),
    ParameterSpec('wait_timeout_s', 10.0,
                  'Longest wait for them; then the replay starts anyway, with a warning', 's',
                  0.0, 3600.0, read_only=True),
]


class BagReplay(Node):
    """Publishes one Imu topic of a bag on ``imu``."""

    def __init__(self, node_name: str = 'bag_replay', **kwargs):
        super().__init__(node_name, **kwargs)
        self.values = declare_parameters(self, PARAMETERS)
        if not self.values['bag']:
            raise ParameterValueError("parameter 'bag' is required: -p bag:=/path/to/bag_dir",
                                      'bag')
        self.messages = iter_raw_messages(self.values['bag'], self.values['topic'])
        self.published = 0
        self.done = False
        self._pending = None  # the next (stamp_ns, raw) when it is not yet due
        self._first_stamp_ns = None
        self._wall_start = None
        self._created = time.monotonic()
        self._waiting = self.values['wait_for_subscribers'] > 0
        pacing = self.values['pacing']
        depth = self.values['burst_size' if pacing == 'fastest' else 'queue_depth']
        self.publisher = self.create_publisher(
            Imu, 'imu', QoSProfile(depth=depth, reliability=ReliabilityPolicy.RELIABLE))
        if pacing == 'realtime':
            self.timer = self.create_timer(0.005, self._publish_due)
        elif pacing == 'fastest':
            self.timer = self.create_timer(0.001, self._publish_when_acknowledged)
        self.get_logger().info(
            f"replaying {self.values['topic']} of {self.values['bag']} on "
            f'{self.publisher.topic_name}, pacing {pacing}')

    def _next(self):
        if self._pending is not None:
            pending, self._pending = self._pending, None
            return pending
        try:
            stamp_ns, _msgtype, raw = next(self.messages)
        except StopIteration:
            self._finish()
            return None
        return stamp_ns, raw

    def publish_burst(self, count: int | None = None) -> int:
        """Publish the next ``count`` messages (default ``burst_size``); return how many."""
        count = self.values['burst_size'] if count is None else count
        sent = 0
        while sent < count and not self.done:
            item = self._next()
            if item is None:
                break
            self.publisher.publish(item[1])
            sent += 1
        self.published += sent
        return sent

    def _subscribers_ready(self) -> bool:
        """False while waiting for ``wait_for_subscribers`` (discovery takes up to seconds,
        and what is published before a subscriber matches is lost to it)."""
        if not self._waiting:
            return True
        if self.publisher.get_subscription_count() >= self.values['wait_for_subscribers']:
            self._waiting = False
        elif time.monotonic() - self._created > self.values['wait_timeout_s']:
            self._waiting = False
            self.get_logger().warning(
                f"no {self.values['wait_for_subscribers']} subscriber(s) after "
                f"{self.values['wait_timeout_s']:g} s: replaying anyway")
        return not self._waiting

    def _publish_when_acknowledged(self) -> None:
        if self._subscribers_ready() and self.publisher.wait_for_all_acked(Duration(seconds=0)):
            self.publish_burst()

    def _publish_due(self) -> None:
        if not self._subscribers_ready():
            return
        now = time.monotonic()
        while not self.done:
            item = self._next()
            if item is None:
                return
            stamp_ns, raw = item
            if self._first_stamp_ns is None:
                self._first_stamp_ns, self._wall_start = stamp_ns, now
            due_s = (stamp_ns - self._first_stamp_ns) / NANOSECONDS_PER_SECOND
            if due_s / self.values['rate_factor'] > now - self._wall_start:
                self._pending = item
                return
            self.publisher.publish(raw)
            self.published += 1

    def _finish(self) -> None:
        self.done = True
        self.get_logger().info(f'bag exhausted: {self.published} messages published')
        if self.values['shutdown_when_done'] and self.values['pacing'] != 'manual':
            self.context.try_shutdown()


def main(args=None) -> int:
    return run_node(BagReplay, args)
