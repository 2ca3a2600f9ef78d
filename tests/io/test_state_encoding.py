"""The output-row contract against msg/RockingState.msg, and the compiled RockingState /
RockingStateArray encoding and decoding against rclpy's own (de)serialization."""


import pathlib

import numpy as np
import pytest

from rocking_monitor.core import layout as lay
from rocking_monitor.core.state_fields import PLANAR_FIELDS, STATE_FIELDS
from rocking_monitor.io import cdr
from rocking_monitor.io.msgs_pkg import message_texts

rclpy = pytest.importorskip('rclpy')
from rclpy.serialization import deserialize_message, serialize_message  # noqa: E402
from rocking_monitor_msgs.msg import RockingState, RockingStateArray  # noqa: E402

from rocking_monitor.ros.convert import state_message  # noqa: E402


def _fields(text):
    out = []
    for line in text.splitlines():
        line = line.split('#', 1)[0].strip()
        if not line or '=' in line:
            continue
        kind, name = line.split()[:2]
        out.append((name, kind))
    return out


def test_contract_is_the_message_field_order_and_types():
    fields = _fields(message_texts()['RockingState'])
    assert fields[:2] == [('header', 'std_msgs/Header'), ('object_name', 'string')]
    assert fields[2:] == [(name, kind) for name, kind, _ in STATE_FIELDS]
    # every column named once, none of them the time or the inputs
    cols = [col for _, _, col in STATE_FIELDS]
    assert len(set(cols)) == len(cols) and lay.STATUS_T not in cols and lay.STATUS_A_H not in cols


def _rows(n, seed=0):
    """Output rows whose every contract field holds its own value (ints where ints go)."""
    rng = np.random.default_rng(seed)
    rows = np.full((n, lay.STATUS_COLS), np.nan)
    for i in range(n):
        for _, kind, col in STATE_FIELDS:
            rows[i, col] = (rng.integers(0, 6) if kind == 'uint8' else
                            rng.integers(0, 2**31) if kind == 'uint32' else rng.normal())
    return rows


def _check(msg, row, name, frame, sec, nsec):
    assert (msg.header.stamp.sec, msg.header.stamp.nanosec) == (sec, nsec)
    assert (msg.header.frame_id, msg.object_name) == (frame, name)
    for field, kind, col in STATE_FIELDS:
        assert getattr(msg, field) == (row[col] if kind == 'float64' else int(row[col])), field


# frame and name lengths that put the fields at every alignment
@pytest.mark.parametrize('frame', ['', 'd', 'deck', 'deck_link_7'])
def test_compiled_states_are_what_rclpy_reads(frame):
    names = ['a', 'box', 'generator', 'crate_12345']
    rows = _rows(len(names))
    enc = cdr.StateMessages(frame, names)
    for data, name, row in zip(enc.each(rows, -3, 999_999_999), names, rows):
        _check(deserialize_message(data, RockingState), row, name, frame, -3, 999_999_999)
        # rclpy's message from the same row through the same contract reads the same (the
        # bytes differ only in padding, which Fast-CDR leaves unset)
        ref = state_message(row, name, _stamp(-3, 999_999_999), frame)
        _check(deserialize_message(serialize_message(ref), RockingState), row, name, frame,
               -3, 999_999_999)
    arr = deserialize_message(enc.array(rows, 7, 8), RockingStateArray)
    assert (arr.header.stamp.sec, arr.header.frame_id, len(arr.states)) == (7, frame, 4)
    for msg, name, row in zip(arr.states, names, rows):
        _check(msg, row, name, frame, 7, 8)
    series = enc.series(2, np.stack([rows[2], rows[0]]), np.array([1, 2]), np.array([3, 4]))
    _check(deserialize_message(series[1].tobytes(), RockingState), rows[0], 'generator',
           frame, 2, 4)


def _stamp(sec, nsec):
    from builtin_interfaces.msg import Time
    return Time(sec=sec, nanosec=nsec)


def test_decoder_gives_back_every_field_and_refuses_a_cut_message():
    names = ['a', 'generator']
    rows = _rows(2, seed=1)
    enc = cdr.StateMessages('deck', names)
    msgs = enc.each(rows, 5, 6)
    cut = msgs[1][:-3]
    buf = np.frombuffer(b''.join(msgs + [cut]), dtype=np.uint8)
    lengths = np.array([len(m) for m in msgs] + [len(cut)], dtype=np.int64)
    starts = np.concatenate([[0], np.cumsum(lengths)[:-1]]).astype(np.int64)
    out = np.empty((3, cdr.STATE_COLS))
    cdr.decode_states(buf, starts, lengths, out)
    assert out[:, cdr.ROW_OK].tolist() == [1.0, 1.0, 0.0]
    for i in range(2):
        got = out[i, cdr.ROW_FIELDS:]
        np.testing.assert_array_equal(got, rows[i, [col for _, _, col in STATE_FIELDS]])
        s, n = int(out[i, cdr.ROW_NAME_START]), int(out[i, cdr.ROW_NAME_LEN])
        assert buf[s:s + n].tobytes().decode() == names[i]



PLANAR_BAG = pathlib.Path(__file__).parents[1] / 'data' / 'planar_era' / 'states.mcap'


def _state_payloads(path):
    from mcap.reader import make_reader
    with open(path, 'rb') as f:
        return [m.data for _, ch, m in make_reader(f).iter_messages()
                if ch.topic.endswith('/states')]


def test_a_state_recorded_before_the_second_plane_still_decodes_and_a_cut_one_does_not():
    old = _state_payloads(PLANAR_BAG)[5]
    rows = _rows(1, seed=3)
    new = cdr.StateMessages('deck', ['generator']).each(rows, 5, 6)[0]
    msgs = [old, new, new[:-3], old[:-1]]
    buf = np.frombuffer(b''.join(msgs), dtype=np.uint8)
    lengths = np.array([len(m) for m in msgs], dtype=np.int64)
    starts = np.concatenate([[0], np.cumsum(lengths)[:-1]]).astype(np.int64)
    out = np.empty((len(msgs), cdr.STATE_COLS))
    cdr.decode_states(buf, starts, lengths, out)
    assert out[:, cdr.ROW_OK].tolist() == [1.0, 1.0, 0.0, 0.0]
    assert np.isfinite(out[0, cdr.ROW_FIELDS:cdr.ROW_FIELDS + PLANAR_FIELDS]).all()
    assert np.isnan(out[0, cdr.ROW_FIELDS + PLANAR_FIELDS:]).all()
    np.testing.assert_array_equal(out[1, cdr.ROW_FIELDS:],
                                  rows[0, [col for _, _, col in STATE_FIELDS]])


def test_a_node_recording_from_before_the_second_plane_replays_to_its_recorded_states(
        tmp_path):
    """The old demo's recording (its configuration has no depths): today's replay takes the
    configuration from the bag and gives every recorded state back, bit for bit in the
    fields the recording has; the across plane is not modelled."""
    import math

    from rocking_monitor.core import codes as c
    from rocking_monitor.io.bag_read import read_states
    from rocking_monitor.io.replay import replay
    bag = PLANAR_BAG.parent / 'demo.mcap'
    recorded, problems = read_states(bag)
    assert problems == [] and set(recorded) == {'generator', 'container'}
    replay(bag, tmp_path / 'again.mcap')
    again, _ = read_states(tmp_path / 'again.mcap')
    planar = [col for _, _, col in STATE_FIELDS[:PLANAR_FIELDS]]
    for name, old in recorded.items():
        new = again[name]
        assert len(old.t) > 300
        np.testing.assert_array_equal(new.t, old.t)
        np.testing.assert_array_equal(new.rows[:, planar], old.rows[:, planar])
        assert (new.rows[:, lay.STATUS_MODE_ACROSS] == c.ACROSS_NOT_MODELLED).all()
        assert all(math.isnan(v) for v in new.rows[:, lay.STATUS_THETA_ACROSS])
    assert np.abs(recorded['generator'].field('theta_norm')).max() > 0.05
