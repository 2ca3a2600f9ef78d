"""The forecast's input: the accepted deck samples over the last window as bins, and the
bin width each forecast takes (the coarsest that still holds the input's motion)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from rocking_monitor.core.forecast.settings import ForecastSettings
from rocking_monitor.core.kernels import ensemble as e

# a width holds the input's motion when its bins leave inside them at most this share of the
# input's variance more than the finest bins do (or a within-bin std below HOLD_FLOOR more).
# What coarser bins miss of a wave-frequency deck is smooth (its curvature inside them), and
# a smooth crest loses little of its height (a 0.2 Hz crest in 0.25 s bins, fed between
# their centres: 1.2 % on average); rough motion inside the bins, which the block feels at
# its crests at about twice its std, is flagged from 1 % (validity.HIGH_FREQUENCY_FRACTION).
# Measured against the finest width, not against zero: white sensor noise sits inside bins
# of every width (the unbiased within-bin variance, which this rule reads, holds it as
# sigma^2 at any width), and finer bins would only cost time without holding more of it.
HOLD_FRACTION = 0.02
HOLD_FLOOR = 0.05  # [m/s^2] a within-bin std below this (0.005 g) cannot matter


@dataclass(frozen=True)
class WindowBins:
    """The window's bins at one width, since the last gap (oldest first)."""

    dt: float               # [s] bin width
    means: np.ndarray       # (N, q) bin means
    within_by_channel: np.ndarray  # (N, q) within-bin variance: the mean square of the
    #                         samples about their bin's mean (what the bins miss of them)
    gaps: bool              # a bin with no sample cut the window short
    t_last: float           # [s] centre of the newest bin (stamp)
    count: np.ndarray       # (N,) samples per bin

    @property
    def within(self) -> np.ndarray:
        """(N,) the within-bin variance summed over channels."""
        return self.within_by_channel.sum(axis=1)

    @property
    def seconds(self) -> float:
        return self.means.shape[0] * self.dt


@dataclass(frozen=True)
class FineBins:
    """The window's raw bins at the finest width (what a forecast job carries)."""

    dt: float                # [s] the finest width
    origin: float            # [s] stamp of bin 0's start
    first_index: int         # bin index of row 0
    sums: np.ndarray         # (N, 2q + 1): sums (q), sums of squares (q), sample count

    def at(self, factor: int, window: float) -> WindowBins:
        """Bins ``factor`` times as wide (aligned on ``origin``; only complete ones), at most
        ``window`` seconds of the newest, cut at the last bin without a sample."""
        q = (self.sums.shape[1] - 1) // 2
        rows, hi, gaps = _grouped(self.sums, self.first_index, factor, window / self.dt)
        count = rows[:, 2 * q]
        means = rows[:, :q] / count[:, None]
        within = np.maximum(rows[:, q:2 * q] / count[:, None] - means * means, 0.0)
        t_last = self.origin + (hi / factor - 0.5) * factor * self.dt
        return WindowBins(factor * self.dt, means, within, gaps, t_last, count)


def _grouped(rows: np.ndarray, first_index: int, factor: int, fine_window: float
             ) -> tuple[np.ndarray, int, bool]:
    """Rows (sums, count last) of consecutive fine bins from ``first_index`` summed in
    groups of ``factor`` aligned on bin 0, complete groups only, at most ``fine_window``
    fine bins of the newest, cut after the last group without a sample: ``(groups, hi,
    gaps)``, ``hi`` the fine index where the newest group ends."""
    lo = -(-first_index // factor) * factor
    hi = ((first_index + rows.shape[0]) // factor) * factor
    rows = rows[lo - first_index:hi - first_index]
    m = rows.shape[0] // factor
    if factor > 1:
        rows = rows.reshape(m, factor, *rows.shape[1:]).sum(axis=1)
    rows = rows[max(0, m - int(round(fine_window / factor))):]
    count = rows[:, -1] if rows.ndim == 2 else rows
    empty = np.flatnonzero(count <= 0.0)
    if empty.size:
        rows = rows[empty[-1] + 1:]
    return rows, hi, bool(empty.size)


def width_factors(s: ForecastSettings) -> list[int]:
    """The widths a forecast may take, in multiples of ``dt_min``, coarsest first: 1, 2, 5,
    10, 20, 50, ... below ``dt / dt_min``, and that."""
    top = int(round(s.dt / s.finest))
    ladder = {top}
    k = 1
    while k < top:
        ladder.update(f for f in (k, 2 * k, 5 * k) if f < top)
        k *= 10
    return sorted(ladder, reverse=True)


def _within(b: WindowBins) -> float:
    """The mean unbiased within-bin variance (n / (n - 1); 0 for one sample): the mean
    square about the bin's mean holds white noise as sigma^2 (1 - 1/n), more in wider bins,
    which would read as motion the wider bins miss; this holds it as sigma^2 at any width."""
    if not b.within.size:
        return 0.0
    n = b.count
    return float(np.mean(np.where(n > 1.0, b.within * n / np.maximum(n - 1.0, 1.0), 0.0)))


def holds_motion(b: WindowBins, finest: WindowBins) -> bool:
    """Whether bins ``b`` hold the input's motion as well as the ``finest`` bins do, within
    ``HOLD_FRACTION`` of its variance (or ``HOLD_FLOOR``)."""
    total = float(b.means.var(axis=0).sum()) + _within(b) if b.means.size else 0.0
    return _within(b) - _within(finest) <= max(HOLD_FRACTION * total, HOLD_FLOOR ** 2)


def choose_bins(fine: FineBins, s: ForecastSettings) -> WindowBins:
    """The bins a forecast is fitted to: the coarsest width of :func:`width_factors` that
    holds the input's motion as well as the finest width does (:func:`holds_motion`), among
    the widths whose window is as long as the coarsest's (an input slower than a width leaves
    its bins empty: gaps of that width, not of the input; a width with a gap the coarsest
    does not see is not taken either). Coarser bins are cheaper: fewer
    input points per member and a longer reach per order of the deck model. What even the
    finest bins miss, the validity check flags (HIGH_FREQUENCY)."""
    factors = width_factors(s)
    usable = [fine.at(factors[0], s.window)]
    for f in factors[1:]:
        b = fine.at(f, s.window)
        if b.seconds < usable[0].seconds - usable[0].dt or (b.gaps and not usable[0].gaps):
            break
        usable.append(b)
    return next(b for b in usable if holds_motion(b, usable[-1]))


class DeckWindow:
    """The accepted deck samples of the last ``window`` seconds, in a ring of bins of width
    ``dt_min`` (sums, so every coarser width is exact)."""

    def __init__(self, settings: ForecastSettings, channels: int) -> None:
        self.settings = settings
        self.dt = settings.finest
        self.channels = channels
        top = width_factors(settings)[0]
        rows = int(math.ceil(settings.window / self.dt)) + 2 * top + 2
        self._acc = np.zeros(2 * channels + 2)
        self._bins = np.zeros((rows, 2 * channels + 1))
        self._index = np.full(rows, -1, dtype=np.int64)
        self._head = np.zeros(1, dtype=np.int64)
        self.origin: float | None = None  # [s] the first sample's stamp: bins start there

    def add(self, ts: np.ndarray, xs: np.ndarray) -> None:
        """Samples ``ts`` (m,) [s] and their channels ``xs`` (m, q)."""
        if self.origin is None:
            if ts.shape[0] == 0:
                return
            self.origin = float(ts[0])
        e.bin_samples(ts, xs, self.dt, self.origin, self._acc, self._bins, self._index,
                      self._head)

    def _ring(self, column: int | None = None) -> tuple[np.ndarray, int]:
        """The closed rows (or one column of them), oldest first, and the first's index."""
        closed = int(self._head[0])
        size = self._bins.shape[0]
        take = min(closed, size)
        start = (closed - take) % size
        src = self._bins if column is None else self._bins[:, column]
        if start + take <= size:
            out = src[start:start + take].copy()
        else:
            out = np.concatenate((src[start:], src[:start + take - size]))
        return out, int(self._index[start]) if take else 0

    def fine(self) -> FineBins:
        """The closed bins at ``dt_min``, oldest first (a copy)."""
        rows, first = self._ring()
        return FineBins(self.dt, self.origin or 0.0, first, rows)

    def seconds(self) -> float:
        """[s] of contiguous input in the window at the coarsest width ``dt`` (cheap: what
        the node's diagnostics and the forecast's due check read)."""
        counts, first = self._ring(2 * self.channels)
        factor = width_factors(self.settings)[0]
        groups, _, _ = _grouped(counts, first, factor, self.settings.window / self.dt)
        return groups.shape[0] * factor * self.dt

    def recent(self) -> tuple[np.ndarray, np.ndarray, bool]:
        """``(bins, within_var, gaps)`` at the coarsest width ``dt``: the closed bins since
        the last gap (oldest first, at most ``window`` seconds), the within-bin variance
        summed over channels, and whether a gap cut the window short."""
        b = self.fine().at(width_factors(self.settings)[0], self.settings.window)
        return b.means, b.within, b.gaps

    @property
    def last_bin_time(self) -> float:
        """Centre [s] of the newest closed bin at the coarsest width."""
        return self.fine().at(width_factors(self.settings)[0], self.settings.window).t_last
