"""Poincare sections (stroboscopic samples) and the classification of a response.

Classification rule (also in ``docs/model.md``), applied to the samples after the transient,
in the normalized state ``(Theta, dTheta/dtau, dU/dtau)`` with ``U = u / R`` (the slip
velocity, so a block that slides steadily is not taken for one at rest):

* ``overturned``: the block overturned (at any time);
* ``rest``: every sample has ``|Theta| < 1e-9`` and no rotation rate and no slip;
* ``periodic``: the smallest ``m <= max_period`` with ``|P[k+m] - P[k]| <= tol`` for every
  sample, a ``(n, m)`` mode: a response period of ``m`` excitation periods with ``n`` rocking
  cycles in it (``n`` = significant impacts, pre-impact ``|dTheta/dtau| >= 0.01``, per
  response period / 2, rounded; the paper's (1, 1) harmonic and (1, 3) one-third
  subharmonic);
* otherwise ``chaotic`` when the largest Lyapunov exponent (if given, per unit tau) less twice
  its standard error exceeds ``CHAOS_PER_TAU``, else ``quasi-periodic``; without an exponent,
  ``aperiodic``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from rocking_monitor.analysis.case import Case, run
from rocking_monitor.core import codes as c
from rocking_monitor.core.simulate import SimulationResult

REST, PERIODIC, QUASI_PERIODIC, CHAOTIC, APERIODIC, OVERTURNED = (
    'rest', 'periodic', 'quasi-periodic', 'chaotic', 'aperiodic', 'overturned')
RESPONSE_TYPES = (REST, PERIODIC, QUASI_PERIODIC, CHAOTIC, APERIODIC, OVERTURNED)
CHAOS_PER_TAU = 0.01  # the largest exponent's lower bound above this [1/tau]: chaotic


@dataclass
class Section:
    """Stroboscopic samples after the transient: ``tau`` and the normalized state
    ``theta_norm``, ``theta_norm_dot`` (``dTheta/dtau``) and ``slip_norm_dot``
    (``d(u/R)/dtau``); ``impacts`` in the sampled window; ``overturned`` and when
    (``tau_overturn``, NaN if not). ``impacts`` counts the significant ones only."""

    case: Case
    tau: np.ndarray
    theta_norm: np.ndarray
    theta_norm_dot: np.ndarray
    slip_norm_dot: np.ndarray
    impacts: int
    overturned: bool
    tau_overturn: float
    max_theta_norm: float
    net_slide_norm: float

    @property
    def points(self) -> np.ndarray:
        return np.stack([self.theta_norm, self.theta_norm_dot, self.slip_norm_dot], axis=1)


def _check_counts(n_transient: int, n_sampled: int) -> None:
    for name, value in (('n_transient', n_transient), ('n_sampled', n_sampled)):
        if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 0:
            raise ValueError(f'{name} must be an integer >= 0 (got {value!r})')
    if n_sampled < 1:
        raise ValueError(f'n_sampled must be >= 1 (got {n_sampled!r})')


def overturn_tau(res: SimulationResult) -> float:
    """When the block overturned, in tau, from the event log (NaN if it did not); the run
    itself may go on to its end with the block lying on its side."""
    if not res.overturned:
        return math.nan
    hit = np.flatnonzero(res.events.mode_to == c.OVERTURNED)
    t = float(res.events.t[hit[0]]) if hit.size else float(res.final.t)
    return t * res.block.p


def section(case: Case, n_transient: int, n_sampled: int) -> Section:
    """Run ``n_transient + n_sampled`` excitation periods from the case's initial state and
    keep the last ``n_sampled`` stroboscopic samples."""
    _check_counts(n_transient, n_sampled)
    res = run(case, (n_transient + n_sampled + 0.5) * case.period_tau, record_every=10 ** 9)
    return section_of(res, case, n_transient, n_sampled)


def section_of(res: SimulationResult, case: Case, n_transient: int, n_sampled: int
               ) -> Section:
    """The section of an existing run ``res`` of ``case``: its stroboscopic samples ``k`` in
    ``[n_transient, n_transient + n_sampled)`` (fewer when the run is shorter), without the
    samples at or after the overturn (taken from the event log)."""
    _check_counts(n_transient, n_sampled)
    T = case.period_tau
    block = res.block
    keep = slice(n_transient, n_transient + n_sampled)  # strobe k is at (k + 1) T
    tau = res.strobe_t[keep] * block.p
    ev_tau = res.events.t * block.p
    significant = np.abs(res.events.omega_pre) / (block.p * block.psi) >= \
        case.options().significant_impact
    in_window = (ev_tau > n_transient * T) & (ev_tau <= (n_transient + n_sampled) * T) & \
        res.events.impacts & significant
    t_over = overturn_tau(res)
    ok = tau < t_over if res.overturned else np.ones(tau.shape, dtype=bool)

    def strobe(a: np.ndarray) -> np.ndarray:
        return a[keep][ok]

    return Section(
        case=case, tau=tau[ok], theta_norm=strobe(res.strobe_theta_norm),
        theta_norm_dot=strobe(res.strobe_theta_norm_dot),
        slip_norm_dot=strobe(res.strobe_u_dot) / (block.p * block.R),
        impacts=int(np.count_nonzero(in_window)), overturned=res.overturned,
        tau_overturn=t_over, max_theta_norm=res.final.max_theta_norm,
        net_slide_norm=res.final.net_slide / block.R)


@dataclass(frozen=True)
class Classification:
    kind: str
    n: int = 0          # rocking cycles per response period (periodic only)
    m: int = 0          # response period in excitation periods (periodic only)

    @property
    def label(self) -> str:
        return f'periodic ({self.n},{self.m})' if self.kind == PERIODIC else self.kind


def classify(sec: Section, lyapunov_per_tau: float | None = None, max_period: int = 16,
             tol: float = 1e-5, lyapunov_stderr: float = 0.0) -> Classification:
    """Response type of a section (see the module docstring for the rule). The exponent is
    per unit tau; chaotic needs its lower bound ``lyapunov_per_tau - 2 lyapunov_stderr``
    above ``CHAOS_PER_TAU``."""
    if sec.overturned:
        return Classification(OVERTURNED)
    p = sec.points
    if np.all(np.abs(p) < 1e-9):
        return Classification(REST)
    k = p.shape[0]
    for m in range(1, min(max_period, k // 2) + 1):
        if np.max(np.abs(p[m:] - p[:-m])) <= tol:
            cycles = sec.impacts / 2.0 / (k / m) if k else 0.0
            return Classification(PERIODIC, n=max(int(round(cycles)), 0), m=m)
    if lyapunov_per_tau is None or not math.isfinite(lyapunov_per_tau):
        return Classification(APERIODIC)
    if lyapunov_per_tau - 2.0 * lyapunov_stderr > CHAOS_PER_TAU:
        return Classification(CHAOTIC)
    return Classification(QUASI_PERIODIC)
