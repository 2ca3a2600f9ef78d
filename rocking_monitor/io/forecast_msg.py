"""CDR of ``rocking_monitor_msgs/msg/RiskForecast`` (no ROS runtime needed), written and read
by field list: the node and the replay send the same bytes, and bags are read back by it.

The fields after header and object name are :data:`FORECAST_FIELDS`, in message order; a test
checks them against ``msg/RiskForecast.msg`` and against rclpy's deserialization.
"""

from __future__ import annotations

import math
import struct

from rocking_monitor.core.forecast import ForecastAlertSettings, ForecastResult, forecast_level
from rocking_monitor.io.cdr import cdr_string

FORECAST_TYPE = 'rocking_monitor_msgs/msg/RiskForecast'
FORECAST_FIELDS = (
    ('horizon', 'float64'), ('members', 'uint32'), ('window', 'float64'),
    ('model_order', 'uint32'),
    ('p_overturn', 'float64'), ('p_overturn_low', 'float64'), ('p_overturn_high', 'float64'),
    ('p_clearance', 'float64'), ('p_clearance_low', 'float64'),
    ('p_clearance_high', 'float64'),
    ('p_warning', 'float64'), ('p_warning_low', 'float64'), ('p_warning_high', 'float64'),
    ('theta_norm_max_median', 'float64'), ('theta_norm_max_p95', 'float64'),
    ('slide_max_median', 'float64'), ('slide_max_p95', 'float64'),
    ('time_to_overturn_mean', 'float64'),
    ('valid', 'bool'), ('validity', 'uint32'), ('validity_reason', 'string'),
    ('level', 'uint8'),
    ('p_overturn_sea_low', 'float64'), ('p_overturn_sea_high', 'float64'),
    ('p_clearance_sea_low', 'float64'), ('p_clearance_sea_high', 'float64'),
    ('p_warning_sea_low', 'float64'), ('p_warning_sea_high', 'float64'),
    ('bin_width', 'float64'),
)
# fields added after the first recordings: a message without them (an older recording) reads
# them as NaN
LATER_FIELDS = frozenset(name for name, _ in FORECAST_FIELDS[-7:])
_FORMAT = {'float64': ('<d', 8), 'uint32': ('<I', 4), 'uint8': ('<B', 1), 'bool': ('<?', 1)}


def forecast_values(result: ForecastResult, i: int, alerts: ForecastAlertSettings) -> dict:
    """The message's fields for object ``i`` of ``result``."""
    o = result.objects[i]
    return {
        'horizon': result.horizon, 'members': result.members, 'window': result.window_used,
        'model_order': result.order,
        'p_overturn': o.p_overturn, 'p_overturn_low': o.p_overturn_interval[0],
        'p_overturn_high': o.p_overturn_interval[1],
        'p_clearance': o.p_clearance, 'p_clearance_low': o.p_clearance_interval[0],
        'p_clearance_high': o.p_clearance_interval[1],
        'p_warning': o.p_warning, 'p_warning_low': o.p_warning_interval[0],
        'p_warning_high': o.p_warning_interval[1],
        'theta_norm_max_median': o.theta_norm_max_median,
        'theta_norm_max_p95': o.theta_norm_max_p95,
        'slide_max_median': o.slide_max_median, 'slide_max_p95': o.slide_max_p95,
        'time_to_overturn_mean': o.time_to_overturn_mean,
        'valid': result.valid, 'validity': result.validity,
        'validity_reason': result.reason, 'level': forecast_level(o, alerts, result),
        'p_overturn_sea_low': o.p_overturn_sea_interval[0],
        'p_overturn_sea_high': o.p_overturn_sea_interval[1],
        'p_clearance_sea_low': o.p_clearance_sea_interval[0],
        'p_clearance_sea_high': o.p_clearance_sea_interval[1],
        'p_warning_sea_low': o.p_warning_sea_interval[0],
        'p_warning_sea_high': o.p_warning_sea_interval[1],
        'bin_width': result.bin_width,
    }


def _string(text: str, data: bytearray) -> None:
    data += cdr_string(text, len(data))


def encode_forecast(sec: int, nanosec: int, frame_id: str, object_name: str,
                    values: dict) -> bytes:
    """CDR of one RiskForecast (``values``: every field of :data:`FORECAST_FIELDS`)."""
    data = bytearray(struct.pack('<iI', sec, nanosec))  # positions count after encapsulation
    _string(frame_id, data)
    _string(object_name, data)
    for name, kind in FORECAST_FIELDS:
        if kind == 'string':
            _string(values[name], data)
            continue
        fmt, size = _FORMAT[kind]
        data += b'\x00' * ((-len(data)) % size)
        data += struct.pack(fmt, values[name])
    return b'\x00\x01\x00\x00' + bytes(data)


class ForecastDecodeError(ValueError):
    """A RiskForecast payload that cannot be read (cut short or malformed)."""


def decode_forecast(payload: bytes) -> dict:
    """The fields of a RiskForecast payload, with ``sec``, ``nanosec``, ``t`` [s],
    ``frame_id`` and ``object_name``. ForecastDecodeError if it cannot be read."""
    data = memoryview(payload)[4:]
    pos = 0

    def take(size: int) -> memoryview:
        nonlocal pos
        if pos + size > len(data):
            raise ForecastDecodeError(f'RiskForecast cut short at byte {pos + 4} of '
                                      f'{len(payload)}')
        out = data[pos:pos + size]
        pos += size
        return out

    def string() -> str:
        nonlocal pos
        pos += (-pos) % 4
        n = struct.unpack('<I', take(4))[0]
        raw = bytes(take(n))
        if n == 0 or raw[-1] != 0:
            raise ForecastDecodeError('RiskForecast string is not NUL-terminated')
        return raw[:-1].decode(errors='replace')

    sec, nanosec = struct.unpack('<iI', take(8))
    out = {'sec': sec, 'nanosec': nanosec, 't': sec + nanosec * 1e-9, 'frame_id': string(),
           'object_name': string()}
    for name, kind in FORECAST_FIELDS:
        if kind == 'string':
            out[name] = string()
            continue
        fmt, size = _FORMAT[kind]
        pos += (-pos) % size
        if name in LATER_FIELDS and pos >= len(data):
            out[name] = math.nan  # an older recording's message ends before them
            continue
        out[name] = struct.unpack(fmt, take(size))[0]
    if not all(math.isfinite(out[n]) for n, k in FORECAST_FIELDS
               if k == 'float64' and n != 'time_to_overturn_mean' and n not in LATER_FIELDS):
        raise ForecastDecodeError('RiskForecast holds a non-finite probability or figure')
    return out
