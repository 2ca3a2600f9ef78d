"""The right-hand side at one stage of a step, with the deck motion and the event values.

Every stepper (RK4, Dormand-Prince 5(4), DOP853) evaluates the model through these two.
Each comes twice from one definition: as a kernel, and inlined into its caller
(``*_inlined``) for DOP853, whose twelve stages a step made the call itself a third of the
step's cost. Inlining everywhere would triple the cold compile time for no measurable gain
in the other steppers.
"""

from rocking_monitor.core import layout as lay
from rocking_monitor.core.kernels.dynamics import deck_accel, geometric_events, rhs_deck
from rocking_monitor.core.kernels.jit import inline_kernel, kernel


def _deck(exc, t, P):
    """Deck ``(a_h, g_eff, phi_dd)`` at time ``t`` [s] (m/s^2, m/s^2, rad/s^2)."""
    a_h, a_v, phi_dd = deck_accel(exc, t)
    return a_h, P[lay.P_G] + a_v, phi_dd


def _stage(mode, sigma, nu, th, om, v, a_h, g_eff, phi_dd, P):
    """Derivatives at a stage plus all five event values there."""
    dth, dom, du, dv, ea, eb = rhs_deck(mode, sigma, nu, th, om, v, a_h, g_eff, phi_dd, P)
    gi, go, gs = geometric_events(mode, sigma, nu, th, v, P)
    return dth, dom, du, dv, gi, go, gs, ea, eb


deck = kernel(_deck)
stage = kernel(_stage)
deck_inlined = inline_kernel(_deck)
stage_inlined = inline_kernel(_stage)
