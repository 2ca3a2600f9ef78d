"""Bags: CDR codecs against rclpy, the streaming reader (salvage, split, folders), and the
replay command's answers to bad input, with real files (ours and one written by rosbag2)."""

import pathlib
import subprocess
import sys

import numpy as np
import pytest

rclpy = pytest.importorskip('rclpy')

from geometry_msgs.msg import AccelStamped  # noqa: E402
from rclpy.serialization import deserialize_message, serialize_message  # noqa: E402
from rocking_monitor_msgs.msg import RiskAlert  # noqa: E402
from sensor_msgs.msg import Imu  # noqa: E402

from rocking_monitor.io import cdr  # noqa: E402
from rocking_monitor.io.bag_files import BagError, bag_files  # noqa: E402
from rocking_monitor.io.bag_read import list_topics, read_deck  # noqa: E402
from rocking_monitor.io.mcap_record import Recorder  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[2]
TALKER = ROOT / 'tests' / 'data' / 'rosbag2'
PARAMS = ROOT / 'config' / 'deck_equipment.yaml'


def _imu(k, frame='imu_link'):
    m = Imu()
    m.header.stamp.sec, m.header.stamp.nanosec = 100 + k, 1000 * k
    m.header.frame_id = frame
    m.linear_acceleration.x, m.linear_acceleration.y = 0.01 * k, -0.02 * k
    m.linear_acceleration.z = 9.8 + 0.001 * k
    m.angular_velocity.x = 0.5 * k
    return m


def _write(path, n, frame='imu_link', topic='/imu/data', **kw):
    rec = Recorder(path, **kw)
    for k in range(n):
        rec.write(topic, 'sensor_msgs/msg/Imu', serialize_message(_imu(k, frame)),
                  k * 10 ** 7)
    return rec


def test_deck_decoder_matches_rclpy_for_any_frame_id_length(tmp_path):
    for frame in ('', 'a', 'abc', 'abcdefg', 'deck_link_with_a_long_name'):
        path = tmp_path / f'f{len(frame)}.mcap'
        _write(path, 20, frame).close()
        deck = read_deck(path)
        assert len(deck) == 20 and deck.undecodable == 0
        for k in range(20):
            m = _imu(k, frame)
            assert deck.t[k] == m.header.stamp.sec + m.header.stamp.nanosec * 1e-9
            assert tuple(deck.f[k]) == (m.linear_acceleration.x, m.linear_acceleration.y,
                                        m.linear_acceleration.z)
            assert deck.omega[k, 0] == m.angular_velocity.x
            assert deck.cov0[k] == m.linear_acceleration_covariance[0]


def test_accel_stamped_is_read(tmp_path):
    rec = Recorder(tmp_path / 'a.mcap')
    for k in range(5):
        m = AccelStamped()
        m.header.stamp.sec = k
        m.accel.linear.x, m.accel.linear.z = 0.1 * k, 9.0
        m.accel.angular.y = 0.2 * k
        rec.write('/deck/accel', 'geometry_msgs/msg/AccelStamped', serialize_message(m), k)
    rec.close()
    deck = read_deck(tmp_path / 'a.mcap')
    assert deck.datatype == 'geometry_msgs/msg/AccelStamped'
    assert deck.f[:, 0].tolist() == [0.1 * k for k in range(5)]
    assert np.all(deck.f[:, 2] == 9.0)
    assert deck.omega[:, 1].tolist() == [0.2 * k for k in range(5)]  # angular acceleration


def test_our_encoders_give_what_rclpy_decodes():
    raw = cdr.encode_imu(5, 6, 'imu_link', (1.0, 2.0, 3.0), (0.1, 0.2, 0.3))
    m = deserialize_message(raw, Imu)
    assert (m.header.stamp.sec, m.header.stamp.nanosec, m.header.frame_id) == (5, 6, 'imu_link')
    assert (m.linear_acceleration.z, m.angular_velocity.y) == (3.0, 0.2)
    assert m.orientation_covariance[0] == -1.0
    a = deserialize_message(cdr.encode_alert(1, 2, 'deck', 'box', 4, 3, True, 'energy high',
                                             0.95, 0.4, 0.1, 1e300), RiskAlert)
    assert (a.object_name, a.level, a.previous_level, a.changed, a.reason) == (
        'box', 4, 3, True, 'energy high')
    assert (a.energy_ratio, a.theta_norm, a.net_slide, a.clearance) == (0.95, 0.4, 0.1, 1e300)


def test_truncated_file_gives_what_it_has_and_says_where_it_stops(tmp_path):
    path = tmp_path / 'full.mcap'
    rec = _write(path, 3000, chunk_size=16 * 1024)
    rec.close()
    data = path.read_bytes()
    cut = tmp_path / 'cut.mcap'
    cut.write_bytes(data[:len(data) // 2])
    deck = read_deck(cut)
    assert 0 < len(deck) < 3000
    assert deck.problems and 'truncated' in deck.problems[0] and 'byte' in deck.problems[0]
    full = read_deck(path)
    np.testing.assert_array_equal(deck.t, full.t[:len(deck)])


def test_split_recording_reads_back_as_one_bag_in_order(tmp_path):
    rec = _write(tmp_path / 'bag' / 'run.mcap', 1200, split_seconds=1.0)
    rec.close()
    assert len(rec.paths) == 12 and all(p.exists() for p in rec.paths)
    assert [p.name for p in bag_files(tmp_path / 'bag')][:3] == ['run_0.mcap', 'run_1.mcap',
                                                                 'run_2.mcap']
    deck = read_deck(tmp_path / 'bag')
    assert len(deck) == 1200 and np.all(np.diff(deck.t) > 0)


def test_rosbag2_recording_topics_are_listed():
    topics, problems = list_topics(TALKER)
    assert {t.name: (t.datatype, t.count) for t in topics} == {
        '/topic': ('std_msgs/msg/String', 10), '/rosout': ('rcl_interfaces/msg/Log', 10),
        '/parameter_events': ('rcl_interfaces/msg/ParameterEvent', 0)}
    assert problems == []
    with pytest.raises(BagError, match='no deck topic.*/topic'):
        read_deck(TALKER)


def _replay(*args):
    return subprocess.run([sys.executable, '-m', 'rocking_monitor.cli.main', 'replay', *args],
                          capture_output=True, text=True, timeout=120)


@pytest.mark.parametrize('case', ['missing', 'not_mcap', 'talker', 'wrong_type', 'absent',
                                  'empty', 'bad_params'])
def test_replay_refuses_bad_input_clearly(tmp_path, case):
    out = str(tmp_path / 'out.mcap')
    empty = tmp_path / 'empty.mcap'
    rec = Recorder(empty)
    rec.write('/imu/data', 'sensor_msgs/msg/Imu', serialize_message(_imu(0)), 0)
    rec.close()
    rec = Recorder(tmp_path / 'none.mcap')
    rec._writer.register_channel('/imu/data', 'cdr', rec._writer.register_schema(
        'sensor_msgs/msg/Imu', 'ros2msg', b''))
    rec.close()
    bad_params = tmp_path / 'bad.yaml'
    bad_params.write_text(PARAMS.read_text().replace('mu_k: 0.3', 'mu_k: 0.9'))
    args, expect = {
        'missing': ([str(tmp_path / 'nope.mcap')], 'no such file'),
        'not_mcap': ([str(ROOT / 'README.md')], 'not an MCAP file'),
        'talker': ([str(TALKER)], 'topics present: /parameter_events'),
        'wrong_type': ([str(TALKER), '--topic', '/topic'], 'must be sensor_msgs/msg/Imu or'),
        'absent': ([str(empty), '--topic', '/deck'], "'/deck' is not in the bag; topics "
                   'present: /imu/data [sensor_msgs/msg/Imu, 1 msgs]'),
        'empty': ([str(tmp_path / 'none.mcap'), '--params-file', str(PARAMS)],
                  'no messages'),
        'bad_params': ([str(empty), '--params-file', str(bad_params)], 'mu_k'),
    }[case]
    res = _replay(*args, '--out', out)
    assert res.returncode == 2, res.stdout + res.stderr
    assert expect in res.stderr and 'Traceback' not in res.stderr


def test_split_by_size(tmp_path):
    rec = _write(tmp_path / 'bag' / 'big.mcap', 3000, split_bytes=40_000, chunk_size=8_000)
    rec.close()
    assert len(rec.paths) >= 3
    assert all(p.stat().st_size < 40_000 + 16_000 for p in rec.paths)
    deck = read_deck(tmp_path / 'bag')
    assert len(deck) == 3000 and np.all(np.diff(deck.t) > 0)


def test_replay_of_a_truncated_bag_uses_what_it_has_and_says_where_it_stopped(tmp_path):
    path = tmp_path / 'full.mcap'
    _write(path, 3000, chunk_size=16 * 1024).close()
    data = path.read_bytes()
    cut = tmp_path / 'cut.mcap'
    cut.write_bytes(data[:len(data) // 2])
    res = _replay(str(cut), '--params-file', str(PARAMS), '--out', str(tmp_path / 'o.mcap'),
                  '--csv', str(tmp_path / 'o.csv'))
    assert res.returncode == 3, res.stderr
    assert 'truncated or corrupt at byte' in res.stdout and 'Traceback' not in res.stderr
    rows = (tmp_path / 'o.csv').read_text().splitlines()
    assert 2 * 100 < len(rows) - 1 < 2 * 3000   # both objects, the readable part only


def test_sea_state_bag_replays_with_the_deck_rotation(tmp_path):

    from rocking_monitor.analysis.seastate import SeaState, deck_motion
    from rocking_monitor.io import params as table
    from rocking_monitor.io.deck_bag import write_imu_bag
    from rocking_monitor.io.replay import run_replay
    motion = deck_motion(SeaState(hs=4.0, heading=0.3), 120.0, 50.0, t0=2000.0)
    bag = write_imu_bag(tmp_path / 'sea.mcap', motion)
    deck = read_deck(bag)
    np.testing.assert_allclose(deck.omega, motion.omega, rtol=0, atol=0)
    flat = table.flatten(table.load_yaml(PARAMS))
    off = run_replay(bag, flat)
    on = run_replay(bag, dict(flat, deck_rotation='gyro'))
    assert on.monitor.settings.deck_rotation == 'gyro'
    assert np.all(np.isfinite(on.rows[:, :, 5]))  # theta
    assert not np.array_equal(on.rows[:, :, 5], off.rows[:, :, 5])


def test_replay_csv_carries_the_plane_across_as_the_messages_do(tmp_path):
    """The CSV of a replay holds, besides the floats, the impact counts, flags, governing
    plane and mode across of every published state, as the MCAP's messages (decoded by
    mcap_ros2, not our decoder) say: the planar generator's mode across NOT_MODELLED, the
    container's (with a depth) a mode."""
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    from rocking_monitor.analysis.seastate import DeckMotion
    from rocking_monitor.io.deck_bag import write_imu_bag
    from rocking_monitor.io.replay import STATES_TOPIC
    t = 50.0 + np.arange(0.0, 20.0, 0.01)
    f = np.stack([6.0 * np.sin(2.0 * np.pi * 0.5 * t), 4.0 * np.cos(2.0 * np.pi * 0.5 * t),
                  np.full_like(t, 9.81)], axis=1)
    still = np.zeros_like(f)
    bag = write_imu_bag(tmp_path / 'deck.mcap', DeckMotion(t, f, still, *still.T))
    res = _replay(str(bag), '--params-file', str(PARAMS), '--out', str(tmp_path / 'o.mcap'),
                  '--csv', str(tmp_path / 'o.csv'))
    assert res.returncode == 0, res.stdout + res.stderr
    lines = (tmp_path / 'o.csv').read_text().splitlines()
    head = lines[0].split(',')
    rows = [dict(zip(head, line.split(','))) for line in lines[1:]]
    with open(tmp_path / 'o.mcap', 'rb') as fh:
        reader = make_reader(fh, decoder_factories=[DecoderFactory()])
        msgs = [d.decoded_message for d in reader.iter_decoded_messages(topics=[STATES_TOPIC])]
    assert len(rows) == len(msgs) > 1000
    modes = {0: 'REST', 1: 'SLIDE', 2: 'ROCK', 3: 'ROCK_SLIDE', 4: 'OVERTURNED',
             5: 'LIFTOFF', 6: 'STALLED', 255: 'NOT_MODELLED'}
    for row, m in zip(rows, msgs):
        assert row['object'] == m.object_name
        assert row['mode_across'] == modes[m.mode_across]
        assert row['governing_plane'] == ('along', 'across')[m.governing_plane]
        assert int(row['flags']) == m.flags
        assert int(row['impacts']) == m.impact_count
        assert int(row['significant_impacts']) == m.significant_impact_count
        assert float(row['theta_across']) == pytest.approx(m.theta_across, rel=1e-8,
                                                           nan_ok=True)
    across = {name: {r['mode_across'] for r in rows if r['object'] == name}
              for name in ('generator', 'container')}
    assert across['generator'] == {'NOT_MODELLED'}
    assert across['container'] - {'NOT_MODELLED'} == across['container']
    assert across['container'] - {'REST'}  # it moves across, too
