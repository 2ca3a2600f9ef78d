"""Batch simulation: one block under one excitation, returning arrays and the event log."""

from __future__ import annotations

import math
import os
from dataclasses import dataclass

import numpy as np

from rocking_monitor.core import codes as c
from rocking_monitor.core import layout as lay
from rocking_monitor.core.block import Block, ModelOptions, parameter_vector
from rocking_monitor.core.excitation import Harmonic, Sampled
from rocking_monitor.core.kernels.drivers import run_sampled, run_strobed, segment
from rocking_monitor.core.kernels.dynamics import energy_ratio
from rocking_monitor.core.kernels.integrator import ROOM_PER_TURN
from rocking_monitor.core.state import BlockState, cm_position, initial_state


@dataclass
class Events:
    """Impacts and transitions, one entry each, in time order.

    ``kind`` is ``codes.EVENT_*`` (impact, transition, settle); ``omega_pre``/``omega_post``
    the rotation rate [rad/s] and ``v_pre``/``v_post`` the pivot slip velocity [m/s] before and
    after.
    """

    t: np.ndarray
    kind: np.ndarray
    mode_from: np.ndarray
    mode_to: np.ndarray
    theta: np.ndarray
    omega_pre: np.ndarray
    omega_post: np.ndarray
    v_pre: np.ndarray
    v_post: np.ndarray
    sigma: np.ndarray

    @classmethod
    def from_rows(cls, rows: np.ndarray) -> Events:
        def col(k: int, dtype: type = float) -> np.ndarray:
            return rows[:, k].astype(dtype)

        return cls(t=col(lay.EV_LOG_T), kind=col(lay.EV_LOG_KIND, np.int8),
                   mode_from=col(lay.EV_LOG_MODE_FROM, np.int8),
                   mode_to=col(lay.EV_LOG_MODE_TO, np.int8), theta=col(lay.EV_LOG_THETA),
                   omega_pre=col(lay.EV_LOG_OMEGA_PRE), omega_post=col(lay.EV_LOG_OMEGA_POST),
                   v_pre=col(lay.EV_LOG_V_PRE), v_post=col(lay.EV_LOG_V_POST),
                   sigma=col(lay.EV_LOG_SIGMA, np.int8))

    @property
    def impacts(self) -> np.ndarray:
        """Mask of the impacts (settling impacts included)."""
        return self.kind != c.EVENT_TRANSITION


@dataclass
class SimulationResult:
    """Time series, events and stroboscopic samples of one run (SI units).

    ``t`` [s], ``theta`` [rad], ``theta_dot`` [rad/s], ``x``/``x_dot`` centre of mass [m,
    m/s], ``u``/``u_dot`` base position and slip velocity [m, m/s], ``mode`` (``Mode``
    values). ``strobe_*`` are the states at ``t0 + k T`` for harmonic excitation (Poincare
    section; ``strobe_u_dot`` the slip velocity there). Normalized views: ``tau = p t``,
    ``theta_norm = theta / psi``, ``theta_norm_dot = dTheta/dtau``.
    """

    block: Block
    options: ModelOptions
    t: np.ndarray
    theta: np.ndarray
    theta_dot: np.ndarray
    u: np.ndarray
    u_dot: np.ndarray
    mode: np.ndarray
    sigma: np.ndarray
    events: Events
    strobe_t: np.ndarray
    strobe_theta: np.ndarray
    strobe_theta_dot: np.ndarray
    strobe_u: np.ndarray
    strobe_u_dot: np.ndarray
    final: BlockState

    @property
    def x(self) -> np.ndarray:
        return cm_position(self.theta, self.theta_dot, self.u, self.u_dot, self.sigma,
                           self.block)[0]

    @property
    def x_dot(self) -> np.ndarray:
        return cm_position(self.theta, self.theta_dot, self.u, self.u_dot, self.sigma,
                           self.block)[1]

    @property
    def tau(self) -> np.ndarray:
        return self.t * self.block.p

    @property
    def theta_norm(self) -> np.ndarray:
        return self.theta / self.block.psi

    @property
    def theta_norm_dot(self) -> np.ndarray:
        return self.theta_dot / (self.block.p * self.block.psi)

    @property
    def strobe_theta_norm(self) -> np.ndarray:
        return self.strobe_theta / self.block.psi

    @property
    def strobe_theta_norm_dot(self) -> np.ndarray:
        return self.strobe_theta_dot / (self.block.p * self.block.psi)

    @property
    def overturned(self) -> bool:
        return self.final.mode == c.Mode.OVERTURNED

    def energy_ratio(self, g_eff: np.ndarray | float | None = None) -> np.ndarray:
        """Frozen-field energy ratio E/E_crit along the series (spec §7); ``g_eff`` [m/s^2]
        defaults to g (free motion)."""
        P = parameter_vector(self.block, self.options)
        g_eff = np.broadcast_to(self.block.g if g_eff is None else g_eff, self.t.shape)
        return np.array([energy_ratio(th, om, g, P)
                         for th, om, g in zip(self.theta, self.theta_dot, g_eff)])


def simulate(block: Block, excitation: Harmonic | Sampled, t_end: float,
             options: ModelOptions | None = None, *, t0: float = 0.0, theta0: float = 0.0,
             theta_dot0: float = 0.0, u0: float = 0.0, u_dot0: float = 0.0,
             record_every: int = 1, strobe_period: float | None = None) -> SimulationResult:
    """Simulate ``block`` under ``excitation`` from ``t0`` to ``t_end`` [s].

    The series holds the state after every ``record_every``-th integration step and at every
    event (plus the initial state). For harmonic excitation the stroboscopic samples are
    taken every ``strobe_period`` [s] (default: the horizontal period) from ``t0``.
    """
    options = options or ModelOptions()
    if not (math.isfinite(t_end) and t_end > t0):
        raise ValueError(f't_end must be finite and > t0={t0!r} (got {t_end!r})')
    if isinstance(record_every, bool) or int(record_every) != record_every or record_every < 1:
        raise ValueError(f'record_every must be an integer >= 1 (got {record_every!r})')
    P = parameter_vector(block, options)
    if isinstance(excitation, Harmonic):
        exc = excitation.vector()
        period = excitation.period if strobe_period is None else float(strobe_period)
        if not (math.isfinite(period) and period > 0.0):
            raise ValueError(f'strobe_period must be > 0 s (got {strobe_period!r})')
        first = exc
    elif isinstance(excitation, Sampled):
        period = None
        i = max(0, min(np.searchsorted(excitation.t, t0, side='right') - 1,
                       excitation.t.size - 2))
        inside = excitation.t[0] <= t0 < excitation.t[-1]
        a_h0, a_v0 = excitation(t0)
        r0 = float(np.interp(t0, excitation.t, excitation.phi_dd, left=0.0, right=0.0))
        first = segment(t0, float(a_h0), float(a_v0), t0 + 1.0, float(a_h0), float(a_v0), r0,
                        r0) if not inside else segment(
            excitation.t[i], excitation.a_h[i], excitation.a_v[i], excitation.t[i + 1],
            excitation.a_h[i + 1], excitation.a_v[i + 1], excitation.phi_dd[i],
            excitation.phi_dd[i + 1])
    else:
        raise ValueError(f'excitation must be Harmonic or Sampled (got {type(excitation)!r})')

    st = initial_state(P, first, t0, theta0, theta_dot0, u0, u_dot0)
    out = np.empty((_series_rows(P, options, t0, t_end, record_every), lay.SERIES_COLS))
    evlog = np.empty((256, lay.EVENT_COLS))
    n_strobe = 0 if period is None else int((t_end - t0) / period + 1e-9) + 1
    strobe = np.empty((n_strobe, lay.STROBE_COLS))
    counters = np.zeros(lay.N_BUF, dtype=np.int64)
    out[0, [lay.SERIES_T, lay.SERIES_THETA, lay.SERIES_OMEGA, lay.SERIES_U, lay.SERIES_V,
            lay.SERIES_MODE, lay.SERIES_SIGMA, lay.SERIES_NU]] = (
        t0, st[lay.S_THETA], st[lay.S_OMEGA], st[lay.S_U], st[lay.S_V], st[lay.S_MODE],
        st[lay.S_SIGMA], st[lay.S_NU])
    counters[lay.BUF_SERIES] = 1
    while True:
        if period is not None:
            status = run_strobed(st, P, exc, t_end, period, t0, strobe, out, evlog, counters,
                                 record_every)
        else:
            status = run_sampled(st, P, excitation.t, excitation.a_h, excitation.a_v,
                                 excitation.phi_dd, t_end,
                                 out, evlog, counters, record_every)
        if status == 0:
            break
        room = 2 * ROOM_PER_TURN
        if counters[lay.BUF_SERIES] + room > out.shape[0]:
            out = _grow(out)
        if counters[lay.BUF_EVENTS] + room > evlog.shape[0]:
            evlog = _grow(evlog)
    rows = out[:counters[lay.BUF_SERIES]]
    strobe = strobe[:counters[lay.BUF_STROBE]]
    return SimulationResult(
        block=block, options=options, t=rows[:, lay.SERIES_T].copy(),
        theta=rows[:, lay.SERIES_THETA].copy(), theta_dot=rows[:, lay.SERIES_OMEGA].copy(),
        u=rows[:, lay.SERIES_U].copy(), u_dot=rows[:, lay.SERIES_V].copy(),
        mode=rows[:, lay.SERIES_MODE].astype(np.int8), sigma=rows[:, lay.SERIES_SIGMA].copy(),
        events=Events.from_rows(evlog[:counters[lay.BUF_EVENTS]]),
        strobe_t=strobe[:, lay.STROBE_T].copy(), strobe_theta=strobe[:, lay.STROBE_THETA].copy(),
        strobe_theta_dot=strobe[:, lay.STROBE_OMEGA].copy(),
        strobe_u=strobe[:, lay.STROBE_U].copy(), strobe_u_dot=strobe[:, lay.STROBE_V].copy(),
        final=BlockState.from_vector(st, block))


INITIAL_ROWS = 1 << 20  # the series starts at most this long and grows as the run needs
EPS = 2.220446049250313e-16


def _series_rows(P: np.ndarray, options: ModelOptions, t0: float, t_end: float,
                 record_every: int) -> int:
    """Rows to reserve for the series: the steps the run takes (fixed steps: exactly; an
    adaptive method: at most) over ``record_every``, plus room for ~1000 events, capped at
    ``INITIAL_ROWS`` (the buffer grows beyond). Refuses a fixed-step run whose series
    cannot fit in this machine's memory, and a step below the round-off of the time."""
    step = P[lay.P_STEP]
    if step <= 1e3 * EPS * max(1.0, abs(t0), abs(t_end)):
        raise ValueError(f'step_tau={options.step_tau!r} is a step of {step:.3g} s, below the '
                         f'round-off of the time at t = {t_end:g} s: raise step_tau')
    n_steps = (t_end - t0) / step + 2.0
    rows = n_steps / record_every + 1024.0
    if options.method == 'rk4':
        need = rows * lay.SERIES_COLS * 8.0
        have = _memory_bytes()
        if need > have:
            raise ValueError(
                f'this run records {rows:.3g} rows ({need / 2 ** 30:.3g} GiB) with step_tau='
                f'{options.step_tau!r} and record_every={record_every!r}, more than this '
                f'machine\'s memory ({have / 2 ** 30:.3g} GiB): raise record_every (the '
                'trajectory is the same whatever is recorded) or step_tau')
    return int(min(rows, INITIAL_ROWS))


def _memory_bytes() -> float:
    try:
        return float(os.sysconf('SC_PHYS_PAGES') * os.sysconf('SC_PAGE_SIZE'))
    except (ValueError, OSError, AttributeError):
        return math.inf


def _grow(buf: np.ndarray) -> np.ndarray:
    bigger = np.empty((2 * buf.shape[0], buf.shape[1]))
    bigger[:buf.shape[0]] = buf
    return bigger
