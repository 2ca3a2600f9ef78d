"""A recording made before the deck layout existed (its recorded configuration has no IMU
position or mounting and no object positions) replays with every object at the IMU, the
same bits as the layout given explicitly as zero; the same bag with an object elsewhere
replays differently, so the layout is really read."""

import math

import numpy as np

from rocking_monitor.core import layout as lay
from rocking_monitor.io import cdr
from rocking_monitor.io.mcap_record import SENSOR_QOS, Recorder
from rocking_monitor.io.replay import recorded_config, run_replay

G = 9.80665
# what a recording of the earlier node held: no x/y/z, no imu_* keys
OLD_CONFIG = {'objects': "['generator']", 'generator.width': '1.0',
              'generator.height': '4.0', 'deck_rotation': "'gyro'",
              'rotation_filter': '0.0'}


def _old_bag(path):
    rec = Recorder(path, metadata=OLD_CONFIG)
    t = 1000.0 + np.arange(1500) / 100.0
    roll = math.radians(4.0) * np.sin(0.8 * (t - t[0]))
    roll_rate = math.radians(4.0) * 0.8 * np.cos(0.8 * (t - t[0]))
    a_y = 3.0 * np.sin(6.0 * (t - t[0]))
    for k in range(t.size):
        ns = int(round(t[k] * 1e9))
        data = cdr.encode_imu(ns // 10 ** 9, ns % 10 ** 9, 'deck_link',
                              (a_y[k], 0.0, G * math.cos(roll[k])),
                              angular_velocity=(roll_rate[k], 0.0, 0.0))
        assert rec.write('/imu/data', 'sensor_msgs/msg/Imu', data, ns, qos=SENSOR_QOS)
    rec.close()


def test_a_recording_without_a_layout_replays_with_every_object_at_the_imu(tmp_path):
    bag = tmp_path / 'old.mcap'
    _old_bag(bag)
    config = recorded_config(bag)
    assert not any(k.startswith('imu_') or k.endswith(('.x', '.y', '.z')) for k in config)
    old = run_replay(bag)
    assert old.monitor.objects[0].position == (0.0, 0.0, 0.0)
    explicit = run_replay(bag, {**config, 'generator.x': 0.0, 'generator.y': 0.0,
                                'generator.z': 0.0, 'imu_x': 0.0, 'imu_y': 0.0,
                                'imu_z': 0.0, 'imu_roll': 0.0, 'imu_pitch': 0.0,
                                'imu_yaw': 0.0})
    np.testing.assert_array_equal(old.rows, explicit.rows)
    assert old.rows[:, 0, lay.STATUS_IMPACTS].max() > 0  # it rocked: a real comparison
    elsewhere = run_replay(bag, {**config, 'generator.z': 12.0})
    assert not np.array_equal(old.rows, elsewhere.rows)
