"""The live recording in a process of its own, so writing the bag never holds the deck
callback: not through the GIL (the MCAP writer builds chunks, CRCs and indexes in Python),
and hardly through the CPU (the writer runs at nice 10, on every core but the first:
io/background.py).

The node's callback only appends its messages to a queue; a sender thread hands what
gathered every ``period`` to the writer process in one pickled batch (C code, the GIL
released while the pipe takes it). The process runs a :class:`mcap_record.Recorder`, so the
files are the same as an in-process recording's. It reports its error and file list back
after each batch.

Crash guarantees: the node queues a flush every second (the writer closes its chunk and
rewrites ``metadata.yaml``), so a kill -9 of both loses at most the last second; a kill -9 of
the node alone loses only what was still queued (one ``period``): the writer sees the pipe
close and finishes the file.
"""

from __future__ import annotations

import multiprocessing
import os
import pathlib
import pickle
import threading
import time
from collections import deque

from rocking_monitor.io.background import keep_off_first_core
from rocking_monitor.io.mcap_record import RELIABLE_QOS, Recorder

NICE = 10
START_TIMEOUT = 30.0  # [s] for the writer process to start and open its file


def _state(rec: Recorder) -> tuple:
    """What the writer tells the node: its error, its files, the messages written."""
    return rec.error, [str(p) for p in rec.paths], rec.messages


def _serve(conn, status, args: tuple, kwargs: dict) -> None:
    """The writer's loop: batches of writes in, the recorder's state out, until the batch
    that says close, or the pipe's end (the node died: finish the file)."""
    import signal
    # a terminal's Ctrl-C reaches the whole process group: the node closes this process
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    keep_off_first_core()
    try:
        os.nice(NICE)
    except OSError:
        pass
    rec = Recorder(*args, **kwargs)
    reported = (rec.error, len(rec.paths))
    status.send(_state(rec))
    closing = False
    while not closing:
        try:
            items = pickle.loads(conn.recv_bytes())
        except (EOFError, OSError):
            break
        for what, *a in items:
            if what == 'write_many':
                rec.write_many(*a[:4], qos=a[4])
            elif what == 'write':
                rec.write(*a[:5], qos=a[5])
            elif what == 'flush':
                rec.flush()
            else:
                closing = True
        now = (rec.error, len(rec.paths))
        if now != reported or closing:
            reported = now
            status.send(_state(rec))
    rec.close()
    try:
        status.send(_state(rec))
    except OSError:
        pass


class ProcessRecorder:
    """A :class:`Recorder` (``args``, ``kwargs`` its own) written by a spawned process.

    The same methods as the recorder, each only queueing: at most ``max_queued`` writes wait
    in the node; beyond that a write is refused and counted in :attr:`refused` (the writer
    does not keep up): never silently, never without bound. ``error``, ``ok`` and ``paths``
    are the writer's, seen one ``period`` after it meets them.
    """

    def __init__(self, *args, max_queued: int = 200_000, period: float = 0.02,
                 **kwargs) -> None:
        self.path = pathlib.Path(args[0] if args else kwargs['path'])
        self.max_queued = max_queued
        self.refused = 0
        self.messages = 0  #: written by the writer, as it last said
        self._error: str | None = None
        self._paths: list[pathlib.Path] = []
        self._queue: deque = deque()
        self._period = period
        self._stop = threading.Event()
        ctx = multiprocessing.get_context('spawn')  # never fork a process with DDS threads
        self._conn, child = ctx.Pipe(duplex=False)[::-1]
        self._status, child_status = ctx.Pipe(duplex=False)
        self._proc = ctx.Process(target=_serve, args=(child, child_status, args, kwargs),
                                 daemon=True, name='rocking_monitor recorder')
        self._proc.start()
        child.close()
        child_status.close()
        if not self._status.poll(START_TIMEOUT):
            self._error = (f'recording to {self.path} failed: the writer process did not '
                           f'start within {START_TIMEOUT:.0f} s')
            self._proc.terminate()
            return
        self._take_status()
        self._thread = threading.Thread(target=self._run, name='recorder', daemon=True)
        self._thread.start()

    def _take_status(self) -> None:
        try:
            while self._status.poll():
                error, paths, self.messages = self._status.recv()
                self._error = error or self._error
                self._paths = [pathlib.Path(p) for p in paths]
        except (EOFError, OSError):
            if self._error is None and self._proc.exitcode not in (None, 0):
                self._error = (f'recording to {self.path} failed: the writer process died '
                               f'(code {self._proc.exitcode})')

    @property
    def ok(self) -> bool:
        return self._error is None

    @property
    def error(self) -> str | None:
        if self._error:
            return self._error
        if self.refused:
            return (f'recording to {self.path} is behind: {self.refused} messages not '
                    'recorded (the disk does not keep up)')
        return None

    @property
    def paths(self) -> list[pathlib.Path]:
        return self._paths

    def _put(self, item: tuple) -> bool:
        if self._error is not None:
            return False
        if len(self._queue) >= self.max_queued:
            self.refused += 1
            return False
        self._queue.append(item)
        return True

    def write(self, topic: str, datatype: str, data: bytes, log_time_ns: int,
              publish_time_ns: int | None = None, qos: str = RELIABLE_QOS) -> bool:
        """Queue one message (see :meth:`Recorder.write`); False if refused."""
        return self._put(('write', topic, datatype, data, log_time_ns, publish_time_ns, qos))

    def write_many(self, topic: str, datatype: str, payloads: list[bytes],
                   log_times_ns: list[int], qos: str = RELIABLE_QOS) -> bool:
        """Queue messages of one topic (see :meth:`Recorder.write_many`)."""
        return self._put(('write_many', topic, datatype, payloads, log_times_ns, qos))

    def flush(self) -> None:
        """Queue a flush (the current chunk closed, metadata.yaml rewritten)."""
        self._put(('flush',))

    def _send(self, closing: bool = False) -> None:
        items = [self._queue.popleft() for _ in range(len(self._queue))]
        if closing:
            items.append(('close',))
        if items:
            try:
                self._conn.send_bytes(pickle.dumps(items, protocol=pickle.HIGHEST_PROTOCOL))
            except (OSError, ValueError) as err:
                if self._error is None:
                    self._error = (f'recording to {self.path} failed: the writer process '
                                   f'is gone ({type(err).__name__}: {err})')
        self._take_status()

    def _run(self) -> None:
        while not self._stop.wait(self._period):
            self._send()

    def close(self, timeout: float = 30.0) -> None:
        """Write what is queued, finish the file and stop the writer."""
        self._stop.set()
        if getattr(self, '_thread', None) is not None:
            self._thread.join(timeout=timeout)
        if self._proc.is_alive():
            self._send(closing=True)
            end = time.monotonic() + timeout
            while self._proc.is_alive() and time.monotonic() < end:
                self._status.poll(0.05)
                self._take_status()
            self._proc.join(timeout=max(0.0, end - time.monotonic()))
            if self._proc.is_alive():
                self._proc.terminate()
                self._error = self._error or (f'recording to {self.path}: the writer did not '
                                              f'finish within {timeout:.0f} s')
        self._take_status()
        self._conn.close()
