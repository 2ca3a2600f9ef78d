"""Compiled start states: the mode a block starts in, and a state at rest."""

import math

import numpy as np

from rocking_monitor.core import codes as c
from rocking_monitor.core import layout as lay
from rocking_monitor.core.kernels.dynamics import deck_accel, energy_ratio
from rocking_monitor.core.kernels.jit import kernel
from rocking_monitor.core.kernels.transitions import select_flat, select_rock_or_rock_slide


@kernel
def initial_mode(st, P, exc):
    """Select the mode of the state ``st`` from the excitation at its time (spec §4) and
    set its energy-ratio maximum."""
    t = st[lay.S_T]
    th = st[lay.S_THETA]
    om = st[lay.S_OMEGA]
    v = st[lay.S_V]
    if th == 0.0 and om == 0.0:
        mode, sigma, nu, flags = select_flat(v, t, exc, P)
    else:
        sigma = 1.0 if (th > 0.0 or (th == 0.0 and om > 0.0)) else -1.0
        if v != 0.0:
            mode = c.ROCK_SLIDE
            nu = 1.0 if v > 0.0 else -1.0
            flags = 0
        else:
            mode, nu, flags = select_rock_or_rock_slide(sigma, th, om, t, exc, P)
    st[lay.S_MODE] = mode
    st[lay.S_SIGMA] = sigma
    st[lay.S_NU] = nu
    st[lay.S_FLAGS] = flags
    eta = energy_ratio(th, om, P[lay.P_G] + deck_accel(exc, t)[1], P)
    st[lay.S_MAX_ETA] = eta if math.isfinite(eta) else 0.0


@kernel
def rest_state(P, exc, t0):
    """A state at rest (theta = 0, no slip) at ``t0`` [s], base at u = 0, the mode selected
    from the excitation ``exc`` at ``t0`` (compiled; the same as :func:`initial_state`)."""
    st = np.zeros(lay.N_STATE)
    st[lay.S_T] = t0
    st[lay.S_EVENT_T] = t0
    st[lay.S_DT_NEXT] = P[lay.P_STEP]
    initial_mode(st, P, exc)
    return st
