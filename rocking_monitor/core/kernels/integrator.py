"""Event-locating integration of one block over an interval, compiled.

:func:`advance` integrates a state vector (layout ``layout.S_*``) from its time to a target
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
from rocking_monitor.core import layout as lay
from rocking_monitor.core.kernels.apply import apply_event
from rocking_monitor.core.kernels.detect import find_event, may_cross
from rocking_monitor.core.kernels.dop853 import dop853_step
from rocking_monitor.core.kernels.dynamics import (
    energy_ratio,
    energy_ratio_and_rate,
    rest_margins,
)
from rocking_monitor.core.kernels.extrema import eta_and_rate, eta_peak, theta_peak
from rocking_monitor.core.kernels.jit import inline_kernel, kernel
from rocking_monitor.core.kernels.locate import EPS, slopes, tolerance
from rocking_monitor.core.kernels.records import StepStart
from rocking_monitor.core.kernels.stages import deck, stage
from rocking_monitor.core.kernels.steppers import dopri5_step, rk4_step

# rows one loop turn can add to the series and to the event log (a step or an event, and a
# stall's closing row): the buffers need this much room at the top of each turn
ROOM_PER_TURN = 4
FLAT_BAND = 0.05  # full-contact margins below this share of the deck's scale are searched
REST_SLACK = 1e-9  # REST's margins clear of this share of g at both ends of a linear segment:
#                    the fixed-step loop there is only counted (see _rest_holds)


@kernel
def step_bound(exc, P):
    """The longest step [s]: ``P_STEP``, and under harmonic deck motion ``1 / P_EXC_STEPS``
    of the period of its fastest component (so no onset or dip can hide inside a step)."""
    h = P[lay.P_STEP]
    if exc[lay.EXC_KIND] == lay.EXC_HARMONIC:
        w = 0.0
        for k in (lay.EXC_A_H, lay.EXC_A_V, lay.EXC_A_R):
            if exc[k] != 0.0:
                w = max(w, abs(exc[k + 1]))  # the channel's frequency follows its amplitude
        if w > 0.0:
            h = min(h, 2.0 * math.pi / (w * P[lay.P_EXC_STEPS]))
    return h


@inline_kernel
def _fixed_step(remaining, h_max):
    """The fixed-step method's next step [s]: ``remaining`` split evenly into steps no longer
    than ``h_max`` (the counted rest loop takes the same steps as the stepping one)."""
    return remaining / max(math.ceil(remaining / h_max * (1.0 - 1e-12)), 1)


@inline_kernel
def _rest_holds(exc, t_a, t_b, P):
    """Whether REST certainly holds from ``t_a`` to ``t_b`` [s] of a linear segment, so a
    step loop there cannot change the state: REST's margins (``rest_margins`` and ``g'``)
    are affine minus absolute values of affine functions of time, hence concave, and their
    least value over the interval is at one of its ends; both ends clear of the event
    tolerance by ``REST_SLACK`` of g (far beyond the round-off of the stages between)."""
    clear = 2.0 * P[lay.P_F_TOL] + REST_SLACK * P[lay.P_G]
    for t in (t_a, t_b):
        a_h, g_eff, phi_dd = deck(exc, t, P)
        tipping, sliding = rest_margins(a_h, g_eff, phi_dd, P)
        if not (tipping > clear and sliding > clear and g_eff > clear):
            return False
    return True


@kernel
def _flat_band(exc, P):
    """Margin [m/s^2] below which full-contact margins are searched exactly in a step."""
    scale = P[lay.P_G]
    if exc[lay.EXC_KIND] == lay.EXC_HARMONIC:
        scale += abs(exc[lay.EXC_A_H]) + abs(exc[lay.EXC_A_V]) + abs(exc[lay.EXC_A_R]) * 4.0 * P[
            lay.P_R] / (
            3.0 * math.cos(P[lay.P_PSI]))
    return FLAT_BAND * scale


@kernel
def _append(buf, counters, which, values):
    """Append ``values`` (a tuple in the buffer's column order: ``SERIES_*`` for the
    series, ``EV_LOG_*`` for the event log) as the next row of ``buf``, whose fill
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
    _append(evlog, counters, lay.BUF_EVENTS, (t, float(kind), float(mode_from),
                                              float(mode_to), th, om_pre, om_post, v_pre,
                                              v_post, sigma))


@kernel
def _record(out, counters, t, th, om, u, v, mode, sigma, nu):
    _append(out, counters, lay.BUF_SERIES, (t, th, om, u, v, float(mode), sigma, nu))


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
def _peaks(s, dt, r, e1, eta_start, g_rate, exc, P, max_tn, max_eta):
    """The running maxima of ``|theta| / psi`` and the energy ratio over the rocking step
    ``r`` (stage ``e1`` at its end) of size ``dt`` from ``s`` (a ``StepStart``), peaks inside
    it included; returns them with the energy ratio and its rate at the step's end (the next
    step's start). ``eta_start`` is ``(eta0, deta0)``, the ratio and its rate at the start,
    ``g_rate`` [m/s^3] the rate of g' at the step's end."""
    eta0, deta0 = eta_start
    if s.sigma * s.om > 0.0 and s.sigma * r[lay.R_OM] <= 0.0:
        max_tn = theta_peak(s, dt, (r[lay.R_TH], r[lay.R_OM], e1[lay.G_DOM]), exc, P, max_tn)
    psi = P[lay.P_PSI]
    eta1, deta1 = energy_ratio_and_rate(r[lay.R_TH], r[lay.R_OM], e1[lay.G_DOM], r[lay.R_G],
                                        g_rate, P[lay.P_R], psi, math.cos(psi))
    if deta0 > 0.0 and deta1 < 0.0:
        max_eta = eta_peak(s, dt, (eta0, deta0, eta1, deta1), exc, P, max_eta)
    if eta1 > max_eta:
        max_eta = eta1
    return max_tn, max_eta, eta1, deta1


@kernel
def advance(st, P, exc, t_target, out, evlog, counters, rec_every):
    """Integrate state ``st`` in place up to ``t_target`` [s] under excitation ``exc``.

    ``out`` (rows of ``SERIES_COLS``) receives the state after every ``rec_every``-th step and at
    every event, ``evlog`` (rows of ``EVENT_COLS``) every impact and transition; ``counters``
    holds their fill levels (``BUF_SERIES``, ``BUF_EVENTS``). Pass zero-row arrays
    (:func:`drivers.no_buffers`) to record nothing.
    Returns 0 when ``t_target`` was reached (or the object is frozen: overturned, lifted off
    or stalled), 1 when it stopped early (at a step boundary) because a buffer is nearly
    full: enlarge it and call again.
    """
    t = st[lay.S_T]
    th = st[lay.S_THETA]
    om = st[lay.S_OMEGA]
    u = st[lay.S_U]
    v = st[lay.S_V]
    mode = int(st[lay.S_MODE])
    sigma = st[lay.S_SIGMA]
    nu = st[lay.S_NU]
    impacts = st[lay.S_IMPACTS]
    sig_impacts = st[lay.S_SIG_IMPACTS]
    flags = int(st[lay.S_FLAGS])
    max_tn = st[lay.S_MAX_THETA_NORM]
    max_eta = st[lay.S_MAX_ETA]
    max_slide = st[lay.S_MAX_SLIDE]
    u0 = st[lay.S_U0]
    t_event = st[lay.S_EVENT_T]
    dt_next = st[lay.S_DT_NEXT]
    steps = int(st[lay.S_STEPS])
    burst_t = st[lay.S_BURST_T]
    burst_n = int(st[lay.S_BURST_N])
    psi = P[lay.P_PSI]
    adaptive = P[lay.P_METHOD] != c.METHOD_RK4
    # step-size control (Hairer): the factor is err^(-1/(order of the error estimate + 1))
    dop853 = P[lay.P_METHOD] == c.METHOD_DOP853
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
    harmonic = exc[lay.EXC_KIND] == lay.EXC_HARMONIC
    # the rate of g' = g + a_v, for the energy ratio's rate (see dynamics.g_eff_rate)
    av_rate_amp = exc[lay.EXC_A_V] * exc[lay.EXC_W_V] if harmonic else 0.0
    av_w = exc[lay.EXC_W_V] if harmonic else 0.0
    av_phase = exc[lay.EXC_PHI_V] if harmonic else 0.0
    av_slope = 0.0 if harmonic or exc[lay.EXC_T1] <= exc[lay.EXC_T0] else (
        exc[lay.EXC_AV1] - exc[lay.EXC_AV0]) / (exc[lay.EXC_T1] - exc[lay.EXC_T0])
    band = _flat_band(exc, P)
    # a bound on the loop: the steps the interval needs, with room for every event
    span = max(t_target - t, 0.0)
    max_turns = 100000 + 64 * int(min(span / h_max, 1e9)) if stall == 0 else 0
    if (mode == c.REST and stall == 0 and not adaptive and not harmonic and not recording
            and not logging and _rest_holds(exc, t, t_target, P)):
        # at rest through a sample interval (the common case of a monitor and of the
        # forecast's members): no step can change the state, so the step loop is only
        # counted, step for step (the same times, the same S_STEPS), and nothing else of
        # the state is written (what the full exit below would write is what it holds)
        turns = 0
        while t_target - t > t_end_eps and turns < max_turns:
            turns += 1
            remaining = t_target - t
            dt = _fixed_step(remaining, h_max)
            t = t_target if dt == remaining else t + dt
            steps += 1
        st[lay.S_T] = max(t, t_target)
        st[lay.S_STEPS] = steps
        return 0
    # event values at the step start, at its end, the tolerances
    work = np.zeros((3, lay.N_EVENTS))
    ev0 = work[0]
    ev1 = work[1]
    tols = work[2]
    fresh = np.zeros(lay.N_EVENTS, dtype=np.bool_)
    for j in range(lay.N_EVENTS):
        tols[j] = tolerance(j, P)
    restart = True
    rejected = False
    rejections = 0
    same_instant = 0
    zeno_run = 0  # impacts in a row closer together than ZENO_INTERVAL (or the round-off)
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
            k1th, k1om, k1u, k1v = e[lay.G_DTH], e[lay.G_DOM], e[lay.G_DU], e[lay.G_DV]
            for j in range(lay.N_EVENTS):
                ev0[j] = e[lay.G_EV + j]
                fresh[j] = abs(ev0[j]) <= tols[j]
            if rocking:
                eta0, deta0 = eta_and_rate(th, om, k1om, g_eff0, t, exc, P)
            restart = False
        if recording and counters[lay.BUF_SERIES] + room > out.shape[0]:
            status = 1
            break
        if logging and counters[lay.BUF_EVENTS] + room > evlog.shape[0]:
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
            start = StepStart(mode, sigma, nu, th, om, u, v, t, k1th, k1om, k1u, k1v)
            if dop853:
                r = dop853_step(start, dt, exc, P)
            else:
                r = dopri5_step(start, dt, exc, P)
            err = r[lay.R_ERR]
            if not math.isfinite(err + r[lay.R_TH] + r[lay.R_OM] + r[lay.R_U] + r[lay.R_V]):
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
            dt = _fixed_step(remaining, h_max)
            # called directly: through the method dispatch of `step` RK4 runs at half speed
            start = StepStart(mode, sigma, nu, th, om, u, v, t, k1th, k1om, k1u, k1v)
            r = rk4_step(start, dt, exc, P)
            if not math.isfinite(r[lay.R_TH] + r[lay.R_OM] + r[lay.R_U] + r[lay.R_V]):
                stall = c.STALL_NON_FINITE
                break
        t1 = t_target if dt == remaining else t + dt
        e1 = stage(mode, sigma, nu, r[lay.R_TH], r[lay.R_OM], r[lay.R_V], r[lay.R_AH], r[lay.R_G],
                   r[lay.R_PHIDD], P)
        # the full search only where the cheap scalar test says an event may be inside
        look = False
        for j in range(lay.N_EVENTS):
            d0 = slopes(j, sigma, nu, k1th, k1om, k1v)[0]
            d1 = slopes(j, sigma, nu, e1[lay.G_DTH], e1[lay.G_DOM], e1[lay.G_DV])[0]
            if may_cross(j, flat, ev0[j], e1[lay.G_EV + j], r[lay.R_MIN + j], r[lay.R_MIN_AT + j],
                         d0 * dt, d1 * dt, -tols[j] if fresh[j] else 0.0, band, harmonic):
                look = True
                break
        best_j = -1
        best_dt = 0.0
        best_r = r
        if look:
            best_j, best_dt, best_r = find_event(start, dt, r, e1, ev0, fresh, tols,
                                                 (band, harmonic), exc, P)

        if best_j < 0:
            if rocking:
                max_tn, max_eta, eta0, deta0 = _peaks(
                    start, dt, r, e1, (eta0, deta0),
                    _g_rate(harmonic, av_rate_amp, av_w, av_phase, av_slope, t1), exc, P,
                    max_tn, max_eta)
            t = t1
            th = r[lay.R_TH]
            om = r[lay.R_OM]
            u = r[lay.R_U]
            v = r[lay.R_V]
            k1th, k1om, k1u, k1v = e1[lay.G_DTH], e1[lay.G_DOM], e1[lay.G_DU], e1[lay.G_DV]
            for j in range(lay.N_EVENTS):
                ev1[j] = e1[lay.G_EV + j]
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
                eb = stage(mode, sigma, nu, best_r[lay.R_TH], best_r[lay.R_OM], best_r[lay.R_V],
                           best_r[lay.R_AH], best_r[lay.R_G], best_r[lay.R_PHIDD], P)
                max_tn, max_eta, _, _ = _peaks(
                    start, best_dt, best_r, eb, (eta0, deta0),
                    _g_rate(harmonic, av_rate_amp, av_w, av_phase, av_slope, t + best_dt),
                    exc, P, max_tn, max_eta)
            t = t + best_dt
            th = best_r[lay.R_TH]
            om = best_r[lay.R_OM]
            u = best_r[lay.R_U]
            v = best_r[lay.R_V]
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
            if t - last_impact_t <= max(c.ZENO_INTERVAL,
                                        c.ZENO_RESOLUTION_ULPS * EPS * abs(t)):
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
        st[lay.S_STALL_REASON] = stall
        t_event = t
        t = max(t, t_target) if math.isfinite(t_target) else t
    st[lay.S_T] = t if status == 1 else max(t, t_target)
    st[lay.S_THETA] = th
    st[lay.S_OMEGA] = om
    st[lay.S_U] = u
    st[lay.S_V] = v
    st[lay.S_MODE] = mode
    st[lay.S_SIGMA] = sigma
    st[lay.S_NU] = nu
    st[lay.S_IMPACTS] = impacts
    st[lay.S_SIG_IMPACTS] = sig_impacts
    st[lay.S_FLAGS] = flags
    st[lay.S_MAX_THETA_NORM] = max_tn
    st[lay.S_MAX_ETA] = max_eta
    st[lay.S_MAX_SLIDE] = max_slide
    st[lay.S_EVENT_T] = t_event
    st[lay.S_DT_NEXT] = dt_next
    st[lay.S_STEPS] = steps
    st[lay.S_BURST_T] = burst_t
    st[lay.S_BURST_N] = burst_n
    return status


__all__ = ['ROOM_PER_TURN', 'advance', 'step_bound']
