"""RiskForecast: the field list against msg/RiskForecast.msg, and our CDR against rclpy's own
serialization, both ways, at every alignment of the strings."""

import math

import numpy as np
import pytest

from rocking_monitor.core.forecast import Validity
from rocking_monitor.io.forecast_msg import (
    FORECAST_FIELDS,
    ForecastDecodeError,
    decode_forecast,
    encode_forecast,
)
from rocking_monitor.io.msgs_pkg import message_texts

rclpy = pytest.importorskip('rclpy')
from rclpy.serialization import deserialize_message, serialize_message  # noqa: E402
from rocking_monitor_msgs.msg import RiskForecast  # noqa: E402


def _fields(text):
    out, constants = [], {}
    for line in text.splitlines():
        line = line.split('#', 1)[0].strip()
        if not line:
            continue
        if '=' in line:
            kind_name, value = line.split('=')
            constants[kind_name.split()[1]] = int(value)
            continue
        kind, name = line.split()[:2]
        out.append((name, kind))
    return out, constants


def test_field_list_is_the_message_and_the_validity_bits_match():
    fields, constants = _fields(message_texts()['RiskForecast'])
    assert fields[:2] == [('header', 'std_msgs/Header'), ('object_name', 'string')]
    assert fields[2:] == list(FORECAST_FIELDS)
    for bit in Validity:
        if bit:
            assert constants[f'VALIDITY_{bit.name}'] == int(bit)


def _values(seed, reason):
    rng = np.random.default_rng(seed)
    out = {}
    for name, kind in FORECAST_FIELDS:
        out[name] = {'float64': lambda: float(rng.normal()),
                     'uint32': lambda: int(rng.integers(0, 2 ** 32)),
                     'uint8': lambda: int(rng.integers(0, 256)),
                     'bool': lambda: bool(rng.integers(0, 2)),
                     'string': lambda: reason}[kind]()
    out['time_to_overturn_mean'] = math.nan
    return out


@pytest.mark.parametrize('frame, name, reason', [('', 'a', ''), ('d', 'bc', 'x'),
                                                 ('deck', 'gen', 'window not yet full'),
                                                 ('deck_link_7', 'container', 'abc')])
def test_our_cdr_is_what_rclpy_reads_and_writes(frame, name, reason):
    values = _values(len(frame) + len(name), reason)
    data = encode_forecast(1_800_000_000, 123456789, frame, name, values)
    msg = deserialize_message(data, RiskForecast)
    assert (msg.header.stamp.sec, msg.header.stamp.nanosec) == (1_800_000_000, 123456789)
    assert (msg.header.frame_id, msg.object_name) == (frame, name)
    for field, _ in FORECAST_FIELDS:
        got, want = getattr(msg, field), values[field]
        assert got == want or (isinstance(want, float) and math.isnan(want) and math.isnan(got))
    # and rclpy's bytes read back by ours (its padding bytes are not zeroed: compare fields)
    back = decode_forecast(serialize_message(msg))
    mine = decode_forecast(data)
    assert back.keys() == mine.keys()
    assert all(back[k] == mine[k] or back[k] != back[k] for k in back)
    assert back['object_name'] == name and back['frame_id'] == frame
    assert back['p_warning'] == values['p_warning'] and back['validity_reason'] == reason


def test_a_cut_or_corrupt_forecast_is_refused_with_a_reason():
    data = encode_forecast(1, 2, 'deck', 'obj', _values(0, 'ok'))
    with pytest.raises(ForecastDecodeError, match='cut short'):
        decode_forecast(data[:len(data) // 2])
    values = _values(0, 'ok')
    values['p_overturn'] = math.inf
    with pytest.raises(ForecastDecodeError, match='non-finite'):
        decode_forecast(encode_forecast(1, 2, 'deck', 'obj', values))


def test_a_forecast_recorded_before_the_sea_intervals_reads_them_as_nan(monkeypatch):
    """The fields appended after the first recordings (the sea intervals, the bin width)
    read as NaN from a message without them."""
    import rocking_monitor.io.forecast_msg as fm
    values = _values(3, 'ok')
    assert fm.LATER_FIELDS == {f'p_{e}_sea_{s}' for e in ('overturn', 'clearance', 'warning')
                               for s in ('low', 'high')} | {'bin_width'}
    before = [f for f in FORECAST_FIELDS if f[0] not in fm.LATER_FIELDS]
    assert FORECAST_FIELDS[:len(before)] == tuple(before)  # appended, never inserted
    monkeypatch.setattr(fm, 'FORECAST_FIELDS', tuple(before))
    old = encode_forecast(1, 2, 'deck', 'obj', values)
    monkeypatch.undo()
    back = decode_forecast(old)
    assert all(math.isnan(back[name]) for name in fm.LATER_FIELDS)
    assert back['level'] == values['level'] and back['p_warning'] == values['p_warning']
    new = decode_forecast(encode_forecast(1, 2, 'deck', 'obj', values))
    assert all(new[name] == values[name] for name in fm.LATER_FIELDS)
