"""Republish a bag's deck topic over ROS 2 at the recorded rate (a bag player for systems
without rosbag2). The recorded CDR bytes are published unchanged; header stamps stay as
recorded, so a live node downstream integrates the recorded time base."""

from __future__ import annotations

import time
from collections.abc import Callable

import rclpy
from geometry_msgs.msg import AccelStamped
from rclpy.qos import qos_profile_sensor_data
from sensor_msgs.msg import Imu

from rocking_monitor.io.bag_read import DeckRecord

_TYPES = {'sensor_msgs/msg/Imu': Imu, 'geometry_msgs/msg/AccelStamped': AccelStamped}


def play(deck: DeckRecord, topic: str, speed: float = 1.0,
         on_progress: Callable[[str, float], None] | None = None,
         wait_for_subscriber: float = 5.0, settle: float = 0.5) -> int:
    """Publish ``deck.raw`` on ``topic`` spaced as recorded (log times / ``speed``).

    Waits up to ``wait_for_subscriber`` [s] for a subscriber, then ``settle`` [s] more, since
    DDS discovery completes on the subscriber's side a little after the publisher sees it
    (messages sent before are lost, as with ``ros2 bag play``). Returns the number of
    messages sent; stops cleanly on Ctrl-C."""
    if not speed > 0.0:
        raise ValueError(f'speed must be > 0 (got {speed!r})')
    if deck.raw is None:
        raise ValueError('the deck record was read without its raw messages (keep_raw=True)')
    own = not rclpy.ok()
    if own:
        rclpy.init()
    node = rclpy.create_node('rocking_monitor_player')
    pub = node.create_publisher(_TYPES[deck.datatype], topic, qos_profile_sensor_data)
    sent = 0
    try:
        deadline = time.monotonic() + wait_for_subscriber
        while pub.get_subscription_count() == 0 and time.monotonic() < deadline:
            time.sleep(0.02)
        if pub.get_subscription_count():
            time.sleep(settle)
        t0_log = int(deck.log_time_ns[0])
        t0_wall = time.monotonic()
        for i, data in enumerate(deck.raw):
            due = t0_wall + (int(deck.log_time_ns[i]) - t0_log) * 1e-9 / speed
            pause = due - time.monotonic()
            if pause > 0:
                time.sleep(pause)
            pub.publish(data)
            sent += 1
            if on_progress is not None and i % 100 == 0:
                on_progress('publishing', i / len(deck.raw))
    except KeyboardInterrupt:
        pass
    finally:
        node.destroy_node()
        if own:
            rclpy.try_shutdown()
    return sent
