"""What the node says when its input degrades, seen in /diagnostics (the figures as values):
inputs lost on the way, samples arriving long after their stamps, an input in another frame;
and the alerts of the flapping case as an operator gets them on ~/alerts."""

import time

from diagnostic_msgs.msg import DiagnosticStatus
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rocking_monitor_msgs.msg import RiskAlert, RockingStateArray
from sensor_msgs.msg import Imu

from rocking_monitor.ros.convert import seconds_to_stamp
from tests.ros.helpers import G, Harness


def _imu(t, frame=''):
    msg = Imu()
    msg.header.stamp = seconds_to_stamp(t)
    msg.header.frame_id = frame
    msg.linear_acceleration.z = G
    return msg


def _input_status(h):
    st = h.node.diagnostics().status[0]
    return st, {kv.key: kv.value for kv in st.values}


def test_inputs_lost_on_the_way_are_counted_and_warned_and_states_keep_flowing(ros):
    h = Harness([Parameter('input_queue_depth', Parameter.Type.INTEGER, 1)])
    arrays = []
    h.peer.create_subscription(RockingStateArray, '/rocking_monitor/state_array',
                               arrays.append, 1000)
    try:
        h.send(100.0, (0.0, 0.0, G))
        st, values = _input_status(h)
        assert st.level == DiagnosticStatus.OK, st.message
        # a burst while the node is not taking samples: its queue holds one
        for k in range(1, 61):
            h.pub.publish(_imu(100.0 + 0.01 * k))
        time.sleep(0.3)
        h.spin_until(lambda: False, timeout=0.5)
        accepted = h.node.monitor.counters.accepted
        st, values = _input_status(h)
    finally:
        h.close()
    assert 2 <= accepted < 30
    assert st.level == DiagnosticStatus.WARN and 'deck inputs lost' in st.message
    # the publisher's sequence numbers say exactly how many never reached the callback
    assert int(values['dropped_sequence_gaps']) == 61 - int(values['received'])
    assert int(values['received']) == accepted
    assert len(arrays) == accepted  # every taken sample still gives its states


def test_samples_long_after_their_stamps_are_an_error_naming_the_limit(ros):
    h = Harness([Parameter('max_stamp_lag', Parameter.Type.DOUBLE, 0.5)])
    try:
        start = time.time()
        for k in range(5):  # on time
            h.send(start + 0.01 * k, (0.0, 0.0, G))
        on_time, _ = _input_status(h)
        time.sleep(1.5)  # the sensor's stamps go on from where they were: 1.5 s behind
        for k in range(5, 10):
            h.send(start + 0.01 * k, (0.0, 0.0, G))
        late, values = _input_status(h)
    finally:
        h.close()
    assert on_time.level == DiagnosticStatus.OK, on_time.message
    assert late.level == DiagnosticStatus.ERROR and 'max_stamp_lag 0.5' in late.message
    assert float(values['stamp_lag_s']) > 1.4


def test_an_input_in_another_frame_is_reported_with_both_frames(ros):
    h = Harness()
    try:
        h.pub.publish(_imu(100.0, 'deck_link'))
        h.spin_until(lambda: h.node.monitor.counters.accepted == 1)
        same, _ = _input_status(h)
        h.pub.publish(_imu(100.01, 'imu_link'))
        h.spin_until(lambda: h.node.monitor.counters.accepted == 2)
        other, values = _input_status(h)
    finally:
        h.close()
    assert same.level == DiagnosticStatus.OK, same.message
    assert other.level == DiagnosticStatus.WARN
    assert "'imu_link'" in other.message and "'deck_link'" in other.message
    assert values['frame_mismatches'] == '1'


def test_the_flapping_case_reaches_the_operator_as_a_few_alerts(ros):
    """10 s of the test deck: the objects' instantaneous level changes tens of times (the
    states say so), the alerts a handful, and the first WARNING comes at the sample that
    reached it."""
    h = Harness()
    alerts = []
    h.peer.create_subscription(RiskAlert, '/rocking_monitor/alerts', alerts.append, QoSProfile(
        depth=1000, reliability=ReliabilityPolicy.RELIABLE,
        durability=DurabilityPolicy.TRANSIENT_LOCAL))
    try:
        h.send_deck(1000)
        h.spin_until(lambda: len(h.states) >= 2000)
        h.spin_until(lambda: False, timeout=0.3)
    finally:
        h.close()
    changed = [a for a in alerts if a.changed]
    for name in ('generator', 'container'):
        raw = [s.risk_level for s in h.states if s.object_name == name]
        flips = sum(1 for a, b in zip(raw, raw[1:]) if a != b)
        mine = [a for a in changed if a.object_name == name]
        assert flips >= 40 and 1 <= len(mine) <= 3, (name, flips, len(mine))
    warn = [a for a in changed if a.level >= 3]
    assert warn, 'the case reaches WARNING'
    first = warn[0]
    raw_first = next(s for s in h.states if s.object_name == first.object_name and
                     s.risk_level >= 3)
    assert (first.header.stamp.sec, first.header.stamp.nanosec) == (
        raw_first.header.stamp.sec, raw_first.header.stamp.nanosec)
