"""Reading deck motion from a bag: one MCAP file, or a rosbag2 folder (``metadata.yaml`` with
its ``relative_file_paths``, or just ``*.mcap`` files, read in name order).

Files are read as a stream of records, so a truncated file (a crash, a kill -9, a copy cut
short) gives everything up to its last complete record, and the reader says where it stopped.
Every chunk's CRC (and the data section's, where the writer set one) is checked: a corrupt
chunk is reported with its byte range and message time range, its records are not used, and
the rest of the file is read (``check_crc=False`` uses them anyway, for forensic work).
Every problem a user can cause raises :class:`BagError` with a message that names the file and
what is accepted.
"""

from __future__ import annotations

import io
import pathlib
import re
import zlib
from collections.abc import Callable
from dataclasses import dataclass, field

import lz4.frame
import numpy as np
import yaml
import zstandard
from mcap.data_stream import ReadDataStream
from mcap.exceptions import McapError
from mcap.reader import make_reader
from mcap.records import Channel, Chunk, Metadata, Schema

from rocking_monitor.core.kernels import monitor_kernel as mk
from rocking_monitor.core.state_fields import FIELD_COLUMN, STATE_FIELDS
from rocking_monitor.io import cdr
from rocking_monitor.io.forecast_msg import FORECAST_TYPE, ForecastDecodeError, decode_forecast

MAGIC = b'\x89MCAP0\r\n'
_SCHEMA, _CHANNEL, _MESSAGE, _CHUNK, _DATA_END, _FOOTER = 0x03, 0x04, 0x05, 0x06, 0x0F, 0x02
_METADATA = 0x0C
ACCEPTED_TYPES = tuple(cdr.DECK_TYPES)


class BagError(Exception):
    """A bag that cannot be read as asked; the message says why and what is accepted."""


@dataclass
class Topic:
    name: str
    datatype: str
    count: int


@dataclass
class FileWalk:
    """What a streaming pass over one file found."""

    path: pathlib.Path
    channels: dict[int, tuple[str, str]] = field(default_factory=dict)  # id -> (topic, type)
    counts: dict[int, int] = field(default_factory=dict)
    stopped: str | None = None  # why the file ended early, if it did
    corrupt: list[str] = field(default_factory=list)  # chunks skipped (or used) as corrupt

    @property
    def problems(self) -> list[str]:
        return self.corrupt + ([self.stopped] if self.stopped else [])


@dataclass
class DeckRecord:
    """Deck samples of one topic, in recorded order.

    ``stamp_sec``/``stamp_nanosec`` the header stamps, ``t`` [s] = sec + nanosec 1e-9 (as the
    node computes it), ``log_time_ns`` the recording time, ``f`` (m, 3) linear acceleration
    [m/s^2] in the message's frame, ``omega`` (m, 3) the angular part: angular velocity
    [rad/s] for Imu, angular acceleration [rad/s^2] for AccelStamped, ``cov0``
    linear_acceleration_covariance[0]
    (-1: not reported). ``undecodable`` counts messages whose CDR could not be read;
    ``problems`` lists files that ended early, with where; ``raw`` the messages' CDR bytes
    when asked for.
    """

    topic: str
    datatype: str
    stamp_sec: np.ndarray
    stamp_nanosec: np.ndarray
    t: np.ndarray
    log_time_ns: np.ndarray
    f: np.ndarray
    omega: np.ndarray
    cov0: np.ndarray
    undecodable: int
    problems: list[str]
    raw: list[bytes] | None = None

    def __len__(self) -> int:
        return self.t.shape[0]


def _natural(path: pathlib.Path) -> list:
    """Sort key that puts run_2.mcap before run_10.mcap."""
    return [int(p) if p.isdigit() else p for p in re.split(r'(\d+)', path.name)]


def bag_files(path: str | pathlib.Path) -> list[pathlib.Path]:
    """The MCAP files of a bag (a file, or a rosbag2 folder)."""
    path = pathlib.Path(path)
    if not path.exists():
        raise BagError(f'{path}: no such file or folder (expected an .mcap file or a rosbag2 '
                       f'folder)')
    if path.is_file():
        files = [path]
    else:
        meta = path / 'metadata.yaml'
        if meta.is_file():
            try:
                info = yaml.safe_load(meta.read_text())['rosbag2_bagfile_information']
                files = [path / p for p in info['relative_file_paths']]
            except (yaml.YAMLError, KeyError, TypeError) as err:
                raise BagError(f'{meta}: not a rosbag2 metadata file ({err})') from None
            if info.get('storage_identifier', 'mcap') != 'mcap':
                raise BagError(f'{path}: storage {info.get("storage_identifier")!r} is not '
                               f'supported (only mcap; convert sqlite3 bags with '
                               f'`ros2 bag convert`)')
        else:
            files = sorted(path.glob('*.mcap'), key=_natural)
        if not files:
            raise BagError(f'{path}: folder has no metadata.yaml and no .mcap files')
    for f in files:
        if not f.is_file():
            raise BagError(f'{f}: listed in the bag but missing')
        with open(f, 'rb') as stream:
            head = stream.read(len(MAGIC))
        if head != MAGIC:
            raise BagError(f'{f}: not an MCAP file (it does not start with the MCAP magic '
                           f'bytes; accepted: MCAP files and rosbag2 folders of them)')
    return files


def _decompress(chunk: Chunk) -> bytes:
    if chunk.compression == 'zstd':
        return zstandard.ZstdDecompressor().decompress(chunk.data,
                                                        max_output_size=chunk.uncompressed_size)
    if chunk.compression == 'lz4':
        return lz4.frame.decompress(chunk.data)
    if chunk.compression == '':
        return chunk.data
    raise BagError(f'chunk compression {chunk.compression!r} not supported (zstd, lz4, none)')


def _ns_text(ns: int) -> str:
    return f'{ns * 1e-9:.3f} s'


def walk(path: pathlib.Path,
         on_messages: Callable[[FileWalk, np.ndarray, np.ndarray], None] | None = None,
         on_progress: Callable[[int], None] | None = None,
         check_crc: bool = True) -> FileWalk:
    """Stream through one MCAP file. ``on_messages(walk, buf, rows)`` receives each chunk's
    decompressed bytes (uint8) and its message rows (``cdr.scan_records``: channel, log
    time, data start, data length); ``on_progress(bytes_read)`` is called per chunk. A chunk
    whose CRC does not match (or that does not decompress, or whose records run past its
    end) is listed in ``corrupt`` and not passed on, unless ``check_crc`` is False."""
    found = FileWalk(path)
    schemas: dict[int, str] = {}
    stream = open(path, 'rb')
    size = path.stat().st_size
    count = 0
    crc = zlib.crc32(MAGIC)

    def channel(rec: Channel) -> None:
        found.channels[rec.id] = (rec.topic, schemas.get(rec.schema_id, ''))

    def messages(buf: np.ndarray, rows: np.ndarray) -> None:
        nonlocal count
        ids, n = np.unique(rows[:, 0], return_counts=True)
        for i, k in zip(ids.tolist(), n.tolist()):
            found.counts[i] = found.counts.get(i, 0) + k
        count += rows.shape[0]
        if on_messages is not None and rows.shape[0]:
            on_messages(found, buf, rows)

    def chunk(rec: Chunk, start: int, end_byte: int) -> None:
        where = (f'{path}: chunk at bytes {start}-{end_byte} (messages logged '
                 f'{_ns_text(rec.message_start_time)} to {_ns_text(rec.message_end_time)})')
        try:
            data = _decompress(rec)
        except (zstandard.ZstdError, RuntimeError, ValueError) as err:
            found.corrupt.append(f'{where} does not decompress ({err}); its messages were '
                                 'not used')
            return
        if rec.uncompressed_crc and zlib.crc32(data) != rec.uncompressed_crc:
            if check_crc:
                found.corrupt.append(f'{where} is corrupt (CRC mismatch); its messages were '
                                     'not used (--ignore-crc uses them)')
                return
            found.corrupt.append(f'{where} is corrupt (CRC mismatch); used anyway '
                                 '(--ignore-crc)')
        buf = np.frombuffer(data, dtype=np.uint8)
        rows, other, end = cdr.scan_records(buf)
        if end != buf.shape[0]:
            found.corrupt.append(f'{where}: a record runs past the chunk\'s end; its messages '
                                 'were not used')
            return
        for opcode, start, length in other.tolist():
            sub = ReadDataStream(io.BytesIO(data[start:start + length]))
            if opcode == _SCHEMA:
                s = Schema.read(sub)
                schemas[s.id] = s.name
            elif opcode == _CHANNEL:
                channel(Channel.read(sub))
        messages(buf, rows)

    try:
        if stream.read(len(MAGIC)) != MAGIC:
            raise BagError('not an MCAP file')
        while True:
            head = stream.read(9)
            if len(head) < 9:
                raise EOFError('file ends without a footer')
            opcode, length = head[0], int.from_bytes(head[1:], 'little')
            if opcode == _DATA_END:
                body = stream.read(length)
                stored = int.from_bytes(body[:4], 'little') if len(body) >= 4 else 0
                if stored and stored != crc and not found.corrupt:
                    found.corrupt.append(f'{path}: the data section\'s CRC does not match '
                                         '(a record outside the chunks is damaged)')
                break  # the summary section repeats what the data section had
            if opcode == _FOOTER:
                break
            start = stream.tell() - 9
            if length > size - stream.tell():
                raise EOFError(f'record {opcode:#04x} at byte {start} claims {length} bytes, '
                               f'past the end of the file')
            body = stream.read(length)
            if len(body) < length:
                raise EOFError(f'record {opcode:#04x} at byte {start} cut short')
            if 0x10 < opcode < 0x80:  # neither an MCAP record nor a private one (0x80-0xff)
                found.corrupt.append(f'{path}: record at byte {start} has no valid opcode '
                                     f'({opcode:#04x}): damaged; its {length} bytes skipped')
                continue
            crc = zlib.crc32(body, zlib.crc32(head, crc))
            if opcode not in (_SCHEMA, _CHANNEL, _CHUNK, _MESSAGE):
                continue  # indexes, metadata, attachments: not needed here
            sub = ReadDataStream(io.BytesIO(body))
            if opcode == _SCHEMA:
                rec = Schema.read(sub)
                schemas[rec.id] = rec.name
            elif opcode == _CHANNEL:
                channel(Channel.read(sub))
            elif opcode == _CHUNK:
                try:
                    rec = Chunk.read(sub)
                except (McapError, ValueError, KeyError, UnicodeDecodeError) as err:
                    found.corrupt.append(f'{path}: chunk at bytes {start}-{stream.tell()} '
                                         f'has a damaged header ({err}); skipped')
                    continue
                chunk(rec, start, stream.tell())
                if on_progress is not None:
                    on_progress(stream.tell())
            else:
                buf = np.frombuffer(head + body, dtype=np.uint8)
                messages(buf, cdr.scan_records(buf)[0])
    except BagError as err:
        found.stopped = f'{path}: {err} after {count} messages; read up to there'
    except (McapError, EOFError, ValueError, KeyError, OSError, zstandard.ZstdError,
            RuntimeError) as err:
        what = type(err).__name__ + (f': {err}' if str(err) else '')
        found.stopped = (f'{path}: file is truncated or corrupt at byte {stream.tell()} '
                         f'({what}) after {count} complete messages; read up to there')
    finally:
        stream.close()
    return found


def scan_metadata(path: pathlib.Path, name: str, max_records: int = 100000) -> dict | None:
    """The metadata record ``name`` of an MCAP file, found by reading its records from the
    start (so a file that was never finished, without a summary, works too); None when
    there is none. Stops at the data section's end, a damaged record, or ``max_records``."""
    try:
        with open(path, 'rb') as stream:
            if stream.read(len(MAGIC)) != MAGIC:
                return None
            for _ in range(max_records):
                head = stream.read(9)
                if len(head) < 9:
                    return None
                opcode, length = head[0], int.from_bytes(head[1:], 'little')
                if opcode in (_DATA_END, _FOOTER):
                    return None
                if opcode != _METADATA:
                    stream.seek(length, 1)
                    continue
                body = stream.read(length)
                if len(body) < length:
                    return None
                meta = Metadata.read(ReadDataStream(io.BytesIO(body)))
                if meta.name == name:
                    return dict(meta.metadata)
    except (McapError, EOFError, ValueError, KeyError, OSError, UnicodeDecodeError):
        return None
    return None


def _summary_topics(path: pathlib.Path) -> list[Topic] | None:
    """Topics from a finished file's summary section (None when there is none)."""
    try:
        with open(path, 'rb') as stream:
            summary = make_reader(stream).get_summary()
    except (McapError, EOFError, ValueError, KeyError, OSError):
        return None
    if summary is None or summary.statistics is None:
        return None
    counts = summary.statistics.channel_message_counts
    return [Topic(ch.topic, summary.schemas[ch.schema_id].name if ch.schema_id in
                  summary.schemas else '', counts.get(cid, 0))
            for cid, ch in summary.channels.items()]


def list_topics(path: str | pathlib.Path, check_crc: bool = True, verify: bool = False
                ) -> tuple[list[Topic], list[str]]:
    """Every topic of a bag with its type and message count, and the files' problems. A
    finished file's summary is trusted for the counts unless ``verify`` (then every file is
    read through, its CRCs checked, and the counts are of the messages that can be used);
    an unfinished file is always read through."""
    merged: dict[str, Topic] = {}
    problems = []
    for f in bag_files(path):
        topics = None if verify else _summary_topics(f)
        if topics is None:
            found = walk(f, check_crc=check_crc)
            problems.extend(found.problems)
            topics = [Topic(t, d, found.counts.get(cid, 0))
                      for cid, (t, d) in found.channels.items()]
        for t in topics:
            if t.name in merged:
                merged[t.name].count += t.count
            else:
                merged[t.name] = Topic(t.name, t.datatype, t.count)
    return sorted(merged.values(), key=lambda t: t.name), problems


def describe(topics: list[Topic]) -> str:
    return ', '.join(f'{t.name} [{t.datatype}, {t.count} msgs]' for t in topics) or 'none'


def pick_deck_topic(topics: list[Topic], topic: str | None) -> Topic:
    """The deck topic: the one asked for, or the only one of an accepted type."""
    accepted = ' or '.join(ACCEPTED_TYPES)
    if topic is not None:
        match = [t for t in topics if t.name == topic]
        if not match:
            raise BagError(f'topic {topic!r} is not in the bag; topics present: '
                           f'{describe(topics)}')
        if match[0].datatype not in ACCEPTED_TYPES:
            raise BagError(f'topic {topic!r} has type {match[0].datatype}; a deck topic must be '
                           f'{accepted}')
        chosen = match[0]
    else:
        deck = [t for t in topics if t.datatype in ACCEPTED_TYPES]
        if not deck:
            raise BagError(f'no deck topic ({accepted}) in the bag; topics present: '
                           f'{describe(topics)}')
        if len(deck) > 1:
            raise BagError(f'several deck topics: {describe(deck)}; choose one with --topic')
        chosen = deck[0]
    if chosen.count == 0:
        raise BagError(f'topic {chosen.name!r} has no messages (empty bag)')
    return chosen


def _on_topic(found: FileWalk, rows: np.ndarray, topic: str) -> np.ndarray:
    """The message rows (``cdr.scan_records``) of a chunk that belong to ``topic``."""
    wanted = [cid for cid, (t, _) in found.channels.items() if t == topic]
    return rows[np.isin(rows[:, 0], wanted)]


def _walk_files(files: list[pathlib.Path], take, on_progress=None,
                check_crc: bool = True) -> list[str]:
    """Walk every file with ``take`` (see :func:`walk`); ``on_progress(fraction)`` over all
    of them. Returns the files' problems."""
    total = sum(f.stat().st_size for f in files)
    done = 0
    problems = []
    for f in files:
        base = done
        found = walk(f, take, None if on_progress is None else
                     lambda pos, base=base: on_progress((base + pos) / total), check_crc)
        done += f.stat().st_size
        problems.extend(found.problems)
    return problems


def read_deck(path: str | pathlib.Path, topic: str | None = None,
              on_progress: Callable[[float], None] | None = None,
              keep_raw: bool = False, check_crc: bool = True) -> DeckRecord:
    """Read the deck topic of a bag (see :func:`pick_deck_topic`); ``on_progress(fraction)``
    is called as the files are read. Messages that decode to impossible values (a stamp
    before 1970 or past 2106, nanoseconds >= 1e9, a log time before 1970) are not used and
    reported with the corrupt chunks."""
    files = bag_files(path)
    topics, _ = list_topics(path, check_crc)
    chosen = pick_deck_topic(topics, topic)
    kind = cdr.DECK_TYPES[chosen.datatype]
    blocks: list[np.ndarray] = []
    raw: list[bytes] = []

    def take(found: FileWalk, buf: np.ndarray, rows: np.ndarray) -> None:
        sel = _on_topic(found, rows, chosen.name)
        if sel.shape[0]:
            out = np.empty((sel.shape[0], cdr.DECK_COLS + 1))
            cdr.decode_deck(buf, sel[:, 2].copy(), sel[:, 3].copy(), kind, out)
            out[:, cdr.DECK_COLS] = sel[:, 1]
            blocks.append(out)
            if keep_raw:
                raw.extend(buf[s:s + n].tobytes() for s, n in sel[:, 2:4].tolist())

    problems = _walk_files(files, take, on_progress, check_crc)
    rows = np.concatenate(blocks) if blocks else np.empty((0, cdr.DECK_COLS + 1))
    ok = rows[:, cdr.D_OK] == 1.0
    absurd = ok & ~((rows[:, cdr.D_SEC] >= 0.0) & (rows[:, cdr.D_SEC] < 2.0 ** 32)
                    & (rows[:, cdr.D_NANOSEC] >= 0.0) & (rows[:, cdr.D_NANOSEC] < 1e9)
                    & (rows[:, cdr.DECK_COLS] >= 0.0))
    if np.any(absurd):
        first = int(np.flatnonzero(absurd)[0])
        problems.append(f'{int(np.count_nonzero(absurd))} {chosen.name} messages have '
                        f'impossible stamps (the first: sec {rows[first, cdr.D_SEC]:.0f}, '
                        f'nanosec {rows[first, cdr.D_NANOSEC]:.0f}); they were not used')
        ok &= ~absurd
    bad = int(np.count_nonzero(~ok))
    rows = rows[ok]
    raw = [r for r, good in zip(raw, ok) if good] if keep_raw else None
    if rows.shape[0] == 0:
        raise BagError(f'no readable {chosen.datatype} message on {chosen.name!r}'
                       + (f' ({"; ".join(problems)})' if problems else ''))
    sec = rows[:, cdr.D_SEC].astype(np.int64)
    nanosec = rows[:, cdr.D_NANOSEC].astype(np.int64)
    omega = rows[:, [cdr.D_WX, cdr.D_WY, cdr.D_WZ]]
    return DeckRecord(
        topic=chosen.name, datatype=chosen.datatype, stamp_sec=sec, stamp_nanosec=nanosec,
        t=sec + nanosec * 1e-9, log_time_ns=rows[:, cdr.DECK_COLS].astype(np.int64),
        f=rows[:, [cdr.D_FX, cdr.D_FY, cdr.D_FZ]].copy(), omega=omega,
        cov0=rows[:, cdr.D_COV0].copy(), undecodable=bad, problems=problems, raw=raw)


STATE_TYPE = 'rocking_monitor_msgs/msg/RockingState'


@dataclass
class ObjectStates:
    """One object's published states, in recorded order: ``t`` [s] (header stamps) and
    ``rows`` (m, OUT_COLS), the monitor's output rows as the messages carry them (every
    column of the output-row contract, SI units; the others NaN)."""

    name: str
    t: np.ndarray
    rows: np.ndarray

    def field(self, name: str) -> np.ndarray:
        """One RockingState field by its message name, e.g. ``'theta'`` or ``'mode'``."""
        return self.rows[:, FIELD_COLUMN[name]]


def read_states(path: str | pathlib.Path, topic: str | None = None, check_crc: bool = True
                ) -> tuple[dict[str, ObjectStates], list[str]]:
    """The RockingState messages of a bag, per object (the topic defaults to the only one of
    that type), and the files' problems."""
    files = bag_files(path)
    topics, _ = list_topics(path, check_crc)
    states = [t for t in topics if t.datatype == STATE_TYPE and (topic is None or
                                                                  t.name == topic)]
    if not states:
        raise BagError(f'no {STATE_TYPE} topic' + (f' named {topic!r}' if topic else '') +
                       f' in the bag; topics present: {describe(topics)}')
    if len(states) > 1:
        raise BagError(f'several state topics: {describe(states)}; choose one')
    chosen = states[0].name
    blocks: list[np.ndarray] = []
    names: list[bytes] = []

    def take(found: FileWalk, buf: np.ndarray, rows: np.ndarray) -> None:
        sel = _on_topic(found, rows, chosen)
        if sel.shape[0]:
            out = np.empty((sel.shape[0], cdr.STATE_COLS))
            cdr.decode_states(buf, sel[:, 2].copy(), sel[:, 3].copy(), out)
            ok = out[:, cdr.S_OK] == 1.0
            out = out[ok]
            names.extend(buf[int(a):int(a) + int(n)].tobytes() for a, n in
                         out[:, [cdr.S_NAME_START, cdr.S_NAME_LEN]].tolist())
            blocks.append(out)

    problems = _walk_files(files, take, check_crc=check_crc)
    if not blocks:
        raise BagError(f'no readable state messages on {chosen!r}')
    rows = np.concatenate(blocks)
    labels = np.array(names, dtype=object)
    result = {}
    for raw in dict.fromkeys(names):
        sel = rows[labels == raw]
        t = sel[:, cdr.S_SEC] + sel[:, cdr.S_NANOSEC] * 1e-9
        out_rows = np.full((sel.shape[0], mk.OUT_COLS), np.nan)
        out_rows[:, mk.O_T] = t
        for j, (_, _, col) in enumerate(STATE_FIELDS):
            out_rows[:, col] = sel[:, cdr.S_FIELDS + j]
        result[raw.decode()] = ObjectStates(name=raw.decode(), t=t, rows=out_rows)
    return result, problems


def read_forecasts(path: str | pathlib.Path, check_crc: bool = True
                   ) -> tuple[list[dict], list[str]]:
    """The RiskForecast messages of a bag (``io.forecast_msg.decode_forecast`` fields, in
    log order) and the problems: the files' and each message that cannot be read."""
    files = bag_files(path)
    topics, _ = list_topics(path, check_crc)
    chosen = [t.name for t in topics if t.datatype == FORECAST_TYPE]
    out: list[dict] = []
    bad: list[str] = []

    def take(found: FileWalk, buf: np.ndarray, rows: np.ndarray) -> None:
        for name in chosen:
            for s, n in _on_topic(found, rows, name)[:, 2:4].tolist():
                try:
                    out.append(decode_forecast(buf[s:s + n].tobytes()))
                except ForecastDecodeError as err:
                    bad.append(f'{found.path}: {err}')

    problems = _walk_files(files, take, check_crc=check_crc) if chosen else []
    return out, problems + bad
