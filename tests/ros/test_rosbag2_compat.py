"""Recordings are rosbag2 bags: rosbags (a reader nobody here wrote) opens every recording,
file and folder, and decodes every message; the QoS recorded is what the publishers offer,
with every key rosbag2 writes; the real rosbag2 bag in tests/data is the format's reference."""

import pathlib
import shutil

import numpy as np
import pytest
import yaml

rclpy = pytest.importorskip('rclpy')

from rclpy.parameter import Parameter  # noqa: E402
from rosbags.highlevel import AnyReader  # noqa: E402
from rosbags.rosbag2 import Reader  # noqa: E402
from rosbags.rosbag2.storage_mcap import McapReader  # noqa: E402

from rocking_monitor.analysis.seastate import DeckMotion  # noqa: E402
from rocking_monitor.io.deck_bag import write_imu_bag  # noqa: E402
from rocking_monitor.io.replay import ALERTS_TOPIC, STATES_TOPIC, replay  # noqa: E402
from rocking_monitor.ros.convert import offered_qos  # noqa: E402
from tests.ros.helpers import G, Harness, deck_record  # noqa: E402

DATA = pathlib.Path(__file__).resolve().parents[1] / 'data' / 'rosbag2'
QOS_KEYS = {'history', 'depth', 'reliability', 'durability', 'deadline', 'lifespan',
            'liveliness', 'liveliness_lease_duration', 'avoid_ros_namespace_conventions'}


def _reference_qos_keys():
    info = yaml.safe_load((DATA / 'talker.metadata.yaml').read_text())
    topics = info['rosbag2_bagfile_information']['topics_with_message_count']
    return {key for t in topics
            for profile in yaml.safe_load(t['topic_metadata']['offered_qos_profiles'])
            for key in profile}


def _decode_all(path):
    """Every message of a bag (file or folder) through rosbags, with the types the bag
    carries; returns {topic: [message, ...]}."""
    out = {}
    with AnyReader([pathlib.Path(path)]) as reader:
        for conn, _, raw in reader.messages():
            out.setdefault(conn.topic, []).append(reader.deserialize(raw, conn.msgtype))
    return out


def test_the_reference_bag_opens_and_our_profiles_have_its_keys(tmp_path):
    """The real rosbag2 bag (as a folder with metadata.yaml) opens with rosbags, and every
    QoS profile this project writes has exactly the keys rosbag2 writes."""
    folder = tmp_path / 'talker'
    folder.mkdir()
    shutil.copy(DATA / 'talker.mcap', folder / 'talker.mcap')
    shutil.copy(DATA / 'talker.metadata.yaml', folder / 'metadata.yaml')
    with Reader(folder) as reader:
        assert reader.message_count == 20
    assert _reference_qos_keys() == QOS_KEYS


def _record(tmp_path, name, n=200, overrides=()):
    path = tmp_path / name
    h = Harness([Parameter('record_path', Parameter.Type.STRING, str(path)), *overrides])
    try:
        t, a_h, a_v = deck_record(n)
        for ti, ah, av in zip(t, a_h, a_v):
            h.send(ti, (ah, 0.0, G + av))
        h.spin_until(lambda: len(h.states) >= 2 * n)
        offered = {topic: yaml.safe_load(offered_qos(h.node, topic, own)) for topic, own in (
            (STATES_TOPIC, h.node.state_pub.qos_profile),
            (ALERTS_TOPIC, h.node.alert_pub.qos_profile),
            (h.node.resolved_input, None))}
        n_objects = len(h.node.monitor.objects)
    finally:
        h.close()
    return path, offered, n_objects


def test_a_node_recording_folder_is_a_rosbag2_bag_with_the_offered_qos(ros, tmp_path):
    folder, offered, n_objects = _record(tmp_path, 'run')
    assert (folder / 'metadata.yaml').is_file()
    with Reader(folder) as reader:
        counts = {c.topic: c.msgcount for c in reader.connections}
        qos = {c.topic: c.ext.offered_qos_profiles for c in reader.connections}
        assert reader.message_count == sum(counts.values())
    messages = _decode_all(folder)
    assert {t: len(m) for t, m in messages.items()} == counts
    assert len(messages[STATES_TOPIC]) == 400 and len(messages['/imu/data']) == 200
    assert messages[STATES_TOPIC][-1].object_name in ('generator', 'container')
    meta = yaml.safe_load((folder / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    assert meta['version'] == 9 and meta['storage_identifier'] == 'mcap'
    for entry in meta['topics_with_message_count']:
        topic = entry['topic_metadata']['name']
        profiles = entry['topic_metadata']['offered_qos_profiles']
        assert [set(p) for p in profiles] == [QOS_KEYS] * len(profiles)
        assert profiles == offered.get(topic, profiles)  # what the graph says is offered
    states, alerts = offered[STATES_TOPIC][0], offered[ALERTS_TOPIC][0]
    assert states['depth'] == 100 * n_objects and states['reliability'] == 'reliable'
    assert alerts['durability'] == 'transient_local' and alerts['depth'] == n_objects
    assert states['deadline'] == {'sec': 9223372036, 'nsec': 854775807}  # as DDS reports
    # rosbags parses the same profiles
    assert qos[ALERTS_TOPIC][0].durability.name == 'TRANSIENT_LOCAL'
    assert qos[STATES_TOPIC][0].depth == 100 * n_objects


def test_replay_and_seastate_outputs_open_in_rosbags_as_file_and_folder(ros, tmp_path):
    """The ROS-free writers: replay output and a sea-state bag, as a bare file (rosbags'
    MCAP storage) and as a bag folder (rosbags' Reader), every message decoded; the replay
    records the same QoS as the node."""
    live, offered, _ = _record(tmp_path, 'live.mcap', n=100)
    t = np.arange(0.0, 2.0, 0.01)
    motion = DeckMotion(t=t, f=np.column_stack([0.5 * np.sin(t), 0 * t, G + 0 * t]),
                        omega=np.zeros((t.size, 3)), roll=0 * t, pitch=0 * t, heave=0 * t)
    for suffix in ('.mcap', ''):
        out = replay(live, tmp_path / f'replay{suffix}')
        sea = write_imu_bag(tmp_path / f'sea{suffix}', motion)
        for path in (tmp_path / f'replay{suffix}', sea):
            if suffix:
                mcap = McapReader(path)
                mcap.open()
                try:
                    assert mcap.connections
                    for conn in mcap.connections:
                        assert conn.ext.offered_qos_profiles
                finally:
                    mcap.close()
            else:
                with Reader(path) as reader:
                    assert reader.message_count > 0
        messages = _decode_all(tmp_path / f'replay{suffix}')
        assert len(messages[STATES_TOPIC]) == out.states_published
        assert len(_decode_all(sea)['/imu/data']) == t.size
    meta = yaml.safe_load((tmp_path / 'replay' / 'metadata.yaml').read_text())
    replay_qos = {e['topic_metadata']['name']: e['topic_metadata']['offered_qos_profiles']
                  for e in meta['rosbag2_bagfile_information']['topics_with_message_count']}
    assert replay_qos[STATES_TOPIC] == offered[STATES_TOPIC]
    assert replay_qos[ALERTS_TOPIC] == offered[ALERTS_TOPIC]


def test_a_split_folder_lists_every_file_in_its_metadata(tmp_path):
    from rclpy.serialization import serialize_message
    from sensor_msgs.msg import Imu

    from rocking_monitor.io.mcap_record import Recorder
    folder = tmp_path / 'split'
    rec = Recorder(folder, split_seconds=1.0, chunk_size=4000)
    for k in range(300):
        imu = Imu()
        imu.header.stamp.sec = k
        assert rec.write('/imu/data', 'sensor_msgs/msg/Imu', serialize_message(imu),
                         k * 10_000_000)
        if k == 150:  # metadata.yaml is rewritten at each flush, so a killed run has it
            rec.flush()
            meta = yaml.safe_load((folder / 'metadata.yaml').read_text())
            assert meta['rosbag2_bagfile_information']['message_count'] == 151
    rec.close()
    meta = yaml.safe_load((folder / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    files = sorted(p.name for p in folder.glob('*.mcap'))
    assert len(files) == 3 and sorted(meta['relative_file_paths']) == files
    assert [f['message_count'] for f in meta['files']] == [100, 100, 100]
    with Reader(folder) as reader:
        assert reader.message_count == 300
        stamps = [reader_msg[1] for reader_msg in reader.messages()]
    assert stamps == [k * 10_000_000 for k in range(300)]


def test_an_existing_bag_folder_is_never_written_over(tmp_path):
    from rocking_monitor.io.mcap_record import Recorder
    folder = tmp_path / 'run'
    first = Recorder(folder)
    assert first.write('/t', 'std_msgs/msg/String', b'\x00\x01\x00\x00\x01\x00\x00\x00\x00', 1)
    first.close()
    before = {p.name: p.read_bytes() for p in folder.iterdir()}
    second = Recorder(folder)
    assert not second.ok and 'already holds a bag' in second.error
    assert second.write('/t', 'std_msgs/msg/String', b'', 2) is False
    second.close()
    assert {p.name: p.read_bytes() for p in folder.iterdir()} == before


def test_a_renamed_node_s_recording_replays_under_its_names_and_qos(ros, tmp_path):
    """A node started with `-r __ns:=/vessel -r __node:=deck_monitor` records under
    /vessel/deck_monitor/*, its parameter changes included; the replay writes the same
    topics (it wrote /rocking_monitor/*), applies the changes, and records every output,
    the forecast included, with the QoS the node offered (the forecast was volatile depth
    200 in replays, transient local depth 2 in the node). Read back by rosbags."""
    from rosbags.highlevel import AnyReader
    path = tmp_path / 'renamed.mcap'
    forecast = [Parameter('forecast_enabled', Parameter.Type.BOOL, True)] + [
        Parameter(k, Parameter.Type.DOUBLE, v) for k, v in (
            ('forecast_window', 10.0), ('forecast_min_window', 10.0),
            ('forecast_period', 5.0), ('forecast_horizon', 10.0), ('forecast_dt', 0.05))] + [
        Parameter('forecast_members', Parameter.Type.INTEGER, 16),
        Parameter('forecast_max_order', Parameter.Type.INTEGER, 6)]
    h = Harness([Parameter('record_path', Parameter.Type.STRING, str(path)), *forecast],
                cli_args=['--ros-args', '-r', '__ns:=/vessel', '-r', '__node:=deck_monitor'])
    try:
        assert h.node.topics.prefix == '/vessel/deck_monitor'
        t, a_h, a_v = deck_record(1300)
        for k, (ti, ah, av) in enumerate(zip(t, a_h, a_v)):
            if k == 100:
                assert all(r.successful for r in h.node.set_parameters(
                    [Parameter('publish_every', Parameter.Type.INTEGER, 2)]))
            h.send(ti, (ah, 0.0, G + av))
        h.spin_until(lambda: h.node.forecast_stats['made'] >= 1, timeout=60.0)
        h.spin_until(lambda: False, timeout=0.5)
        assert h.node.forecast_stats['made'] >= 1
    finally:
        h.close()

    def channels(bag):
        with AnyReader([pathlib.Path(bag)]) as reader:
            return {c.topic: (c.msgtype, c.ext.offered_qos_profiles)
                    for c in reader.connections}

    live = channels(path)
    outputs = {t for t in live if t.startswith('/vessel/deck_monitor/')}
    assert {'/vessel/deck_monitor/states', '/vessel/deck_monitor/parameter_changes',
            '/vessel/deck_monitor/forecast', '/vessel/deck_monitor/alerts'} <= outputs
    out = tmp_path / 'replay.mcap'
    result = replay(path, out)
    assert result.changes == 1
    replayed = channels(out)
    assert not any(t.startswith('/rocking_monitor') for t in replayed)
    for topic in outputs - {'/vessel/deck_monitor/parameter_changes'}:
        assert topic in replayed, topic
        assert replayed[topic][0] == live[topic][0]
        assert replayed[topic][1] == live[topic][1], topic
    fq = replayed['/vessel/deck_monitor/forecast'][1][0]
    assert fq.durability.name == 'TRANSIENT_LOCAL' and fq.depth == 2
