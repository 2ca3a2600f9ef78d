"""Event-locating integration of one block over an interval, compiled.

:func:`advance` integrates a state vector (layout ``codes.S_*``) from its time to a target
time under one excitation vector. Steps are fixed (RK4: the interval is cut into equal steps
no longer than the step bound, a pure function of the current and target times, so an
interrupted and resumed run takes the same steps) or adaptive (Dormand-Prince 5(4) or DOP853,
the step bound as the largest step). The step bound is ``P_STEP`` and, under harmonic deck
motion, ``1 / P_EXC_STEPS`` of the fastest period; under sampled input every sample is a
step boundary anyway.

Each step is searched for the earliest event (:mod:`~.detect`: the end, every interior stage,
the interpolants' dips); a crossing is located to the event tolerances (:mod:`~.locate`), the
state is advanced exactly there, the event is applied (:mod:`~.apply`) and integration restarts
from that point. The maxima of |theta| and of the energy ratio are taken inside steps
(:mod:`~.extrema`).

An event function that is zero at a restart (theta after an impact, the slip velocity after a
reversal) is *fresh*: its next crossing is searched on ``g(dt)/dt``, which removes the trivial
root at ``dt = 0`` and finds the return even when it lies deep inside one step (impact chatter).

No-progress guard (D16): more than ``MAX_SAME_INSTANT`` events without time advancing, more
than ``MAX_REJECTIONS`` rejected steps in a row, a step below round-off, a non-finite state or
excitation, or more loop turns than the interval can need, freeze the object in
``Mode.STALLED`` with ``Flag.STALLED`` and the reason in ``S_STALL_REASON``, and return. The
loop never runs unbounded.
"""

import math

import numpy as np

from rocking_monitor.core import codes as c
from rocking_monitor.core.kernels.apply import apply_event
from rocking_monitor.core.kernels.detect import find_event, may_cross
from rocking_monitor.core.kernels.dop853 import dop853_step
from rocking_monitor.core.kernels.dynamics import EXC_LEN, energy_ratio, energy_ratio_and_rate
from rocking_monitor.core.kernels.extrema import eta_and_rate, eta_peak, theta_peak
from rocking_monitor.core.kernels.jit import inline_kernel, kernel
from rocking_monitor.core.kernels.locate import EPS, slopes, tolerance
from rocking_monitor.core.kernels.stages import deck, stage
from rocking_monitor.core.kernels.steppers import dopri5_step, rk4_step

OUT_COLS = c.OUT_COLS
EVENT_COLS = c.EVENT_COLS
# rows one loop turn can add to the series and to the event log (a step or an event, and a
# stall's closing row): the buffers need this much room at the top of each turn
ROOM_PER_TURN = 4
FLAT_BAND = 0.05  # full-contact margins below this share of the deck's scale are searched


@kernel
def step_bound(exc, P):
    """The longest step [s]: ``P_STEP``, and under harmonic deck motion ``1 / P_EXC_STEPS``
    of the period of its fastest component (so no onset or dip can hide inside a step)."""
    h = P[c.P_STEP]
    if exc[0] == 0.0:
        w = 0.0
        for k in (1, 4, 7):
            if exc[k] != 0.0:
                w = max(w, abs(exc[k + 1]))
        if w > 0.0:
            h = min(h, 2.0 * math.pi / (w * P[c.P_EXC_STEPS]))
    return h


@kernel
def _flat_band(exc, P):
    """Margin [m/s^2] below which full-contact margins are searched exactly in a step."""
    scale = P[c.P_G]
    if exc[0] == 0.0:
        scale += abs(exc[1]) + abs(exc[4]) + abs(exc[7]) * 4.0 * P[c.P_R] / (
            3.0 * math.cos(P[c.P_PSI]))
    return FLAT_BAND * scale


@kernel
def _append(buf, counters, which, values):
    """Append ``values`` (a tuple in the buffer's column order: ``codes.OUT_*`` for the
    series, ``codes.EV_LOG_*`` for the event log) as the next row of ``buf``, whose fill
    level is ``counters[which]``; a full buffer takes nothing (the caller checks room)."""
    n = counters[which]
    if n < buf.shape[0]:
        row = buf[n]
        for i in range(len(values)):
            row[i] = values[i]
        counters[which] = n + 1


@kernel
def _log_event(evlog, counters, t, kind, mode_from, mode_to, th, om_pre, om_post, v_pre,
               v_post, sigma):
    _append(evlog, counters, 1, (t, float(kind), float(mode_from), float(mode_to), th, om_pre,
                                 om_post, v_pre, v_post, sigma))


@kernel
def _record(out, counters, t, th, om, u, v, mode, sigma, nu):
    _append(out, counters, 0, (t, th, om, u, v, float(mode), sigma, nu))


@kernel
def _finite_vector(x):
    for k in range(x.shape[0]):
        if not math.isfinite(x[k]):
            return False
    return True


@inline_kernel
def _g_rate(harmonic, amp, w, phase, slope, t):
    """Rate of g' = g + a_v at ``t`` [m/s^3] (see dynamics.g_eff_rate), from plain floats."""
    if harmonic:
        return amp * math.cos(w * t + phase) if amp != 0.0 else 0.0
    return slope


@inline_kernel  # in the step loop: the searches (calls passing arrays) run only at a turn
def _peaks(mode, sigma, nu, th, om, u, v, t, dt, k1th, k1om, k1u, k1v, r, e1, eta0, deta0,
           g_rate, exc, P, max_tn, max_eta):
    """The running maxima of ``|theta| / psi`` and the energy ratio over the rocking step
    ``r`` (stage ``e1`` at its end) of size ``dt``, peaks inside it included; returns them
    with the energy ratio and its rate at the step's end (the next step's start).
    ``g_rate`` [m/s^3] is the rate of g' at the step's end."""
    if sigma * om > 0.0 and sigma * r[c.R_OM] <= 0.0:
        max_tn = theta_peak(mode, sigma, nu, th, om, k1om, u, v, t, dt, k1u, k1v, r[c.R_TH],
                            r[c.R_OM], e1[c.G_DOM], exc, P, max_tn)
    psi = P[c.P_PSI]
    eta1, deta1 = energy_ratio_and_rate(r[c.R_TH], r[c.R_OM], e1[c.G_DOM], r[c.R_G], g_rate,
                                        P[c.P_R], psi, math.cos(psi))
    if deta0 > 0.0 and deta1 < 0.0:
        max_eta = eta_peak(mode, sigma, nu, th, om, u, v, t, dt, k1th, k1om, k1u, k1v, eta0,
                           deta0, eta1, deta1, exc, P, max_eta)
    if eta1 > max_eta:
        max_eta = eta1
    return max_tn, max_eta, eta1, deta1


@kernel
def advance(st, P, exc, t_target, out, evlog, counters, rec_every):
    """Integrate state ``st`` in place up to ``t_target`` [s] under excitation ``exc``.

    ``out`` (rows of ``OUT_COLS``) receives the state after every ``rec_every``-th step and at
    every event, ``evlog`` (rows of ``EVENT_COLS``) every impact and transition; ``counters``
    holds their fill levels ``[n_out, n_events]``. Pass zero-row arrays to record nothing.
    Returns 0 when ``t_target`` was reached (or the object is frozen: overturned, lifted off
    or stalled), 1 when it stopped early (at a step boundary) because a buffer is nearly
    full: enlarge it and call again.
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
    max_eta = st[c.S_MAX_ETA]
    max_slide = st[c.S_MAX_SLIDE]
    u0 = st[c.S_U0]
    t_event = st[c.S_EVENT_T]
    dt_next = st[c.S_DT_NEXT]
    steps = int(st[c.S_STEPS])
    burst_t = st[c.S_BURST_T]
    burst_n = int(st[c.S_BURST_N])
    psi = P[c.P_PSI]
    adaptive = P[c.P_METHOD] != c.METHOD_RK4
    # step-size control (Hairer): the factor is err^(-1/(order of the error estimate + 1))
    dop853 = P[c.P_METHOD] == c.METHOD_DOP853
    grow_max = 10.0 if dop853 else 5.0
    recording = out.shape[0] > 0
    logging = evlog.shape[0] > 0
    room = ROOM_PER_TURN
    status = 0
    stall = 0
    t_end_eps = 64.0 * EPS * max(1.0, abs(t_target))

    frozen = mode == c.OVERTURNED or mode == c.LIFTOFF or mode == c.STALLED
    if frozen:
        t = max(t, t_target)
    elif not (_finite_vector(exc) and math.isfinite(t_target) and math.isfinite(
            th + om + u + v + t)):
        stall = c.STALL_NON_FINITE
    h_max = step_bound(exc, P)
    harmonic = exc[0] == 0.0
    # the rate of g' = g + a_v, for the energy ratio's rate (see dynamics.g_eff_rate)
    av_rate_amp = exc[4] * exc[5] if harmonic else 0.0
    av_w = exc[5] if harmonic else 0.0
    av_phase = exc[6] if harmonic else 0.0
    av_slope = 0.0 if harmonic or exc[4] <= exc[1] else (exc[6] - exc[3]) / (exc[4] - exc[1])
    band = _flat_band(exc, P)
    # a bound on the loop: the steps the interval needs, with room for every event
    span = max(t_target - t, 0.0)
    max_turns = 100000 + 64 * int(min(span / h_max, 1e9)) if stall == 0 else 0
    # event values at the step start, at its end, the tolerances
    work = np.zeros((3, c.N_EVENTS))
    ev0 = work[0]
    ev1 = work[1]
    tols = work[2]
    fresh = np.zeros(c.N_EVENTS, dtype=np.bool_)
    for j in range(c.N_EVENTS):
        tols[j] = tolerance(j, P)
    restart = True
    rejected = False
    rejections = 0
    same_instant = 0
    zeno_run = 0  # impacts in a row closer together than ZENO_RESOLUTION_ULPS of round-off
    last_impact_t = -math.inf
    turns = 0
    k1th = k1om = k1u = k1v = 0.0
    eta0 = deta0 = math.nan

    while stall == 0 and t_target - t > t_end_eps:
        turns += 1
        if turns > max_turns:
            stall = c.STALL_STEP_UNDERFLOW
            break
        rocking = mode == c.ROCK or mode == c.ROCK_SLIDE
        flat = mode == c.REST or mode == c.SLIDE
        if restart:
            a_h0, g_eff0, phi_dd0 = deck(exc, t, P)
            e = stage(mode, sigma, nu, th, om, v, a_h0, g_eff0, phi_dd0, P)
            k1th, k1om, k1u, k1v = e[c.G_DTH], e[c.G_DOM], e[c.G_DU], e[c.G_DV]
            for j in range(c.N_EVENTS):
                ev0[j] = e[c.G_EV + j]
                fresh[j] = abs(ev0[j]) <= tols[j]
            if rocking:
                eta0, deta0 = eta_and_rate(th, om, k1om, g_eff0, t, exc, P)
            restart = False
        if recording and counters[0] + room > out.shape[0]:
            status = 1
            break
        if logging and counters[1] + room > evlog.shape[0]:
            status = 1
            break
        remaining = t_target - t
        if adaptive:
            trial = min(dt_next, h_max)
            dt = min(trial, remaining)
            if dt <= 16.0 * EPS * max(1.0, abs(t)):
                stall = c.STALL_STEP_UNDERFLOW
                break
            # the steppers called directly, as RK4 below: through `step` DOP853 is 8 % slower
            if dop853:
                r = dop853_step(mode, sigma, nu, th, om, u, v, t, dt, k1th, k1om, k1u, k1v,
                                exc, P)
            else:
                r = dopri5_step(mode, sigma, nu, th, om, u, v, t, dt, k1th, k1om, k1u, k1v,
                                exc, P)
            err = r[c.R_ERR]
            if not math.isfinite(err + r[c.R_TH] + r[c.R_OM] + r[c.R_U] + r[c.R_V]):
                err = math.inf  # a non-finite trial is rejected like an inaccurate one
            if err > 1.0:
                rejections += 1
                if rejections > c.MAX_REJECTIONS:
                    stall = c.STALL_NON_FINITE if err == math.inf else c.STALL_STEP_UNDERFLOW
                    break
                if err == math.inf:
                    dt_next = 0.2 * dt
                else:
                    # err^(-1/8) by three square roots: a third of pow's cost, every step
                    fac = 1.0 / math.sqrt(math.sqrt(math.sqrt(err))) if dop853 else err ** -0.2
                    dt_next = dt * max(0.2, 0.9 * fac)
                rejected = True
                continue
            rejections = 0
            fac = 1.0 / math.sqrt(math.sqrt(math.sqrt(err))) if dop853 else err ** -0.2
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
            if not math.isfinite(r[c.R_TH] + r[c.R_OM] + r[c.R_U] + r[c.R_V]):
                stall = c.STALL_NON_FINITE
                break
        t1 = t_target if dt == remaining else t + dt
        e1 = stage(mode, sigma, nu, r[c.R_TH], r[c.R_OM], r[c.R_V], r[c.R_AH], r[c.R_G],
                   r[c.R_PHIDD], P)
        # the full search only where the cheap scalar test says an event may be inside
        look = False
        for j in range(c.N_EVENTS):
            d0 = slopes(j, sigma, nu, k1th, k1om, k1v)[0]
            d1 = slopes(j, sigma, nu, e1[c.G_DTH], e1[c.G_DOM], e1[c.G_DV])[0]
            if may_cross(j, flat, ev0[j], e1[c.G_EV + j], r[c.R_MIN + j], r[c.R_MIN_AT + j],
                         d0 * dt, d1 * dt, -tols[j] if fresh[j] else 0.0, band, harmonic):
                look = True
                break
        best_j = -1
        best_dt = 0.0
        best_r = r
        if look:
            best_j, best_dt, best_r = find_event(mode, sigma, nu, th, om, u, v, t, dt, k1th,
                                                 k1om, k1u, k1v, r, e1, ev0, fresh, tols,
                                                 band, harmonic, exc, P)

        if best_j < 0:
            if rocking:
                max_tn, max_eta, eta0, deta0 = _peaks(
                    mode, sigma, nu, th, om, u, v, t, dt, k1th, k1om, k1u, k1v, r, e1, eta0,
                    deta0, _g_rate(harmonic, av_rate_amp, av_w, av_phase, av_slope, t1), exc, P,
                    max_tn, max_eta)
            t = t1
            th = r[c.R_TH]
            om = r[c.R_OM]
            u = r[c.R_U]
            v = r[c.R_V]
            k1th, k1om, k1u, k1v = e1[c.G_DTH], e1[c.G_DOM], e1[c.G_DU], e1[c.G_DV]
            for j in range(c.N_EVENTS):
                ev1[j] = e1[c.G_EV + j]
                fresh[j] = fresh[j] and abs(ev1[j]) <= tols[j]
                ev0[j] = ev1[j]
            steps += 1
            tn = abs(th) / psi
            if tn > max_tn:
                max_tn = tn
            slide = abs(u - u0)
            if slide > max_slide:
                max_slide = slide
            if recording and steps % rec_every == 0:
                _record(out, counters, t, th, om, u, v, mode, sigma, nu)
            continue

        # An event at t + best_dt: move there (the located step) and apply the transition.
        # The step that found it was not taken, so it must not grow the next one.
        if adaptive:
            dt_next = min(dt_next, dt)
        if best_dt > 0.0:
            if rocking:
                eb = stage(mode, sigma, nu, best_r[c.R_TH], best_r[c.R_OM], best_r[c.R_V],
                           best_r[c.R_AH], best_r[c.R_G], best_r[c.R_PHIDD], P)
                max_tn, max_eta, _, _ = _peaks(
                    mode, sigma, nu, th, om, u, v, t, best_dt, k1th, k1om, k1u, k1v, best_r,
                    eb, eta0, deta0,
                    _g_rate(harmonic, av_rate_amp, av_w, av_phase, av_slope, t + best_dt),
                    exc, P, max_tn, max_eta)
            t = t + best_dt
            th = best_r[c.R_TH]
            om = best_r[c.R_OM]
            u = best_r[c.R_U]
            v = best_r[c.R_V]
        tn = abs(th) / psi
        if tn > max_tn:
            max_tn = tn
        slide = abs(u - u0)
        if slide > max_slide:
            max_slide = slide
        if rocking:
            eta = energy_ratio(th, om, deck(exc, t, P)[1], P)
            if eta > max_eta:
                max_eta = eta
        if t - t_event <= 16.0 * EPS * max(1.0, abs(t)):
            same_instant += 1
            if same_instant > c.MAX_SAME_INSTANT:
                stall = c.STALL_SAME_INSTANT
                break
        else:
            same_instant = 0
        mode_from = mode
        om_pre = om
        v_pre = v
        kind, mode, sigma, nu, th, om, v, fl, impact, significant, burst_t, burst_n = \
            apply_event(best_j, mode, sigma, nu, th, om, v, t, burst_t, burst_n, exc, P)
        flags |= fl
        if impact:
            impacts += 1
            if significant:
                sig_impacts += 1
            if t - last_impact_t <= c.ZENO_RESOLUTION_ULPS * EPS * max(1.0, abs(t)):
                zeno_run += 1
            else:
                zeno_run = 0
            last_impact_t = t
            if zeno_run > c.MAX_SAME_INSTANT:
                stall = c.STALL_ZENO
                break
        t_event = t
        if mode == c.REST and mode_from == c.REST:
            restart = True  # a tangency (transitions.TANGENCY_TAU): no event, stay at rest
            continue
        if logging:
            _log_event(evlog, counters, t, kind, mode_from, mode, th, om_pre, om, v_pre, v,
                       sigma)
        if recording:
            _record(out, counters, t, th, om, u, v, mode, sigma, nu)
        if mode == c.OVERTURNED or mode == c.LIFTOFF:
            t = t_target
            break
        restart = True

    if stall != 0:
        if zeno_run > 0 and stall != c.STALL_NON_FINITE:
            stall = c.STALL_ZENO  # what stopped the solver was the impacts' accumulation
        # freeze where it stands, say why, and give the caller its time back
        if logging:
            _log_event(evlog, counters, t, c.EVENT_TRANSITION, mode, c.STALLED, th, om, om, v,
                       v, sigma)
        if recording:
            _record(out, counters, t, th, om, u, v, c.STALLED, sigma, nu)
        mode = c.STALLED
        flags |= c.F_STALLED
        st[c.S_STALL_REASON] = stall
        t_event = t
        t = max(t, t_target) if math.isfinite(t_target) else t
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
    st[c.S_MAX_ETA] = max_eta
    st[c.S_MAX_SLIDE] = max_slide
    st[c.S_EVENT_T] = t_event
    st[c.S_DT_NEXT] = dt_next
    st[c.S_STEPS] = steps
    st[c.S_BURST_T] = burst_t
    st[c.S_BURST_N] = burst_n
    return status


__all__ = ['EXC_LEN', 'EVENT_COLS', 'OUT_COLS', 'ROOM_PER_TURN', 'advance', 'step_bound']
