"""Transients: how long a response takes to reach its final state, and whether it was
chaotic on the way (the ``transient-then-X`` class).

Damped rocking often wanders chaotically for hundreds of tau before it locks onto a
periodic orbit, comes to rest or overturns (Fig. 16 with the spec's impact law: about
290 tau of chaos, then period 10). A classification of the samples after a fixed transient
calls that response periodic, and rightly so for its steady state; this module says what
came before.

* The transient of a periodic response ends at the first stroboscopic sample ``k`` from
  which ``|P[j + m] - P[j]| <= tol`` holds for every later ``j`` (``m`` its period), of a
  response at rest at the first sample from which every one is at rest, of an overturning
  one at the overturn. A chaotic or quasi-periodic response has no end of transient.
* The transient is *chaotic* when it lasts at least ``TRANSIENT_MIN_PERIODS`` excitation
  periods and the largest exponent measured over it (finite-time, from tau = 0, the same
  two-trajectory method as the steady exponent) less twice its standard error exceeds
  ``CHAOS_PER_TAU``. A regular approach to an orbit contracts (negative exponent) however
  long it takes, so length alone never makes a transient chaotic.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from rocking_monitor.analysis.case import Case
from rocking_monitor.analysis.lyapunov import rocking_lyapunov
from rocking_monitor.analysis.poincare import (
    CHAOS_PER_TAU,
    OVERTURNED,
    PERIODIC,
    REST,
    Classification,
    section_of,
)
from rocking_monitor.core.simulate import SimulationResult

TRANSIENT_MIN_PERIODS = 20  # shorter transients are too short for an exponent


@dataclass(frozen=True)
class Transient:
    """The final state reached at ``tau`` (normalized time), in the ``periods``-th excitation
    period; ``lyapunov_per_tau`` the largest exponent over those periods with its standard
    error (NaN: not measured, the transient being shorter than ``TRANSIENT_MIN_PERIODS``)."""

    periods: int
    tau: float
    lyapunov_per_tau: float = math.nan
    stderr: float = math.nan

    @property
    def chaotic(self) -> bool:
        err = self.stderr if math.isfinite(self.stderr) else 0.0
        return (self.periods >= TRANSIENT_MIN_PERIODS and math.isfinite(self.lyapunov_per_tau)
                and self.lyapunov_per_tau - 2.0 * err > CHAOS_PER_TAU)


def settle_index(points: np.ndarray, m: int, tol: float = 1e-5) -> int:
    """The first sample ``k`` from which ``points`` (samples x coordinates) repeat with
    period ``m`` to ``tol`` up to the end: ``max |P[j + m] - P[j]| <= tol`` for every
    ``j >= k``. ``len(points) - m`` when even the last pair differs."""
    if m < 1:
        raise ValueError(f'm must be >= 1 (got {m!r})')
    p = np.asarray(points, dtype=float)
    if p.shape[0] <= m:
        return 0
    d = np.max(np.abs(p[m:] - p[:-m]), axis=1)
    bad = np.flatnonzero(~(d <= tol))  # NaN counts as a difference
    return 0 if bad.size == 0 else int(bad[-1]) + 1


def rest_index(points: np.ndarray, threshold: float = 1e-9) -> int:
    """The first sample from which every sample is at rest (all coordinates below
    ``threshold``)."""
    p = np.asarray(points, dtype=float)
    moving = np.flatnonzero(~np.all(np.abs(p) < threshold, axis=1))
    return 0 if moving.size == 0 else int(moving[-1]) + 1


def transient_tau(res: SimulationResult, case: Case, cls: Classification,
                  tol: float = 1e-5) -> float | None:
    """When (in tau) ``res`` reached the state ``cls`` describes: the first Poincare sample on
    its periodic orbit or at lasting rest (sample ``k`` is at ``(k + 1) T``), or the overturn.
    None for a response that never settles (chaotic, quasi-periodic, aperiodic)."""
    if cls.kind == OVERTURNED:
        return section_of(res, case, 0, 1).tau_overturn
    if cls.kind not in (PERIODIC, REST):
        return None
    sec = section_of(res, case, 0, max(res.strobe_t.size, 1))
    k = settle_index(sec.points, cls.m, tol) if cls.kind == PERIODIC else \
        rest_index(sec.points)
    return (k + 1) * case.period_tau


def transient_of(res: SimulationResult, case: Case, cls: Classification,
                 tol: float = 1e-5) -> Transient | None:
    """The transient of the run ``res`` of ``case`` (classified ``cls``), with its exponent
    when it is long enough to measure one. ``res`` must start at tau = 0 (``case.run``)."""
    tau = transient_tau(res, case, cls, tol)
    if tau is None:
        return None
    k = math.ceil(tau / case.period_tau - 1e-9)  # the periods it took, the last one begun
    if k < TRANSIENT_MIN_PERIODS:
        return Transient(k, tau)
    # the pair from tau = 0 over the transient; after an overturn nothing is measured
    lyap = rocking_lyapunov(case, k, n_transient=0)
    return Transient(k, tau, lyap.per_time, lyap.stderr)


def label(cls: Classification, transient: Transient | None) -> str:
    """The classification's label, prefixed when a chaotic transient came first."""
    if transient is None or not transient.chaotic:
        return cls.label
    return f'chaotic transient ({transient.tau:.0f} tau), then {cls.label}'
