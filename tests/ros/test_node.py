"""The node over real DDS, launch-free: in-process and across two processes."""

import math
import os
import subprocess
import sys
import time

import numpy as np
import pytest

rclpy = pytest.importorskip('rclpy')

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus  # noqa: E402
from rclpy.executors import SingleThreadedExecutor  # noqa: E402
from rclpy.node import Node  # noqa: E402
from rclpy.parameter import Parameter  # noqa: E402
from rclpy.qos import QoSProfile, ReliabilityPolicy  # noqa: E402
from rocking_monitor_msgs.msg import RockingState  # noqa: E402
from sensor_msgs.msg import Imu  # noqa: E402

from rocking_monitor.core import Block, Sampled, StreamingModel, simulate  # noqa: E402
from rocking_monitor.core import codes as c  # noqa: E402
from rocking_monitor.core import layout as lay  # noqa: E402
from rocking_monitor.core.monitor import Monitor  # noqa: E402
from rocking_monitor.core.state_fields import STATE_FIELDS  # noqa: E402
from rocking_monitor.ros.convert import seconds_to_stamp  # noqa: E402
from tests.ros.helpers import PARAMS, G, Harness, deck_record, start_node_process  # noqa: E402


def test_published_states_match_the_model_sample_for_sample(ros):
    h = Harness()
    try:
        t, a_h, a_v = h.send_deck(400)
        assert h.spin_until(lambda: len(h.states) >= 2 * len(t))
    finally:
        h.close()
    objects = h.node.monitor.objects
    planar = [o for o in objects if o.depth == 0.0]
    assert planar and len(planar) < len(objects)   # the shipped file has an object with depth
    yaws = [o.yaw for o in planar]
    model = StreamingModel([o.block for o in planar], [o.options for o in planar])
    by_name = {o.name: [m for m in h.states if m.object_name == o.name] for o in objects}
    origin = h.node.monitor.clock_origin  # the model runs on the time since the first sample's
    assert origin == math.floor(t[0])     # whole second
    for k, (ti, ah, av) in enumerate(zip(t, a_h, a_v)):
        model.update(ti - origin, ah * np.cos(yaws), np.full(len(planar), av))
        for i, o in enumerate(planar):
            msg = by_name[o.name][k]
            assert msg.header.stamp == seconds_to_stamp(ti)
            assert msg.theta == model.states[i, lay.S_THETA]
            assert msg.net_slide == model.states[i, lay.S_U] - model.states[i, lay.S_U0]
            assert msg.mode_across == RockingState.MODE_NOT_MODELLED
            assert math.isnan(msg.theta_across)
    # an object with depth: every field as the core monitor gives it for the same samples
    ref = Monitor(objects).process_batch(t, a_h, 0.0 * a_h, G + a_v)[1]
    for i, o in enumerate(objects):
        for k, msg in enumerate(by_name[o.name]):
            for name, kind, col in STATE_FIELDS:
                want = ref[k, i, col] if kind == 'float64' else int(ref[k, i, col])
                assert getattr(msg, name) == want or (math.isnan(want) and math.isnan(
                    getattr(msg, name))), (o.name, k, name)
    deep = by_name[next(o.name for o in objects if o.depth > 0.0)]
    assert max(abs(m.net_slide_across) for m in deep) > 0.01   # deck along x, object at yaw
    # ... and against the batch model of the same samples.
    gen = objects[0]
    batch = simulate(gen.block, Sampled(t - origin, a_h, a_v), t[-1] - origin, gen.options,
                     t0=t[0] - origin)
    assert by_name[gen.name][-1].theta == batch.final.theta
    assert by_name[gen.name][-1].impact_count == batch.final.impacts > 5
    assert max(m.net_slide for m in by_name['container']) > 0.05


def test_bad_samples_are_rejected_counted_and_do_not_corrupt_state(ros):
    h = Harness([Parameter('max_gap', Parameter.Type.DOUBLE, 0.2)])
    try:
        t, a_h, a_v = deck_record(50)
        for ti, ah, av in zip(t[:30], a_h[:30], a_v[:30]):
            h.send(ti, (ah, 0.0, G + av))
        before = h.node.monitor.states.copy()
        h.send(t[30], (math.nan, 0.0, G))           # NaN
        h.send(t[29], (0.0, 0.0, G))                # stamp goes backwards
        h.send(t[29], (0.0, 0.0, G))                # repeats
        h.send(t[30], (500.0, 0.0, G))              # implausible
        np.testing.assert_array_equal(h.node.monitor.states, before)
        counters = h.node.monitor.counters
        assert (counters.rejected_nonfinite, counters.rejected_stamp,
                counters.rejected_implausible) == (1, 2, 1)
        h.send(t[30] + 5.0, (0.0, 0.0, G))          # a gap longer than max_gap
        assert h.node.monitor.counters.gaps == 1
        assert h.node.monitor.statuses[0].mode == c.Mode.REST
        diag = {kv.key: kv.value for kv in h.node.diagnostics().status[0].values}
        assert diag['rejected_stamp'] == '2' and diag['gaps'] == '1'
        assert h.node.diagnostics().status[0].level == DiagnosticStatus.WARN
    finally:
        h.close()


def _assert_input_warns(h, key, value, text):
    """The input's /diagnostics status is WARN, says ``text`` and has ``key`` = ``value``."""
    status = h.node.diagnostics().status[0]
    values = {kv.key: kv.value for kv in status.values}
    assert values[key] == value
    assert status.level == DiagnosticStatus.WARN and text in status.message, status.message


def test_a_sample_stamped_ahead_is_outlived_and_diagnostics_say_so(ros):
    """Over DDS: one sample stamped 1000 s ahead, then the deck's own stamps again. The node
    refuses them for max_gap of their stamps, then goes on from them (as after a gap, with
    the forecast window), instead of refusing the next 1000 s; /diagnostics says so."""
    h = Harness([Parameter('max_gap', Parameter.Type.DOUBLE, 0.2)])
    try:
        t, a_h, a_v = deck_record(100)
        for ti, ah, av in zip(t[:30], a_h[:30], a_v[:30]):
            h.send(ti, (ah, 0.0, G + av))
        h.send(t[30] + 1000.0, (a_h[30], 0.0, G + a_v[30]))
        for ti, ah, av in zip(t[31:], a_h[31:], a_v[31:]):
            h.send(ti, (ah, 0.0, G + av))
        counters = h.node.monitor.counters
        refused = int(np.sum(t[31:] - t[31] <= 0.2))
        assert counters.steps_back == 1 and counters.rejected_stamp == refused
        assert counters.accepted == len(t) - refused
        assert h.node.monitor.t == pytest.approx(t[-1])
        _assert_input_warns(h, 'stamp_steps_back', '1', 'stepped back')
    finally:
        h.close()


def test_a_stalled_object_is_restarted_and_diagnostics_say_so(ros):
    """The core's no-progress guard freezes an object in STALLED (here set as the guard
    leaves it): its state message says STALLED, the next sample restarts it from rest, and
    /diagnostics goes WARN with the count."""
    h = Harness()
    try:
        t, a_h, a_v = deck_record(20)
        for ti, ah, av in zip(t[:10], a_h[:10], a_v[:10]):
            h.send(ti, (ah, 0.0, G + av))
        assert h.node.monitor.counters.stalls == 0
        h.node.monitor.states[0, lay.S_MODE] = c.STALLED
        h.node.monitor.states[0, lay.S_FLAGS] = c.F_STALLED
        h.send(t[10], (a_h[10], 0.0, G + a_v[10]))
        assert h.node.monitor.counters.stalls == 1
        assert h.node.monitor.statuses[0].mode != c.Mode.STALLED
        assert h.node.monitor.statuses[0].flags & c.Flag.STALLED
        _assert_input_warns(h, 'model_stalls', '1', 'model stalled')
    finally:
        h.close()


def test_runtime_parameter_changes_are_validated(ros):
    h = Harness()
    try:
        ok = h.node.set_parameters([Parameter('generator.warning_energy',
                                              Parameter.Type.DOUBLE, 0.3)])[0]
        assert ok.successful
        assert h.node.monitor.objects[0].thresholds.warning_energy == 0.3
        bad = h.node.set_parameters([Parameter('generator.warning_energy',
                                               Parameter.Type.DOUBLE, 0.95)])[0]
        assert not bad.successful and 'critical_energy' in bad.reason
        late = h.node.set_parameters([Parameter('silence_warn', Parameter.Type.DOUBLE,
                                                10.0)])[0]  # beyond silence_error (5 s)
        assert not late.successful and 'silence_warn (10.0 s) must be <=' in late.reason
        ro = h.node.set_parameters([Parameter('generator.width', Parameter.Type.DOUBLE, 2.0)])[0]
        assert not ro.successful and 'read-only' in ro.reason
    finally:
        h.close()


def _run_cli(args, **kw):
    env = dict(os.environ)
    return subprocess.run([sys.executable, '-m', 'rocking_monitor.cli.main', *args],
                          capture_output=True, text=True, env=env, timeout=120, **kw)


def test_invalid_parameter_file_stops_with_a_clear_message(tmp_path):
    bad = tmp_path / 'bad.yaml'
    bad.write_text(PARAMS.read_text().replace('mu_k: 0.3', 'mu_k: 0.9'))
    res = _run_cli(['node', '--params-file', str(bad)])
    assert res.returncode == 2
    assert 'mu_k' in res.stderr and '0.9' in res.stderr and 'Traceback' not in res.stderr
    typo = tmp_path / 'typo.yaml'
    typo.write_text(PARAMS.read_text().replace('width: 1.0', 'width: 1'))
    res = _run_cli(['node', '--params-file', str(typo)])
    assert res.returncode == 2 and 'width' in res.stderr and 'Traceback' not in res.stderr


def test_node_in_another_process(ros, tmp_path):
    proc = start_node_process()
    peer = Node('test_remote_peer')
    try:
        pub = peer.create_publisher(Imu, '/imu/data', QoSProfile(
            depth=100, reliability=ReliabilityPolicy.RELIABLE))
        states = []
        sub = peer.create_subscription(RockingState, '/rocking_monitor/states',
                                       states.append, 1000)
        ex = SingleThreadedExecutor()
        ex.add_node(peer)
        end = time.monotonic() + 60
        while (pub.get_subscription_count() == 0 or sub.get_publisher_count() == 0) and \
                time.monotonic() < end:
            ex.spin_once(timeout_sec=0.05)
        assert pub.get_subscription_count() > 0, 'node did not come up'
        t, a_h, a_v = deck_record(100)
        for ti, ah, av in zip(t, a_h, a_v):
            msg = Imu()
            msg.header.stamp = seconds_to_stamp(ti)
            msg.linear_acceleration.x, msg.linear_acceleration.z = ah, G + av
            pub.publish(msg)
            ex.spin_once(timeout_sec=0.005)
        # the input is sensor-data QoS (best effort): under load a sample may be lost on the
        # way. What must never be lost is a state for every sample the node accepted, as its
        # /diagnostics count them, and those states are the model's on exactly those samples.
        end = time.monotonic() + 20
        while len(states) < 2 * len(t) and time.monotonic() < end:
            ex.spin_once(timeout_sec=0.05)
        accepted = []
        diag_sub = peer.create_subscription(DiagnosticArray, '/diagnostics', lambda m: accepted
                                            .extend(int(kv.value) for kv in m.status[0].values
                                                    if kv.key == 'processed'), 10)
        end = time.monotonic() + 10
        while not accepted and time.monotonic() < end:
            ex.spin_once(timeout_sec=0.05)
        peer.destroy_subscription(diag_sub)
        gen = [m for m in states if m.object_name == 'generator']
        assert accepted and len(gen) == accepted[-1] >= len(t) // 2
        got = {(m.header.stamp.sec, m.header.stamp.nanosec) for m in gen}
        sent = [seconds_to_stamp(x) for x in t]
        keep = [i for i, st in enumerate(sent) if (st.sec, st.nanosec) in got]
        assert len(keep) == len(gen)
        model = StreamingModel(Block(1.0, 4.0, mu_s=0.35, mu_k=0.3))
        origin = math.floor(t[keep[0]])  # the monitor's clock: from the first sample's second
        for i in keep:
            model.update(t[i] - origin, a_h[i], a_v[i])
        assert gen[-1].theta == model.states[0, lay.S_THETA]
        ex.shutdown()
    finally:
        peer.destroy_node()
        proc.terminate()
        out, _ = proc.communicate(timeout=30)
    assert proc.returncode == 0, out
    assert 'Traceback' not in out


def test_steady_alerts_carry_the_last_sample_s_own_stamp_to_the_nanosecond(ros):
    """An epoch stamp as a float keeps 240 ns: the steady alerts re-published every
    alert_period took their stamp from it and missed the sample's by up to that."""
    from rocking_monitor_msgs.msg import RiskAlert
    h = Harness([Parameter('alert_period', Parameter.Type.DOUBLE, 0.2)])
    alerts = []
    h.peer.create_subscription(RiskAlert, h.node.topics.alerts, alerts.append, 100)
    try:
        stamps = [(1797927000, 123456789), (1797927000, 133456791)]
        for sec, nsec in stamps:
            msg = Imu()
            msg.header.stamp.sec, msg.header.stamp.nanosec = sec, nsec
            msg.linear_acceleration.z = G
            before = h.node.monitor.counters.accepted
            h.pub.publish(msg)
            assert h.spin_until(lambda b=before: h.node.monitor.counters.accepted > b)
        n = len(h.node.monitor.objects)
        assert h.spin_until(lambda: len(alerts) >= 2 * n, timeout=5.0)
    finally:
        h.close()
    steady = [(a.header.stamp.sec, a.header.stamp.nanosec) for a in alerts[-n:]]
    assert steady == [stamps[-1]] * n
