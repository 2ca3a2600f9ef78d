"""The node's writer process writes what an in-process recorder writes, and reports its
errors back."""

import pathlib

from mcap.reader import make_reader

from rocking_monitor.io.mcap_record import RELIABLE_QOS, SENSOR_QOS, Recorder
from rocking_monitor.io.record_process import ProcessRecorder

META = {'objects': '[generator]', 'g': '9.80665'}


def _messages(path: pathlib.Path) -> tuple[list, list]:
    with open(path, 'rb') as f:
        reader = make_reader(f)
        msgs = [(ch.topic, sc.name, ch.metadata['offered_qos_profiles'], m.log_time, m.data)
                for sc, ch, m in reader.iter_messages()]
        meta = [(r.name, r.metadata) for r in reader.iter_metadata()]
    return msgs, meta


def _feed(rec) -> None:
    for k in range(500):
        rec.write('/imu/data', 'std_msgs/msg/String', b'\x00\x01\x00\x00' + bytes([k % 256]) * 8,
                  1_000_000_000 + k * 1_000_000, qos=SENSOR_QOS)
        if k % 10 == 0:
            rec.write_many('/rocking_monitor/states', 'std_msgs/msg/String',
                           [bytes([k % 256, j]) * 6 for j in range(3)],
                           [1_000_000_000 + k * 1_000_000] * 3, qos=RELIABLE_QOS)
        if k % 100 == 0:
            rec.flush()
    rec.close()


def test_the_writer_process_writes_the_same_file_as_the_recorder(tmp_path):
    own, other = tmp_path / 'own.mcap', tmp_path / 'process.mcap'
    _feed(Recorder(own, metadata=META))
    rec = ProcessRecorder(other, metadata=META)
    _feed(rec)
    assert rec.ok and rec.error is None and rec.paths == [other]
    got, expected = _messages(other), _messages(own)
    assert len(got[0]) == 500 + 50 * 3
    assert got == expected
    assert rec.messages == 650


def test_the_writer_process_says_why_it_cannot_record(tmp_path):
    folder = tmp_path / 'bag'
    folder.mkdir()
    (folder / 'metadata.yaml').write_text('{}')
    refused = ProcessRecorder(folder)  # never over an earlier recording
    assert not refused.ok and 'already holds a bag' in refused.error
    assert refused.write('/t', 'std_msgs/msg/String', b'x', 1) is False
    refused.close()
    full = ProcessRecorder('/dev/full')
    assert full.ok
    _feed(full)  # the disk fails at the first chunk written
    assert not full.ok and 'No space left' in full.error
