"""Time and inputs: use_sim_time, AccelStamped input, the input rate, backlog reporting and
SIGTERM, over real DDS."""

import math
import signal
import time

import numpy as np
import pytest

rclpy = pytest.importorskip('rclpy')

from diagnostic_msgs.msg import DiagnosticStatus  # noqa: E402
from geometry_msgs.msg import AccelStamped  # noqa: E402
from mcap.reader import make_reader  # noqa: E402
from rclpy.node import Node  # noqa: E402
from rclpy.parameter import Parameter  # noqa: E402
from rosgraph_msgs.msg import Clock  # noqa: E402
from sensor_msgs.msg import Imu  # noqa: E402

from rocking_monitor.core.monitor import Monitor  # noqa: E402
from rocking_monitor.ros.convert import seconds_to_stamp  # noqa: E402
from tests.ros.helpers import (  # noqa: E402
    G,
    Harness,
    deck_record,
    start_node_process,
    wait_for_subscriber,
)


def test_use_sim_time_takes_the_clock_topic_and_keeps_the_states(ros, tmp_path):
    path = tmp_path / 'sim.mcap'
    h = Harness([Parameter('use_sim_time', Parameter.Type.BOOL, True),
                 Parameter('record_path', Parameter.Type.STRING, str(path))])
    clock_pub = h.peer.create_publisher(Clock, '/clock', 10)
    try:
        h.spin_until(lambda: clock_pub.get_subscription_count() > 0)
        t, a_h, a_v = deck_record(100, t0=5000.0)
        for ti, ah, av in zip(t, a_h, a_v):
            clock_pub.publish(Clock(clock=seconds_to_stamp(ti + 0.5)))
            h.spin_until(lambda ti=ti: h.node.get_clock().now().nanoseconds >=
                         int((ti + 0.5) * 1e9) - 1000, timeout=2.0)
            h.send(ti, (ah, 0.0, G + av))
        h.spin_until(lambda: len(h.states) >= 200)
        lag = {kv.key: kv.value for kv in h.node.diagnostics().status[0].values}
    finally:
        h.close()
    mon = Monitor(h.node.monitor.objects, h.node.monitor.settings)
    mon.process_batch(t, a_h, 0 * t, G + a_v)
    np.testing.assert_array_equal(h.node.monitor.states, mon.states)
    assert float(lag['stamp_lag_s']) == pytest.approx(0.5, abs=1e-6)  # sim clock - stamp
    with open(path, 'rb') as f:
        logs = [m.log_time for _, c, m in make_reader(f).iter_messages(topics=['/imu/data'])]
    assert logs[-1] == int(round((t[-1] + 0.5) * 1e9))  # recorded on the simulated clock


def test_accel_stamped_input(ros):
    h = Harness([Parameter('input_type', Parameter.Type.STRING, 'accel'),
                 Parameter('gravity_included', Parameter.Type.BOOL, False)],
                input_msg=AccelStamped)
    pub = h.pub
    try:
        t, a_h, a_v = deck_record(200)
        for ti, ah, av in zip(t, a_h, a_v):
            msg = AccelStamped()
            msg.header.stamp = seconds_to_stamp(ti)
            msg.accel.linear.x, msg.accel.linear.z = ah, av
            n = h.node.monitor.counters.accepted
            pub.publish(msg)
            h.spin_until(lambda n=n: h.node.monitor.counters.accepted > n, timeout=5.0)
    finally:
        h.close()
    assert h.node.input_type is AccelStamped
    mon = Monitor(h.node.monitor.objects, h.node.monitor.settings)
    mon.process_batch(t, a_h, 0 * t, a_v)
    np.testing.assert_array_equal(h.node.monitor.states, mon.states)
    assert h.node.monitor.statuses[0].impacts > 0


def test_gyro_rotation_reaches_the_model(ros):
    h = Harness([Parameter('deck_rotation', Parameter.Type.STRING, 'gyro')])
    try:
        t, a_h, a_v = deck_record(200)
        w_y = 0.05 * np.sin(9.0 * (t - t[0]))  # pitch rate [rad/s]
        for ti, ah, av, wy in zip(t, a_h, a_v, w_y):
            h.send(ti, (ah, 0.0, G + av), (0.0, wy, 0.0))
        settings = h.node.monitor.settings
    finally:
        h.close()
    assert settings.deck_rotation == 'gyro' and settings.rotation_filter == 0.05
    with_rotation = Monitor(h.node.monitor.objects, settings)
    with_rotation.process_batch(t, a_h, 0 * t, G + a_v, 0 * t, w_y)
    np.testing.assert_array_equal(h.node.monitor.states, with_rotation.states)
    without = Monitor(h.node.monitor.objects)
    without.process_batch(t, a_h, 0 * t, G + a_v)
    assert not np.array_equal(without.states, with_rotation.states)


def _run(t, a_h, a_v):
    h = Harness()
    try:
        for ti, ah, av in zip(t, a_h, a_v):
            h.send(ti, (ah, 0.0, G + av))
        h.spin_until(lambda: len(h.states) >= 2 * t.size)
    finally:
        h.close()
    return {(m.object_name, round(m.header.stamp.sec + m.header.stamp.nanosec * 1e-9, 6)): m
            for m in h.states}


def _compare(slow, fast, rel):
    common = sorted(set(slow) & set(fast))
    for name in ('generator', 'container'):
        keys = [k for k in common if k[0] == name]
        for field in ('theta_norm', 'net_slide'):
            a = np.array([getattr(slow[k], field) for k in keys])
            b = np.array([getattr(fast[k], field) for k in keys])
            assert np.abs(a - b).max() <= rel * max(np.abs(b).max(), 1e-3), (name, field)
    return len(common)


def test_input_rate_changes_the_states_only_through_the_interpolation(ros):
    t50, a_h, a_v = deck_record(151, rate=50.0)
    # 500 Hz samples of the very signal the 50 Hz record stands for (its linear interpolant):
    # the model steps on its own grid either way, so the states agree to integration accuracy
    t500 = deck_record(1501, rate=500.0)[0]
    slow = _run(t50, a_h, a_v)
    fast = _run(t500, np.interp(t500, t50, a_h), np.interp(t500, t50, a_v))
    assert _compare(slow, fast, 1e-5) == 2 * 151


def test_50_and_500_hz_samples_of_the_same_motion_give_close_states(ros):
    t50, a_h50, a_v50 = deck_record(76, rate=50.0)
    t500, a_h500, a_v500 = deck_record(751, rate=500.0)
    # over 1.5 s the 50 Hz interpolation error of the 3 Hz deck motion (about 2 % at the
    # peaks) is all that separates them
    assert _compare(_run(t50, a_h50, a_v50), _run(t500, a_h500, a_v500), 0.05) == 2 * 76


def test_a_growing_backlog_is_reported(ros):
    h = Harness()
    try:
        start = time.time()
        for k in range(40):  # stamps advance 1 ms per sample, the wall clock 50 ms
            h.send(start + 0.001 * k, (0.0, 0.0, G))
            time.sleep(0.05)
        status = h.node.diagnostics().status[0]
    finally:
        h.close()
    assert status.level == DiagnosticStatus.WARN and 'falling behind' in status.message


def test_sigterm_shuts_down_cleanly_and_finishes_the_recording(ros, tmp_path):
    path = tmp_path / 'term.mcap'
    proc = start_node_process('-p', f'record_path:={path}')
    peer = Node('test_term_peer')
    try:
        pub = peer.create_publisher(Imu, '/imu/data', 10)
        wait_for_subscriber(pub)
        for k in range(50):
            msg = Imu()
            msg.header.stamp = seconds_to_stamp(100.0 + 0.01 * k)
            msg.linear_acceleration.z = G
            pub.publish(msg)
            time.sleep(0.01)
        time.sleep(0.3)
        proc.send_signal(signal.SIGTERM)
        out, _ = proc.communicate(timeout=30)
    finally:
        peer.destroy_node()
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 0 and 'Traceback' not in out
    with open(path, 'rb') as f:
        summary = make_reader(f).get_summary()  # only a finished file has one
    assert summary is not None and summary.statistics.message_count >= 50
    assert math.isfinite(summary.statistics.message_end_time)


def test_silence_before_and_after_the_first_sample_shows_in_diagnostics(ros):
    h = Harness([Parameter('silence_warn', Parameter.Type.DOUBLE, 0.2),
                 Parameter('silence_error', Parameter.Type.DOUBLE, 0.6)])
    try:
        levels = []
        for pause in (0.3, 0.5):  # before any sample: WARN, then ERROR
            time.sleep(pause)
            status = h.node.diagnostics().status[0]
            levels.append((status.level, status.message))
        assert levels[0][0] == DiagnosticStatus.WARN and 'none yet' in levels[0][1]
        assert levels[1][0] == DiagnosticStatus.ERROR and 'no deck input' in levels[1][1]
        h.send_deck(30)
        assert 'no deck input' not in h.node.diagnostics().status[0].message
        time.sleep(0.3)
        status = h.node.diagnostics().status[0]
        assert status.level == DiagnosticStatus.WARN and 'none yet' not in status.message
        values = {kv.key: kv.value for kv in status.values}
        assert float(values['seconds_since_input']) >= 0.3
    finally:
        h.close()


def test_an_imu_that_turns_to_g_units_later_is_an_error(ros):
    """Over DDS: 3 s of a right IMU (the first window passes), then g units. The check
    judges every 20 s of input again, so the input status goes ERROR naming g units (it
    stayed OK while the states were wrong)."""
    h = Harness()
    try:
        t = 100.0 + np.arange(0.0, 44.0, 0.02)  # windows 0-2, 2-22 (mixed), 22-42 s
        for k, ti in enumerate(t):
            scale = 1.0 if ti - t[0] < 3.0 else 1.0 / G
            h.send(ti, (0.3 * math.sin(ti) * scale, 0.0, G * scale))
            if k == 140:
                first = h.node.diagnostics().status[0]
        late = h.node.diagnostics().status[0]
    finally:
        h.close()
    assert first.level == DiagnosticStatus.OK, first.message
    assert late.level == DiagnosticStatus.ERROR and 'g units' in late.message, late.message


def test_input_that_arrives_but_is_all_refused_shows_in_diagnostics(ros):
    """A stuck sensor clock (every stamp the same), over DDS: the samples arrive, so there
    is no silence, but the model stands still; WARN after silence_warn, ERROR after
    silence_error, and clear again once samples are taken."""
    h = Harness([Parameter('silence_warn', Parameter.Type.DOUBLE, 0.2),
                 Parameter('silence_error', Parameter.Type.DOUBLE, 1.0)])
    try:
        t, a_h, a_v = deck_record(40)
        for ti, ah, av in zip(t[:20], a_h[:20], a_v[:20]):
            h.send(ti, (ah, 0.0, G + av))
        levels = []
        for pause in (0.35, 0.8):
            stop = time.monotonic() + pause
            while time.monotonic() < stop:  # the stuck clock: the last stamp again, at 50 Hz
                h.send(t[19], (a_h[19], 0.0, G + a_v[19]))
                time.sleep(0.02)
            status = h.node.diagnostics().status[0]
            levels.append((status.level, status.message))
        assert levels[0][0] == DiagnosticStatus.WARN, levels
        assert levels[1][0] == DiagnosticStatus.ERROR, levels
        assert all('none was taken' in m and 'does not increase' in m for _, m in levels)
        assert 'no deck input' not in levels[1][1]
        for ti, ah, av in zip(t[20:], a_h[20:], a_v[20:]):
            h.send(ti, (ah, 0.0, G + av))
        status = h.node.diagnostics().status[0]
        assert 'none was taken' not in status.message
    finally:
        h.close()


@pytest.mark.parametrize('case,overrides,transform,expected', [
    ('NED frame', [], lambda ah, av: (ah, 0.0, -(G + av)), 'about -g on z'),
    ('g units', [], lambda ah, av: (ah / G, 0.0, (G + av) / G), 'g units'),
    ('gravity flag true, no gravity', [], lambda ah, av: (ah, 0.0, av), 'gravity_included: false'),
    ('gravity flag false, gravity', [('gravity_included', Parameter.Type.BOOL, False)],
     lambda ah, av: (ah, 0.0, G + av), 'gravity_included: true'),
], ids=['ned', 'g-units', 'no-gravity', 'gravity'])
def test_a_misconfigured_imu_is_named_in_diagnostics(ros, case, overrides, transform,
                                                     expected):
    h = Harness([Parameter(n, k, v) for n, k, v in overrides])
    try:
        h.send_deck(300, transform)
        status = h.node.diagnostics().status[0]
    finally:
        h.close()
    assert status.level == DiagnosticStatus.ERROR and expected in status.message


def test_a_well_configured_imu_passes_the_input_check(ros):
    h = Harness()
    try:
        h.send_deck(300)
        values = {kv.key: kv.value for kv in h.node.diagnostics().status[0].values}
    finally:
        h.close()
    assert values['input_check'] == 'OK'
