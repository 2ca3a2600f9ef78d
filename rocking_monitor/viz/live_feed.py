"""The node's live Rerun views, fed from the deck callback without slowing it."""

from __future__ import annotations

import threading
from collections import deque

import numpy as np

from rocking_monitor.viz.recording import open_stream
from rocking_monitor.viz.rerun_log import DeckPlan, StreamLogger, log_forecast_result


class RerunFeed:
    """Live Rerun views fed from the deck callback without slowing it: the callback only
    queues the statuses; a thread logs them five times a second."""

    def __init__(self, objects, mode: str, path: str, draw_rate: float,
                 imu: tuple[float, float, float] = (0.0, 0.0, 0.0)) -> None:
        names = [o.name for o in objects]
        self.rec, self.target = open_stream('rocking_monitor', names, mode, path)
        self._logger = StreamLogger(self.rec, names, [o.block for o in objects],
                                    draw_rate=draw_rate, plan=DeckPlan.of(objects, imu))
        self._queue: deque = deque()
        self._t0: float | None = None
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name='rerun_feed', daemon=True)
        self._thread.start()

    def add(self, t: float, rows: np.ndarray) -> None:
        """Queue the output rows (n, STATUS_COLS; a copy) of the sample at ``t`` [s]."""
        self._queue.append((t, rows))

    def add_forecast(self, result) -> None:
        """Queue a :class:`core.forecast.ForecastResult` (drawn with the next batch)."""
        self._queue.append((None, result))

    def _drain(self) -> None:
        n = len(self._queue)
        if not n:
            return
        for _ in range(n):
            t, rows = self._queue.popleft()
            if t is None:  # a forecast
                self._logger.flush()
                log_forecast_result(self.rec, self._logger.names, rows,
                                    self._t0 if self._t0 is not None else rows.t0)
                continue
            if self._t0 is None:
                self._t0 = t
                self._logger.t0 = t
            self._logger.add(t, rows)
        self._logger.flush()

    def _run(self) -> None:
        while not self._stop.wait(0.2):
            self._drain()

    def close(self) -> None:
        self._stop.set()
        self._thread.join(timeout=5.0)
        self._drain()
        self.rec.flush()

