"""The lever arm over DDS: objects away from the IMU are excited where they stand, and every
way the transfer can degrade shows in /diagnostics (a stuck gyro, an AccelStamped without
angular terms, one without angular velocity), or the node refuses to start (no rotation
input at all). A rotated mounting is read as configured."""

import math

import numpy as np
import pytest
from diagnostic_msgs.msg import DiagnosticStatus
from geometry_msgs.msg import AccelStamped
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from visualization_msgs.msg import Marker, MarkerArray

from rocking_monitor.core import layout as lay
from rocking_monitor.io.params import ConfigError
from rocking_monitor.ros.convert import seconds_to_stamp
from rocking_monitor.ros.node import RockingMonitorNode
from tests.ros.helpers import G, Harness

RATE = 50.0
ROLL, ROLL_W = math.radians(8.0), 2.0 * math.pi / 8.0  # 8 deg, 8 s


def _param(name, value):
    kind = {float: Parameter.Type.DOUBLE, str: Parameter.Type.STRING}[type(value)]
    return Parameter(name, kind, value)


def _away(**extra):
    """The shipped objects, the generator 30 m forward and 12 m up of the IMU."""
    return [_param('generator.x', 30.0), _param('generator.z', 12.0),
            *(_param(k, v) for k, v in extra.items())]


def _rolling_deck(t0, seconds):
    """A deck rolling about x: specific force and the gyro's rate (deck axes)."""
    t = t0 + np.arange(int(seconds * RATE)) / RATE
    phi = ROLL * np.sin(ROLL_W * (t - t0))
    rate = ROLL * ROLL_W * np.cos(ROLL_W * (t - t0))
    f = np.stack([0.0 * t, G * np.sin(phi), G * np.cos(phi)], axis=1)
    w = np.stack([rate, 0.0 * t, 0.0 * t], axis=1)
    return t, f, w


def _input_status(h):
    st = h.node.diagnostics().status[0]
    return st, {kv.key: kv.value for kv in st.values}


def test_a_stuck_gyro_under_a_lever_arm_is_an_error_that_clears(ros):
    h = Harness(_away(deck_rotation='gyro'))
    try:
        t, f, w = _rolling_deck(100.0, 12.0)
        for tk, fk in zip(t, f):
            h.send(tk, fk)               # the gyro reads zero while the deck rolls
        stuck, values = _input_status(h)
        t2, f2, w2 = _rolling_deck(t[-1] + 1.0 / RATE, 12.0)
        for tk, fk, wk in zip(t2, f2, w2):
            h.send(tk, fk, wk)           # a live gyro
        live, live_values = _input_status(h)
        far = h.node.monitor.status[0]
        near = h.node.monitor.status[1]
    finally:
        h.close()
    assert stuck.level == DiagnosticStatus.ERROR
    assert 'lever arm' in stuck.message and 'generator' in stuck.message
    assert 'imu_x' in stuck.message and 'stayed constant' in stuck.message
    assert values['lever_arm_check'].startswith('the deck input')
    assert live.level == DiagnosticStatus.OK, live.message
    assert live_values['lever_arm_check'] == 'OK'
    # the generator 12 m above the IMU feels the roll's Euler force; the container at the
    # IMU does not (a_v differs by the centripetal and Euler terms too)
    assert far[lay.STATUS_A_V] != near[lay.STATUS_A_V]


def test_an_angular_acceleration_input_says_the_centripetal_term_is_left_out(ros):
    h = Harness(_away(input_type='accel', deck_rotation='angular_accel'),
                input_msg=AccelStamped)
    try:
        t, f, _ = _rolling_deck(100.0, 12.0)
        alpha = -ROLL * ROLL_W ** 2 * np.sin(ROLL_W * (t - 100.0))
        for k in range(t.size):
            msg = AccelStamped()
            msg.header.stamp = seconds_to_stamp(t[k])
            msg.accel.linear.x, msg.accel.linear.y, msg.accel.linear.z = f[k]
            msg.accel.angular.x = alpha[k]
            n = h.node.monitor.counters.accepted
            h.pub.publish(msg)
            h.spin_until(lambda n=n: h.node.monitor.counters.accepted > n, timeout=5.0)
        st, values = _input_status(h)
    finally:
        h.close()
    assert st.level == DiagnosticStatus.WARN
    assert 'centripetal term' in st.message and 'generator' in st.message
    assert values['lever_arm_check'] == 'OK'


def test_an_accel_stamped_without_angular_terms_is_an_error(ros):
    h = Harness(_away(input_type='accel', deck_rotation='angular_accel'),
                input_msg=AccelStamped)
    try:
        t, f, _ = _rolling_deck(100.0, 12.0)
        for k in range(t.size):
            msg = AccelStamped()
            msg.header.stamp = seconds_to_stamp(t[k])
            msg.accel.linear.x, msg.accel.linear.y, msg.accel.linear.z = f[k]
            n = h.node.monitor.counters.accepted
            h.pub.publish(msg)
            h.spin_until(lambda n=n: h.node.monitor.counters.accepted > n, timeout=5.0)
        st, _ = _input_status(h)
    finally:
        h.close()
    assert st.level == DiagnosticStatus.ERROR
    assert 'angular acceleration stayed constant' in st.message


def test_a_lever_arm_without_rotation_input_stops_the_node_with_the_cause(ros):
    with pytest.raises(ConfigError, match=r'generator stand away from the IMU.*deck_rotation'):
        RockingMonitorNode(parameter_overrides=_away())


def test_an_upside_down_imu_is_read_as_configured(ros):
    """Mounted upside down (180 deg roll): unconfigured, the input check names it; with
    imu_roll = pi the node reads the deck as the upright sensor would."""
    t, f, w = _rolling_deck(100.0, 3.0)
    flip = np.array([1.0, -1.0, -1.0])  # what a sensor rolled by pi reads: R^T v
    results = []
    for overrides in ([], [_param('imu_roll', math.pi)]):
        h = Harness(overrides)
        try:
            for tk, fk in zip(t, f):
                h.send(tk, fk * flip)
            results.append((h.node.input_check.problem, h.node.monitor.states.copy()))
        finally:
            h.close()
    upright = Harness()
    try:
        for tk, fk in zip(t, f):
            upright.send(tk, fk)
        reference = upright.node.monitor.states.copy()
    finally:
        upright.close()
    assert 'about -g on z' in results[0][0]
    assert results[1][0] == ''
    np.testing.assert_array_equal(results[1][1], reference)


def test_the_deck_layout_goes_out_as_markers_in_the_deck_frame(ros):
    """~/markers over DDS, as RViz or Foxglove would take it (late joiner: latched): a box
    per object at its base centre, turned by its yaw, in its risk colour; the IMU."""
    h = Harness(_away(deck_rotation='gyro', imu_x=2.0, imu_y=-1.0))
    got = []
    h.peer.create_subscription(MarkerArray, h.node.topics.markers, got.append, QoSProfile(
        depth=1, reliability=ReliabilityPolicy.RELIABLE,
        durability=DurabilityPolicy.TRANSIENT_LOCAL))
    try:
        t, f, w = _rolling_deck(100.0, 1.0)
        for tk, fk, wk in zip(t, f, w):
            h.send(tk, fk, wk)
        # the layout went out at start (latched); a tick sends it again only if a level
        # changed over the rolling deck
        assert h.spin_until(lambda: got, timeout=5.0)
        h.node._publish_diagnostics()
        h.spin_until(lambda: False, timeout=0.5)
        first, seen = got[-1], len(got)
        # nothing changed since: no new message (100 objects' markers would stall the deck
        # callback at every diagnostics tick)
        for _ in range(3):
            h.node._publish_diagnostics()
        h.spin_until(lambda: len(got) > seen, timeout=1.0)
        assert len(got) == seen
        # a surge that throws the generator: its level changes, the layout goes out again
        for k in range(int(2 * RATE)):
            h.send(t[-1] + (k + 1) / RATE, (8.0, 0.0, G), (0.0, 0.0, 0.0))
        assert max(h.node.rules.levels) > 0
        h.node._publish_diagnostics()
        assert h.spin_until(lambda: len(got) > seen, timeout=5.0)
    finally:
        h.close()
    colours = [[(m.color.r, m.color.g, m.color.b) for m in a.markers if m.type == Marker.CUBE]
               for a in (first, got[-1])]
    assert colours[0] != colours[1]
    markers = first.markers
    boxes = [m for m in markers if m.type == Marker.CUBE]
    objects = h.node.monitor.objects
    assert [m.header.frame_id for m in markers] == [h.node.frame_id] * len(markers)
    assert len(boxes) == len(objects)
    for box, o in zip(boxes, objects):
        assert (box.pose.position.x, box.pose.position.y) == o.position[:2]
        assert box.pose.position.z == pytest.approx(o.position[2] + 0.5 * o.block.height)
        assert 2.0 * math.atan2(box.pose.orientation.z, box.pose.orientation.w) == \
            pytest.approx(o.yaw)
        assert (box.scale.x, box.scale.z) == (o.block.width, o.block.height)
        assert box.scale.y == (o.depth or o.block.width)   # the container has a depth
    sphere = next(m for m in markers if m.type == Marker.SPHERE)
    assert (sphere.pose.position.x, sphere.pose.position.y) == (2.0, -1.0)
    texts = {m.text for m in markers if m.type == Marker.TEXT_VIEW_FACING}
    assert texts == {o.name for o in objects}


def test_a_recording_carries_the_layout_and_replays_it_bit_for_bit(ros, tmp_path):
    """A live run with a layout and a rotated IMU, recorded; `replay` without a parameters
    file (the configuration is in the bag) gives the same states, and `view` transfers the
    deck to each object as the run did."""
    from rocking_monitor.io.replay import STATES_TOPIC, replay
    from rocking_monitor.viz.recording import bag_to_rrd, objects_of
    from tests.ros.test_record_replay import _decoded, _key
    path = tmp_path / 'live.mcap'
    mounting = 0.3
    R_T = np.array([[math.cos(mounting), math.sin(mounting), 0.0],
                    [-math.sin(mounting), math.cos(mounting), 0.0], [0.0, 0.0, 1.0]])
    h = Harness([_param('record_path', str(path)), _param('imu_yaw', mounting),
                 *_away(deck_rotation='gyro')])
    try:
        t, f, w = _rolling_deck(100.0, 4.0)
        for tk, fk, wk in zip(t, f, w):
            h.send(tk, R_T @ fk, R_T @ wk)   # what the turned IMU reads
        h.spin_until(lambda: len(h.states) >= 2 * t.size)
        live_rows = h.node.monitor.status.copy()
    finally:
        h.close()
    objects, settings = objects_of(path)
    assert objects[0].position == (30.0, 0.0, 12.0) and settings.imu_mounting[2] == mounting
    result = replay(path, tmp_path / 'replay.mcap')
    assert [_key(m) for m in _decoded(tmp_path / 'replay.mcap', STATES_TOPIC)] == \
        [_key(m) for m in _decoded(path, STATES_TOPIC)]
    np.testing.assert_array_equal(result.rows[-1], live_rows)
    _, problems = bag_to_rrd(path, tmp_path / 'view.rrd', objects, settings)
    assert not problems


@pytest.mark.parametrize('seed', [0, 1, 2])
def test_the_layout_bytes_are_the_marker_array_of_those_levels(seed):
    """LayoutMarkers rewrites only the boxes' colours in the serialized array: the bytes
    read back as the array deck_markers builds for the same levels, field for field."""
    from builtin_interfaces.msg import Time
    from rclpy.serialization import deserialize_message, serialize_message

    from rocking_monitor.core import Block
    from rocking_monitor.core.monitor import MonitoredObject
    from rocking_monitor.ros.markers import LayoutMarkers, deck_markers
    rng = np.random.default_rng(seed)
    objects = [MonitoredObject(f'o{i}', Block(float(rng.uniform(0.5, 2.0)), 3.0),
                               yaw=float(rng.uniform(-3, 3)),
                               position=tuple(float(v) for v in rng.uniform(-50, 50, 3)))
               for i in range(int(rng.integers(1, 120)))]
    layout = LayoutMarkers(objects, (1.0, -2.0, 3.0), 'deck')
    for _ in range(4):
        levels = [int(v) for v in rng.integers(0, 6, len(objects))]
        # through the serializer both ways: CDR's padding bytes are not initialized, and
        # the colours are float32 on the wire
        want = serialize_message(deck_markers(objects, (1.0, -2.0, 3.0), levels, 'deck',
                                              Time()))
        got = layout.data(levels)
        assert len(got) == len(want)
        assert deserialize_message(got, MarkerArray) == deserialize_message(want, MarkerArray)
