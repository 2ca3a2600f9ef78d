"""Equations of motion of each contact mode (spec §3), compiled.

Everything is per unit mass, in SI units, in the deck frame. ``theta > 0`` pivots on the left
(-x) bottom corner; ``sigma`` is the pivot side (+1 left, -1 right), ``nu`` the sign of the
pivot's slip velocity, ``g_eff = g + a_v`` the effective gravity. The generalized coordinates
are ``(theta, omega, u, v)``: rotation, its rate, the base position u and its rate (the pivot
slip velocity, spec §0).

Besides the derivatives, :func:`rhs_deck` returns the two force margins of the mode (positive while
the mode is admissible), so the integrator can test them at every stage of a step (D10).
"""

import math

from rocking_monitor.core import codes as c
from rocking_monitor.core import layout as lay
from rocking_monitor.core.kernels.jit import inline_kernel, kernel

INF = math.inf


@inline_kernel
def deck_accel(exc, t):
    """Deck motion ``(a_h, a_v, phi_dd)`` at time ``t`` [s]: horizontal and vertical
    acceleration [m/s^2] and the deck's angular acceleration about the axis normal to the
    rocking plane, in the sense of theta [rad/s^2] (spec §9; zero unless given).

    ``exc`` is an excitation vector (``layout.EXC_*``): harmonic motion ``a = A sin(w t +
    phi)`` per channel, or a linear segment between two samples (streaming and sampled
    records).
    """
    if exc[lay.EXC_KIND] == lay.EXC_HARMONIC:
        A_v = exc[lay.EXC_A_V]
        A_r = exc[lay.EXC_A_R]
        a_v = A_v * math.sin(exc[lay.EXC_W_V] * t + exc[lay.EXC_PHI_V]) if A_v != 0.0 else 0.0
        phi_dd = (A_r * math.sin(exc[lay.EXC_W_R] * t + exc[lay.EXC_PHI_R]) if A_r != 0.0
                  else 0.0)
        return exc[lay.EXC_A_H] * math.sin(exc[lay.EXC_W_H] * t + exc[lay.EXC_PHI_H]), a_v, phi_dd
    t0 = exc[lay.EXC_T0]
    span = exc[lay.EXC_T1] - t0
    w = (t - t0) / span if span > 0.0 else 1.0
    ah0, av0, r0 = exc[lay.EXC_AH0], exc[lay.EXC_AV0], exc[lay.EXC_R0]
    return (ah0 + w * (exc[lay.EXC_AH1] - ah0), av0 + w * (exc[lay.EXC_AV1] - av0),
            r0 + w * (exc[lay.EXC_R1] - r0))


@inline_kernel
def g_eff_rate(exc, t):
    """Time derivative of the effective gravity ``g + a_v`` at ``t`` [s] [m/s^3]; on a linear
    segment its constant slope."""
    if exc[lay.EXC_KIND] == lay.EXC_HARMONIC:
        A_v = exc[lay.EXC_A_V]
        w_v = exc[lay.EXC_W_V]
        return A_v * w_v * math.cos(w_v * t + exc[lay.EXC_PHI_V]) if A_v != 0.0 else 0.0
    span = exc[lay.EXC_T1] - exc[lay.EXC_T0]
    return (exc[lay.EXC_AV1] - exc[lay.EXC_AV0]) / span if span > 0.0 else 0.0


@inline_kernel
def rock_forces(sigma, theta, omega, a_h, g_eff, phi_dd, P):
    """ROCK (pivot stuck): angular acceleration and contact force per unit mass (§3.3).

    ``phi_dd`` [rad/s^2] is the deck's angular acceleration (theta's sense). Its Euler force
    field is taken about the pivot (spec §9: ``-I_o phi_dd`` in the moment equation), so the
    contact force also carries its resultant ``-phi_dd x (r_cm - r_pivot)``. Returns
    ``(alpha, f_x, f_y)`` with alpha in rad/s^2 (relative to the deck) and forces in m/s^2.
    """
    R = P[lay.P_R]
    q = P[lay.P_PSI] - sigma * theta
    s = math.sin(q)
    co = math.cos(q)
    # the contact force follows the absolute angular acceleration (relative + the deck's)
    alpha_abs = -0.75 / R * (sigma * g_eff * s - a_h * co)
    f_x = a_h - R * (co * alpha_abs + sigma * s * omega * omega)
    f_y = g_eff + R * (sigma * s * alpha_abs - co * omega * omega)
    return alpha_abs - phi_dd, f_x, f_y


@inline_kernel
def rock_slide_accels(sigma, nu, theta, omega, a_h, g_eff, phi_dd, P):
    """ROCK_SLIDE (pivot slipping in direction nu, kinetic friction): §3.4.

    With the Euler moment of §9 the centre-of-mass moment equation reads ``I_cm (theta'' +
    phi_dd) = -R f_y (sigma s + nu mu c)``, which gives ``f_y = (g' - R c omega^2 - R sigma
    s phi_dd) / D``. Returns ``(alpha, u_ddot, f_y, normal_margin)``: angular acceleration
    [rad/s^2], base acceleration [m/s^2], normal force per unit mass [m/s^2], and ``D f_y``
    whose sign decides lift-off.

    ``P[P_ROCK_SLIDE_EQS]`` other than the spec's (analysis only) swaps in the paper's
    printed equations, see :func:`printed_rock_slide`; the kinematics of the pivot
    (``u_ddot`` from ``x_ddot`` and ``alpha``) stay exact.
    """
    R = P[lay.P_R]
    mu = P[lay.P_MU_K]
    q = P[lay.P_PSI] - sigma * theta
    s = math.sin(q)
    co = math.cos(q)
    eqs = P[lay.P_ROCK_SLIDE_EQS]
    if eqs == c.ROCK_SLIDE_EQS_PRINTED:
        alpha, x_ddot, f_y, normal = printed_rock_slide(sigma, nu, s, co, omega, a_h, g_eff,
                                                        phi_dd, P)
    else:
        normal = g_eff - R * co * omega * omega - R * sigma * s * phi_dd
        den = 1.0 + 3.0 * s * s + 3.0 * sigma * nu * mu * s * co
        f_y = normal / den
        alpha = -3.0 / R * sigma * (s + sigma * nu * mu * co) * f_y - phi_dd
        friction = nu * mu * f_y
        if eqs == c.ROCK_SLIDE_EQS_PRINTED_FRICTION:
            friction *= sigma * co  # eq. 15's spurious S(Theta) cos psi(1 - |Theta|)
        x_ddot = -a_h - friction
    u_ddot = x_ddot + R * (co * alpha + sigma * s * omega * omega)
    return alpha, u_ddot, f_y, normal


@inline_kernel
def printed_rock_slide(sigma, nu, s, co, omega, a_h, g_eff, phi_dd, P):
    """The paper's eqs. 12-16 exactly as printed, in SI (analysis only: not physical).

    ``Theta'' = -f_1``, ``X'' = -f_2 - 4/3 a_h/g`` with ``gamma = 3/4`` (eq. 16), ``S(Theta) =
    sigma`` and ``S(x_o') = nu``, the sign of the pivot's slip velocity (the corrected eq. 20:
    the printed one lacks ``Theta'``),
    ``N = 1 + a_v/g - gamma c Theta'^2``, ``D = 1 + gamma s^2 + gamma S(Theta) S(x_o') mu_k
    c s``, ``f_1 = S(Theta) (s + S(Theta) S(x_o') mu_k c) N / D`` and ``f_2 = S(Theta)
    S(x_o') mu_k c N / (gamma D)``. With ``theta = psi Theta``, ``t = tau / p`` and
    ``x = R X``: ``alpha = -psi p^2 f_1`` and ``x_ddot = -a_h - R p^2 f_2``. Against the
    spec (§8, eq. 14 (a)-(c), eq. 15) this lacks the overall 1/psi in f_1 and the psi^2 on
    the centripetal term, has the wrong gamma in D and the factor ``S(Theta) c`` on the
    friction. The deck's rotation enters as in the spec. Returns ``(alpha, x_ddot, g N /
    D, g N)`` [rad/s^2, m/s^2, m/s^2, m/s^2]; the last decides lift-off.
    """
    R = P[lay.P_R]
    psi = P[lay.P_PSI]
    mu = P[lay.P_MU_K]
    gamma = 0.75
    # g N: Theta'^2 = omega^2 / (p psi)^2 and g gamma / p^2 = R, so g gamma c Theta'^2 = R c
    # omega^2 / psi^2 (the spec's term is R c omega^2)
    normal = g_eff - R * co * omega * omega / (psi * psi) - R * sigma * s * phi_dd
    den = 1.0 + gamma * s * s + gamma * sigma * nu * mu * co * s
    p2 = P[lay.P_P] * P[lay.P_P]
    scale = normal / (P[lay.P_G] * den)  # N / D
    alpha = -psi * p2 * sigma * (s + sigma * nu * mu * co) * scale - phi_dd
    x_ddot = -a_h - R * p2 * sigma * nu * mu * co * scale / gamma
    return alpha, x_ddot, normal / den, normal


@inline_kernel
def rest_margins(a_h, g_eff, phi_dd, P):
    """REST's admission rule (spec §3.1): ``(tipping, sliding)`` margins [m/s^2], both
    positive while the block stays at rest: ``b/h g' - |a_tip|`` and ``mu_s g' - |a_h|``.

    The event function of REST and the flat-mode selector both use these, so the two can
    never disagree about whether REST holds.
    """
    k = P[lay.P_B] / P[lay.P_H]
    mu_s = P[lay.P_MU_S]
    sliding = INF if mu_s == INF else mu_s * g_eff - abs(a_h)
    return k * g_eff - abs(tipping_accel(a_h, phi_dd, P)), sliding


@inline_kernel
def rock_margins(sigma, theta, omega, a_h, g_eff, phi_dd, P):
    """ROCK's admission rule (spec §3.3): ``(friction, normal, f_x, alpha)``: the friction
    margin ``mu_s f_y - |f_x|`` and the normal force ``f_y`` [m/s^2], both positive while
    the pivot stays stuck on the deck, with the contact force ``f_x`` and the angular
    acceleration [rad/s^2]. Used by ROCK's event functions and by the selector alike."""
    alpha, f_x, f_y = rock_forces(sigma, theta, omega, a_h, g_eff, phi_dd, P)
    mu_s = P[lay.P_MU_S]
    friction = INF if mu_s == INF else mu_s * f_y - abs(f_x)
    return friction, f_y, f_x, alpha


@inline_kernel
def rhs_deck(mode, sigma, nu, theta, omega, v, a_h, g_eff, phi_dd, P):
    """Time derivatives of ``(theta, omega, u, v)`` and the mode's two force margins, for the
    deck acceleration ``a_h``, effective gravity ``g_eff = g + a_v`` [m/s^2] and deck angular
    acceleration ``phi_dd`` [rad/s^2].

    Margins (m/s^2, positive while admissible): REST ``min`` of :func:`rest_margins` and
    ``g'``; SLIDE ``inf`` and ``g'``; ROCK :func:`rock_margins`; ROCK_SLIDE ``inf`` and
    ``D f_y``.
    """
    if mode == c.ROCK:
        friction, f_y, _, alpha = rock_margins(sigma, theta, omega, a_h, g_eff, phi_dd, P)
        return omega, alpha, 0.0, 0.0, friction, f_y
    if mode == c.ROCK_SLIDE:
        alpha, u_ddot, f_y, normal = rock_slide_accels(sigma, nu, theta, omega, a_h, g_eff,
                                                       phi_dd, P)
        return omega, alpha, v, u_ddot, INF, normal
    if mode == c.SLIDE:
        return 0.0, 0.0, v, -a_h - nu * P[lay.P_MU_K] * g_eff, INF, g_eff
    if mode == c.REST:
        tipping, sliding = rest_margins(a_h, g_eff, phi_dd, P)
        return 0.0, 0.0, 0.0, 0.0, min(tipping, sliding), g_eff
    return 0.0, 0.0, 0.0, 0.0, INF, INF


@inline_kernel
def tipping_accel(a_h, phi_dd, P):
    """Horizontal deck acceleration that tips a block in full contact like ``a_h`` and the
    deck's angular acceleration together: ``a_h - 4 R phi_dd / (3 cos psi)`` [m/s^2]."""
    if phi_dd == 0.0:
        return a_h
    return a_h - 4.0 * P[lay.P_R] * phi_dd / (3.0 * math.cos(P[lay.P_PSI]))


@inline_kernel
def geometric_events(mode, sigma, nu, theta, v, P):
    """Event functions that depend on the state alone (positive while nothing happens).

    Returns ``(impact, overturn, slip_stop)``: ``sigma theta`` (reaching 0 is an impact),
    ``theta_ov - sigma theta`` and ``nu v`` (the slip velocity reaching 0).
    """
    if mode == c.ROCK:
        return sigma * theta, P[lay.P_THETA_OV] - sigma * theta, INF
    if mode == c.ROCK_SLIDE:
        return sigma * theta, P[lay.P_THETA_OV] - sigma * theta, nu * v
    if mode == c.SLIDE:
        return INF, INF, nu * v
    return INF, INF, INF


@inline_kernel
def energy_ratio_and_rate(theta, omega, alpha, g_eff, g_rate, R, psi, cos_psi):
    """:func:`energy_ratio` and its time derivative [1/s] along a rocking motion with angular
    acceleration ``alpha`` [rad/s^2] while the effective gravity changes at ``g_rate``
    [m/s^3]; NaN for both when ``g_eff <= 0``. Plain floats (``R`` [m], ``psi`` [rad] and its
    cosine), so the step loop calls it without passing arrays."""
    if g_eff <= 0.0:
        return math.nan, math.nan
    q = psi - abs(theta)
    sigma = 1.0 if theta >= 0.0 else -1.0
    kinetic = (2.0 / 3.0) * R * omega * omega / g_eff
    rate = ((4.0 / 3.0) * R * omega * alpha / g_eff - kinetic * g_rate / g_eff
            + sigma * math.sin(q) * omega)
    return (kinetic + math.cos(q) - cos_psi) / (1.0 - cos_psi), rate / (1.0 - cos_psi)


@kernel
def energy_ratio(theta, omega, g_eff, P):
    """Frozen-field energy ratio eta = E / E_crit of the rotation about the pivot (§7).

    NaN when ``g_eff <= 0`` (undefined). Uses ``E = 1/2 I_o omega^2 + m g' R (cos(psi - |theta|)
    - cos psi)`` and ``E_crit = m g' R (1 - cos psi)``.
    """
    if g_eff <= 0.0:
        return math.nan
    R = P[lay.P_R]
    psi = P[lay.P_PSI]
    cpsi = math.cos(psi)
    kinetic = (2.0 / 3.0) * R * omega * omega / g_eff
    return (kinetic + math.cos(psi - abs(theta)) - cpsi) / (1.0 - cpsi)
