"""Event-locating integration of one block over an interval, compiled.

:func:`advance` integrates a state vector (layout ``codes.S_*``) from its time to a target
time under one excitation vector. Steps are fixed (RK4: the interval is cut into equal steps
no longer than ``P_STEP``, a pure function of the current and target times, so an interrupted
and resumed run takes the same steps) or adaptive (Dormand-Prince 5(4) or DOP853). After
every step the five event functions are checked at the step's end and interior stages; a
crossing is located by root finding on the step size (Hermite-interpolant trials where the
event's slopes are known, modified regula falsi otherwise) to the event tolerances, the state is
advanced exactly there, the transition is applied and integration restarts from that point.

An event function that is zero at a restart (theta after an impact, the slip velocity after a
reversal) is *fresh*: its next crossing is searched on ``g(dt)/dt``, which removes the trivial
root at ``dt = 0`` and finds the return even when it lies deep inside one step (impact chatter).
"""

import math

import numpy as np

from rocking_monitor.core import codes as c
from rocking_monitor.core.dop853 import dop853_step
from rocking_monitor.core.impact import apply_impact
from rocking_monitor.core.jit import kernel
from rocking_monitor.core.steppers import deck, dopri5_step, rk4_step, stage, step
from rocking_monitor.core.transitions import select_flat, select_rock_or_rock_slide, slip_onset

OUT_COLS = 8      # t, theta, omega, u, v, mode, sigma, nu
EVENT_COLS = 10   # t, kind, mode_from, mode_to, theta, omega_pre, omega_post, v_pre, v_post, sigma


@kernel
def _events_at(mode, sigma, nu, th, om, v, t, exc, P):
    """Derivatives and the five event values at a state at time ``t``."""
    a_h, g_eff, phi_dd = deck(exc, t, P)
    return stage(mode, sigma, nu, th, om, v, a_h, g_eff, phi_dd, P)


@kernel
def _slopes(j, sigma, nu, dth, dom, dv):
    """First and second time derivatives of event function ``j`` from the state derivatives;
    NaN where the stage does not give them (the force margins, the slip stop's curvature)."""
    if j == 0:
        return sigma * dth, sigma * dom
    if j == 1:
        return -sigma * dth, -sigma * dom
    if j == 2:
        return nu * dv, math.nan
    return math.nan, math.nan


@kernel
def _probe(j, mode, sigma, nu, th, om, u, v, t, dt, k1th, k1om, k1u, k1v, exc, P):
    """A real step of size ``dt`` from the step start: event ``j``'s value, first and second
    derivatives at its end, and the step's result."""
    r = step(mode, sigma, nu, th, om, u, v, t, dt, k1th, k1om, k1u, k1v, exc, P)
    e = stage(mode, sigma, nu, r[0], r[1], r[3], r[10], r[11], r[12], P)
    d1, d2 = _slopes(j, sigma, nu, e[0], e[1], e[3])
    return e[4 + j], d1, d2, r


@kernel
def _tolerance(j, P):
    if j <= 1:
        return P[c.P_THETA_TOL]
    if j == 2:
        return P[c.P_V_TOL]
    return P[c.P_F_TOL]


@kernel
def _hermite_root(a, ga, da, ca, b, gb, db, cb, target):
    """Where the Hermite interpolant of ``g`` on ``[a, b]`` equals ``target``, by safeguarded
    Newton on the polynomial. Values ``ga > target > gb``, slopes ``da``, ``db``; with the
    second derivatives ``ca``, ``cb`` the quintic interpolant, without (NaN) the cubic."""
    w = b - a
    fa = ga - target
    fb = gb - target
    # coefficients of the interpolant in s = (t - a) / w, lowest power first
    if math.isnan(ca) or math.isnan(cb):
        k0, k1 = fa, w * da
        k2 = -3.0 * fa - 2.0 * w * da + 3.0 * fb - w * db
        k3 = 2.0 * fa + w * da - 2.0 * fb + w * db
        k4 = k5 = 0.0
    else:
        wa = w * da
        wb = w * db
        qa = w * w * ca
        qb = w * w * cb
        k0, k1, k2 = fa, wa, 0.5 * qa
        k3 = -10.0 * fa - 6.0 * wa - 1.5 * qa + 10.0 * fb - 4.0 * wb + 0.5 * qb
        k4 = 15.0 * fa + 8.0 * wa + 1.5 * qa - 15.0 * fb + 7.0 * wb - qb
        k5 = -6.0 * fa - 3.0 * wa - 0.5 * qa + 6.0 * fb - 3.0 * wb + 0.5 * qb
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
def _locate(j, fresh, b, gb, db, cb, rb, mode, sigma, nu, th, om, u, v, t, k1th, k1om, k1u,
            k1v, g0, d0, c0, exc, P):
    """Step size in ``(0, b]`` at which event ``j`` crosses zero, on the crossed side, and
    the step's result there.

    ``gb <= 0`` is the event value at ``b``, ``db``, ``cb`` its first and second derivatives
    and ``rb`` the step to ``b``; ``g0 > 0``, ``d0``, ``c0`` the same at 0 (unused when
    fresh). Where both slopes are known (impact, overturning, slip stop) each trial is the
    root of the Hermite interpolant on the bracket (quintic with the curvatures, else cubic),
    aimed half a tolerance past zero: one or two real steps locate an impact. Otherwise, and
    for fresh functions, regula falsi (Illinois).
    """
    tol = _tolerance(j, P)
    t_eps = 16.0 * 2.220446049250313e-16 * max(1.0, abs(t))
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
            m = _hermite_root(a, ga, da, ca, b, qb_true, db, cb, -0.5 * tol)
        elif have_a and qa != qb:
            m = b - qb * (b - a) / (qb - qa)
        else:
            m = 0.5 * (a + b)
        if not (a < m < b):
            m = 0.5 * (a + b)
        gm, dm, cm, rm = _probe(j, mode, sigma, nu, th, om, u, v, t, m, k1th, k1om, k1u, k1v,
                            exc, P)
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


@kernel
def _log_event(evlog, counters, t, kind, mode_from, mode_to, th, om_pre, om_post, v_pre,
               v_post, sigma):
    n = counters[1]
    if n < evlog.shape[0]:
        row = evlog[n]
        row[0] = t
        row[1] = kind
        row[2] = mode_from
        row[3] = mode_to
        row[4] = th
        row[5] = om_pre
        row[6] = om_post
        row[7] = v_pre
        row[8] = v_post
        row[9] = sigma
        counters[1] = n + 1


@kernel
def _record(out, counters, t, th, om, u, v, mode, sigma, nu):
    n = counters[0]
    if n < out.shape[0]:
        row = out[n]
        row[0] = t
        row[1] = th
        row[2] = om
        row[3] = u
        row[4] = v
        row[5] = mode
        row[6] = sigma
        row[7] = nu
        counters[0] = n + 1


@kernel
def advance(st, P, exc, t_target, out, evlog, counters, rec_every):
    """Integrate state ``st`` in place up to ``t_target`` [s] under excitation ``exc``.

    ``out`` (rows of ``OUT_COLS``) receives the state after every ``rec_every``-th step and at
    every event, ``evlog`` (rows of ``EVENT_COLS``) every impact and transition; ``counters``
    holds their fill levels ``[n_out, n_events]``. Pass zero-row arrays to record nothing.
    Returns 0 when ``t_target`` was reached, 1 when it stopped early (at a step boundary)
    because a buffer is nearly full: enlarge it and call again.
    """
    t = st[c.S_T]
    th = st[c.S_THETA]
    om = st[c.S_OMEGA]
    u = st[c.S_U]
    v = st[c.S_V]
    mode = int(st[c.S_MODE])
    sigma = st[c.S_SIGMA]
    nu = st[c.S_NU]
    impacts = st[c.S_IMPACTS]
    sig_impacts = st[c.S_SIG_IMPACTS]
    flags = int(st[c.S_FLAGS])
    max_tn = st[c.S_MAX_THETA_NORM]
    t_event = st[c.S_EVENT_T]
    dt_next = st[c.S_DT_NEXT]
    steps = int(st[c.S_STEPS])
    psi = P[c.P_PSI]
    p = P[c.P_P]
    h_max = P[c.P_STEP]
    adaptive = P[c.P_METHOD] != c.METHOD_RK4
    # step-size control (Hairer): the factor is err^(-1/(order of the error estimate + 1))
    dop853 = P[c.P_METHOD] == c.METHOD_DOP853
    grow_max = 10.0 if dop853 else 5.0
    recording = out.shape[0] > 0
    logging = evlog.shape[0] > 0
    max_impacts = P[c.P_MAX_IMPACTS_STEP]
    status = 0
    t_end_eps = 64.0 * 2.220446049250313e-16 * max(1.0, abs(t_target))

    if mode == c.OVERTURNED or mode == c.LIFTOFF:
        t = max(t, t_target)
    # event values at the step start, at its end, their interior minima, the tolerances
    work = np.zeros((4, 5))
    ev0 = work[0]
    ev1 = work[1]
    emid = work[2]
    tols = work[3]
    fresh = np.zeros(5, dtype=np.bool_)
    for j in range(5):
        tols[j] = _tolerance(j, P)
    restart = True
    rejected = False
    burst_t = st[c.S_BURST_T]
    burst_n = int(st[c.S_BURST_N])
    k1th = k1om = k1u = k1v = 0.0

    while t_target - t > t_end_eps:
        if restart:
            e = _events_at(mode, sigma, nu, th, om, v, t, exc, P)
            k1th, k1om, k1u, k1v = e[0], e[1], e[2], e[3]
            for j in range(5):
                ev0[j] = e[4 + j]
                fresh[j] = abs(ev0[j]) <= tols[j]
            restart = False
        if recording and counters[0] + 2 * max_impacts + 8 > out.shape[0]:
            status = 1
            break
        if logging and counters[1] + 2 * max_impacts + 8 > evlog.shape[0]:
            status = 1
            break
        remaining = t_target - t
        if adaptive:
            trial = min(dt_next, h_max)
            dt = min(trial, remaining)
            # the steppers called directly, as RK4 below: through `step` DOP853 is 8 % slower
            if dop853:
                r = dop853_step(mode, sigma, nu, th, om, u, v, t, dt, k1th, k1om, k1u, k1v,
                                exc, P)
            else:
                r = dopri5_step(mode, sigma, nu, th, om, u, v, t, dt, k1th, k1om, k1u, k1v,
                                exc, P)
            err = r[4]
            # err^(-1/8) by three square roots: a third of pow's cost, every step
            fac = 1.0 / math.sqrt(math.sqrt(math.sqrt(err))) if dop853 else err ** -0.2
            if err > 1.0:
                dt_next = dt * max(0.2, 0.9 * fac)
                rejected = True
                continue
            grow = min(grow_max, 0.9 * fac) if err > 0.0 else grow_max
            dt_next = dt * (min(grow, 1.0) if rejected else grow)  # Hairer: no growth
            rejected = False                                        # right after a rejection
            if dt < trial:
                # cut short by the interval's end (an output or input sample): the short
                # step's error says nothing against the step that was planned
                dt_next = max(dt_next, trial)
        else:
            n = math.ceil(remaining / h_max * (1.0 - 1e-12))
            dt = remaining / max(n, 1)
            # called directly: through the method dispatch of `step` RK4 runs at half speed
            r = rk4_step(mode, sigma, nu, th, om, u, v, t, dt, k1th, k1om, k1u, k1v, exc, P)
        t1 = t_target if dt == remaining else t + dt
        e1 = stage(mode, sigma, nu, r[0], r[1], r[3], r[10], r[11], r[12], P)
        for j in range(5):
            ev1[j] = e1[4 + j]
            emid[j] = r[5 + j]

        best_j = -1
        best_dt = 2.0 * dt
        best_r = r
        for j in range(5):
            if ev1[j] == math.inf and emid[j] == math.inf:
                continue
            if fresh[j]:
                hit_end = ev1[j] < -tols[j]
                hit_mid = emid[j] < -tols[j]
            else:
                hit_end = ev1[j] <= 0.0
                hit_mid = emid[j] <= 0.0
                if ev0[j] <= 0.0:
                    best_j = j
                    best_dt = 0.0
                    break
            if not (hit_end or hit_mid):
                continue
            b = dt
            gb = ev1[j]
            db, cb = _slopes(j, sigma, nu, e1[0], e1[1], e1[3])
            rb = r
            if not hit_end:
                b = 0.5 * dt
                gb, db, cb, rb = _probe(j, mode, sigma, nu, th, om, u, v, t, b, k1th, k1om, k1u,
                                    k1v, exc, P)
                if gb > (-tols[j] if fresh[j] else 0.0):
                    continue
            d0, c0 = _slopes(j, sigma, nu, k1th, k1om, k1v)
            dt_j, r_j = _locate(j, fresh[j], b, gb, db, cb, rb, mode, sigma, nu, th, om,
                                u, v, t, k1th, k1om, k1u, k1v, ev0[j], d0, c0, exc, P)
            if dt_j < best_dt:
                best_dt = dt_j
                best_j = j
                best_r = r_j

        if best_j < 0:
            t = t1
            th = r[0]
            om = r[1]
            u = r[2]
            v = r[3]
            k1th, k1om, k1u, k1v = e1[0], e1[1], e1[2], e1[3]
            for j in range(5):
                fresh[j] = fresh[j] and abs(ev1[j]) <= tols[j]
                ev0[j] = ev1[j]
            steps += 1
            tn = abs(th) / psi
            if tn > max_tn:
                max_tn = tn
            if recording and steps % rec_every == 0:
                _record(out, counters, t, th, om, u, v, mode, sigma, nu)
            continue

        # An event at t + best_dt: move there (the located step) and apply the transition.
        # The step that found it was not taken, so it must not grow the next one.
        if adaptive:
            dt_next = min(dt_next, dt)
        if best_dt > 0.0:
            t = t + best_dt
            th = best_r[0]
            om = best_r[1]
            u = best_r[2]
            v = best_r[3]
        tn = abs(th) / psi
        if tn > max_tn:
            max_tn = tn
        mode_from = mode
        om_pre = om
        v_pre = v
        kind = c.EVENT_TRANSITION
        if best_j == 0:
            kind = c.EVENT_IMPACT
            impacts += 1
            if burst_n == 0 or t - burst_t > h_max:
                burst_t = t
                burst_n = 0
            burst_n += 1
            if abs(om) / (p * psi) >= P[c.P_SIG_IMPACT]:
                sig_impacts += 1
            om2, v2, landed, fallback = apply_impact(sigma, om, v, P)
            th = 0.0  # the impact laws hold at theta = 0; the located residual is ~1e-12 psi
            if fallback:
                flags |= c.F_IMPACT_FALLBACK
            if landed:
                flags |= c.F_LANDED_FLAT
                th = 0.0
                om = 0.0
                v = v2
                mode, sigma, nu, fl = select_flat(v, t, exc, P)
                flags |= fl
            elif abs(om2) / (p * psi) < P[c.P_ZENO] or burst_n > max_impacts:
                kind = c.EVENT_SETTLE
                flags |= c.F_ZENO_SETTLED
                burst_n = 0
                th = 0.0
                om = 0.0
                v = v2
                mode, sigma, nu, fl = select_flat(v, t, exc, P)
                flags |= fl
            else:
                sigma = -sigma
                om = om2
                v = v2
                if v2 == 0.0:
                    mode, nu, fl = select_rock_or_rock_slide(sigma, th, om, t, exc, P)
                    flags |= fl
                else:
                    mode = c.ROCK_SLIDE
                    nu = 1.0 if v2 > 0.0 else -1.0
        elif best_j == 1:
            mode = c.OVERTURNED
            flags |= c.F_OVERTURNED
        elif best_j == 2:
            v = 0.0
            if mode == c.SLIDE:
                mode, sigma, nu, fl = select_flat(0.0, t, exc, P)
            else:
                mode, nu, fl = select_rock_or_rock_slide(sigma, th, om, t, exc, P)
            flags |= fl
        elif best_j == 3:
            if mode == c.REST:
                mode, sigma, nu, fl = select_flat(0.0, t, exc, P)
            else:
                mode = c.ROCK_SLIDE
                nu, fl = slip_onset(sigma, th, om, t, exc, P)
            flags |= fl
        else:
            if P[c.P_OVERTURN] == c.OVERTURN_FLAT and abs(th) > psi:
                mode = c.OVERTURNED
                flags |= c.F_OVERTURNED
            else:
                mode = c.LIFTOFF
                flags |= c.F_LIFTOFF
        t_event = t
        if logging:
            _log_event(evlog, counters, t, kind, mode_from, mode, th, om_pre, om, v_pre, v,
                       sigma)
        if recording:
            _record(out, counters, t, th, om, u, v, mode, sigma, nu)
        if mode == c.OVERTURNED or mode == c.LIFTOFF:
            t = t_target
            break
        restart = True

    st[c.S_T] = t if status == 1 else max(t, t_target)
    st[c.S_THETA] = th
    st[c.S_OMEGA] = om
    st[c.S_U] = u
    st[c.S_V] = v
    st[c.S_MODE] = mode
    st[c.S_SIGMA] = sigma
    st[c.S_NU] = nu
    st[c.S_IMPACTS] = impacts
    st[c.S_SIG_IMPACTS] = sig_impacts
    st[c.S_FLAGS] = flags
    st[c.S_MAX_THETA_NORM] = max_tn
    st[c.S_EVENT_T] = t_event
    st[c.S_DT_NEXT] = dt_next
    st[c.S_STEPS] = steps
    st[c.S_BURST_T] = burst_t
    st[c.S_BURST_N] = burst_n
    return status
