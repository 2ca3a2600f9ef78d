"""One integration step of the active mode: classic RK4, Dormand-Prince 5(4) and DOP853.

A step also reports the smallest value each event function took at the step's interior
stages, so a threshold that dips below zero inside a step is not missed (spec D10). The event
functions are, in order: impact (``sigma theta``), overturning, slip stop (``nu v``), force
margin A and force margin B (see :func:`rocking_monitor.core.kernels.dynamics.rhs_deck`).
"""

import math

from rocking_monitor.core import codes as c
from rocking_monitor.core import layout as lay
from rocking_monitor.core.kernels.dop853 import dop853_step
from rocking_monitor.core.kernels.jit import kernel
from rocking_monitor.core.kernels.stages import deck, stage


@kernel
def rk4_step(s, dt, exc, P):
    """Classic RK4 step of size ``dt`` from the step start ``s`` (a ``StepStart``).

    Returns the new state, an error estimate (always 0), the minimum of each event function
    over the two midpoint stages and where (0.5), and the deck at ``t + dt`` (``layout.R_*``).
    """
    mode, sigma, nu, th, om, u, v, t, k1th, k1om, k1u, k1v = s
    hh = 0.5 * dt
    ah_m, g_m, r_m = deck(exc, t + hh, P)  # both midpoint stages share it
    ah_1, g_1, r_1 = deck(exc, t + dt, P)
    a_th, a_om, a_u, a_v, gi2, go2, gs2, ea2, eb2 = stage(
        mode, sigma, nu, th + hh * k1th, om + hh * k1om, v + hh * k1v, ah_m, g_m, r_m, P)
    b_th, b_om, b_u, b_v, gi3, go3, gs3, ea3, eb3 = stage(
        mode, sigma, nu, th + hh * a_th, om + hh * a_om, v + hh * a_v, ah_m, g_m, r_m, P)
    c_th, c_om, c_u, c_v, _, _, _, _, _ = stage(
        mode, sigma, nu, th + dt * b_th, om + dt * b_om, v + dt * b_v, ah_1, g_1, r_1, P)
    w = dt / 6.0
    th1 = th + w * (k1th + 2.0 * (a_th + b_th) + c_th)
    om1 = om + w * (k1om + 2.0 * (a_om + b_om) + c_om)
    u1 = u + w * (k1u + 2.0 * (a_u + b_u) + c_u)
    v1 = v + w * (k1v + 2.0 * (a_v + b_v) + c_v)
    return (th1, om1, u1, v1, 0.0, min(gi2, gi3), min(go2, go3), min(gs2, gs3),
            min(ea2, ea3), min(eb2, eb3), 0.5, 0.5, 0.5, 0.5, 0.5, ah_1, g_1, r_1)


# Dormand-Prince 5(4) tableau.
_C2, _C3, _C4, _C5 = 1.0 / 5.0, 3.0 / 10.0, 4.0 / 5.0, 8.0 / 9.0
_A21 = 1.0 / 5.0
_A31, _A32 = 3.0 / 40.0, 9.0 / 40.0
_A41, _A42, _A43 = 44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0
_A51, _A52, _A53, _A54 = 19372.0 / 6561.0, -25360.0 / 2187.0, 64448.0 / 6561.0, -212.0 / 729.0
_A61, _A62, _A63, _A64, _A65 = (9017.0 / 3168.0, -355.0 / 33.0, 46732.0 / 5247.0, 49.0 / 176.0,
                                -5103.0 / 18656.0)
_B1, _B3, _B4, _B5, _B6 = (35.0 / 384.0, 500.0 / 1113.0, 125.0 / 192.0, -2187.0 / 6784.0,
                           11.0 / 84.0)
_E1, _E3, _E4, _E5, _E6, _E7 = (71.0 / 57600.0, -71.0 / 16695.0, 71.0 / 1920.0,
                                -17253.0 / 339200.0, 22.0 / 525.0, -1.0 / 40.0)


@kernel
def dopri5_step(s, dt, exc, P):
    """Dormand-Prince 5(4) step; returns the 5th-order state, the scaled error norm
    (``<= 1`` means accept, with ``P_RTOL``/``P_ATOL``) and the interior event minima."""
    mode, sigma, nu, th, om, u, v, t, k1th, k1om, k1u, k1v = s
    x1, y1, z1, w1 = k1th, k1om, k1u, k1v
    ah_1, g_1, r_1 = deck(exc, t + dt, P)
    ah2, g2, r2 = deck(exc, t + _C2 * dt, P)
    ah3, g3, r3 = deck(exc, t + _C3 * dt, P)
    ah4, g4, r4 = deck(exc, t + _C4 * dt, P)
    ah5, g5, r5 = deck(exc, t + _C5 * dt, P)
    x2, y2, z2, w2, gi2, go2, gs2, ea2, eb2 = stage(
        mode, sigma, nu, th + dt * _A21 * x1, om + dt * _A21 * y1, v + dt * _A21 * w1,
        ah2, g2, r2, P)
    x3, y3, z3, w3, gi3, go3, gs3, ea3, eb3 = stage(
        mode, sigma, nu, th + dt * (_A31 * x1 + _A32 * x2), om + dt * (_A31 * y1 + _A32 * y2),
        v + dt * (_A31 * w1 + _A32 * w2), ah3, g3, r3, P)
    x4, y4, z4, w4, gi4, go4, gs4, ea4, eb4 = stage(
        mode, sigma, nu, th + dt * (_A41 * x1 + _A42 * x2 + _A43 * x3),
        om + dt * (_A41 * y1 + _A42 * y2 + _A43 * y3),
        v + dt * (_A41 * w1 + _A42 * w2 + _A43 * w3), ah4, g4, r4, P)
    x5, y5, z5, w5, gi5, go5, gs5, ea5, eb5 = stage(
        mode, sigma, nu, th + dt * (_A51 * x1 + _A52 * x2 + _A53 * x3 + _A54 * x4),
        om + dt * (_A51 * y1 + _A52 * y2 + _A53 * y3 + _A54 * y4),
        v + dt * (_A51 * w1 + _A52 * w2 + _A53 * w3 + _A54 * w4), ah5, g5, r5, P)
    x6, y6, z6, w6, _, _, _, _, _ = stage(
        mode, sigma, nu, th + dt * (_A61 * x1 + _A62 * x2 + _A63 * x3 + _A64 * x4 + _A65 * x5),
        om + dt * (_A61 * y1 + _A62 * y2 + _A63 * y3 + _A64 * y4 + _A65 * y5),
        v + dt * (_A61 * w1 + _A62 * w2 + _A63 * w3 + _A64 * w4 + _A65 * w5), ah_1, g_1, r_1, P)
    th1 = th + dt * (_B1 * x1 + _B3 * x3 + _B4 * x4 + _B5 * x5 + _B6 * x6)
    om1 = om + dt * (_B1 * y1 + _B3 * y3 + _B4 * y4 + _B5 * y5 + _B6 * y6)
    u1 = u + dt * (_B1 * z1 + _B3 * z3 + _B4 * z4 + _B5 * z5 + _B6 * z6)
    v1 = v + dt * (_B1 * w1 + _B3 * w3 + _B4 * w4 + _B5 * w5 + _B6 * w6)
    x7, y7, z7, w7, _, _, _, _, _ = stage(mode, sigma, nu, th1, om1, v1, ah_1, g_1, r_1, P)
    rtol = P[lay.P_RTOL]
    atol = P[lay.P_ATOL]
    err = 0.0
    for e, y0, yn in (
        (_E1 * x1 + _E3 * x3 + _E4 * x4 + _E5 * x5 + _E6 * x6 + _E7 * x7, th, th1),
        (_E1 * y1 + _E3 * y3 + _E4 * y4 + _E5 * y5 + _E6 * y6 + _E7 * y7, om, om1),
        (_E1 * z1 + _E3 * z3 + _E4 * z4 + _E5 * z5 + _E6 * z6 + _E7 * z7, u, u1),
        (_E1 * w1 + _E3 * w3 + _E4 * w4 + _E5 * w5 + _E6 * w6 + _E7 * w7, v, v1),
    ):
        sc = atol + rtol * max(abs(y0), abs(yn))
        q = dt * e / sc
        err += q * q
    err = math.sqrt(err / 4.0)
    mi, ci = _min_at(gi2, gi3, gi4, gi5)
    mo, co = _min_at(go2, go3, go4, go5)
    ms, cs = _min_at(gs2, gs3, gs4, gs5)
    ma, ca = _min_at(ea2, ea3, ea4, ea5)
    mb, cb = _min_at(eb2, eb3, eb4, eb5)
    return (th1, om1, u1, v1, err, mi, mo, ms, ma, mb, ci, co, cs, ca, cb, ah_1, g_1, r_1)


@kernel
def _min_at(g2, g3, g4, g5):
    """The smallest of DOPRI5's four interior stage values and its stage's ``c``."""
    m, at = g2, _C2
    if g3 < m:
        m, at = g3, _C3
    if g4 < m:
        m, at = g4, _C4
    if g5 < m:
        m, at = g5, _C5
    return m, at


@kernel
def step(s, dt, exc, P):
    """One step of size ``dt`` [s] from ``s`` (a ``StepStart``) with the configured method
    (``P_METHOD``)."""
    method = P[lay.P_METHOD]
    if method == c.METHOD_DOPRI5:
        return dopri5_step(s, dt, exc, P)
    if method == c.METHOD_DOP853:
        return dop853_step(s, dt, exc, P)
    return rk4_step(s, dt, exc, P)
