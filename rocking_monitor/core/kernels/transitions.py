"""Mode selection and the transitions of spec §4, compiled.

Each function takes the state at an event (already located) and returns the new mode with
its pivot side, slip direction and flags. A mode is admitted by the same margins that its
event functions watch (:func:`~rocking_monitor.core.kernels.dynamics.rest_margins`,
:func:`~rocking_monitor.core.kernels.dynamics.rock_margins`): admissible while every margin is
> 0, left as soon as one is <= 0, so a selector can never pick a mode whose event fires at
once (the integrator's no-progress guard, D16, catches what is left).
"""


from rocking_monitor.core import codes as c
from rocking_monitor.core import layout as lay
from rocking_monitor.core.kernels.dynamics import (
    deck_accel,
    rest_margins,
    rock_margins,
    rock_slide_accels,
    tipping_accel,
)
from rocking_monitor.core.kernels.jit import kernel

# A REST margin within its tolerance of zero is a crossing only if it is still below zero
# this long after (normalized time): a deck that just touches a threshold and turns back is a
# tangency, and the block stays at rest (docs/model.md, "Tangencies").
TANGENCY_TAU = 1e-6


@kernel
def _sign(x):
    return 1.0 if x > 0.0 else -1.0


@kernel
def _rest_margins_at(t, exc, P):
    """REST's (tipping, sliding) margins [m/s^2] under the deck at time ``t`` [s]."""
    a_h, a_v, phi_dd = deck_accel(exc, t)
    return rest_margins(a_h, P[lay.P_G] + a_v, phi_dd, P)


@kernel
def slip_onset(sigma, theta, omega, t, exc, P):
    """Slip direction when a stuck pivot starts to slip: ``nu = -sign(f_x)`` (D13).

    Returns ``(nu, flags)``; flags ``F_SLIP_DIRECTION`` when the resulting slip acceleration
    points against ``nu`` (§4, slip-direction consistency).
    """
    a_h, a_v, phi_dd = deck_accel(exc, t)
    g_eff = P[lay.P_G] + a_v
    _, _, f_x, _ = rock_margins(sigma, theta, omega, a_h, g_eff, phi_dd, P)
    nu = -_sign(f_x)
    _, u_ddot, _, _ = rock_slide_accels(sigma, nu, theta, omega, a_h, g_eff, phi_dd, P)
    return nu, (c.F_SLIP_DIRECTION if u_ddot * nu < 0.0 else 0)


@kernel
def select_rock_or_rock_slide(sigma, theta, omega, t, exc, P):
    """Pivot stuck if static friction can hold it (§3.3), else slipping against ``f_x``.

    Returns ``(mode, nu, flags)``.
    """
    a_h, a_v, phi_dd = deck_accel(exc, t)
    g_eff = P[lay.P_G] + a_v
    friction, f_y, _, _ = rock_margins(sigma, theta, omega, a_h, g_eff, phi_dd, P)
    if f_y <= 0.0:
        return c.LIFTOFF, 0.0, c.F_LIFTOFF
    if friction > 0.0:
        return c.ROCK, 0.0, 0
    nu, flags = slip_onset(sigma, theta, omega, t, exc, P)
    return c.ROCK_SLIDE, nu, flags


@kernel
def select_flat(v, t, exc, P):
    """Mode of a block in full contact (theta = omega = 0) with base velocity ``v`` (§4).

    Uses the ramp rule (D7) when both thresholds are exceeded. The rocking threshold is on
    the tipping acceleration (the deck's angular acceleration included, §9), the sliding one
    on ``a_h``. Returns ``(mode, sigma, nu, flags)``.
    """
    a_h, a_v, phi_dd = deck_accel(exc, t)
    g_eff = P[lay.P_G] + a_v
    if g_eff <= 0.0:
        return c.LIFTOFF, 1.0, 0.0, c.F_LIFTOFF
    k = P[lay.P_B] / P[lay.P_H]
    mu_s = P[lay.P_MU_S]
    if v != 0.0:
        nu = _sign(v)
        if P[lay.P_MU_K] <= k:
            return c.SLIDE, 1.0, nu, 0
        return c.ROCK_SLIDE, -nu, nu, 0
    tip_margin, slide_margin = rest_margins(a_h, g_eff, phi_dd, P)
    tips = tip_margin <= 0.0
    slides = slide_margin <= 0.0
    tol = P[lay.P_F_TOL]
    if (tips and tip_margin >= -tol) or (slides and slide_margin >= -tol):
        tip_later, slide_later = _rest_margins_at(t + TANGENCY_TAU / P[lay.P_P], exc, P)
        tips = tips and (tip_margin < -tol or tip_later < 0.0)
        slides = slides and (slide_margin < -tol or slide_later < 0.0)
    if not (tips or slides):
        return c.REST, 1.0, 0.0, 0
    if tips and (k <= mu_s or not slides):
        sigma = _sign(tipping_accel(a_h, phi_dd, P))
        mode, nu, flags = select_rock_or_rock_slide(sigma, 0.0, 0.0, t, exc, P)
        return mode, sigma, nu, flags
    nu = -_sign(a_h)
    if P[lay.P_MU_K] <= k:
        return c.SLIDE, 1.0, nu, 0
    return c.ROCK_SLIDE, -nu, nu, 0
