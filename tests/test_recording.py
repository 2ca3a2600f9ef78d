"""MCAP recording round trip: written by the recorder, read back with the mcap library."""

import pytest

rclpy = pytest.importorskip('rclpy')

from mcap.reader import make_reader  # noqa: E402
from mcap_ros2.decoder import DecoderFactory  # noqa: E402
from rclpy.serialization import serialize_message  # noqa: E402
from rocking_monitor_msgs.msg import RockingState  # noqa: E402
from sensor_msgs.msg import Imu  # noqa: E402

from rocking_monitor.io.mcap_record import Recorder  # noqa: E402


def test_round_trip_decodes_every_message(tmp_path):
    path = tmp_path / 'run.mcap'
    rec = Recorder(path, metadata={'objects': "['generator']"})
    for k in range(50):
        imu = Imu()
        imu.header.stamp.sec = 100 + k
        imu.linear_acceleration.z = 9.81 + k
        rec.write('/imu/data', 'sensor_msgs/msg/Imu', serialize_message(imu), k * 10 ** 9)
        st = RockingState(object_name='generator', theta=0.001 * k, impact_count=k)
        rec.write('/rocking_monitor/states', 'rocking_monitor_msgs/msg/RockingState',
                  serialize_message(st), k * 10 ** 9 + 1)
        if k == 20:
            rec.flush()
    rec.close()
    assert rec.ok
    with open(path, 'rb') as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        assert reader.get_header().profile == 'ros2'
        got = list(reader.iter_decoded_messages())
        meta = {m.name: m.metadata for m in reader.iter_metadata()}
    imus = [d.decoded_message for d in got if d.channel.topic == '/imu/data']
    states = [d.decoded_message for d in got if d.channel.topic == '/rocking_monitor/states']
    assert [m.linear_acceleration.z for m in imus] == [9.81 + k for k in range(50)]
    assert [m.impact_count for m in states] == list(range(50))
    assert got[1].schema.name == 'rocking_monitor_msgs/msg/RockingState'
    assert 'MSG: std_msgs/Header' in got[1].schema.data.decode()
    assert meta['rocking_monitor']['objects'] == "['generator']"


def test_unwritable_path_is_reported_not_raised(tmp_path):
    blocker = tmp_path / 'file'
    blocker.write_text('x')
    rec = Recorder(blocker / 'sub' / 'run.mcap')
    assert not rec.ok and 'run.mcap' in rec.error
    assert rec.write('/t', 'sensor_msgs/msg/Imu', b'', 0) is False
    rec.close()
