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

import math
import struct

import numpy as np
from numba import njit

from rocking_monitor.core.state_fields import PLANAR_FIELDS, STATE_FIELDS, TYPE_SIZE

MESSAGE_OPCODE = 0x05
IMU = 0
ACCEL_STAMPED = 1
DECK_TYPES = {'sensor_msgs/msg/Imu': IMU, 'geometry_msgs/msg/AccelStamped': ACCEL_STAMPED}
# the node's input_type parameter -> the deck message type it subscribes to
INPUT_TYPES = {'imu': 'sensor_msgs/msg/Imu', 'accel': 'geometry_msgs/msg/AccelStamped'}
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


def header_frame_id(payload: bytes) -> bytes:
    """The ``header.frame_id`` of a CDR message that starts with a ``std_msgs/Header`` (its
    bytes, without the NUL; empty when absent or cut short)."""
    if len(payload) < 16:
        return b''
    n = int.from_bytes(payload[12:16], 'little')
    return payload[16:15 + n] if n > 1 else b''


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


def cdr_string(text: str, pos: int) -> bytes:
    """The one CDR string writer: a string at payload offset ``pos`` (counted after the
    encapsulation header), as pad to 4, u32 length (with the NUL), the bytes, NUL."""
    raw = text.encode() + b'\x00'
    return b'\x00' * ((-pos) % 4) + struct.pack('<I', len(raw)) + raw


# RockingState's fields after header and object_name (the output-row contract), as the
# compiled writer and reader take them: kind 0 uint8, 1 uint32, 2 float64; size; column.
_KIND_CODE = {'uint8': 0, 'uint32': 1, 'float64': 2}
FIELD_KINDS = np.array([_KIND_CODE[kind] for _, kind, _ in STATE_FIELDS], dtype=np.int64)
FIELD_SIZES = np.array([TYPE_SIZE[kind] for _, kind, _ in STATE_FIELDS], dtype=np.int64)
FIELD_COLS = np.array([col for _, _, col in STATE_FIELDS], dtype=np.int64)


class _Payload:
    """A CDR payload under construction; positions count from after the encapsulation
    header, where CDR's alignment is measured from."""

    def __init__(self) -> None:
        self.data = bytearray()

    @property
    def pos(self) -> int:
        return len(self.data)

    def align(self, n: int) -> None:
        self.data += b'\x00' * ((-len(self.data)) % n)

    def stamp(self) -> int:
        """A zero ``builtin_interfaces/Time``; its position."""
        self.align(4)
        at = self.pos
        self.data += b'\x00' * 8
        return at

    def string(self, text: str) -> None:
        self.data += cdr_string(text, self.pos)

    def u32(self, value: int) -> None:
        self.align(4)
        self.data += struct.pack('<I', value)

    def state(self, frame_id: str, object_name: str) -> tuple[int, list[int]]:
        """A zeroed RockingState; the position of its stamp and of each contract field."""
        stamp = self.stamp()
        self.string(frame_id)
        self.string(object_name)
        fields = []
        for size in FIELD_SIZES.tolist():
            self.align(size)
            fields.append(self.pos)
            self.data += b'\x00' * size
        return stamp, fields

    def message(self) -> np.ndarray:
        return np.frombuffer(b'\x00\x01\x00\x00' + bytes(self.data), dtype=np.uint8).copy()


@_jit
def _put(buf, p, value, nbytes):
    v = np.int64(value)
    for j in range(nbytes):
        buf[p + j] = (v >> (8 * j)) & 0xFF


@_jit
def write_states(buf, stamp_pos, field_pos, kinds, cols, rows, sec, nsec):
    """Write a stamp ``sec, nsec`` at each of ``stamp_pos`` and object ``i``'s output row
    ``rows[i]`` at ``field_pos[i]`` (absolute offsets into ``buf``, one per contract field
    of kind ``kinds[j]`` from column ``cols[j]``). The contract comes in as arguments, not
    globals: numba's cache would keep globals of another file as they were."""
    scratch = np.empty(1)
    raw = scratch.view(np.uint8)
    for p in stamp_pos:
        _put(buf, p, sec, 4)
        _put(buf, p + 4, nsec, 4)
    for i in range(field_pos.shape[0]):
        for j in range(field_pos.shape[1]):
            v = rows[i, cols[j]]
            p = field_pos[i, j]
            kind = kinds[j]
            if kind == 2:
                scratch[0] = v
                buf[p:p + 8] = raw
            elif math.isfinite(v):
                _put(buf, p, v, 1 if kind == 0 else 4)


@_jit
def write_state_series(template, stamp_pos, field_pos, kinds, cols, rows, sec, nsec):
    """One object's RockingState at each of ``m`` samples: ``(m, len(template))`` bytes from
    its ``rows`` (m, STATUS_COLS) and stamps ``sec, nsec`` (m,)."""
    m = rows.shape[0]
    out = np.empty((m, template.shape[0]), dtype=np.uint8)
    for k in range(m):
        out[k, :] = template
        write_states(out[k], stamp_pos, field_pos, kinds, cols, rows[k:k + 1], sec[k],
                     nsec[k])
    return out


class StateMessages:
    """The RockingState messages of a fixed set of objects in one frame, serialized once and
    refilled in place by compiled code at every sample: one message per object
    (:meth:`each`) or one ``RockingStateArray`` of all (:meth:`array`)."""

    def __init__(self, frame_id: str, names: list[str]) -> None:
        self.frame_id, self.names = frame_id, list(names)
        self._each = []
        for name in self.names:
            w = _Payload()
            stamp, fields = w.state(frame_id, name)
            self._each.append((w.message(), np.array([stamp + 4], dtype=np.int64),
                               np.array([fields], dtype=np.int64) + 4))
        # every object's message back to back, so one compiled call refills them all
        sizes = [len(m) for m, _, _ in self._each]
        self._bounds = np.concatenate([[0], np.cumsum(sizes)]).tolist()
        self._all = np.concatenate([m for m, _, _ in self._each])
        self._all_stamps = np.concatenate([st + a for (_, st, _), a in
                                           zip(self._each, self._bounds)])
        self._all_fields = np.vstack([f + a for (_, _, f), a in zip(self._each, self._bounds)])
        w = _Payload()
        stamps = [w.stamp()]
        w.string(frame_id)
        w.u32(len(self.names))
        fields = []
        for name in self.names:
            stamp, pos = w.state(frame_id, name)
            stamps.append(stamp)
            fields.append(pos)
        self._array = w.message()
        self._array_stamps = np.array(stamps, dtype=np.int64) + 4
        self._array_fields = np.array(fields, dtype=np.int64).reshape(len(self.names), -1) + 4

    def template(self, i: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Object ``i``'s zeroed message, its stamp position and field positions (1, F)."""
        return self._each[i]

    def each(self, rows: np.ndarray, sec: int, nsec: int) -> list[bytes]:
        """One RockingState per object from the output rows (n, STATUS_COLS)."""
        write_states(self._all, self._all_stamps, self._all_fields, FIELD_KINDS, FIELD_COLS,
                     rows, sec, nsec)
        raw, b = self._all, self._bounds
        return [raw[b[i]:b[i + 1]].tobytes() for i in range(len(self.names))]

    def array(self, rows: np.ndarray, sec: int, nsec: int) -> bytes:
        """One RockingStateArray of every object from the output rows (n, STATUS_COLS)."""
        write_states(self._array, self._array_stamps, self._array_fields, FIELD_KINDS,
                     FIELD_COLS, rows, sec, nsec)
        return self._array.tobytes()

    def series(self, i: int, rows: np.ndarray, sec: np.ndarray, nsec: np.ndarray
               ) -> np.ndarray:
        """Object ``i``'s messages at many samples (rows (m, STATUS_COLS)); (m, L) bytes."""
        buf, stamp, fields = self._each[i]
        return write_state_series(buf, stamp, fields, FIELD_KINDS, FIELD_COLS,
                                  np.ascontiguousarray(rows),
                                  np.ascontiguousarray(sec, dtype=np.int64),
                                  np.ascontiguousarray(nsec, dtype=np.int64))

    def array_series(self, rows: np.ndarray, sec: np.ndarray, nsec: np.ndarray
                     ) -> list[bytes]:
        """The RockingStateArray at many samples (rows (m, n, STATUS_COLS))."""
        return [self.array(rows[k], int(sec[k]), int(nsec[k])) for k in range(rows.shape[0])]


def encode_alert(sec: int, nanosec: int, frame_id: str, object_name: str, level: int,
                 previous_level: int, changed: bool, reason: str, energy_ratio: float,
                 theta_norm: float, net_slide: float, clearance: float) -> bytes:
    """CDR of a ``rocking_monitor_msgs/msg/RiskAlert``."""
    pos = 8
    frame = cdr_string(frame_id, pos)
    pos += len(frame)
    name = cdr_string(object_name, pos)
    pos += len(name)
    small = struct.pack('<BB?', level, previous_level, changed)
    pos += 3
    why = cdr_string(reason, pos)
    pos += len(why)
    pad = b'\x00' * ((-pos) % 8)
    return (b'\x00\x01\x00\x00' + struct.pack('<iI', sec, nanosec) + frame + name + small + why
            + pad + struct.pack('<4d', energy_ratio, theta_norm, net_slide, clearance))


# Columns of decode_states' output: stamp, where the object name is, then the contract's
# fields in their order (ROW_FIELDS + j for STATE_FIELDS[j]).
ROW_SEC, ROW_NANOSEC, ROW_NAME_START, ROW_NAME_LEN, ROW_OK, ROW_FIELDS = range(6)
STATE_COLS = ROW_FIELDS + len(STATE_FIELDS)


@_jit
def _decode_states(buf, starts, lengths, kinds, sizes, required, out):
    scratch = np.empty(1)
    raw = scratch.view(np.uint8)
    for k in range(starts.shape[0]):
        r = out[k]
        s = starts[k]
        n = lengths[k]
        if not _payload(buf, r, ROW_OK, s, n, 24):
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
        complete = True
        for j in range(kinds.shape[0]):
            if j == required and 4 + pos == n:
                # a recording from before the later fields: they are absent, not cut off
                r[ROW_FIELDS + j:] = np.nan
                break
            size = sizes[j]
            pos = (pos + size - 1) // size * size
            if 4 + pos + size > n:
                complete = False
                break
            kind = kinds[j]
            if kind == 0:
                r[ROW_FIELDS + j] = buf[b + pos]
            elif kind == 1:
                r[ROW_FIELDS + j] = _u32(buf, b + pos)
            else:
                raw[:] = buf[b + pos:b + pos + 8]
                r[ROW_FIELDS + j] = scratch[0]
            pos += size
        if not complete:
            r[ROW_FIELDS:] = np.nan
            continue
        r[ROW_SEC] = np.int32(_u32(buf, b))
        r[ROW_NANOSEC] = _u32(buf, b + 4)
        r[ROW_NAME_START] = name_start
        r[ROW_NAME_LEN] = max(name_len - 1, 0)
        r[ROW_OK] = 1.0


def decode_states(buf: np.ndarray, starts: np.ndarray, lengths: np.ndarray,
                  out: np.ndarray) -> None:
    """Decode RockingState messages into ``out`` (STATE_COLS); the object name is left in
    ``buf`` at ``ROW_NAME_START`` (absolute offset) with ``ROW_NAME_LEN`` bytes (no NUL).
    A message that ends after the planar fields (a recording from before the second plane)
    is read with the later fields NaN."""
    _decode_states(buf, starts, lengths, FIELD_KINDS, FIELD_SIZES, PLANAR_FIELDS, out)


def encode_string_msg(text: str) -> bytes:
    """A ``std_msgs/msg/String`` in little-endian CDR."""
    return b'\x00\x01\x00\x00' + cdr_string(text, 0)


def decode_string_msg(payload: bytes) -> str:
    """The text of a ``std_msgs/msg/String`` (little-endian CDR); ValueError if damaged."""
    if len(payload) < 8 or payload[1] != 1:
        raise ValueError('not a little-endian CDR string message')
    n = struct.unpack_from('<I', payload, 4)[0]
    if n < 1 or 8 + n > len(payload):
        raise ValueError('string length runs past the message')
    return payload[8:8 + n - 1].decode()
