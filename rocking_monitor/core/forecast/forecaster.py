"""The forecaster beside a monitor: it collects the accepted samples and says when a
forecast is due, and takes the job."""

from __future__ import annotations

import bisect
import collections
import math

import numpy as np

from rocking_monitor.core.forecast.compute import ForecastJob
from rocking_monitor.core.forecast.settings import ForecastSettings
from rocking_monitor.core.forecast.window import DeckWindow
from rocking_monitor.core.monitor import Monitor

SKIPPED_KEPT = 10000  # instants without a forecast remembered (a day at a 10 s period)


class Forecaster:
    """Collects a monitor's accepted samples and says when a forecast is due.

    Feed it every accepted sample (:meth:`add`, in the monitor's units: specific force when
    ``gravity_included``); at each sample ask :meth:`due` and, when it says so, take a
    :meth:`job` before the next sample changes the monitor. The instants are the first
    accepted sample of each ``period`` counted from the first accepted sample, once
    ``min_window`` of input is there.
    """

    def __init__(self, monitor: Monitor, settings: ForecastSettings | None = None,
                 at: list[float] | None = None) -> None:
        self.monitor = monitor
        # explicit instants [s] instead of one per period: the first accepted sample at or
        # after each (offline forecasts at chosen times)
        self._at = None if at is None else sorted(float(x) for x in at)
        self.settings = settings or ForecastSettings()
        ms = monitor.settings
        self.channels = 3 if ms.deck_rotation == 'off' else 6
        self._g = ms.g if ms.gravity_included else 0.0
        self.window = DeckWindow(self.settings, self.channels)
        self._slot: int | None = None
        self._one = np.zeros((1, self.channels))
        self._t = np.zeros(1)
        self._last_t = -math.inf  # [s] the last sample's stamp
        #: times the window started again because the deck's clock stepped back
        self.restarts = 0
        #: ``(t [s], contiguous input [s])`` of the latest instants that had no forecast
        #: because the window held less than ``min_window`` (filling, or cut by a gap)
        self.skipped: collections.deque[tuple[float, float]] = collections.deque(
            maxlen=SKIPPED_KEPT)

    def add(self, t: np.ndarray, f_x: np.ndarray, f_y: np.ndarray, f_z: np.ndarray,
            w_x: np.ndarray | None = None, w_y: np.ndarray | None = None,
            w_z: np.ndarray | None = None) -> None:
        """Accepted samples (arrays of one length, sensor axes as the monitor takes them) in
        stamp order; the window keeps them in deck axes."""
        to_deck = self.monitor.to_deck
        f_x, f_y, f_z = to_deck(*(np.asarray(a, dtype=float) for a in (f_x, f_y, f_z)))
        cols = [f_x, f_y, f_z - self._g]
        if self.channels == 6:
            zeros = np.zeros(np.shape(t))
            cols += to_deck(*(zeros if w is None else np.asarray(w, dtype=float)
                              for w in (w_x, w_y, w_z)))
        xs = np.ascontiguousarray(np.column_stack(cols), dtype=float)
        self._add_in_order(np.ascontiguousarray(t, dtype=float), xs)

    def _add_in_order(self, t: np.ndarray, xs: np.ndarray) -> None:
        """Into the window, which starts again at a stamp at or before the one before it:
        the monitor accepts one only where the deck's clock stepped back (it restarts there
        as after a gap), and the window and the instants start again with it."""
        if not t.size:
            return
        starts = np.flatnonzero(t <= np.concatenate(([self._last_t], t[:-1])))
        for k, (lo, hi) in enumerate(zip(np.r_[0, starts], np.r_[starts, t.size])):
            if k:
                self._start_again()
            if hi > lo:
                self.window.add(t[lo:hi], xs[lo:hi])
        self._last_t = float(t[-1])

    def _start_again(self) -> None:
        self.window = DeckWindow(self.settings, self.channels)
        self._slot = None
        self.restarts += 1

    def add_sample(self, t: float, f_x: float, f_y: float, f_z: float, w_x: float = 0.0,
                   w_y: float = 0.0, w_z: float = 0.0) -> None:
        """One accepted sample, without allocation (the live node's path)."""
        one = self._one
        to_deck = self.monitor.to_deck
        f_x, f_y, f_z = to_deck(f_x, f_y, f_z)
        one[0, 0], one[0, 1], one[0, 2] = f_x, f_y, f_z - self._g
        if self.channels == 6:
            one[0, 3], one[0, 4], one[0, 5] = to_deck(w_x, w_y, w_z)
        self._t[0] = t
        if t <= self._last_t:
            self._start_again()
        self._last_t = t
        self.window.add(self._t, one)

    def due(self, t: float) -> bool:
        """Whether a forecast starts at the accepted sample stamped ``t`` [s] (call after
        :meth:`add` of that sample and its monitor step)."""
        slot = self._slot_of(t)
        if slot == self._slot:
            return False
        self._slot = slot
        if slot < 0 and self._at is not None:  # before the first instant asked for
            return False
        have = self.window.seconds()
        if have >= self.settings.min_window:
            return True
        self.skipped.append((float(t), have))
        return False

    def next_candidate(self, t: np.ndarray) -> int:
        """Index of the first stamp in ``t`` [s] in another period than the last forecast
        instant's (where :meth:`due` may say yes), or -1."""
        if self._slot is None:
            return 0 if t.size else -1
        if self._at is None:
            slots = np.floor(self._since_first(t, float(t[0])) / self.settings.period)
        else:
            slots = np.searchsorted(np.asarray(self._at), t, side='right') - 1.0
        hits = np.flatnonzero(slots != self._slot)
        return int(hits[0]) if hits.size else -1

    def _slot_of(self, t: float) -> int:
        """The period of stamps ``t`` falls in (or the index of the last explicit instant
        at or before it; -1 before the first)."""
        if self._at is None:
            return math.floor(self._since_first(t, t) / self.settings.period)
        return bisect.bisect_right(self._at, t) - 1

    def _since_first(self, t, before):
        """[s] since the first accepted sample (``before`` stands for it until one came):
        periods count from there, not from absolute stamps, so two runs of the same input
        forecast at the same instants of it."""
        return t - (self.window.origin if self.window.origin is not None else before)

    def job(self, stamp: tuple[int, int] = (0, 0)) -> ForecastJob:
        """The forecast's input now (copies: the monitor may go on); ``stamp`` the header
        stamp of the sample it starts from."""
        m = self.monitor
        return ForecastJob(
            t0=float(m.t), slot=int(self._slot), settings=self.settings,
            fine=self.window.fine(), input_settings=m.settings_row.copy(), deck=m.deck_row.copy(),
            names=[o.name for o in m.objects],
            states=m.states.copy(), params=m.params.copy(), objects=m.object_rows.copy(),
            last=m.last_rows.copy(), stamp=(int(stamp[0]), int(stamp[1])))
