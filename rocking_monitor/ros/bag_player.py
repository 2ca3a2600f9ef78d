"""Play a bag's deck topic over ROS 2 the way ``ros2 bag play`` does, for systems without
rosbag2: reliable by default (best effort on request), at the recorded rate times ``rate``,
from a start offset, optionally looped, optionally publishing ``/clock`` with the bag's time
for ``use_sim_time`` consumers. The recorded CDR bytes are published unchanged; header stamps
stay as recorded, so a live node downstream integrates the recorded time base."""

from __future__ import annotations

import math
import time
from collections.abc import Callable

import rclpy
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock

from rocking_monitor.io.bag_read import DeckRecord
from rocking_monitor.ros.convert import DECK_CLASSES, seconds_to_stamp

_TYPES = DECK_CLASSES
QOS_CHOICES = ('reliable', 'best_effort')


def play(deck: DeckRecord, topic: str, rate: float = 1.0,
         on_progress: Callable[[str, float], None] | None = None,
         wait_for_subscriber: float = 5.0, settle: float = 0.5, qos: str = 'reliable',
         start_offset: float = 0.0, loops: int = 1, clock_hz: float = 0.0,
         depth: int = 100) -> int:
    """Publish ``deck.raw`` on ``topic`` spaced as recorded (log times / ``rate``).

    ``qos``: ``reliable`` (default, heard by every subscriber) or ``best_effort``;
    ``start_offset`` [s] skips the bag's first seconds; ``loops`` plays it that many times
    (0: until Ctrl-C); ``clock_hz`` > 0 publishes ``/clock`` at that rate [Hz] with the bag
    time (the log time of the message due next). Waits up to ``wait_for_subscriber`` [s] for a
    subscriber, then ``settle`` [s] more, since DDS discovery completes on the subscriber's
    side a little after the publisher sees it. Returns the number of messages sent; stops
    cleanly on Ctrl-C."""
    if not rate > 0.0:
        raise ValueError(f'rate must be > 0 (got {rate!r})')
    if qos not in QOS_CHOICES:
        raise ValueError(f'qos must be one of {", ".join(QOS_CHOICES)} (got {qos!r})')
    if not start_offset >= 0.0:
        raise ValueError(f'start_offset must be >= 0 s (got {start_offset!r})')
    if loops < 0:
        raise ValueError(f'loops must be >= 0 (0: until stopped; got {loops!r})')
    if not (clock_hz >= 0.0 and math.isfinite(clock_hz)):
        raise ValueError(f'the /clock rate must be >= 0 Hz (0: no /clock; got {clock_hz!r})')
    if deck.raw is None:
        raise ValueError('the deck record was read without its raw messages (keep_raw=True)')
    log_ns = [int(x) for x in deck.log_time_ns]
    first = next((i for i, t in enumerate(log_ns) if t >= log_ns[0] + start_offset * 1e9),
                 len(log_ns))
    if log_ns and first == len(log_ns):
        raise ValueError(f'start_offset {start_offset:g} s is past the bag\'s last message '
                         f'({(log_ns[-1] - log_ns[0]) * 1e-9:.1f} s after its first)')
    own = not rclpy.ok()
    if own:
        rclpy.init()
    node = rclpy.create_node('rocking_monitor_player')
    reliability = (ReliabilityPolicy.RELIABLE if qos == 'reliable'
                   else ReliabilityPolicy.BEST_EFFORT)
    pub = node.create_publisher(_TYPES[deck.datatype], topic,
                                QoSProfile(depth=depth, reliability=reliability))
    clock = node.create_publisher(Clock, '/clock', 10) if clock_hz > 0.0 else None
    sent = [0]  # counted per message, so a pass stopped halfway counts what went out
    try:
        deadline = time.monotonic() + wait_for_subscriber
        while pub.get_subscription_count() == 0 and time.monotonic() < deadline:
            time.sleep(0.02)
        if pub.get_subscription_count():
            time.sleep(settle)
        played = 0
        while first < len(log_ns) and (loops == 0 or played < loops):
            _play_once(deck, log_ns, first, pub, clock, clock_hz, rate, on_progress, sent)
            played += 1
    except KeyboardInterrupt:
        pass
    except Exception:
        # SIGTERM: rclpy's handler shuts the context down and the next publish raises;
        # that is a stop, as Ctrl-C is (any other failure leaves the context up)
        if rclpy.ok():
            raise
    finally:
        node.destroy_node()
        if own:
            rclpy.try_shutdown()
    return sent[0]


def _play_once(deck, log_ns, first, pub, clock, clock_hz, rate, on_progress, sent) -> None:
    t0_log = log_ns[first]
    t0_wall = time.monotonic()
    next_clock = t0_wall
    n = len(log_ns) - first
    for k, i in enumerate(range(first, len(log_ns))):
        due = t0_wall + (log_ns[i] - t0_log) * 1e-9 / rate
        while True:
            now = time.monotonic()
            if clock is not None and now >= next_clock:
                # the bag time now: the message due next, less the time still to wait
                bag_ns = log_ns[i] - max(0.0, due - now) * rate * 1e9
                clock.publish(Clock(clock=seconds_to_stamp(bag_ns * 1e-9)))
                next_clock = now + 1.0 / clock_hz
            pause = due - now
            if pause <= 0:
                break
            time.sleep(min(pause, next_clock - now) if clock is not None else pause)
        pub.publish(deck.raw[i])
        sent[0] += 1
        if on_progress is not None and k % 100 == 0:
            on_progress('publishing', k / n)
