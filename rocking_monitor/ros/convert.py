"""Monitor results to ROS messages."""

from __future__ import annotations

from builtin_interfaces.msg import Time
from rocking_monitor_msgs.msg import RiskAlert, RockingState

from rocking_monitor.core.kernels.monitor_kernel import STATUS_FLOATS
from rocking_monitor.core.monitor import MonitoredObject, ObjectStatus


def stamp_to_seconds(stamp: Time) -> float:
    return stamp.sec + stamp.nanosec * 1e-9


def seconds_to_stamp(t: float) -> Time:
    ns = int(round(t * 1e9))
    return Time(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)


_STATE_FIELDS = tuple(STATUS_FLOATS)


def state_message(s: ObjectStatus, stamp: Time, frame_id: str) -> RockingState:
    msg = RockingState()
    msg.header.stamp = stamp
    msg.header.frame_id = frame_id
    msg.object_name = s.name
    msg.mode = int(s.mode)
    msg.risk_level = int(s.risk)
    msg.flags = int(s.flags)
    for field in _STATE_FIELDS:
        setattr(msg, field, getattr(s, field))
    msg.impact_count = s.impacts
    msg.significant_impact_count = s.significant_impacts
    return msg


def alert_message(s: ObjectStatus, obj: MonitoredObject, previous: int, stamp: Time,
                  frame_id: str) -> RiskAlert:
    msg = RiskAlert()
    msg.header.stamp = stamp
    msg.header.frame_id = frame_id
    msg.object_name = s.name
    msg.level = int(s.risk)
    msg.previous_level = int(previous)
    msg.changed = int(previous) != int(s.risk)
    msg.reason = s.reason
    msg.energy_ratio = s.energy_ratio
    msg.theta_norm = s.theta_norm
    msg.net_slide = s.net_slide
    msg.clearance = min(obj.clearance, 1e300)
    return msg
