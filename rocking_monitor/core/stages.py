"""The right-hand side at one stage of a step, with the deck motion and the event values.

Every stepper (RK4, Dormand-Prince 5(4), DOP853) evaluates the model through these two.
"""

from rocking_monitor.core import codes as c
from rocking_monitor.core.dynamics import deck_accel, geometric_events, rhs_deck
from rocking_monitor.core.jit import kernel


@kernel
def deck(exc, t, P):
    """Deck ``(a_h, g_eff, phi_dd)`` at time ``t`` [s] (m/s^2, m/s^2, rad/s^2)."""
    a_h, a_v, phi_dd = deck_accel(exc, t)
    return a_h, P[c.P_G] + a_v, phi_dd


@kernel
def stage(mode, sigma, nu, th, om, v, a_h, g_eff, phi_dd, P):
    """Derivatives at a stage plus all five event values there."""
    dth, dom, du, dv, ea, eb = rhs_deck(mode, sigma, nu, th, om, v, a_h, g_eff, phi_dd, P)
    gi, go, gs = geometric_events(mode, sigma, nu, th, v, P)
    return dth, dom, du, dv, gi, go, gs, ea, eb
