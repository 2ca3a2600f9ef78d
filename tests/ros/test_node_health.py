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


def test_a_clock_jump_is_no_backlog_and_stamps_ahead_are_named(ros):
    """Found by a probe: samples stamped 1000 s ahead, then the deck's own stamps again,
    read as 'falling behind: stamp lag grew 1000 s' (a backlog). A jump of the lag starts
    its history again; stamps ahead of the node clock are said to be."""
    h = Harness([Parameter('max_stamp_lag', Parameter.Type.DOUBLE, 0.5)])
    try:
        start = time.time()
        for k in range(30):
            h.send(start + 0.01 * k, (0.0, 0.0, G))
        for k in range(5):
            h.send(start + 1000.0 + 0.01 * k, (0.0, 0.0, G))
        ahead, _ = _input_status(h)
        for k in range(30, 130):  # the deck's own stamps: refused for max_gap, then taken
            h.send(start + 0.01 * k, (0.0, 0.0, G))
        after, values = _input_status(h)
    finally:
        h.close()
    assert ahead.level == DiagnosticStatus.ERROR and 'ahead of the node clock' in ahead.message
    for st in (ahead, after):
        assert 'falling behind' not in st.message, st.message
    assert 'stepped back' in after.message and values['stamp_steps_back'] == '1'


def test_input_spaced_wider_than_max_gap_is_an_error(ros):
    """1.7 Hz input (or max_gap below the spacing) restarted the objects at every sample,
    and /diagnostics said OK."""
    h = Harness()
    try:
        _input_status(h)  # starts the count of this status's samples
        for k in range(6):
            h.send(100.0 + 0.7 * k, (0.0, 0.0, G))
        st, values = _input_status(h)
    finally:
        h.close()
    assert st.level == DiagnosticStatus.ERROR, st.message
    assert 'restarted from rest at 5 of 6 samples' in st.message and 'max_gap' in st.message
    assert values['gaps'] == '5'


def test_a_past_fault_clears_after_its_hold_and_every_problem_is_logged(ros, monkeypatch):
    """One NaN sample kept the input at WARN for good (a lifetime count); a frame mismatch
    was never logged. Now a fault holds the WARN for DROP_HOLD (shortened here), the count
    stays in the values, and each problem is logged when it appears, and its end."""
    from rocking_monitor.ros import diagnostics
    monkeypatch.setattr(diagnostics, 'DROP_HOLD', 0.5)
    h = Harness()
    logged = []

    class Log:
        def error(self, text):
            logged.append(('error', text))

        def warning(self, text):
            logged.append(('warning', text))

        def info(self, text):
            logged.append(('info', text))

    try:
        h.send(100.0, (0.0, 0.0, G))
        h.node.get_logger = Log
        h.pub.publish(_imu(100.01, 'imu_link'))
        h.spin_until(lambda: h.node.monitor.counters.accepted == 2)
        h.send(100.02, (float('nan'), 0.0, G))
        fault, _ = _input_status(h)
        time.sleep(0.7)
        h.send(100.03, (0.0, 0.0, G))
        later, values = _input_status(h)
    finally:
        h.close()
    assert fault.level == DiagnosticStatus.WARN
    assert 'samples rejected' in fault.message and "'imu_link'" in fault.message
    assert later.level == DiagnosticStatus.OK, later.message
    assert values['rejected_nonfinite'] == '1' and values['frame_mismatches'] == '1'
    texts = [text for _, text in logged]
    assert any("'imu_link'" in t for t in texts) and any('samples rejected' in t for t in texts)
    assert ('info', 'input: OK again') in logged


def test_diagnostics_go_on_under_sim_time_without_a_clock(ros):
    """With use_sim_time and no /clock (a bag paused or ended), /diagnostics stopped, and
    with it the silence watchdog: its timer ran on the ROS clock."""
    from diagnostic_msgs.msg import DiagnosticArray
    h = Harness([Parameter('use_sim_time', Parameter.Type.BOOL, True),
                 Parameter('diagnostics_period', Parameter.Type.DOUBLE, 0.2)])
    got = []
    h.peer.create_subscription(DiagnosticArray, '/diagnostics', got.append, 10)
    try:
        h.spin_until(lambda: len(got) >= 6, timeout=8.0)
    finally:
        h.close()
    assert len(got) >= 6
    assert 'no deck input' in got[-1].status[0].message


def test_an_objects_status_held_by_the_off_delay_says_so():
    """Its level is the annunciated alert, its message was the sample's: 'L2 rocking'
    during an off-delay. The message now names the held level and the present one."""
    from rocking_monitor.core import Block
    from rocking_monitor.core.codes import Risk
    from rocking_monitor.core.monitor import Monitor, MonitoredObject
    from rocking_monitor.ros.diagnostics import object_status
    mon = Monitor([MonitoredObject('generator', Block(1.0, 4.0))])
    mon.process(100.0, 0.0, 0.0, G)
    s = mon.statuses[0]
    assert s.risk == Risk.REST
    held = object_status(s, int(Risk.CRITICAL))
    assert held.level == DiagnosticStatus.ERROR
    assert held.message.startswith('CRITICAL held, clears after the off-delay (now REST')
    assert object_status(s, int(Risk.REST)).message == s.reason


def test_a_callback_held_up_is_a_backlog_a_clock_jump_is_not():
    """The lag's history starts again at a jump of the stamps against the clock, not at a
    stall of the node, whose lag grows by the wall time that passed (a reviewer: a stall
    of 1.5 s cleared the history just as the backlog appeared)."""
    from rocking_monitor.core.monitor import MonitorCounters
    from rocking_monitor.ros.diagnostics import InputHealth
    cfg = {'silence_warn': 1e9, 'silence_error': 1e9, 'max_stamp_lag': 0.0, 'max_gap': 0.5}

    def falling_behind(jump_by_clock):
        health = InputHealth('deck_link')
        for _ in range(30):
            health.processed(1e-4, 0.0)
        if jump_by_clock:
            lag = 30.0  # the sensor's clock stepped back 30 s: no wall time passed
        else:
            time.sleep(1.2)  # the node held up: the samples wait, their lag grows with it
            lag = 1.2
        for _ in range(30):
            health.processed(1e-4, lag)
        health.status(cfg, MonitorCounters(), None, '/imu', 'off', None)
        return any('falling behind' in text for _, text in health.problems)

    assert falling_behind(jump_by_clock=False)
    assert not falling_behind(jump_by_clock=True)
