"""``~/markers``: the deck layout as a ``visualization_msgs/MarkerArray`` for RViz and
Foxglove, in the node's ``frame_id``: a box per object at its base centre (width by depth, a
planar object's width square, and its height, turned by its yaw) in the colour of its
annunciated risk level, its name above it, and the IMU as a sphere.

The layout is fixed by the configuration, only the colours move: :class:`LayoutMarkers`
serializes the array once and rewrites the boxes' colour floats in the CDR bytes on a change
of level (building and converting the 201 Python messages of 100 objects takes about 20 ms,
which the deck callback would wait for; the bytes go out in 10 us). The stamp is zero, which
RViz and Foxglove read as "the latest transform" (``frame_locked``), as for any static
layout.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from builtin_interfaces.msg import Time
from rclpy.serialization import serialize_message
from visualization_msgs.msg import Marker, MarkerArray

from rocking_monitor.core.monitor import MonitoredObject

NAMESPACE = 'rocking_monitor'
# the Rerun views' colours of each risk level (viz.rerun_log.RISK_COLOURS), as RGB in [0, 1]
LEVEL_RGB = {0: (0.59, 0.59, 0.59), 1: (0.24, 0.55, 0.86), 2: (0.24, 0.71, 0.47),
             3: (0.94, 0.71, 0.16), 4: (0.9, 0.35, 0.12), 5: (0.78, 0.08, 0.08)}


def _marker(frame_id: str, stamp, kind: int, ident: int, xyz: Sequence[float]) -> Marker:
    m = Marker()
    m.header.frame_id = frame_id
    m.header.stamp = stamp
    m.ns = NAMESPACE
    m.id = ident
    m.type = kind
    m.action = Marker.ADD
    m.pose.position.x, m.pose.position.y, m.pose.position.z = (float(v) for v in xyz)
    m.pose.orientation.w = 1.0
    m.color.a = 1.0
    m.frame_locked = True
    return m


def deck_markers(objects: Sequence[MonitoredObject], imu: Sequence[float],
                 levels: Sequence[int], frame_id: str, stamp) -> MarkerArray:
    """The layout now: ``levels`` the annunciated risk level of each object."""
    out = MarkerArray()
    for i, (o, level) in enumerate(zip(objects, levels)):
        x, y, z = o.position
        box = _marker(frame_id, stamp, Marker.CUBE, 2 * i, (x, y, z + 0.5 * o.block.height))
        box.pose.orientation.z = math.sin(0.5 * o.yaw)
        box.pose.orientation.w = math.cos(0.5 * o.yaw)
        box.scale.x = float(o.block.width)
        box.scale.y = float(o.depth or o.block.width)  # a planar object drawn square
        box.scale.z = float(o.block.height)
        box.color.r, box.color.g, box.color.b = LEVEL_RGB.get(int(level), LEVEL_RGB[0])
        label = _marker(frame_id, stamp, Marker.TEXT_VIEW_FACING, 2 * i + 1,
                        (x, y, z + o.block.height + 0.5))
        label.text = o.name
        label.scale.z = 0.5
        label.color.r = label.color.g = label.color.b = 1.0
        out.markers += [box, label]
    sensor = _marker(frame_id, stamp, Marker.SPHERE, 2 * len(objects), imu)
    sensor.scale.x = sensor.scale.y = sensor.scale.z = 0.4
    sensor.text = 'IMU'
    sensor.color.r = sensor.color.g = sensor.color.b = 1.0
    out.markers.append(sensor)
    return out


class LayoutMarkers:
    """The deck layout as serialized ``MarkerArray`` bytes whose boxes take the colour of
    each object's level (:func:`deck_markers` with a zero stamp, bit for bit)."""

    def __init__(self, objects: Sequence[MonitoredObject], imu: Sequence[float],
                 frame_id: str) -> None:
        n = len(objects)
        arr = deck_markers(objects, imu, [0] * n, frame_id, Time())
        boxes = arr.markers[0:2 * n:2]
        # each box's red channel set to a value no other float32 field holds, to find where
        # the serializer put it (CDR aligns a float32 to 4 bytes of the payload)
        for i, box in enumerate(boxes):
            box.color.r = -1.0e6 - i
        data = serialize_message(arr)
        words = np.frombuffer(data[:len(data) // 4 * 4], dtype='<f4')
        self._red = np.empty(n, dtype=np.int64)
        for i in range(n):
            at = np.flatnonzero(words == np.float32(-1.0e6 - i))
            if at.size != 1:
                raise RuntimeError(f'marker {i}: its colour is not found once in the bytes')
            self._red[i] = at[0]
        self._buffer = bytearray(data)
        self._words = np.frombuffer(self._buffer, dtype='<f4', count=words.size)
        self._rgb = np.array([LEVEL_RGB.get(k, LEVEL_RGB[0]) for k in range(6)],
                             dtype=np.float32)

    def data(self, levels: Sequence[int]) -> bytes:
        """The serialized array with each box in the colour of its object's level."""
        rgb = self._rgb[np.clip(np.asarray(levels, dtype=np.int64), 0, len(self._rgb) - 1)]
        for channel in range(3):
            self._words[self._red + channel] = rgb[:, channel]
        return bytes(self._buffer)
