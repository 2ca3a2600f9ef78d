"""Largest Lyapunov exponent of the non-smooth rock/slide flow: two nearby trajectories
with periodic renormalization (Benettin's method), adapted to impacts and mode switches.

Both trajectories are integrated by the compiled core with every event located, so each
handles its own impacts and transitions. Once per excitation period (at the stroboscopic
times) their separation ``d`` is measured in the normalized state ``(Theta, dTheta/dtau,
d(u/R)/dtau)`` (the base position is left out: the flow is invariant to a shift of it). The
growth ``ln(d / d0)`` is added up and the perturbed trajectory is put back at distance ``d0``
along the current separation, moving only the coordinates that are free in the reference's
contact mode (none at rest, the slip velocity while sliding, the rotation while rocking,
both while rocking and sliding). A measurement is skipped (the pair runs on for another
period) when the two are not in the same mode and pivot at that moment: then one has just
impacted or switched and the other not yet, and ``d`` says nothing about nearby orbits.

The exponent is reported per unit normalized time and per excitation period, with the
running estimate (convergence) and a standard error from batch means. The method itself
(:func:`benettin`) is generic and checked on the Lorenz system's published exponent.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from rocking_monitor.analysis.case import Case
from rocking_monitor.core import codes as c
from rocking_monitor.core import layout as lay
from rocking_monitor.core.block import parameter_vector
from rocking_monitor.core.kernels.integrator import advance
from rocking_monitor.core.state import initial_state


@dataclass
class LyapunovResult:
    """``per_time`` the exponent per unit of the driver's time (normalized tau for the
    rocking flow), ``per_period`` times the period; ``stderr`` its batch-means error (per
    time); ``running`` the estimate after each measurement; ``skipped`` the measurements
    left out; ``collapsed`` when the separation vanished (both at rest: a stable state)."""

    per_time: float
    per_period: float
    stderr: float
    running: np.ndarray
    time: np.ndarray
    skipped: int
    collapsed: bool


def benettin(step: Callable[[], float], separation: Callable[[], float | None],
             rescale: Callable[[float], bool], n_intervals: int, d0: float,
             period: float = 1.0, n_batches: int = 10) -> LyapunovResult:
    """Two-trajectory estimate of the largest Lyapunov exponent.

    ``step()`` advances both trajectories by one interval and returns its length;
    ``separation()`` gives their distance, or None when it cannot be measured now;
    ``rescale(d)`` puts the perturbed one back at distance ``d0`` along the separation
    (False if it cannot be done now).
    """
    logs, times, elapsed, skipped = [], [], 0.0, 0
    pending = 0.0
    collapsed = False
    for _ in range(n_intervals):
        pending += step()
        d = separation()
        if d is None:
            skipped += 1
            continue
        if d == 0.0:
            collapsed = True
            break
        if not rescale(d):
            skipped += 1
            continue
        logs.append(math.log(d / d0))
        elapsed += pending
        pending = 0.0
        times.append(elapsed)
    logs_a = np.asarray(logs)
    times_a = np.asarray(times)
    if collapsed or logs_a.size == 0:
        lam = -math.inf if collapsed else math.nan
        return LyapunovResult(lam, lam * period, math.nan, np.array([lam]), np.array([elapsed]),
                              skipped, collapsed)
    running = np.cumsum(logs_a) / times_a
    lam = float(running[-1])
    dt = np.diff(np.concatenate([[0.0], times_a]))
    batches = np.array_split(np.arange(logs_a.size), n_batches)
    rates = [logs_a[b].sum() / dt[b].sum() for b in batches if b.size]
    err = float(np.std(rates, ddof=1) / math.sqrt(len(rates))) if len(rates) > 1 else math.nan
    return LyapunovResult(lam, lam * period, err, running, times_a, skipped, False)


_FREE = {c.REST: (), c.SLIDE: (lay.S_V,), c.ROCK: (lay.S_THETA, lay.S_OMEGA),
         c.ROCK_SLIDE: (lay.S_THETA, lay.S_OMEGA, lay.S_V)}


class _Pair:
    """The reference and the perturbed trajectory of one case."""

    def __init__(self, case: Case, d0: float) -> None:
        block = case.block()
        self.P = parameter_vector(block, case.options())
        self.exc = case.excitation().vector()
        self.p, self.psi, self.R = block.p, block.psi, block.R
        # normalized coordinate = scale * SI coordinate
        self.scale = {lay.S_THETA: 1.0 / self.psi, lay.S_OMEGA: 1.0 / (self.psi * self.p),
                      lay.S_V: 1.0 / (self.p * self.R)}
        self.ref = initial_state(self.P, self.exc, 0.0, case.theta_norm0 * self.psi,
                                 case.theta_norm_dot0 * self.psi * self.p)
        self.pert = self.ref.copy()
        self.period = case.period_tau / self.p
        self.t = 0.0
        self.k = 0  # excitation periods done
        self.d0 = d0
        self._out = np.zeros((0, lay.SERIES_COLS))
        self._log = np.zeros((0, lay.EVENT_COLS))
        self._cnt = np.zeros(3, dtype=np.int64)

    def advance(self, n_periods: int = 1, reference_only: bool = False) -> float:
        """Both trajectories ``n_periods`` on, one period at a time to ``k T`` exactly, as
        :func:`core.simulate` steps a run with strobes: so the reference *is* the case's
        run (:func:`analysis.case.run`), bit for bit, and only the perturbation is new.
        ``reference_only``: the reference alone (the perturbed one is to be reset to it)."""
        for _ in range(n_periods):
            self.k += 1
            self.t = self.k * self.period
            for st in (self.ref,) if reference_only else (self.ref, self.pert):
                advance(st, self.P, self.exc, self.t, self._out, self._log, self._cnt, 1)
        return n_periods * self.period * self.p

    def overturned(self) -> bool:
        return self.ref[lay.S_MODE] in (c.OVERTURNED, c.LIFTOFF) or \
            self.pert[lay.S_MODE] in (c.OVERTURNED, c.LIFTOFF)

    def diff(self) -> np.ndarray:
        return np.array([(self.pert[k] - self.ref[k]) * s for k, s in self.scale.items()])

    def separation(self) -> float | None:
        a, b = self.ref, self.pert
        if self.overturned():
            return None
        if a[lay.S_MODE] != b[lay.S_MODE] or a[lay.S_SIGMA] != b[lay.S_SIGMA] or \
                a[lay.S_NU] != b[lay.S_NU]:
            return None
        return float(np.linalg.norm(self.diff()))

    def kick(self, direction: np.ndarray) -> bool:
        """Set pert = ref + d0 * direction on the free coordinates (False if none)."""
        free = _FREE.get(int(self.ref[lay.S_MODE]), ())
        keys = list(self.scale)
        comp = np.array([direction[keys.index(k)] if k in free else 0.0 for k in keys])
        n = np.linalg.norm(comp)
        if n == 0.0:
            return False
        new = self.ref.copy()
        for k, v in zip(keys, comp / n * self.d0):
            new[k] = self.ref[k] + v / self.scale[k]
        if lay.S_THETA in free and np.sign(new[lay.S_THETA]) != self.ref[lay.S_SIGMA]:
            return False
        self.pert[:] = new
        return True

    def rescale(self, d: float) -> bool:
        return self.kick(self.diff() / d)


def rocking_lyapunov(case: Case, n_periods: int = 2000, n_transient: int = 200,
                     d0: float = 1e-9) -> LyapunovResult:
    """Largest Lyapunov exponent of ``case`` (per unit tau and per excitation period).

    The pair starts after ``n_transient`` periods, with the first perturbation along the
    free coordinates (rotation rate first)."""
    if n_periods < 10:
        raise ValueError(f'n_periods must be >= 10 (got {n_periods!r})')
    pair = _Pair(case, d0)
    if n_transient:
        pair.advance(n_transient, reference_only=True)
        pair.pert[:] = pair.ref
    tries = 0
    while not pair.kick(np.array([0.3, 1.0, 0.5])):
        pair.advance(1, reference_only=True)
        pair.pert[:] = pair.ref
        tries += 1
        if tries > 50 or pair.overturned():
            return LyapunovResult(math.nan, math.nan, math.nan, np.array([math.nan]),
                                  np.array([0.0]), 0, False) if pair.overturned() else \
                LyapunovResult(-math.inf, -math.inf, math.nan, np.array([-math.inf]),
                               np.array([0.0]), 0, True)
    return benettin(pair.advance, pair.separation, pair.rescale, n_periods, d0,
                    period=case.period_tau)
