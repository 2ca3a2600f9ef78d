"""The readers of a bag (:mod:`.bag_files`) through the record stream (:mod:`.mcap_stream`):
its topics, the deck motion of one topic, and the monitor's states and forecasts.

A truncated file gives everything up to its last complete record, a corrupt chunk is
skipped and reported (:mod:`.mcap_stream`); every problem a user can cause raises
:class:`~rocking_monitor.io.bag_files.BagError`, naming the file and what is accepted.
"""

from __future__ import annotations

import pathlib
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from mcap.exceptions import McapError
from mcap.reader import make_reader

from rocking_monitor.core import codes as c
from rocking_monitor.core import layout as lay
from rocking_monitor.core.state_fields import FIELD_COLUMN, STATE_FIELDS
from rocking_monitor.io import cdr
from rocking_monitor.io.bag_files import BagError, bag_files
from rocking_monitor.io.forecast_msg import FORECAST_TYPE, ForecastDecodeError, decode_forecast
from rocking_monitor.io.mcap_stream import FileWalk, walk

ACCEPTED_TYPES = tuple(cdr.DECK_TYPES)


@dataclass
class Topic:
    name: str
    datatype: str
    count: int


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
    topics, problems = list_topics(path, check_crc)
    try:
        chosen = pick_deck_topic(topics, topic)
    except BagError as err:
        if not problems:
            raise
        # a file cut short before its deck messages: say so, not only that none are there
        raise BagError(f'{err}; the bag is damaged: {"; ".join(problems)}') from None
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
    ``rows`` (m, STATUS_COLS), the monitor's output rows as the messages carry them (every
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
            ok = out[:, cdr.ROW_OK] == 1.0
            out = out[ok]
            names.extend(buf[int(a):int(a) + int(n)].tobytes() for a, n in
                         out[:, [cdr.ROW_NAME_START, cdr.ROW_NAME_LEN]].tolist())
            blocks.append(out)

    problems = _walk_files(files, take, check_crc=check_crc)
    if not blocks:
        raise BagError(f'no readable state messages on {chosen!r}')
    rows = np.concatenate(blocks)
    labels = np.array(names, dtype=object)
    result = {}
    for raw in dict.fromkeys(names):
        sel = rows[labels == raw]
        t = sel[:, cdr.ROW_SEC] + sel[:, cdr.ROW_NANOSEC] * 1e-9
        out_rows = np.full((sel.shape[0], lay.STATUS_COLS), np.nan)
        out_rows[:, lay.STATUS_T] = t
        for j, (_, _, col) in enumerate(STATE_FIELDS):
            out_rows[:, col] = sel[:, cdr.ROW_FIELDS + j]
        planar = np.isnan(out_rows[:, lay.STATUS_MODE_ACROSS])  # recorded before the 2nd plane
        out_rows[planar, lay.STATUS_MODE_ACROSS] = c.ACROSS_NOT_MODELLED
        out_rows[planar, lay.STATUS_PLANE] = c.PLANE_ALONG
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
