"""The forecast's own process, so an update (seconds of compiled work) never holds the deck
callback: not through the GIL, and not through the CPU either, since the process runs under
Linux's SCHED_IDLE policy (only on CPU time nothing else wants; nice 19 where that policy is
not available), on every core but the first (io/background.py) with a thread for each.

The node hands it a :class:`core.forecast.ForecastJob` when one is due and it is idle, and
picks the :class:`core.forecast.ForecastResult` up from a timer. The result is the same as a
replay's (members are seeded per index; thread count does not matter).
"""

from __future__ import annotations

import multiprocessing
import os
import threading
import time

from rocking_monitor.core.forecast import ForecastJob, ForecastResult
from rocking_monitor.io.background import keep_off_first_core, set_for_every_thread

NICE = 19


def default_threads() -> int:
    """Every core this process may use but one (at least one)."""
    try:
        cores = len(os.sched_getaffinity(0))
    except AttributeError:  # not Linux
        cores = os.cpu_count() or 1
    return max(1, cores - 1)


def _lowest_priority() -> None:
    """SCHED_IDLE for this process's threads and those it starts (bench_forecast: with nice 10
    the node's callback p99 went from 1.3 to 5.3 ms while an update ran; see there)."""
    try:
        set_for_every_thread(lambda tid: os.sched_setscheduler(tid, os.SCHED_IDLE,
                                                               os.sched_param(0)))
        return
    except (AttributeError, OSError):
        pass
    try:
        os.nice(NICE)
    except OSError:
        pass


def _warm() -> None:
    """Load (or compile) the forecast's kernels now, at the lowest priority, while the node
    starts: loaded at the first job instead, with the process's start-up, they took a core
    for a second of the run (bench_node: the deck's p99 rose from 1.7 to 6 ms around the
    first forecast)."""
    from rocking_monitor.core import Block
    from rocking_monitor.core.monitor import Monitor, MonitoredObject
    from rocking_monitor.io.warm_up import warm_forecast
    try:
        warm_forecast(Monitor([MonitoredObject('warm', Block(1.0, 4.0))]))
    except Exception:  # noqa: BLE001 - a real job meets the same error and reports it
        pass


def _serve(conn, threads: int) -> None:
    """The worker's loop: a job in, a result (or an error text) out, until None or EOF."""
    import signal
    # a terminal's Ctrl-C reaches the whole process group: the node ends this process
    # itself (None, or terminate), so the worker must not die mid-job with a traceback
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    keep_off_first_core()  # before numba starts its threads: they keep to the same cores
    _lowest_priority()
    import numba

    from rocking_monitor.core.forecast import compute_forecast
    numba.set_num_threads(max(1, min(threads, numba.config.NUMBA_NUM_THREADS)))
    _warm()
    while True:
        try:
            job = conn.recv()
        except (EOFError, OSError):
            return
        if job is None:
            return
        start = time.perf_counter()
        try:
            result = compute_forecast(job)
            conn.send(('ok', result, time.perf_counter() - start))
        except Exception as err:  # reported to the node, which shows it in /diagnostics
            conn.send(('error', f'{type(err).__name__}: {err}', time.perf_counter() - start))


class ForecastWorker:
    """One forecast at a time in a spawned process (started by :meth:`start`, or again at
    a job when it died)."""

    def __init__(self, threads: int = 0) -> None:
        self.threads = threads or default_threads()
        self._proc = None
        self._conn = None
        self._sender: threading.Thread | None = None
        self.busy = False
        self.restarts = 0  #: times the process had to be started again
        self.error: str | None = None
        self.last_seconds = float('nan')  # compute time of the last forecast [s]

    def start(self) -> None:
        """Start the process now (the node does, before the deck comes: its start-up and
        the kernels' loading never meet the deck callback); idempotent."""
        if self._proc is None or not self._proc.is_alive():
            self._start()

    def _start(self) -> None:
        ctx = multiprocessing.get_context('spawn')  # never fork a process with DDS threads
        self._conn, child = ctx.Pipe()
        self._proc = ctx.Process(target=_serve, args=(child, self.threads), daemon=True,
                                 name='rocking_monitor forecast')
        self._proc.start()
        child.close()

    def submit(self, job: ForecastJob) -> bool:
        """Hand a job over; False (and nothing sent) while the last one is still running."""
        if self.busy:
            return False
        if self._proc is None or not self._proc.is_alive():
            if self._proc is not None:
                self.restarts += 1
                self._conn.close()
            self._start()
        # a job (the window's fine bins, about 1 MB) is more than the pipe's buffer: sent from
        # the caller, the deck callback would wait for the idle-priority process to read it
        self.busy = True
        self._sender = threading.Thread(target=self._send, args=(self._conn, job), daemon=True,
                                        name='rocking_monitor forecast send')
        self._sender.start()
        return True

    def _send(self, conn, job: ForecastJob) -> None:
        try:
            conn.send(job)
        except (OSError, ValueError):
            pass  # the process died: poll() sees it and says so

    def poll(self) -> ForecastResult | None:
        """The finished result, if any (errors go to :attr:`error`)."""
        if not self.busy:
            return None
        if self._sender is not None and self._sender.is_alive():
            if not self._proc.is_alive():
                self._sender.join(timeout=1.0)
            else:
                return None
        try:
            if not self._conn.poll():
                if not self._proc.is_alive():
                    self.busy = False
                    self.error = (f'forecast process died (code {self._proc.exitcode}) '
                                  'during an update')
                return None
            status, value, seconds = self._conn.recv()
        except (EOFError, OSError) as err:
            self.busy = False
            self._proc.join(timeout=1.0)
            self.error = (f'forecast process died (code {self._proc.exitcode}) during an '
                          f'update ({type(err).__name__})')
            return None
        self.busy = False
        self.last_seconds = seconds
        if status != 'ok':
            self.error = f'forecast failed: {value}'
            return None
        self.error = None
        return value

    def close(self) -> None:
        if self._proc is None:
            return
        if self._sender is not None:
            self._sender.join(timeout=2.0)
        try:
            self._conn.send(None)
        except (OSError, ValueError):
            pass
        self._proc.join(timeout=2.0)
        if self._proc.is_alive():
            self._proc.terminate()
            self._proc.join(timeout=2.0)
        self._conn.close()
        self._proc = None
