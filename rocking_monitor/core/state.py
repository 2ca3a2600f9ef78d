"""Initial state vectors and named views of a state (SI and the paper's normalized units)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from rocking_monitor.core import codes as c
from rocking_monitor.core import layout as lay
from rocking_monitor.core.block import Block
from rocking_monitor.core.kernels.initial import initial_mode, rest_state

__all__ = ['BlockState', 'cm_position', 'initial_state', 'rest_state']


def initial_state(P: np.ndarray, exc: np.ndarray, t0: float = 0.0, theta0: float = 0.0,
                  theta_dot0: float = 0.0, u0: float = 0.0, u_dot0: float = 0.0) -> np.ndarray:
    """A state vector at ``t0`` [s] with rotation ``theta0`` [rad], ``theta_dot0`` [rad/s],
    base position ``u0`` [m] and slip velocity ``u_dot0`` [m/s]; the mode is selected from the
    excitation at ``t0`` (spec §4)."""
    for name, value in (('t0', t0), ('theta0', theta0), ('theta_dot0', theta_dot0),
                        ('u0', u0), ('u_dot0', u_dot0)):
        if not math.isfinite(value):
            raise ValueError(f'{name} must be finite (got {value!r})')
    if abs(theta0) >= P[lay.P_THETA_OV]:
        raise ValueError(f'|theta0| must be below the overturning angle '
                         f'{P[lay.P_THETA_OV]:.6g} rad (got {theta0!r})')
    st = np.zeros(lay.N_STATE)
    st[lay.S_T] = t0
    st[lay.S_THETA] = theta0
    st[lay.S_OMEGA] = theta_dot0
    st[lay.S_U] = u0
    st[lay.S_U0] = u0
    st[lay.S_V] = u_dot0
    st[lay.S_EVENT_T] = t0
    st[lay.S_DT_NEXT] = P[lay.P_STEP]
    st[lay.S_MAX_THETA_NORM] = abs(theta0) / P[lay.P_PSI]
    initial_mode(st, P, exc)
    return st


@dataclass(frozen=True)
class BlockState:
    """One object's state in SI units, with the paper's normalized views.

    ``theta`` [rad] (> 0 pivots on the left, -x, corner), ``theta_dot`` [rad/s], ``x`` the
    centre-of-mass horizontal position [m] and ``x_dot`` [m/s], ``u`` the base position [m]
    (``u - u0`` is the net slide), ``u_dot`` the pivot slip velocity [m/s]. The maxima since
    the start (``max_theta_norm``, ``max_energy_ratio``, ``max_abs_slide`` [m]) are the true
    peaks, located inside the integrator's steps.
    """

    t: float
    theta: float
    theta_dot: float
    x: float
    x_dot: float
    u: float
    u_dot: float
    mode: c.Mode
    sigma: int
    impacts: int
    significant_impacts: int
    flags: c.Flag
    max_theta_norm: float
    max_energy_ratio: float
    max_abs_slide: float
    stall_reason: c.StallReason
    net_slide: float
    theta_norm: float
    theta_norm_dot: float
    tau: float

    @classmethod
    def from_vector(cls, st: np.ndarray, block: Block) -> BlockState:
        """Name the entries of a kernel state vector."""
        x, x_dot = cm_position(st[lay.S_THETA], st[lay.S_OMEGA], st[lay.S_U], st[lay.S_V],
                               st[lay.S_SIGMA], block)
        return cls(
            t=float(st[lay.S_T]), theta=float(st[lay.S_THETA]), theta_dot=float(st[lay.S_OMEGA]),
            x=float(x), x_dot=float(x_dot), u=float(st[lay.S_U]), u_dot=float(st[lay.S_V]),
            mode=c.Mode(int(st[lay.S_MODE])), sigma=int(st[lay.S_SIGMA]),
            impacts=int(st[lay.S_IMPACTS]), significant_impacts=int(st[lay.S_SIG_IMPACTS]),
            flags=c.Flag(int(st[lay.S_FLAGS])), max_theta_norm=float(st[lay.S_MAX_THETA_NORM]),
            max_energy_ratio=float(st[lay.S_MAX_ETA]), max_abs_slide=float(st[lay.S_MAX_SLIDE]),
            stall_reason=c.StallReason(int(st[lay.S_STALL_REASON])),
            net_slide=float(st[lay.S_U] - st[lay.S_U0]),
            theta_norm=float(st[lay.S_THETA] / block.psi),
            theta_norm_dot=float(st[lay.S_OMEGA] / (block.p * block.psi)),
            tau=float(st[lay.S_T] * block.p))


def cm_position(theta, theta_dot, u, u_dot, sigma, block: Block):
    """Centre-of-mass horizontal position and velocity from base coordinates (spec §1):
    ``x = u + sigma (R sin(psi - |theta|) - b)``, ``x_dot = u_dot - R cos(psi - |theta|)
    theta_dot``. Works on scalars and arrays."""
    q = block.psi - np.abs(theta)
    x = u + sigma * (block.R * np.sin(q) - block.b)
    x_dot = u_dot - block.R * np.cos(q) * theta_dot
    return x, x_dot
