"""Write deck motion as an IMU bag (``sensor_msgs/msg/Imu`` in an MCAP file), the input that
the node, the replay tool and the demos read."""

from __future__ import annotations

import pathlib
from collections.abc import Callable

import numpy as np

from rocking_monitor.analysis.seastate import DeckMotion
from rocking_monitor.io import cdr
from rocking_monitor.io.mcap_record import SENSOR_QOS, Recorder

IMU_TYPE = 'sensor_msgs/msg/Imu'


def write_imu_bag(path: str | pathlib.Path, motion: DeckMotion, topic: str = '/imu/data',
                  frame_id: str = 'deck_link', metadata: dict[str, str] | None = None,
                  on_progress: Callable[[float], None] | None = None) -> pathlib.Path:
    """Write ``motion`` (specific force and angular velocity, deck axes) as one Imu message
    per sample, stamped with the sample times, to ``path``. Raises OSError when the file
    cannot be written."""
    rec = Recorder(path, metadata=metadata, chunk_size=4 << 20)
    if not rec.ok:
        raise OSError(rec.error)
    ns = np.round(motion.t * 1e9).astype(np.int64)
    sec, nsec = ns // 1_000_000_000, ns % 1_000_000_000
    for i in range(ns.size):
        data = cdr.encode_imu(int(sec[i]), int(nsec[i]), frame_id,
                              tuple(motion.f[i].tolist()), tuple(motion.omega[i].tolist()))
        if not rec.write(topic, IMU_TYPE, data, int(ns[i]), qos=SENSOR_QOS):
            break
        if on_progress is not None and i % 20000 == 0:
            on_progress(i / ns.size)
    rec.close()
    if not rec.ok:
        raise OSError(rec.error)
    return pathlib.Path(path)
