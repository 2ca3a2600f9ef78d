"""Monitor results to ROS messages."""

from __future__ import annotations

import numpy as np
from builtin_interfaces.msg import Time
from geometry_msgs.msg import AccelStamped
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rocking_monitor_msgs.msg import RockingState
from sensor_msgs.msg import Imu

from rocking_monitor.core.state_fields import STATE_FIELDS
from rocking_monitor.io.rosbag2 import qos_profile, qos_yaml

# the deck message types (``io.cdr.DECK_TYPES``' names) as rclpy classes
DECK_CLASSES = {'sensor_msgs/msg/Imu': Imu, 'geometry_msgs/msg/AccelStamped': AccelStamped}


def stamp_to_seconds(stamp: Time) -> float:
    return stamp.sec + stamp.nanosec * 1e-9


def seconds_to_stamp(t: float) -> Time:
    ns = int(round(t * 1e9))
    return Time(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)


def qos_from_profile(profile: dict) -> QoSProfile:
    """An rclpy QoS profile from a :mod:`rocking_monitor.io.rosbag2` profile dict (history,
    depth, reliability, durability; the rest left at the middleware's defaults)."""
    return QoSProfile(history=HistoryPolicy[profile['history'].upper()],
                      depth=profile['depth'],
                      reliability=ReliabilityPolicy[profile['reliability'].upper()],
                      durability=DurabilityPolicy[profile['durability'].upper()])


def _duration(d) -> dict:
    ns = d.nanoseconds
    return {'sec': ns // 1_000_000_000, 'nsec': ns % 1_000_000_000}


def offered_qos(node: Node, topic: str, own: QoSProfile | None = None) -> str | None:
    """The ``offered_qos_profiles`` of ``topic`` as rosbag2 records them: every publisher's
    profile as DDS discovery reports it (reliability, durability, deadline, lifespan,
    liveliness and lease as really offered). Discovery does not carry history and depth; for
    the node's own publisher (``own``) they are taken from its profile, for others they stay
    as reported (``unknown``, 0). None while no publisher is known."""
    infos = node.get_publishers_info_by_topic(topic)
    if own is not None:
        infos = [i for i in infos if i.node_name == node.get_name()
                 and i.node_namespace == node.get_namespace()][:1]
    profiles = []
    for info in infos:
        q = info.qos_profile
        history = (own.history if own is not None else q.history).name.lower()
        depth = own.depth if own is not None else q.depth
        profiles.append(qos_profile(
            depth, q.reliability.name.lower(), q.durability.name.lower(), history,
            _duration(q.deadline), _duration(q.lifespan), q.liveliness.name.lower(),
            _duration(q.liveliness_lease_duration)))
    return qos_yaml(profiles) if profiles else None


def state_message(row: np.ndarray, name: str, stamp: Time, frame_id: str) -> RockingState:
    """A RockingState of one object's output row (``monitor_kernel.O_*`` columns), field by
    field through the output-row contract."""
    msg = RockingState()
    msg.header.stamp = stamp
    msg.header.frame_id = frame_id
    msg.object_name = name
    for field, kind, col in STATE_FIELDS:
        setattr(msg, field, float(row[col]) if kind == 'float64' else int(row[col]))
    return msg
