"""rosbag2-compatible MCAP recording: profile ``ros2``, ``ros2msg`` schemas with their full
dependency closure, ``cdr`` messages, zstd chunks, every channel's ``offered_qos_profiles`` in
rosbag2's form, the configuration as metadata.

A path ending in ``.mcap`` (or naming an existing file) is one bare MCAP file (numbered
``<stem>_N.mcap`` when split); any other path is a rosbag2 bag folder:
``<path>/<name>_N.mcap`` and ``<path>/metadata.yaml`` (format 9), rewritten at every flush
and whenever a file closes, so ``ros2 bag info``, ``ros2 bag play`` and rosbags open it.

Messages arrive already CDR-serialized (``rclpy.serialization.serialize_message``), so this
module needs no ROS runtime. A write error (full disk, unwritable path) is caught, remembered
in :attr:`Recorder.error` and stops the recording; the caller keeps monitoring.
"""

from __future__ import annotations

import pathlib
import re
import sys

from mcap.writer import CompressionType, Writer

from rocking_monitor.io.msgs_pkg import PACKAGE, message_texts
from rocking_monitor.io.rosbag2 import BagMetadata, qos_profile, qos_yaml, sensor_profile

_BUILTIN = {'bool', 'byte', 'char', 'float32', 'float64', 'int8', 'uint8', 'int16', 'uint16',
            'int32', 'uint32', 'int64', 'uint64', 'string', 'wstring'}
SENSOR_QOS = qos_yaml([sensor_profile(5)])  # rclpy's sensor-data profile: an IMU driver's
RELIABLE_QOS = qos_yaml([qos_profile(10)])  # rclpy's default publisher profile


def _msg_text(pkg: str, name: str) -> str:
    if pkg == PACKAGE:
        return message_texts()[name]
    for root in [pathlib.Path(sys.prefix) / 'share'] + [pathlib.Path(p) / 'share'
                                                       for p in sys.path if p]:
        path = root / pkg / 'msg' / f'{name}.msg'
        if path.is_file():
            return path.read_text()
    raise FileNotFoundError(f'no definition found for {pkg}/msg/{name}')


def _dependencies(pkg: str, text: str) -> list[str]:
    deps = []
    for line in text.splitlines():
        line = line.split('#', 1)[0].strip()
        if not line or '=' in line.split()[0]:
            continue
        parts = line.split()
        if len(parts) < 2:
            continue
        base = re.sub(r'\[.*\]$', '', parts[0])
        base = re.sub(r'<=\d+$', '', base)
        if base in _BUILTIN or re.match(r'^(w?string)<=\d+$', parts[0]):
            continue
        if base == 'Header':
            base = 'std_msgs/Header'
        if '/' not in base:
            base = f'{pkg}/{base}'
        deps.append(base)
    return deps


def schema_text(datatype: str) -> str:
    """``ros2msg`` schema of ``pkg/msg/Type``: the definition, then each dependency after a
    line of 80 ``=`` and ``MSG: pkg/Type``, as rosbag2 writes it."""
    pkg, _, name = datatype.split('/')
    top = _msg_text(pkg, name)
    parts = [top.rstrip('\n')]
    seen: set[str] = set()
    queue = _dependencies(pkg, top)
    while queue:
        dep = queue.pop(0)
        key = dep.replace('/msg/', '/')
        if key in seen:
            continue
        seen.add(key)
        dpkg, dname = key.split('/')
        text = _msg_text(dpkg, dname)
        parts.append('=' * 80 + f'\nMSG: {dpkg}/{dname}\n' + text.rstrip('\n'))
        queue.extend(_dependencies(dpkg, text))
    return '\n'.join(parts) + '\n'


class Recorder:
    """Writes serialized ROS 2 messages to one MCAP file, or to a numbered series of files
    (``<stem>_0.mcap``, ``<stem>_1.mcap``, ...) when ``split_bytes`` [bytes] or
    ``split_seconds`` [s of log time] is set: each part is a complete MCAP file with its own
    schemas, channels and metadata, and a folder of them reads back as one bag."""

    def __init__(self, path: pathlib.Path | str, metadata: dict[str, str] | None = None,
                 chunk_size: int = 1 << 20, split_bytes: int = 0,
                 split_seconds: float = 0.0) -> None:
        self.path = pathlib.Path(path)
        # a bag folder unless the path names an .mcap file or an existing file (a device)
        is_file = self.path.suffix == '.mcap' or (self.path.exists() and not self.path.is_dir())
        self.folder = None if is_file else self.path
        self.bag = BagMetadata()
        self.error: str | None = None
        self.messages = 0
        self.metadata = {k: str(v) for k, v in (metadata or {}).items()}
        self.chunk_size = chunk_size
        self.split_bytes = int(split_bytes)
        self.split_ns = int(split_seconds * 1e9)
        self.paths: list[pathlib.Path] = []
        self._stream = None
        self._writer = None
        if self.folder is not None and self.folder.is_dir() and (
                (self.folder / 'metadata.yaml').exists() or any(self.folder.glob('*.mcap'))):
            # as ros2 bag record: never write over an earlier recording
            self.error = (f'recording to {self.folder} refused: the folder already holds a '
                          'bag; choose another record_path or move it away')
            return
        self._open(self._part_path(0))

    def _part_path(self, index: int) -> pathlib.Path:
        if self.folder is not None:
            return self.folder / f'{self.folder.name}_{index}.mcap'
        if not (self.split_bytes or self.split_ns):
            return self.path
        return self.path.with_name(f'{self.path.stem}_{index}{self.path.suffix or ".mcap"}')

    def _open(self, path: pathlib.Path) -> None:
        self._channels: dict[str, int] = {}
        self._schemas: dict[str, int] = {}
        self._first_ns: int | None = None
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            self._stream = open(path, 'wb')
            self.paths.append(path)
            self.bag.add_file(path)
            self._writer = Writer(self._stream, chunk_size=self.chunk_size,
                                  compression=CompressionType.ZSTD)
            self._writer.start(profile='ros2', library='rocking_monitor')
            if self.metadata:
                self._writer.add_metadata('rocking_monitor', self.metadata)
            self._write_bag_metadata()
        except OSError as err:
            self._fail(err)

    def _write_bag_metadata(self) -> None:
        if self.folder is not None:
            self.bag.write(self.folder)

    def _maybe_split(self, log_time_ns: int) -> None:
        if self._first_ns is None:
            self._first_ns = log_time_ns
            return
        if ((self.split_bytes and self._stream.tell() >= self.split_bytes)
                or (self.split_ns and log_time_ns - self._first_ns >= self.split_ns)):
            self.close()
            self._open(self._part_path(len(self.paths)))
            self._first_ns = log_time_ns  # the new part starts with this message

    @property
    def ok(self) -> bool:
        return self.error is None

    def _fail(self, err: Exception) -> None:
        self.error = f'recording to {self.path} failed: {err}'
        self._writer = None

    def write(self, topic: str, datatype: str, data: bytes, log_time_ns: int,
              publish_time_ns: int | None = None, qos: str = RELIABLE_QOS) -> bool:
        """Add one CDR message; False once recording has failed."""
        if self._writer is None:
            return False
        try:
            if self.split_bytes or self.split_ns:
                self._maybe_split(log_time_ns)
                if self._writer is None:
                    return False
            channel = self._channels.get(topic)
            if channel is None:
                schema = self._schemas.get(datatype)
                if schema is None:
                    schema = self._writer.register_schema(
                        datatype, 'ros2msg', schema_text(datatype).encode())
                    self._schemas[datatype] = schema
                channel = self._writer.register_channel(
                    topic, 'cdr', schema, metadata={'offered_qos_profiles': qos})
                self._channels[topic] = channel
            self._writer.add_message(channel, log_time=log_time_ns, data=data,
                                     publish_time=publish_time_ns or log_time_ns,
                                     sequence=self.messages)
            self.bag.add_message(topic, datatype, qos, log_time_ns)
            self.messages += 1
            return True
        except (OSError, ValueError) as err:
            self._fail(err)
            return False

    def write_many(self, topic: str, datatype: str, payloads: list[bytes],
                   log_times_ns: list[int], qos: str = RELIABLE_QOS) -> bool:
        """Add many CDR messages of one topic (the replay's bulk path; no splitting check
        between them). False once recording has failed."""
        if not payloads:
            return self.ok
        if self.split_bytes or self.split_ns:
            return all(self.write(topic, datatype, d, t, qos=qos)
                       for d, t in zip(payloads, log_times_ns))
        if not self.write(topic, datatype, payloads[0], log_times_ns[0], qos=qos):
            return False
        channel = self._channels[topic]
        add = self._writer.add_message
        seq = self.messages
        try:
            for data, t in zip(payloads[1:], log_times_ns[1:]):
                add(channel, log_time=t, data=data, publish_time=t, sequence=seq)
                seq += 1
            if len(payloads) > 1:
                self.bag.add_message(topic, datatype, qos, min(log_times_ns[1:]),
                                     len(payloads) - 1, max(log_times_ns[1:]))
        except (OSError, ValueError) as err:
            self._fail(err)
        self.messages = seq
        return self.ok

    def flush(self) -> None:
        """Close the current chunk so everything so far survives a crash."""
        if self._writer is not None and self._stream is not None:
            try:
                self._writer.flush()  # closes the current chunk
                self._stream.flush()
                self._write_bag_metadata()
            except OSError as err:
                self._fail(err)

    def close(self) -> None:
        """Finish the file (summary, index) and close it."""
        if self._writer is not None:
            try:
                self._writer.finish()
                self._write_bag_metadata()
            except OSError as err:
                self._fail(err)
            self._writer = None
        if self._stream is not None:
            try:
                self._stream.close()
            except OSError:
                pass
            self._stream = None
