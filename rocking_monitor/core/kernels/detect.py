"""Event detection on one step: the earliest zero of any event function inside it (D10).

A step knows each event function at its start and end, its minimum over the interior stages
and that stage's place, and (impact, overturning, slip stop) its slopes at both ends. An event
is sought wherever any of these says the function may have gone below zero inside the step,
not only where it is below zero at the end:

* a stage below zero: a real step to that stage's place confirms it (and if not, a bounded
  scan of the step does);
* the cubic Hermite interpolant of a function with known slopes dips below zero inside;
* the parabola through the start, the lowest stage and the end dips below zero inside;
* in full contact (REST, SLIDE) under harmonic deck motion the margins depend on the deck
  alone, so their minimum over the step is found exactly (golden section on the deck) when
  the sampled values come near zero. Under a sampled record the margins are concave on each
  linear segment, so their minimum is at a sample.

Together with the integrator's step bound (a fraction of the fastest harmonic period, or the
sample interval of sampled input) this finds onsets, slip stops, impacts, lift-off and
overturning at any step size. A dip that stays above zero by less than the interpolants'
error is a grazing contact with no effect on the motion.
"""

import math

from rocking_monitor.core import codes as c
from rocking_monitor.core import layout as lay
from rocking_monitor.core.kernels.jit import inline_kernel, kernel
from rocking_monitor.core.kernels.locate import locate, probe, slopes
from rocking_monitor.core.kernels.stages import deck, stage

INF = math.inf
GOLDEN = 0.6180339887498949
SCAN_POINTS = 8  # the bounded scan when a stage saw a dip that its probe did not confirm
DIP_MARGIN = 0.25  # an interpolant's dip within this share of its depth above zero is probed


@kernel
def cubic_extremum(q0, d0, q1, d1, maximum):
    """Interior local minimum (``maximum`` False) or maximum of the cubic Hermite
    interpolant on ``s`` in (0, 1) with values ``q0``, ``q1`` and slopes per unit ``s``
    ``d0``, ``d1``: ``(s, value, second derivative per unit s^2)``, or ``(-1, nan, nan)``."""
    k1 = d0
    k2 = -3.0 * q0 - 2.0 * d0 + 3.0 * q1 - d1
    k3 = 2.0 * q0 + d0 - 2.0 * q1 + d1
    best_s = -1.0
    best_v = math.nan
    best_c = math.nan
    # roots of k1 + 2 k2 s + 3 k3 s^2
    a = 3.0 * k3
    b = 2.0 * k2
    if a == 0.0:
        roots = (-k1 / b if b != 0.0 else -1.0, -1.0)
    else:
        disc = b * b - 4.0 * a * k1
        if disc < 0.0:
            return best_s, best_v, best_c
        sq = math.sqrt(disc)
        roots = ((-b - sq) / (2.0 * a), (-b + sq) / (2.0 * a))
    for s in roots:
        if not (0.0 < s < 1.0):
            continue
        curv = 2.0 * k2 + 6.0 * k3 * s
        if (curv > 0.0) == maximum or curv == 0.0:
            continue
        value = q0 + s * (k1 + s * (k2 + s * k3))
        if best_s < 0.0 or (value > best_v if maximum else value < best_v):
            best_s, best_v, best_c = s, value, curv
    return best_s, best_v, best_c


@kernel
def _flat_margin(j, mode, sigma, nu, v, t, exc, P):
    """Event ``j`` of a full-contact mode at time ``t``: a function of the deck alone."""
    a_h, g_eff, phi_dd = deck(exc, t, P)
    return stage(mode, sigma, nu, 0.0, 0.0, v, a_h, g_eff, phi_dd, P)[lay.G_EV + j]


@kernel
def _golden_dip(j, mode, sigma, nu, v, t, dt, thr, exc, P):
    """Where in the step (fraction s) margin ``j`` of a full-contact mode is lowest, by
    golden section on the deck motion (at most 48 evaluations); stops early at the first
    value at or below ``thr``. Returns ``(s, value)``."""
    a = 0.0
    b = 1.0
    x1 = b - GOLDEN
    x2 = GOLDEN
    f1 = _flat_margin(j, mode, sigma, nu, v, t + x1 * dt, exc, P)
    f2 = _flat_margin(j, mode, sigma, nu, v, t + x2 * dt, exc, P)
    for _ in range(46):
        if f1 <= thr:
            return x1, f1
        if f2 <= thr:
            return x2, f2
        if f1 < f2:
            b = x2
            x2, f2 = x1, f1
            x1 = b - GOLDEN * (b - a)
            f1 = _flat_margin(j, mode, sigma, nu, v, t + x1 * dt, exc, P)
        else:
            a = x1
            x1, f1 = x2, f2
            x2 = a + GOLDEN * (b - a)
            f2 = _flat_margin(j, mode, sigma, nu, v, t + x2 * dt, exc, P)
        if b - a < 1e-9:
            break
    return (x1, f1) if f1 < f2 else (x2, f2)


@inline_kernel
def _dip(j, start, dt, ends, thr, search, exc, P):
    """Where inside the step of size ``dt`` from ``start`` (a ``StepStart``) (fraction ``s``
    in (0, 1)) to probe event ``j`` for a dip below ``thr`` that the step's end does not
    show; -1 where nothing suggests one. ``ends`` is ``(g0, d0, g1, d1, gm, cm)``: the values
    at the start and end with their slopes per unit ``s`` (NaN where unknown), the lowest
    stage and its place; ``search`` is ``(band, harmonic)`` (see :func:`find_event`)."""
    mode, sigma, nu, v, t = start.mode, start.sigma, start.nu, start.v, start.t
    g0, d0, g1, d1, gm, cm = ends
    band, harmonic = search
    best_s = -1.0
    best_v = INF
    if gm <= thr and 0.0 < cm < 1.0:
        best_s, best_v = cm, gm
    if mode == c.REST or mode == c.SLIDE:
        # the margins depend on the deck alone: find their minimum exactly
        if harmonic and j >= lay.EV_MARGIN_A and min(g0, g1, gm) < band:
            s, value = _golden_dip(j, mode, sigma, nu, v, t, dt, thr, exc, P)
            if value <= thr:
                return s
        return best_s
    if not math.isnan(d0) and not math.isnan(d1):
        # a cubic Hermite interpolant stays above min(g0, g1) - 4/27 (|d0| + |d1|)
        if min(g0, g1) - thr > 0.15 * (abs(d0) + abs(d1)) and best_s < 0.0:
            return -1.0
        s, value, _ = cubic_extremum(g0, d0, g1, d1, False)
    elif 0.0 < cm < 1.0 and gm != INF:
        s, value = _parabola_min(g0, gm, cm, g1)  # through start, lowest stage and end
    else:
        s = -1.0
        value = INF
    if 0.0 < s < 1.0:
        depth = min(g0, g1) - value
        if depth > 0.0 and value - thr <= DIP_MARGIN * depth and value < best_v:
            best_s = s
    return best_s


@inline_kernel
def may_cross(j, flat, g0, g1, gm, cm, d0, d1, thr, band, harmonic):
    """Whether event ``j`` can have a zero in the step, by the cheap part of
    :func:`find_event`'s triggers (values at start ``g0``, end ``g1``, lowest stage ``gm`` at
    ``cm``, slopes per unit step ``d0``, ``d1``): False only when none of them can fire.
    Plain floats, so the step loop asks it every step without passing arrays (whose
    reference counting, in a call per step, cost more than the step)."""
    if g1 == INF and gm == INF:
        return False
    if g0 <= thr or g1 <= thr or gm <= thr:
        return True
    if flat:
        return harmonic and j >= lay.EV_MARGIN_A and min(g0, g1, gm) < band
    if not math.isnan(d0) and not math.isnan(d1):
        return min(g0, g1) - thr <= 0.15 * (abs(d0) + abs(d1))
    if 0.0 < cm < 1.0 and gm != INF:
        s, value = _parabola_min(g0, gm, cm, g1)
        return 0.0 < s < 1.0 and 0.0 < min(g0, g1) - value and (
            value - thr <= DIP_MARGIN * (min(g0, g1) - value))
    return False


@inline_kernel
def _parabola_min(g0, gm, cm, g1):
    """Vertex ``(s, value)`` of the parabola through ``(0, g0)``, ``(cm, gm)``, ``(1, g1)``;
    ``s = -1`` when it opens downwards."""
    w0 = 1.0 / cm
    w1 = 1.0 / (1.0 - cm)
    k2 = (g0 * w0 + g1 * w1) - gm * w0 * w1
    k1 = g1 - g0 - k2
    if k2 <= 0.0:
        return -1.0, INF
    s = -k1 / (2.0 * k2)
    return s, g0 + s * (k1 + s * k2)


@kernel
def find_event(start, dt, r, e1, ev0, fresh, tols, search, exc, P):
    """The earliest event inside the step ``r`` of size ``dt`` from ``start`` (a
    ``StepStart``): ``(j, dt_j, r_j)`` with the event function ``j`` (``layout.EV_*``; -1 for
    none), the step size to it and the step there. ``e1`` is the stage at the step's end,
    ``ev0`` the event values at its start, ``fresh`` the functions that start at zero
    (searched below ``-tol`` on ``g / dt``); ``search`` is ``(band, harmonic)``: the margin
    value [m/s^2] below which a full-contact margin is searched exactly, and whether ``exc``
    is harmonic."""
    sigma, nu = start.sigma, start.nu
    best_j = -1
    best_dt = 2.0 * dt
    best_r = r
    for j in range(lay.N_EVENTS):
        g1 = e1[lay.G_EV + j]
        gm = r[lay.R_MIN + j]
        g0 = ev0[j]
        if g1 == INF and gm == INF:
            continue
        if not fresh[j] and g0 <= 0.0:
            return j, 0.0, r
        thr = -tols[j] if fresh[j] else 0.0
        d0, c0 = slopes(j, sigma, nu, start.k1th, start.k1om, start.k1v)
        d1, c1 = slopes(j, sigma, nu, e1[lay.G_DTH], e1[lay.G_DOM], e1[lay.G_DV])
        s = _dip(j, start, dt, (g0, d0 * dt, g1, d1 * dt, gm, r[lay.R_MIN_AT + j]), thr,
                 search, exc, P)
        b = 0.0
        gb = db = cb = 0.0
        rb = r
        if s > 0.0:
            gb, db, cb, rb = probe(j, start, s * dt, exc, P)
            if gb <= thr:
                b = s * dt
            elif gm <= thr and g1 > thr:
                # a stage was below zero but its probe is not: scan the step, bounded
                for k in range(1, SCAN_POINTS):
                    sk = k / SCAN_POINTS
                    gb, db, cb, rb = probe(j, start, sk * dt, exc, P)
                    if gb <= thr:
                        b = sk * dt
                        break
        if b == 0.0 and g1 <= thr:
            b = dt
            gb = g1
            db = d1
            cb = c1
            rb = r
        if b == 0.0:
            continue
        dt_j, r_j = locate(j, fresh[j], start, (g0, d0, c0), (b, gb, db, cb, rb), exc, P)
        if dt_j < best_dt:
            best_dt = dt_j
            best_j = j
            best_r = r_j
    return best_j, best_dt, best_r
