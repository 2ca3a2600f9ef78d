"""Record with the live node, replay the recording: the same states, bit for bit; a kill -9
during recording leaves a readable file; the bag player feeds a live node."""

import os
import signal
import threading
import time

import numpy as np
import pytest

rclpy = pytest.importorskip('rclpy')

from diagnostic_msgs.msg import DiagnosticStatus  # noqa: E402
from mcap.reader import make_reader  # noqa: E402
from mcap_ros2.decoder import DecoderFactory  # noqa: E402
from rclpy.node import Node  # noqa: E402
from rclpy.parameter import Parameter  # noqa: E402
from rclpy.qos import QoSProfile, ReliabilityPolicy  # noqa: E402
from sensor_msgs.msg import Imu  # noqa: E402

from rocking_monitor.analysis.seastate import DeckMotion  # noqa: E402
from rocking_monitor.core import Block, Harmonic  # noqa: E402
from rocking_monitor.io.bag_read import list_topics, read_deck  # noqa: E402
from rocking_monitor.io.deck_bag import write_imu_bag  # noqa: E402
from rocking_monitor.io.mcap_stream import walk  # noqa: E402
from rocking_monitor.io.replay import STATES_TOPIC, replay  # noqa: E402
from rocking_monitor.ros.bag_player import play  # noqa: E402
from rocking_monitor.ros.convert import seconds_to_stamp  # noqa: E402
from tests.ros.helpers import (  # noqa: E402
    G,
    Harness,
    deck_record,
    start_node_process,
    wait_for_subscriber,
)

FIELDS = ('theta', 'theta_dot', 'theta_norm', 'x', 'x_dot', 'net_slide', 'slip_velocity',
          'max_theta_norm', 'max_energy_ratio', 'max_abs_slide', 'mode', 'risk_level', 'flags',
          'impact_count', 'significant_impact_count')


def _decoded(path, topic):
    with open(path, 'rb') as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        return [d.decoded_message for d in reader.iter_decoded_messages(topics=[topic])]


def _key(m):
    return (m.object_name, m.header.stamp.sec, m.header.stamp.nanosec) + tuple(
        getattr(m, f) for f in FIELDS) + (np.float64(m.energy_ratio).tobytes(),)


def _record_run(tmp_path, n=400, overrides=()):
    path = tmp_path / 'live.mcap'
    h = Harness([Parameter('record_path', Parameter.Type.STRING, str(path)), *overrides])
    try:
        t, a_h, a_v = deck_record(n)
        for k, (ti, ah, av) in enumerate(zip(t, a_h, a_v)):
            h.send(ti, (ah, 0.0, G + av))
            if k == 150:
                h.send(ti, (ah, 0.0, G + av))        # a repeated stamp: rejected
                h.send(ti + 0.001, (np.nan, 0.0, G))  # a NaN: rejected
        h.spin_until(lambda: len(h.states) >= 2 * n)
    finally:
        h.close()
    return path


def test_replay_of_a_node_recording_reproduces_its_states(ros, tmp_path):
    live = _record_run(tmp_path, overrides=[Parameter('publish_every', Parameter.Type.INTEGER,
                                                      3)])
    recorded = _decoded(live, STATES_TOPIC)
    assert len(recorded) == 2 * (400 // 3)
    out = tmp_path / 'replay.mcap'
    result = replay(live, out, csv_path=tmp_path / 'states.csv')  # config from the recording
    assert result.monitor.counters.rejected == 2
    replayed = _decoded(out, STATES_TOPIC)
    assert [_key(m) for m in replayed] == [_key(m) for m in recorded]
    assert max(m.impact_count for m in replayed) > 5
    alerts_live = [(a.object_name, a.header.stamp.sec, a.header.stamp.nanosec, a.level,
                    a.previous_level) for a in _decoded(live, '/rocking_monitor/alerts')
                   if a.changed]
    alerts_replay = [(a.object_name, a.header.stamp.sec, a.header.stamp.nanosec, a.level,
                      a.previous_level) for a in _decoded(out, '/rocking_monitor/alerts')
                     if a.changed]
    assert alerts_live and sorted(alerts_replay) == sorted(alerts_live)
    lines = (tmp_path / 'states.csv').read_text().splitlines()
    assert len(lines) == 1 + len(recorded) and lines[0].startswith('t_s,object,mode,risk')


@pytest.mark.parametrize('killed', ['node', 'node and writer'])
def test_kill_9_while_recording_loses_at_most_the_last_second(ros, tmp_path, killed):
    """The bag is written by a process of the node's own. A kill -9 of the node alone: the
    writer sees its pipe close and finishes the file (complete, nothing the node took is
    missing). A kill -9 of both (the process group, as a service manager or the OOM killer
    does): the file is truncated, everything up to the last flush (every second) is in it."""
    path = tmp_path / 'killed.mcap'
    proc = start_node_process('-p', f'record_path:={path}', session=True)
    peer = Node('test_kill_peer')
    try:
        pub = peer.create_publisher(Imu, '/imu/data', QoSProfile(
            depth=100, reliability=ReliabilityPolicy.RELIABLE))
        wait_for_subscriber(pub)
        time.sleep(0.5)  # discovery completes on the node's side a little after ours
        t, a_h, a_v = deck_record(300)
        for ti, ah, av in zip(t, a_h, a_v):  # 3 s at 100 Hz: the node flushes every second
            msg = Imu()
            msg.header.stamp = seconds_to_stamp(ti)
            msg.linear_acceleration.x, msg.linear_acceleration.z = ah, G + av
            pub.publish(msg)
            time.sleep(0.01)
        time.sleep(0.3)
    finally:
        if killed == 'node':
            proc.kill()
        else:
            os.killpg(proc.pid, signal.SIGKILL)
        proc.communicate(timeout=30)  # its stdout closes when the writer has finished too
        peer.destroy_node()
    assert proc.returncode == -9
    deck = read_deck(path)
    # The node records every sample it receives before it processes it. Samples sent before
    # DDS discovery completed on the node's side never arrived (not a loss of the node's: it
    # never had them); under load that can be the first few. So: one unbroken run of the
    # samples sent, from near the start.
    i0 = int(np.searchsorted(t, deck.t[0]))
    assert i0 <= 20
    np.testing.assert_array_equal(deck.t, t[i0:i0 + len(deck)])
    topics = {tp.name: tp.count for tp in list_topics(path)[0]}
    if killed == 'node':
        assert not deck.problems and walk(path).stopped is None  # a finished file
        assert len(deck) >= 250
        assert topics[STATES_TOPIC] == 2 * len(deck)
        # ... as readers nobody here wrote see it: the mcap library finds the summary that
        # only a finished file has, rosbags reads every input the node took
        with open(path, 'rb') as f:
            assert make_reader(f).get_summary() is not None
        from rosbags.highlevel import AnyReader
        with AnyReader([path]) as reader:
            inputs = sum(1 for conn, _, _ in reader.messages() if conn.topic == '/imu/data')
        assert inputs == len(deck)
    else:
        assert deck.problems and 'truncated' in deck.problems[0]
        assert len(deck) >= 100
        assert topics[STATES_TOPIC] >= 2 * 100
        assert walk(path).stopped is not None
    # replayed without a params file: the configuration is read from the file's start
    from rocking_monitor.io.replay import run_replay
    result = run_replay(path)
    assert [o.name for o in result.objects] == ['generator', 'container']
    assert result.accepted.size == len(deck)


def test_bag_player_feeds_a_live_node_which_agrees_with_the_replay(ros, tmp_path):
    block = Block(1.0, 4.0)
    exc = Harmonic.paper(block, A_h=3.0, Omega=10.0, A_v=2.5)
    t = 1000.0 + np.arange(200) / 100.0
    a_h, a_v = exc(t - t[0])
    motion = DeckMotion(t=t, f=np.stack([a_h, 0 * t, G + a_v], axis=1),
                        omega=np.zeros((t.size, 3)), roll=0 * t, pitch=0 * t, heave=0 * t)
    bag = write_imu_bag(tmp_path / 'deck.mcap', motion)  # log times = stamps: 100 Hz
    deck = read_deck(bag, keep_raw=True)
    live = tmp_path / 'live.mcap'
    h = Harness([Parameter('record_path', Parameter.Type.STRING, str(live))])
    try:
        flat = h.node._flat_parameters()
        player = threading.Thread(target=play, args=(deck, '/imu/data'))
        player.start()
        while player.is_alive():
            h.ex.spin_once(timeout_sec=0.005)
        h.spin_until(lambda: h.node.monitor.counters.accepted >= len(deck), timeout=5.0)
        accepted = h.node.monitor.counters.accepted
    finally:
        h.close()
    assert accepted == 200
    replayed = replay(bag, tmp_path / 'replay.mcap', flat)
    assert replayed.published.size == 200
    assert [_key(m) for m in _decoded(tmp_path / 'replay.mcap', STATES_TOPIC)] == [
        _key(m) for m in _decoded(live, STATES_TOPIC)]


def test_full_disk_is_reported_and_monitoring_goes_on(ros):
    h = Harness([Parameter('record_path', Parameter.Type.STRING, '/dev/full')])
    try:
        t, a_h, a_v = deck_record(50)
        for ti, ah, av in zip(t, a_h, a_v):
            h.send(ti, (ah, 0.0, G + av))
        h.node._flush_recording()  # what the node's 1 s timer does
        h.send(t[-1] + 0.01, (0.0, 0.0, G))
        assert h.spin_until(lambda: len(h.states) >= 2 * 51)
        # the recorder's thread meets the error at its next turn (every 20 ms)
        assert h.spin_until(lambda: h.node.recorder.error is not None, timeout=5.0)
        status = h.node.diagnostics().status[0]
    finally:
        h.close()
    assert h.node.monitor.counters.accepted == 51
    assert status.level == DiagnosticStatus.ERROR and 'No space left' in status.message


def test_bag_player_is_heard_by_a_default_subscriber_and_plays_like_ros2_bag_play(ros,
                                                                                   tmp_path):
    """Reliable by default (a default-QoS subscriber gets every message), /clock with the bag
    time, a start offset, and loops."""
    from rclpy.executors import SingleThreadedExecutor
    from rosgraph_msgs.msg import Clock

    t = 2000.0 + np.arange(50) / 100.0
    motion = DeckMotion(t=t, f=np.stack([0 * t, 0 * t, G + 0 * t], axis=1),
                        omega=np.zeros((t.size, 3)), roll=0 * t, pitch=0 * t, heave=0 * t)
    deck = read_deck(write_imu_bag(tmp_path / 'deck.mcap', motion), keep_raw=True)
    listener = Node('default_listener')
    got, clocks = [], []
    listener.create_subscription(Imu, '/imu/data', got.append, 10)  # default QoS: reliable
    listener.create_subscription(Clock, '/clock', clocks.append, 10)
    ex = SingleThreadedExecutor()
    ex.add_node(listener)
    try:
        for kwargs, expected in ((dict(clock_hz=50.0), 50), (dict(start_offset=0.3), 20),
                                 (dict(loops=2, rate=4.0), 100)):
            got.clear()
            clocks.clear()
            player = threading.Thread(target=play, args=(deck, '/imu/data'),
                                      kwargs=dict(settle=0.3, **kwargs))
            player.start()
            end = time.monotonic() + 20.0
            while (player.is_alive() or len(got) < expected) and time.monotonic() < end:
                ex.spin_once(timeout_sec=0.005)
            player.join(timeout=5.0)
            assert len(got) == expected
            stamps = [m.header.stamp.sec + m.header.stamp.nanosec * 1e-9 for m in got]
            assert stamps[0] == pytest.approx(t[30 if 'start_offset' in kwargs else 0])
            if 'clock_hz' in kwargs:
                bag_times = [c.clock.sec + c.clock.nanosec * 1e-9 for c in clocks]
                assert len(bag_times) >= 5 and all(np.diff(bag_times) >= 0)
                assert t[0] - 1e-6 <= bag_times[0] and bag_times[-1] <= t[-1] + 1e-6
            else:
                assert not clocks
    finally:
        ex.shutdown()
        listener.destroy_node()
    with pytest.raises(ValueError, match='qos must be one of reliable, best_effort'):
        play(deck, '/imu/data', qos='fast')


def test_replay_reproduces_a_run_with_run_time_parameter_changes(ros, tmp_path):
    """Thresholds, publish_every, max_gap and alert_period changed during the run: the
    replay applies each at the sample it applied to live, and every state and alert agrees."""
    path = tmp_path / 'changed.mcap'
    h = Harness([Parameter('record_path', Parameter.Type.STRING, str(path))])
    changes = {
        100: [Parameter('generator.warning_energy', Parameter.Type.DOUBLE, 0.05),
              Parameter('publish_every', Parameter.Type.INTEGER, 3)],
        220: [Parameter('max_gap', Parameter.Type.DOUBLE, 0.05),
              Parameter('container.warning_theta_norm', Parameter.Type.DOUBLE, 0.05),
              Parameter('alert_period', Parameter.Type.DOUBLE, 0.5)],
        300: [Parameter('publish_every', Parameter.Type.INTEGER, 2),
              Parameter('generator.warning_theta_norm', Parameter.Type.DOUBLE, 0.01)],
    }
    try:
        t, a_h, a_v = deck_record(400)
        for k, (ti, ah, av) in enumerate(zip(t, a_h, a_v)):
            if k in changes:
                assert all(r.successful for r in h.node.set_parameters(changes[k]))
            if k == 250:
                ti = ti + 0.1  # a gap longer than the new max_gap: objects restart
                t[k:] += 0.1
            h.send(ti, (ah, 0.0, G + av))
        h.spin_until(lambda: h.node.monitor.counters.accepted >= 400)
        time.sleep(0.2)
        h.spin_until(lambda: False, timeout=0.3)
    finally:
        h.close()
    recorded = _decoded(path, STATES_TOPIC)
    # the node publishes object i at the n-th accepted sample when (n + i) % publish_every
    # == 0, with the value in force: 1 up to sample 100, 3 up to 300, then 2
    expected = sum(1 for i in range(2) for n in range(1, 401)
                   if (n + i) % (1 if n <= 100 else 3 if n <= 300 else 2) == 0)
    assert len(recorded) == expected
    out = tmp_path / 'replay.mcap'
    result = replay(path, out)  # configuration and changes from the recording
    assert result.monitor.counters.gaps == 1
    assert [_key(m) for m in _decoded(out, STATES_TOPIC)] == [_key(m) for m in recorded]

    def changed(p):
        return sorted((a.object_name, a.header.stamp.sec, a.header.stamp.nanosec, a.level,
                       a.previous_level) for a in _decoded(p, '/rocking_monitor/alerts')
                      if a.changed)
    assert changed(path) and changed(out) == changed(path)
    # without the recorded changes the replay differs: the changes are what makes it exact
    from rocking_monitor.io.replay import run_replay
    plain = run_replay(path, apply_changes=False)
    assert plain.states_published != result.states_published
