"""One MCAP file read as a stream of records, so a truncated file (a crash, a kill -9, a copy
cut short) gives everything up to its last complete record, and says where it stopped.
Every chunk's CRC (and the data section's, where the writer set one) is checked: a corrupt
chunk is reported with its byte range and message time range, its records are not used, and
the rest of the file is read (``check_crc=False`` uses them anyway, for forensic work)."""

from __future__ import annotations

import io
import pathlib
import zlib
from collections.abc import Callable
from dataclasses import dataclass, field

import lz4.frame
import numpy as np
import zstandard
from mcap.data_stream import ReadDataStream
from mcap.exceptions import McapError
from mcap.records import Channel, Chunk, Metadata, Schema

from rocking_monitor.io import cdr
from rocking_monitor.io.bag_files import MAGIC, BagError

_SCHEMA, _CHANNEL, _MESSAGE, _CHUNK, _DATA_END, _FOOTER = 0x03, 0x04, 0x05, 0x06, 0x0F, 0x02
_METADATA = 0x0C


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
