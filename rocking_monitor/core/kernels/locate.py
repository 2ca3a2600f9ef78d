"""Root finding on a step: where an event function crosses zero, to its tolerance.

Every trial is a real step of the active method from the step's start (never an
interpolant's value), so a located event is as accurate as an ordinary step. Where the event's
first and second derivatives are known (impact, overturning, slip stop), each trial is the
root of the Hermite interpolant of the bracket's ends; otherwise, and for *fresh* functions
(zero at the step's start), modified regula falsi.
"""

import math

from rocking_monitor.core import layout as lay
from rocking_monitor.core.kernels.jit import inline_kernel, kernel
from rocking_monitor.core.kernels.stages import stage
from rocking_monitor.core.kernels.steppers import step

EPS = 2.220446049250313e-16


@inline_kernel
def slopes(j, sigma, nu, dth, dom, dv):
    """First and second time derivatives of event function ``j`` (``codes.EV_*``) from the
    state derivatives; NaN where the stage does not give them (the force margins, the slip
    stop's curvature)."""
    if j == lay.EV_IMPACT:
        return sigma * dth, sigma * dom
    if j == lay.EV_OVERTURN:
        return -sigma * dth, -sigma * dom
    if j == lay.EV_SLIP_STOP:
        return nu * dv, math.nan
    return math.nan, math.nan


@kernel
def probe(j, s, dt, exc, P):
    """A real step of size ``dt`` from the step start ``s`` (a ``StepStart``): event ``j``'s
    value, first and second derivatives at its end, and the step's result (``layout.R_*``)."""
    mode, sigma, nu = s.mode, s.sigma, s.nu
    r = step(s, dt, exc, P)
    e = stage(mode, sigma, nu, r[lay.R_TH], r[lay.R_OM], r[lay.R_V], r[lay.R_AH], r[lay.R_G],
              r[lay.R_PHIDD], P)
    d1, d2 = slopes(j, sigma, nu, e[lay.G_DTH], e[lay.G_DOM], e[lay.G_DV])
    return e[lay.G_EV + j], d1, d2, r


@kernel
def tolerance(j, P):
    """Event tolerance of function ``j``: rad, m/s or m/s^2."""
    if j <= lay.EV_OVERTURN:
        return P[lay.P_THETA_TOL]
    if j == lay.EV_SLIP_STOP:
        return P[lay.P_V_TOL]
    return P[lay.P_F_TOL]


@kernel
def hermite_coefficients(w, fa, da, ca, fb, db, cb):
    """Coefficients (lowest power first) in ``s = (t - a) / w`` of the Hermite interpolant
    with values ``fa``, ``fb``, slopes ``da``, ``db`` and, unless NaN, second derivatives
    ``ca``, ``cb`` at the ends of ``[a, a + w]``: quintic with them, cubic without."""
    if math.isnan(ca) or math.isnan(cb):
        k2 = -3.0 * fa - 2.0 * w * da + 3.0 * fb - w * db
        k3 = 2.0 * fa + w * da - 2.0 * fb + w * db
        return fa, w * da, k2, k3, 0.0, 0.0
    wa = w * da
    wb = w * db
    qa = w * w * ca
    qb = w * w * cb
    k3 = -10.0 * fa - 6.0 * wa - 1.5 * qa + 10.0 * fb - 4.0 * wb + 0.5 * qb
    k4 = 15.0 * fa + 8.0 * wa + 1.5 * qa - 15.0 * fb + 7.0 * wb - qb
    k5 = -6.0 * fa - 3.0 * wa - 0.5 * qa + 6.0 * fb - 3.0 * wb + 0.5 * qb
    return fa, wa, 0.5 * qa, k3, k4, k5


@kernel
def hermite_root(a, ga, da, ca, b, gb, db, cb, target):
    """Where the Hermite interpolant of ``g`` on ``[a, b]`` equals ``target``, by safeguarded
    Newton on the polynomial. Values ``ga > target > gb``, slopes ``da``, ``db``; with the
    second derivatives ``ca``, ``cb`` the quintic interpolant, without (NaN) the cubic."""
    w = b - a
    fa = ga - target
    fb = gb - target
    k0, k1, k2, k3, k4, k5 = hermite_coefficients(w, fa, da, ca, fb, db, cb)
    lo = 0.0
    hi = 1.0
    s = fa / (fa - fb)
    for _ in range(40):
        f = k0 + s * (k1 + s * (k2 + s * (k3 + s * (k4 + s * k5))))
        if f == 0.0:
            break
        if f > 0.0:
            lo = s
        else:
            hi = s
        d = k1 + s * (2.0 * k2 + s * (3.0 * k3 + s * (4.0 * k4 + s * 5.0 * k5)))
        s_new = s - f / d if d != 0.0 else -1.0
        if not (lo < s_new < hi):
            s_new = 0.5 * (lo + hi)
        # 1e-14 of the bracket is far below what a trial needs (the tolerance over the slope)
        # and above the round-off where Newton would stall and bisect to the end
        if abs(s_new - s) <= 1e-14 or hi - lo <= 1e-14:
            s = s_new
            break
        s = s_new
    return a + w * s


@kernel
def locate(j, fresh, s, ev_start, ev_end, exc, P):
    """Step size in ``(0, b]`` at which event ``j`` crosses zero, on the crossed side, and
    the step's result there, for a step from ``s`` (a ``StepStart``).

    ``ev_end`` is ``(b, gb, db, cb, rb)``: ``gb <= 0`` the event value at ``b``, ``db``,
    ``cb`` its first and second derivatives and ``rb`` the step to ``b``; ``ev_start`` is
    ``(g0, d0, c0)``, the same at 0 with ``g0 > 0`` (unused when fresh). Where both slopes
    are known each trial is the root of the Hermite interpolant on the bracket, aimed half a
    tolerance past zero: one or two real steps locate an impact. A fresh function is searched
    on ``g(dt) / dt``, which removes its trivial root at 0. At most 200 trials.
    """
    b, gb, db, cb, rb = ev_end
    g0, d0, c0 = ev_start
    tol = tolerance(j, P)
    t_eps = 16.0 * EPS * max(1.0, abs(s.t))
    a = 0.0
    da = d0
    ca = c0
    hermite = not fresh and not math.isnan(d0)
    if fresh:
        qb = gb / b
        qa = 0.0
        have_a = False
    else:
        qb = gb
        qa = g0
        have_a = True
    ga = qa
    qb_true = qb
    side = 0
    for _ in range(200):
        width = b - a
        g_true = qb_true * b if fresh else qb_true
        if width <= t_eps:
            break
        if fresh:
            if have_a and width <= 1e-10 * b:
                break
        elif abs(g_true) <= tol:
            break
        if hermite:  # the slopes' kind depends on j alone, so every trial has them too
            m = hermite_root(a, ga, da, ca, b, qb_true, db, cb, -0.5 * tol)
        elif have_a and qa != qb:
            m = b - qb * (b - a) / (qb - qa)
        else:
            m = 0.5 * (a + b)
        if not (a < m < b):
            m = 0.5 * (a + b)
        gm, dm, cm, rm = probe(j, s, m, exc, P)
        qm = gm / m if fresh else gm
        if qm <= 0.0:
            b = m
            qb = qm
            qb_true = qm
            db = dm
            cb = cm
            rb = rm
            if side == -1:
                qa *= 0.5
            side = -1
        else:
            a = m
            qa = qm
            ga = gm
            da = dm
            ca = cm
            have_a = True
            if side == 1:
                qb *= 0.5
            side = 1
    return b, rb
