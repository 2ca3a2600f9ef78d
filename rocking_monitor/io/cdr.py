"""Compiled reading of MCAP chunk contents and of the deck messages' CDR, and CDR writing of
``sensor_msgs/Imu`` (no ROS runtime needed).

Replaying an hour of 100 Hz IMU data means 360 000 messages; decoding each in Python would
cost more than running the model on it. So a decompressed chunk is walked by a compiled loop
that finds its message records, and the fields the monitor needs are read from each message's
CDR at their fixed offsets. Layouts (little-endian CDR, encapsulation ``00 01 00 00``; offsets
after those 4 bytes, 8-byte values aligned to 8)::

    std_msgs/Header: int32 sec @0, uint32 nanosec @4, uint32 n @8, frame_id[n] @12
    sensor_msgs/Imu: orientation 4 f64, its covariance 9 f64, angular_velocity 3 f64,
        its covariance 9 f64, linear_acceleration 3 f64, its covariance 9 f64
    geometry_msgs/AccelStamped: accel.linear 3 f64, accel.angular 3 f64

The decoders are checked against rclpy's own deserialization in the tests.
"""

import struct

import numpy as np
from numba import njit

from rocking_monitor.core.kernels.monitor_kernel import STATUS_FLOATS

MESSAGE_OPCODE = 0x05
IMU = 0
ACCEL_STAMPED = 1
DECK_TYPES = {'sensor_msgs/msg/Imu': IMU, 'geometry_msgs/msg/AccelStamped': ACCEL_STAMPED}
# Columns of decode_deck's output.
D_SEC, D_NANOSEC, D_FX, D_FY, D_FZ, D_COV0, D_WX, D_WY, D_WZ, D_OK = range(10)
DECK_COLS = 10

_jit = njit(cache=True, nogil=True)


@_jit
def _u32(buf, o):
    return (np.uint32(buf[o]) | (np.uint32(buf[o + 1]) << 8) | (np.uint32(buf[o + 2]) << 16)
            | (np.uint32(buf[o + 3]) << 24))


@_jit
def _u64(buf, o):
    return np.uint64(_u32(buf, o)) | (np.uint64(_u32(buf, o + 4)) << np.uint64(32))


@_jit
def _f64(buf, o):
    return buf[o:o + 8].copy().view(np.float64)[0]


@_jit
def scan_records(buf):
    """Walk the records of a decompressed chunk (opcode u8, length u64, content).

    Returns ``(msg, other, end)``: ``msg`` (k, 4) int64 rows of channel id, log time [ns],
    data start and data length for each message record; ``other`` (j, 3) rows of opcode,
    content start and length for every other record; ``end`` the offset where a complete
    walk stopped (``len(buf)`` unless the last record is cut short).
    """
    n = buf.shape[0]
    count_msg = 0
    count_other = 0
    o = 0
    while o + 9 <= n:
        length = _u64(buf, o + 1)
        if o + 9 + length > n:
            break
        if buf[o] == MESSAGE_OPCODE:
            count_msg += 1
        else:
            count_other += 1
        o += 9 + np.int64(length)
    msg = np.empty((count_msg, 4), dtype=np.int64)
    other = np.empty((count_other, 3), dtype=np.int64)
    end = o
    o = 0
    i = 0
    j = 0
    while o < end:
        length = np.int64(_u64(buf, o + 1))
        start = o + 9
        if buf[o] == MESSAGE_OPCODE:
            msg[i, 0] = buf[start] | (np.int64(buf[start + 1]) << 8)
            msg[i, 1] = np.int64(_u64(buf, start + 6))
            msg[i, 2] = start + 22
            msg[i, 3] = length - 22
            i += 1
        else:
            other[j, 0] = buf[o]
            other[j, 1] = start
            other[j, 2] = length
            j += 1
        o = start + length
    return msg, other, end


@_jit
def _payload(buf, out_row, ok_col, s, n, min_len):
    """Mark the row undecoded; True when the message is long enough and little-endian CDR."""
    out_row[:] = np.nan
    out_row[ok_col] = 0.0
    return n >= min_len and buf[s] == 0 and buf[s + 1] == 1


@_jit
def decode_deck(buf, starts, lengths, kind, out):
    """Decode deck messages (``kind`` IMU or ACCEL_STAMPED) into ``out`` (DECK_COLS).

    A message that is too short, or not little-endian CDR, gets ``D_OK = 0``.
    """
    for k in range(starts.shape[0]):
        r = out[k]
        s = starts[k]
        n = lengths[k]
        if not _payload(buf, r, D_OK, s, n, 16):
            continue
        b = s + 4
        name_len = np.int64(_u32(buf, b + 8))
        body = 12 + name_len
        body = (body + 7) // 8 * 8
        need = body + (34 * 8 if kind == IMU else 6 * 8)
        if 4 + need > n:
            continue
        r[D_SEC] = np.int32(_u32(buf, b))
        r[D_NANOSEC] = _u32(buf, b + 4)
        if kind == IMU:
            r[D_WX] = _f64(buf, b + body + 13 * 8)
            r[D_WY] = _f64(buf, b + body + 14 * 8)
            r[D_WZ] = _f64(buf, b + body + 15 * 8)
            a = b + body + 25 * 8
            r[D_COV0] = _f64(buf, a + 3 * 8)
        else:
            a = b + body
            r[D_COV0] = 0.0
            r[D_WX] = _f64(buf, a + 3 * 8)
            r[D_WY] = _f64(buf, a + 4 * 8)
            r[D_WZ] = _f64(buf, a + 5 * 8)
        r[D_FX] = _f64(buf, a)
        r[D_FY] = _f64(buf, a + 8)
        r[D_FZ] = _f64(buf, a + 16)
        r[D_OK] = 1.0


def _header(sec: int, nanosec: int, frame_id: str) -> bytes:
    name = frame_id.encode() + b'\x00'
    head = struct.pack('<4siII', b'\x00\x01\x00\x00', sec, nanosec, len(name)) + name
    return head + b'\x00' * ((-(len(head) - 4)) % 8)


def encode_imu(sec: int, nanosec: int, frame_id: str, linear_acceleration: tuple,
               angular_velocity: tuple = (0.0, 0.0, 0.0),
               orientation: tuple = (0.0, 0.0, 0.0, 1.0),
               orientation_covariance0: float = -1.0) -> bytes:
    """CDR of a ``sensor_msgs/msg/Imu`` (covariances zero, "unknown", except
    ``orientation_covariance[0]``: -1 says the orientation is not provided)."""
    cov = (orientation_covariance0,) + (0.0,) * 8
    return _header(sec, nanosec, frame_id) + struct.pack(
        '<4d9d3d9d3d9d', *orientation, *cov, *angular_velocity, *(0.0,) * 9,
        *linear_acceleration, *(0.0,) * 9)


def _string(text: str, pos: int) -> tuple[bytes, int]:
    """CDR string at payload offset ``pos``: pad to 4, u32 length (with NUL), bytes, NUL."""
    raw = text.encode() + b'\x00'
    pad = b'\x00' * ((-pos) % 4)
    return pad + struct.pack('<I', len(raw)) + raw, pos + len(pad) + 4 + len(raw)


STATE_FLOATS = tuple(STATUS_FLOATS)  # RockingState's float64 fields, in order


def state_layout(frame_id: str, object_name: str) -> tuple[bytes, dict[str, int]]:
    """A zeroed ``rocking_monitor_msgs/RockingState`` CDR message for this frame and object,
    and the byte offset of each field (``sec``, ``nanosec``, ``mode``, ``risk_level``,
    ``flags``, the float64 fields, ``impact_count``, ``significant_impact_count``)."""
    off = {'sec': 4, 'nanosec': 8}
    pos = 8
    frame, pos = _string(frame_id, pos)
    name, pos = _string(object_name, pos)
    body = b'\x00\x01\x00\x00' + struct.pack('<iI', 0, 0) + frame + name
    off['mode'], off['risk_level'] = 4 + pos, 4 + pos + 1
    pos += 2
    pos += (-pos) % 4
    off['flags'] = 4 + pos
    pos += 4
    pos += (-pos) % 8
    for field in STATE_FLOATS:
        off[field] = 4 + pos
        pos += 8
    off['impact_count'], off['significant_impact_count'] = 4 + pos, 4 + pos + 4
    pos += 8
    return body + b'\x00' * (4 + pos - len(body)), off


def fill_states(template: bytes, off: dict[str, int],
                columns: dict[str, np.ndarray]) -> np.ndarray:
    """``m`` RockingState messages (rows of a uint8 array) from the template of
    :func:`state_layout` and one array per field."""
    m = len(next(iter(columns.values())))
    out = np.tile(np.frombuffer(template, dtype=np.uint8), (m, 1))
    kinds = {'sec': '<i4', 'nanosec': '<u4', 'mode': 'u1', 'risk_level': 'u1', 'flags': '<u4',
             'impact_count': '<u4', 'significant_impact_count': '<u4'}
    for name, values in columns.items():
        dtype = np.dtype(kinds.get(name, '<f8'))
        raw = np.ascontiguousarray(values, dtype=dtype).view(np.uint8).reshape(m, dtype.itemsize)
        out[:, off[name]:off[name] + dtype.itemsize] = raw
    return out


def encode_alert(sec: int, nanosec: int, frame_id: str, object_name: str, level: int,
                 previous_level: int, changed: bool, reason: str, energy_ratio: float,
                 theta_norm: float, net_slide: float, clearance: float) -> bytes:
    """CDR of a ``rocking_monitor_msgs/msg/RiskAlert``."""
    pos = 8
    frame, pos = _string(frame_id, pos)
    name, pos = _string(object_name, pos)
    small = struct.pack('<BB?', level, previous_level, changed)
    pos += 3
    why, pos = _string(reason, pos)
    pad = b'\x00' * ((-pos) % 8)
    return (b'\x00\x01\x00\x00' + struct.pack('<iI', sec, nanosec) + frame + name + small + why
            + pad + struct.pack('<4d', energy_ratio, theta_norm, net_slide, clearance))


# Columns of decode_states' output (RockingState).
(S_SEC, S_NANOSEC, S_NAME_START, S_NAME_LEN, S_MODE, S_RISK, S_FLAGS, S_FLOATS) = range(8)
S_IMPACTS = S_FLOATS + len(STATE_FLOATS)
S_SIG_IMPACTS = S_IMPACTS + 1
S_OK = S_SIG_IMPACTS + 1
STATE_COLS = S_OK + 1


@_jit
def decode_states(buf, starts, lengths, out):
    """Decode RockingState messages into ``out`` (STATE_COLS); the object name is left in
    ``buf`` at ``S_NAME_START`` (absolute offset) with ``S_NAME_LEN`` bytes (no NUL)."""
    for k in range(starts.shape[0]):
        r = out[k]
        s = starts[k]
        n = lengths[k]
        if not _payload(buf, r, S_OK, s, n, 24):
            continue
        b = s + 4
        pos = 8
        frame_len = np.int64(_u32(buf, b + pos))
        pos += 4 + frame_len
        pos = (pos + 3) // 4 * 4
        if 4 + pos + 4 > n:
            continue
        name_len = np.int64(_u32(buf, b + pos))
        name_start = b + pos + 4
        pos += 4 + name_len
        mode_pos = pos
        pos += 2
        pos = (pos + 3) // 4 * 4
        flags_pos = pos
        pos += 4
        pos = (pos + 7) // 8 * 8
        if 4 + pos + 11 * 8 + 8 > n:
            continue
        r[S_SEC] = np.int32(_u32(buf, b))
        r[S_NANOSEC] = _u32(buf, b + 4)
        r[S_NAME_START] = name_start
        r[S_NAME_LEN] = max(name_len - 1, 0)
        r[S_MODE] = buf[b + mode_pos]
        r[S_RISK] = buf[b + mode_pos + 1]
        r[S_FLAGS] = _u32(buf, b + flags_pos)
        for j in range(11):
            r[S_FLOATS + j] = _f64(buf, b + pos + 8 * j)
        r[S_IMPACTS] = _u32(buf, b + pos + 88)
        r[S_SIG_IMPACTS] = _u32(buf, b + pos + 92)
        r[S_OK] = 1.0


def encode_string_msg(text: str) -> bytes:
    """A ``std_msgs/msg/String`` in little-endian CDR."""
    data = text.encode()
    return b'\x00\x01\x00\x00' + struct.pack('<I', len(data) + 1) + data + b'\x00'


def decode_string_msg(payload: bytes) -> str:
    """The text of a ``std_msgs/msg/String`` (little-endian CDR); ValueError if damaged."""
    if len(payload) < 8 or payload[1] != 1:
        raise ValueError('not a little-endian CDR string message')
    n = struct.unpack_from('<I', payload, 4)[0]
    if n < 1 or 8 + n > len(payload):
        raise ValueError('string length runs past the message')
    return payload[8:8 + n - 1].decode()
