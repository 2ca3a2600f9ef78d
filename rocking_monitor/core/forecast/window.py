"""The forecast's input: bin means of the accepted deck samples over the last window."""

from __future__ import annotations

import math

import numpy as np

from rocking_monitor.core.forecast.settings import ForecastSettings
from rocking_monitor.core.kernels import ensemble as e


class DeckWindow:
    """Bin means of the accepted deck samples over the last ``window`` seconds (a ring)."""

    def __init__(self, settings: ForecastSettings, channels: int) -> None:
        self.dt = settings.dt
        self.channels = channels
        rows = int(math.ceil(settings.window / settings.dt)) + 2
        self._acc = np.zeros(2 * channels + 2)
        self._bins = np.full((rows, channels + 1), math.nan)
        self._index = np.full(rows, -1, dtype=np.int64)
        self._head = np.zeros(1, dtype=np.int64)
        self._wanted = int(round(settings.window / settings.dt))
        self.origin: float | None = None  # [s] the first sample's stamp: bins start there

    def add(self, ts: np.ndarray, xs: np.ndarray) -> None:
        """Samples ``ts`` (m,) [s] and their channels ``xs`` (m, q)."""
        if self.origin is None:
            if ts.shape[0] == 0:
                return
            self.origin = float(ts[0])
        e.bin_samples(ts, xs, self.dt, self.origin, self._acc, self._bins, self._index,
                      self._head)

    def recent(self) -> tuple[np.ndarray, np.ndarray, bool]:
        """``(bins, within_var, gaps)``: the closed bins since the last gap (oldest first,
        at most ``window`` seconds), the within-bin variance summed over channels, and
        whether a gap cut the window short."""
        closed = int(self._head[0])
        rows = self._bins.shape[0]
        take = min(closed, self._wanted, rows)
        order = [(closed - take + j) % rows for j in range(take)]
        bins = self._bins[order]
        bad = np.flatnonzero(np.isnan(bins[:, 0]))
        gaps = bad.size > 0
        if gaps:
            bins = bins[bad[-1] + 1:]
        return bins[:, :self.channels].copy(), bins[:, self.channels].copy(), gaps

    @property
    def last_bin_time(self) -> float:
        """Centre [s] of the newest closed bin."""
        closed = int(self._head[0])
        row = (closed - 1) % self._bins.shape[0]
        return (self.origin or 0.0) + (float(self._index[row]) + 0.5) * self.dt
