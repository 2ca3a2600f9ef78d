"""Is the forecast calibrated? Synthetic truth from sea states of known spectrum.

For each of ``pairs`` independent deck records of a sea state (:mod:`.seastate`, a fresh seed
each), the monitor runs the first ``history`` seconds, the forecast is made at their end, and
the monitor then runs the actual continuation for the forecast's horizon. Each forecast
probability (overturn, clearance, WARNING and above) is paired with what happened. An object
that has already overturned at the forecast's instant is left out of its events there: its
forecast is certain and would flatter the score.

:func:`reliability` bins the pairs by forecast probability (a reliability diagram), and
:func:`brier` scores them against the base rate.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace

import numpy as np

from rocking_monitor.analysis.seastate import SeaState, deck_motion
from rocking_monitor.core import codes as c
from rocking_monitor.core import layout as lay
from rocking_monitor.core.forecast import (
    Forecaster,
    ForecastSettings,
    compute_forecast,
    wilson_interval,
)
from rocking_monitor.core.monitor import Monitor, MonitoredObject, overturned, slide_length

EVENTS = ('overturn', 'clearance', 'warning')


@dataclass
class CalibrationRun:
    """Forecasts and outcomes (pairs, objects, events); NaN where an object was left out."""

    name: str
    forecast: np.ndarray
    outcome: np.ndarray
    object_names: list[str]

    def pooled(self, event: str | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Flat ``(p, o)`` over pairs and objects (and events, or the one named)."""
        sl = slice(None) if event is None else EVENTS.index(event)
        p, o = self.forecast[..., sl].ravel(), self.outcome[..., sl].ravel()
        keep = ~np.isnan(p)
        return p[keep], o[keep]


def outcomes(rows: np.ndarray, clearance: np.ndarray) -> np.ndarray:
    """What happened over monitor output ``rows`` (m, n, STATUS_COLS): per object (n, 3) the
    events of :data:`EVENTS` as 0/1."""
    risk = rows[:, :, lay.STATUS_RISK]
    slide = slide_length(rows)
    return np.stack([overturned(rows).any(axis=0),
                     (slide >= clearance).any(axis=0),
                     (risk >= c.RISK_WARNING).any(axis=0)], axis=1).astype(float)


def run_calibration(name: str, sea: SeaState, objects: Sequence[MonitoredObject],
                    settings: ForecastSettings, history: float, pairs: int,
                    rate: float = 10.0, first_seed: int = 0,
                    progress: Callable[[int, int], None] | None = None) -> CalibrationRun:
    """Forecast from ``pairs`` independent histories of ``sea`` and run their continuations
    (``history`` [s] of input at ``rate`` [Hz], then the forecast's horizon)."""
    n = len(objects)
    fc = np.full((pairs, n, len(EVENTS)), math.nan)
    oc = np.full((pairs, n, len(EVENTS)), math.nan)
    clearance = np.array([o.clearance for o in objects])
    for j in range(pairs):
        deck = deck_motion(replace(sea, seed=first_seed + j), history + settings.horizon, rate)
        f = deck.f
        cut = int(np.searchsorted(deck.t, history, side='right'))
        monitor = Monitor(objects)
        forecaster = Forecaster(monitor, replace(settings, period=history))
        monitor.process_batch(deck.t[:cut], f[:cut, 0], f[:cut, 1], f[:cut, 2], store=False)
        forecaster.add(deck.t[:cut], f[:cut, 0], f[:cut, 1], f[:cut, 2])
        if not forecaster.due(float(deck.t[cut - 1])):
            raise ValueError(f'{name}: a history of {history} s is shorter than the '
                             f'forecast min_window ({settings.min_window} s)')
        gone = overturned(monitor.status)
        result = compute_forecast(forecaster.job())
        t_end = deck.t[cut - 1] + settings.horizon
        stop = int(np.searchsorted(deck.t, t_end, side='right'))
        _, rows = monitor.process_batch(deck.t[cut:stop], f[cut:stop, 0], f[cut:stop, 1],
                                        f[cut:stop, 2])
        oc[j] = outcomes(rows, clearance)
        for i, o in enumerate(result.objects):
            fc[j, i] = (o.p_overturn, o.p_clearance, o.p_warning)
        fc[j, gone], oc[j, gone] = math.nan, math.nan
        if progress:
            progress(j + 1, pairs)
    return CalibrationRun(name, fc, oc, [o.name for o in objects])


@dataclass(frozen=True)
class ReliabilityBin:
    """Pairs whose forecast fell in ``[low, high)``: their mean forecast, the observed
    frequency and its Wilson 95 % interval."""

    low: float
    high: float
    count: int
    mean_forecast: float
    observed: float
    observed_interval: tuple[float, float]

    @property
    def p_value(self) -> float:
        """Two-sided binomial probability of an observed count at least this far from the
        mean forecast (the bin's pairs taken as ``count`` trials at ``mean_forecast``)."""
        return binomial_two_sided(round(self.observed * self.count), self.count,
                                  self.mean_forecast)


def reliability(p: np.ndarray, o: np.ndarray, edges: Sequence[float] = (
        0.0, 0.05, 0.2, 0.4, 0.6, 0.8, 0.95, 1.0 + 1e-9)) -> list[ReliabilityBin]:
    """The reliability diagram's bins (empty bins left out)."""
    out = []
    for lo, hi in zip(edges[:-1], edges[1:]):
        inside = (p >= lo) & (p < hi)
        m = int(inside.sum())
        if m == 0:
            continue
        hits = int(o[inside].sum())
        w_lo, w_hi = wilson_interval(hits, m)
        out.append(ReliabilityBin(lo, min(hi, 1.0), m, float(p[inside].mean()), hits / m,
                                  (float(w_lo), float(w_hi))))
    return out


def binomial_two_sided(hits: int, n: int, p: float) -> float:
    """Probability, under Binomial(n, p), of a count as unlikely as ``hits`` or less so
    (the sum of all outcomes no more probable than it)."""
    if p <= 0.0:
        return 1.0 if hits == 0 else 0.0
    if p >= 1.0:
        return 1.0 if hits == n else 0.0
    pmf = np.array([math.comb(n, j) * p ** j * (1.0 - p) ** (n - j) for j in range(n + 1)])
    return float(min(1.0, pmf[pmf <= pmf[hits] * (1.0 + 1e-9)].sum()))


def brier(p: np.ndarray, o: np.ndarray) -> float:
    """Mean squared difference of forecast and outcome."""
    return float(np.mean((p - o) ** 2))


def brier_skill(p: np.ndarray, o: np.ndarray, base_rate: float | None = None) -> float:
    """``1 - Brier / Brier(base rate)``; the base rate defaults to the observed frequency
    (the best constant forecast in hindsight, so a positive skill is earned)."""
    rate = float(o.mean()) if base_rate is None else base_rate
    ref = brier(np.full_like(p, rate), o)
    return 1.0 - brier(p, o) / ref if ref > 0.0 else math.nan


def expected_events_z(p: np.ndarray, o: np.ndarray) -> float:
    """How many standard deviations the observed count of events lies from the count the
    forecasts expect (independent pairs: a Poisson-binomial sum)."""
    var = float(np.sum(p * (1.0 - p)))
    diff = float(o.sum() - p.sum())
    return diff / math.sqrt(var) if var > 0.0 else (0.0 if abs(diff) < 0.5 else math.inf)


# -- the standard check: three objects, three sea states -----------------------------------

def standard_objects() -> list[MonitoredObject]:
    """A slender and a stocky rocker and a low-friction slider (0.3 m clearance), all facing
    beam seas (their rocking axis along the deck's y)."""
    from rocking_monitor.core.block import Block
    beam = math.pi / 2.0
    return [MonitoredObject('slender', Block(0.6, 2.0, mu_s=0.6, mu_k=0.55), yaw=beam,
                            clearance=0.3),
            MonitoredObject('stocky', Block(0.8, 2.0, mu_s=0.6, mu_k=0.55), yaw=beam,
                            clearance=0.3),
            MonitoredObject('slider', Block(1.2, 1.0, mu_s=0.3, mu_k=0.25), yaw=beam,
                            clearance=0.3)]


STANDARD_SEAS = {'benign': 0.4, 'marginal': 2.2, 'severe': 3.0}  # Hs [m]


def standard_sea(hs: float, tp: float = 9.0) -> SeaState:
    """Beam seas on a vessel whose deck IMU sits 5 m forward, 2 m to port and 2 m above the
    centre of rotation; a Gaussian sea (Rayleigh amplitudes), as the forecast assumes."""
    return SeaState(hs=hs, tp=tp, heading=math.pi / 2.0, imu_position=(5.0, 2.0, 2.0),
                    random_amplitudes=True)


def standard_settings(**changes) -> ForecastSettings:
    """The default 10 min window, a 2 min horizon, 100 members."""
    base = ForecastSettings(window=600.0, min_window=600.0, horizon=120.0, members=100)
    return replace(base, **changes)
