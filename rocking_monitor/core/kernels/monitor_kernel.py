"""The compiled loop of the streaming monitor: sample rules, model advance and risk levels.

One kernel, :func:`monitor_run`, takes a block of timestamped deck samples and applies the
monitor's rules to each in turn (see :mod:`rocking_monitor.core.monitor`). The live node calls
it with one sample at a time and the replay tool with a whole bag; both go through the same
code, so a replay reproduces the live outputs bit for bit, and a replay costs no Python per
sample.

Arrays (all float64 unless said otherwise; ``n`` objects, ``m`` samples; slots in
:mod:`rocking_monitor.core.layout`):

* ``states`` (n, N_STATE), ``params`` (n, N_PARAM): the model (``S_*``, ``P_*``);
* ``objects`` (planes, OBJ_COLS): yaw cosine and sine, thresholds and clearance (``OBJ_*``),
  one row per vertical plane: the n objects' along planes, then the across planes of those
  with a footprint depth (``states``, ``params`` and ``last`` have the same rows);
* ``settings`` (SET_COLS,): how the input is read (``SET_*``);
* ``last`` (n, LAST_COLS): each object's last accepted sample (``LAST_*``; ``LAST_T`` is NaN
  before the first); ``deck`` (DECK_COLS): the deck's rotation then and the clock's origin
  (``DECK_*``);
* ``counters`` int64 (N_COUNTERS,): ``CNT_*``;
* ``samples`` (m, SAMPLE_COLS): time [s], acceleration or specific force [m/s^2] and the
  rotation input (angular velocity [rad/s] from a gyro or angular acceleration [rad/s^2], as
  ``SET_ROTATION`` says, or zeros), in the sensor's axes; each object is excited where it
  stands (see :mod:`deck_input`);
* ``verdict`` int8 (m,): ``codes.ACCEPTED`` or the ``codes.REJECT_*`` reason, per sample;
* ``out`` (m or 0, n, STATUS_COLS): each object's status after each accepted sample
  (``STATUS_*``); rows of rejected samples are left as they are. With zero rows nothing is
  stored.

The clock: samples carry their stamps [s] (1.8e9 s since the epoch, whose round-off is
2.4e-7 s), but the model runs on ``stamp - origin``: the first accepted sample's stamp floored
to a whole second, moved on by whole seconds once the model's time passes
``codes.CLOCK_REBASE_AFTER``. Both subtractions are exact, so the output rows carry the
samples' own stamps, and the model's event location and Zeno guard work at the resolution of
the time since the run began, not of the calendar.
"""

import math

import numpy as np

from rocking_monitor.core import codes as c
from rocking_monitor.core import layout as lay
from rocking_monitor.core.kernels.deck_input import (
    deck_alpha,
    deck_sample,
    object_input,
    remember,
    remember_deck,
)
from rocking_monitor.core.kernels.drivers import no_buffers, segment
from rocking_monitor.core.kernels.dynamics import energy_ratio
from rocking_monitor.core.kernels.initial import rest_state
from rocking_monitor.core.kernels.integrator import advance
from rocking_monitor.core.kernels.jit import kernel


@kernel
def risk_level(mode, eta, theta_norm, net_slide, obj):
    """``(risk, why)`` from the mode and the spec's measures (§7); thresholds in ``obj``."""
    if mode == c.OVERTURNED:
        return c.RISK_OVERTURNED, c.WHY_OVERTURNED
    if mode == c.LIFTOFF:
        return c.RISK_CRITICAL, c.WHY_LIFTOFF
    if mode == c.STALLED:
        return c.RISK_WARNING, c.WHY_STALLED
    tn = abs(theta_norm)
    finite = math.isfinite(eta)
    if finite and eta >= obj[lay.OBJ_CRIT_ETA]:
        return c.RISK_CRITICAL, c.WHY_CRIT_ETA
    if tn >= obj[lay.OBJ_CRIT_TN]:
        return c.RISK_CRITICAL, c.WHY_CRIT_THETA
    if finite and eta >= obj[lay.OBJ_WARN_ETA]:
        return c.RISK_WARNING, c.WHY_WARN_ETA
    if tn >= obj[lay.OBJ_WARN_TN]:
        return c.RISK_WARNING, c.WHY_WARN_THETA
    if abs(net_slide) >= obj[lay.OBJ_CLEARANCE]:
        return c.RISK_WARNING, c.WHY_CLEARANCE
    if mode == c.SLIDE or mode == c.ROCK_SLIDE:
        return c.RISK_SLIDING, c.WHY_SLIDING
    if mode == c.ROCK:
        return c.RISK_ROCKING, c.WHY_ROCKING
    return c.RISK_REST, c.WHY_REST


@kernel
def _restart(st, P, t, a_h, a_v, r):
    """Restart one object from rest at ``t`` after a gap or a stall, keeping its history."""
    if st[lay.S_MODE] == c.OVERTURNED or st[lay.S_MODE] == c.LIFTOFF:
        st[lay.S_T] = t
        return
    fresh = rest_state(P, segment(t, a_h, a_v, t + 1.0, a_h, a_v, r, r), t)
    for k in (lay.S_U, lay.S_IMPACTS, lay.S_SIG_IMPACTS, lay.S_MAX_THETA_NORM, lay.S_U0,
              lay.S_MAX_ETA, lay.S_MAX_SLIDE, lay.S_STALL_REASON):
        fresh[k] = st[k]
    fresh[lay.S_FLAGS] = float(int(fresh[lay.S_FLAGS]) | int(st[lay.S_FLAGS]))
    st[:] = fresh


@kernel
def _rebase(states, last, deck, shift):
    """Move the clock's origin on by ``shift`` whole seconds (back, for a negative one):
    every model time (the states' ``S_T``, ``S_EVENT_T``, ``S_BURST_T`` and the last
    samples' ``LAST_T``) drops by it."""
    deck[lay.DECK_T_ORIGIN] += shift
    for i in range(states.shape[0]):
        states[i, lay.S_T] -= shift
        states[i, lay.S_EVENT_T] -= shift
        states[i, lay.S_BURST_T] -= shift
        last[i, lay.LAST_T] -= shift


@kernel
def _store(row, st, P, obj, a_h, a_v, origin):
    """Energy ratio, maxima and risk of one object after a sample, into ``row``
    (lay.STATUS_COLS). The maxima are the integrator's, taken inside its steps (exact peaks)."""
    th = st[lay.S_THETA]
    om = st[lay.S_OMEGA]
    eta = energy_ratio(th, om, P[lay.P_G] + a_v, P)
    flags = int(st[lay.S_FLAGS])
    if not math.isfinite(eta):
        flags |= c.F_ENERGY_UNDEFINED
    elif eta > st[lay.S_MAX_ETA]:
        st[lay.S_MAX_ETA] = eta
    net = st[lay.S_U] - st[lay.S_U0]
    if abs(net) > st[lay.S_MAX_SLIDE]:
        st[lay.S_MAX_SLIDE] = abs(net)
    theta_norm = th / P[lay.P_PSI]
    risk, why = risk_level(int(st[lay.S_MODE]), eta, theta_norm, net, obj)
    q = P[lay.P_PSI] - abs(th)
    row[lay.STATUS_T] = st[lay.S_T] + origin
    row[lay.STATUS_MODE] = st[lay.S_MODE]
    row[lay.STATUS_RISK] = risk
    row[lay.STATUS_REASON] = why
    row[lay.STATUS_FLAGS] = flags
    row[lay.STATUS_THETA] = th
    row[lay.STATUS_THETA_DOT] = om
    row[lay.STATUS_THETA_NORM] = theta_norm
    row[lay.STATUS_X] = st[lay.S_U] + st[lay.S_SIGMA] * (P[lay.P_R] * math.sin(q) - P[lay.P_B])
    row[lay.STATUS_X_DOT] = st[lay.S_V] - P[lay.P_R] * math.cos(q) * om
    row[lay.STATUS_NET_SLIDE] = net
    row[lay.STATUS_SLIP_V] = st[lay.S_V]
    row[lay.STATUS_ETA] = eta
    row[lay.STATUS_MAX_THETA_NORM] = st[lay.S_MAX_THETA_NORM]
    row[lay.STATUS_MAX_ETA] = st[lay.S_MAX_ETA]
    row[lay.STATUS_MAX_SLIDE] = st[lay.S_MAX_SLIDE]
    row[lay.STATUS_IMPACTS] = st[lay.S_IMPACTS]
    row[lay.STATUS_SIG_IMPACTS] = st[lay.S_SIG_IMPACTS]
    row[lay.STATUS_A_H] = a_h
    row[lay.STATUS_A_V] = a_v
    row[lay.STATUS_PLANE] = c.PLANE_ALONG
    row[lay.STATUS_MODE_ACROSS] = c.ACROSS_NOT_MODELLED
    for col in range(lay.STATUS_THETA_ACROSS, lay.STATUS_COLS):
        row[col] = math.nan


@kernel
def _share(v_i, v_j, a_i, a_j, half_dt, mu_g):
    """The shares ``(s_i, s_j)`` of the friction cone of a base whose planes i and j slip at
    ``v_i, v_j`` [m/s] under the in-plane accelerations ``a_i, a_j`` [m/s^2] (mid-segment
    values while slipping, the segment's end values while stuck): the direction cosines of
    the slip velocity half a segment (``half_dt`` [s]) on, predicted by the 2-D Coulomb law
    ``dv/dt = -a - mu_k g' v/|v|`` (``mu_g`` = mu_k g' [m/s^2]), so the cone's direction is
    the segment's mean, second order; at a standstill the acceleration's direction, where a
    slip would start (1, 1 with neither). Plane i's friction coefficients times ``s_i`` make
    the two planar Coulomb laws one cone: stick while ``|a| <= mu_s g'``, kinetic friction
    against the slip vector."""
    if v_i != 0.0 or v_j != 0.0:
        speed = math.hypot(v_i, v_j)
        w_i = v_i + half_dt * (-a_i - mu_g * v_i / speed)
        w_j = v_j + half_dt * (-a_j - mu_g * v_j / speed)
        if w_i == 0.0 and w_j == 0.0:
            w_i, w_j = v_i, v_j
        ahead = math.hypot(w_i, w_j)
        return abs(w_i) / ahead, abs(w_j) / ahead
    if a_i != 0.0 or a_j != 0.0:
        size = math.hypot(a_i, a_j)
        return abs(a_i) / size, abs(a_j) / size
    return 1.0, 1.0


@kernel
def _live(mode):
    return mode != c.OVERTURNED and mode != c.LIFTOFF and mode != c.STALLED


@kernel
def _inside_cone(a_i, a_j, g_eff, mu_s):
    """Whether the in-plane accelerations ``a_i, a_j`` [m/s^2] are within the static
    cone ``mu_s g'``."""
    return math.hypot(a_i, a_j) <= mu_s * g_eff


@kernel
def share_cone(P_i, P_j, obj_i, obj_j, st_i, st_j, last_i, last_j, a_i, a_j, a_v, dt):
    """Share one friction cone between the two planes i (along) and j (across) of a base
    for the segment of ``dt`` [s] (0: none before, a start or a restart) ending with the
    in-plane accelerations ``a_i, a_j`` and the vertical ``a_v`` [m/s^2]: each plane's
    parameters ``P`` take their share (:func:`_share`) of the block's friction (``obj``'s
    OBJ_MU_*), from the slip velocities of the states ``st`` and the segment's mid values
    (the last samples ``last``)."""
    v_i, v_j = st_i[lay.S_V], st_j[lay.S_V]
    # a plane out of the model (overturned, lifted off, frozen) holds no share: its frozen
    # slip velocity would keep draining the other's friction
    if not _live(int(st_i[lay.S_MODE])):
        v_i, a_i = 0.0, 0.0
    if not _live(int(st_j[lay.S_MODE])):
        v_j, a_j = 0.0, 0.0
    if dt > 0.0 and (v_i != 0.0 or v_j != 0.0):
        g_mid = P_i[lay.P_G] + 0.5 * (last_i[lay.LAST_A_V] + a_v)
        s_i, s_j = _share(v_i, v_j, 0.5 * (last_i[lay.LAST_A_H] + a_i),
                          0.5 * (last_j[lay.LAST_A_H] + a_j), 0.5 * dt,
                          obj_i[lay.OBJ_MU_K] * g_mid)
    elif _inside_cone(a_i, a_j, P_i[lay.P_G] + a_v, obj_i[lay.OBJ_MU_S]) and (
            dt == 0.0 or _inside_cone(last_i[lay.LAST_A_H], last_j[lay.LAST_A_H],
                                      P_i[lay.P_G] + last_i[lay.LAST_A_V],
                                      obj_i[lay.OBJ_MU_S])):
        # at a standstill with the deck inside the cone at both ends of the segment, so
        # all through it (|a| - mu_s g' is convex along a linear segment): the base sticks
        # whatever the split, and each plane keeps its whole friction (a plane that a share
        # of 0 left on its stick limit would be stepped, not held)
        s_i, s_j = 1.0, 1.0
    else:
        s_i, s_j = _share(0.0, 0.0, a_i, a_j, 0.0, 0.0)
    # a plane standing still with no force in it all through the segment stays so with any
    # friction (the cone's law gives it no slip either): its whole friction lets the
    # integrator hold it at rest instead of stepping it on its stick limit
    if v_j == 0.0 and a_j == 0.0 and (dt == 0.0 or last_j[lay.LAST_A_H] == 0.0):
        s_j = 1.0
    if v_i == 0.0 and a_i == 0.0 and (dt == 0.0 or last_i[lay.LAST_A_H] == 0.0):
        s_i = 1.0
    _set_friction(P_i, obj_i, s_i)
    _set_friction(P_j, obj_j, s_j)


@kernel
def _set_friction(P, obj, share):
    """Plane parameters ``P`` take their share of the block's friction (``obj``'s OBJ_MU_*;
    an infinite coefficient, a base that never slips, stays infinite)."""
    for col, base in ((lay.P_MU_S, lay.OBJ_MU_S), (lay.P_MU_K, lay.OBJ_MU_K),
                      (lay.P_MU_S_IMPACT, lay.OBJ_MU_S_IMPACT),
                      (lay.P_MU_K_IMPACT, lay.OBJ_MU_K_IMPACT)):
        mu = obj[base]
        P[col] = mu if math.isinf(mu) else mu * share


@kernel
def _rocks(mode):
    return mode == c.ROCK or mode == c.ROCK_SLIDE


@kernel
def _merge_across(row, across, st, st_across, obj):
    """Put the across plane's status ``across`` into its object's ``row`` (both
    STATUS_COLS): its columns, the slide vector's length for the clearance and its maximum
    (kept in the across plane's ``S_MAX_SLIDE``), the flags of both planes, CORNER_ROCKING
    once both rock at once (kept in the along plane's state ``st``), and the worse plane's
    risk with the plane that governs it."""
    for k in range(len(lay.ACROSS_OF)):
        to, frm = lay.ACROSS_OF[k]
        row[to] = across[frm]
    slide = math.hypot(row[lay.STATUS_NET_SLIDE], across[lay.STATUS_NET_SLIDE])
    if slide > st_across[lay.S_MAX_SLIDE]:
        st_across[lay.S_MAX_SLIDE] = slide
    row[lay.STATUS_MAX_SLIDE] = max(row[lay.STATUS_MAX_SLIDE], st_across[lay.S_MAX_SLIDE])
    if _rocks(int(st[lay.S_MODE])) and _rocks(int(st_across[lay.S_MODE])):
        st[lay.S_FLAGS] = float(int(st[lay.S_FLAGS]) | c.F_CORNER_ROCKING)
    row[lay.STATUS_FLAGS] = float(int(row[lay.STATUS_FLAGS]) | int(st[lay.S_FLAGS])
                                  | int(across[lay.STATUS_FLAGS]))
    risk, why, plane = row_risk(row, obj)
    row[lay.STATUS_RISK] = risk
    row[lay.STATUS_REASON] = why
    row[lay.STATUS_PLANE] = plane


@kernel
def row_risk(row, obj):
    """``(risk, why, plane)`` of an output row (STATUS_COLS) under the thresholds in
    ``obj``: the worse of its planes (the along plane on a tie), the clearance against the
    slide vector's length."""
    mode_x = int(row[lay.STATUS_MODE_ACROSS])
    if mode_x == c.ACROSS_NOT_MODELLED:
        risk, why = risk_level(int(row[lay.STATUS_MODE]), row[lay.STATUS_ETA],
                               row[lay.STATUS_THETA_NORM], row[lay.STATUS_NET_SLIDE], obj)
        return risk, why, c.PLANE_ALONG
    slide = math.hypot(row[lay.STATUS_NET_SLIDE], row[lay.STATUS_NET_SLIDE_ACROSS])
    risk, why = risk_level(int(row[lay.STATUS_MODE]), row[lay.STATUS_ETA],
                           row[lay.STATUS_THETA_NORM], slide, obj)
    risk_x, why_x = risk_level(mode_x, row[lay.STATUS_ETA_ACROSS],
                               row[lay.STATUS_THETA_NORM_ACROSS], slide, obj)
    if risk_x > risk:
        return risk_x, why_x, c.PLANE_ACROSS
    return risk, why, c.PLANE_ALONG


@kernel
def behind_run(deck, t, max_gap):
    """Whether the sample at model time ``t`` [s], stamped at or behind the last accepted
    one, ends a run of such samples that has gone on for more than ``max_gap`` [s] of its
    own stamps, each after the one before: then the deck's clock stepped back (or the last
    accepted stamps were ahead of it, a glitch) and the input goes on from here, restarted
    like after a gap. A stray late or repeated sample starts a run the next accepted sample
    ends. Updates the run in ``deck`` (``DECK_BEHIND_*``).

    Why: one sample stamped 1000 s ahead made the monitor reject the 1000 s of input after
    it (a replay's probe: an overturn never seen); a clock stepped back by NTP would do the
    same. Samples going back in time are still refused one by one (the model cannot
    integrate backwards); only a run longer than a gap moves the monitor to the new
    timeline."""
    first = deck[lay.DECK_BEHIND_FIRST]
    if math.isnan(first) or not t > deck[lay.DECK_BEHIND_LAST]:
        deck[lay.DECK_BEHIND_FIRST] = t
        deck[lay.DECK_BEHIND_LAST] = t
        return False
    deck[lay.DECK_BEHIND_LAST] = t
    return t - first > max_gap


@kernel
def monitor_run(states, params, objects, settings, last, deck, counters, samples, verdict, out,
                status, across):
    """Apply the monitor to ``samples`` (m, SAMPLE_COLS) in order (see the module docstring).

    The model arrays have a row per plane (the n objects' along planes, then the across
    planes, ``layout.OBJ_ACROSS``); ``status`` (n, STATUS_COLS) always receives the objects'
    statuses, both planes merged, after the last accepted sample; ``across``
    (STATUS_COLS) is scratch for an across plane's row (no allocation per call).
    Returns the number of accepted samples.
    """
    planes = states.shape[0]
    n = status.shape[0]
    storing = out.shape[0] > 0
    no_out, no_log, no_count = no_buffers()
    g = settings[lay.SET_G]
    gravity = settings[lay.SET_GRAVITY_INCLUDED] != 0.0
    rotation = int(settings[lay.SET_ROTATION])
    accepted = 0
    for k in range(samples.shape[0]):
        x = samples[k]
        stamp, fx, fy, fz, wx, wy, wz = deck_sample(settings, x)
        if not (math.isfinite(stamp) and math.isfinite(fx) and math.isfinite(fy)
                and math.isfinite(fz) and math.isfinite(wx) and math.isfinite(wy)
                and math.isfinite(wz)):
            counters[lay.CNT_NONFINITE] += 1
            verdict[k] = c.REJECT_NONFINITE
            continue
        t_last = last[0, lay.LAST_T]
        started = not math.isnan(t_last)
        origin = deck[lay.DECK_T_ORIGIN] if started else math.floor(stamp)
        t = stamp - origin
        stepped_back = False
        if started and t <= t_last:
            if not behind_run(deck, t, settings[lay.SET_MAX_GAP]):
                counters[lay.CNT_STAMP] += 1
                verdict[k] = c.REJECT_STAMP
                continue
            stepped_back = True
        a_z = fz - g if gravity else fz
        if max(abs(fx), abs(fy), abs(a_z)) > settings[lay.SET_MAX_ACCEL]:
            counters[lay.CNT_IMPLAUSIBLE] += 1
            verdict[k] = c.REJECT_IMPLAUSIBLE
            continue
        if not started:
            deck[lay.DECK_T_ORIGIN] = origin
        elif stepped_back and not 0.0 <= t < c.CLOCK_REBASE_AFTER:
            # back before the clock's origin: it moves to the new timeline (a step back to a
            # device's boot time would otherwise leave every model time at the round-off of
            # an epoch stamp, 1e-8 s, for good: the rebase below only moves it on)
            shift = math.floor(stamp) - origin
            _rebase(states, last, deck, shift)
            origin += shift
            t = stamp - origin
            t_last -= shift
        elif t >= c.CLOCK_REBASE_AFTER:
            shift = math.floor(t_last)
            _rebase(states, last, deck, shift)
            origin += shift
            t -= shift
            t_last -= shift
        gap = started and (stepped_back or t - t_last > settings[lay.SET_MAX_GAP])
        verdict[k] = c.ACCEPTED_AFTER_GAP if gap else c.ACCEPTED
        if gap:
            counters[lay.CNT_GAPS] += 1
        if stepped_back:
            counters[lay.CNT_STEPS_BACK] += 1
        deck[lay.DECK_BEHIND_FIRST] = math.nan
        deck[lay.DECK_BEHIND_LAST] = math.nan
        continuing = started and not gap
        alpha = deck_alpha(settings, deck, t - t_last, wx, wy, wz, continuing)
        # the rate, for the centripetal term: known from a gyro only
        omega = (wx, wy, wz) if rotation == c.ROTATION_RATE else (0.0, 0.0, 0.0)
        remember_deck(deck, wx, wy, wz, alpha[0], alpha[1], alpha[2])
        for i in range(planes):
            obj = objects[i]
            a_h, a_v, r = object_input(obj, settings, (fx, fy, a_z), omega, alpha)
            st = states[i]
            j = int(obj[lay.OBJ_ACROSS])
            if j >= 0:
                a_j = object_input(objects[j], settings, (fx, fy, a_z), omega, alpha)[0]
                share_cone(params[i], params[j], obj, objects[j], st, states[j], last[i],
                           last[j], a_h, a_j, a_v, t - t_last if continuing else 0.0)
            if not started:
                st[:] = rest_state(params[i], segment(t, a_h, a_v, t + 1.0, a_h, a_v, r, r), t)
            elif gap:
                _restart(st, params[i], t, a_h, a_v, r)
            elif st[lay.S_MODE] == c.STALLED:
                # frozen by the solver's no-progress guard at the last sample: start again
                counters[lay.CNT_STALLS] += 1
                _restart(st, params[i], t, a_h, a_v, r)
            else:
                exc = segment(t_last, last[i, lay.LAST_A_H], last[i, lay.LAST_A_V], t, a_h, a_v,
                              last[i, lay.LAST_PHI_DD], r)
                advance(st, params[i], exc, t, no_out, no_log, no_count, 1)
            remember(last[i], t, a_h, a_v, r)
            if i < n:
                _store(status[i], st, params[i], obj, a_h, a_v, origin)
            else:
                owner = int(obj[lay.OBJ_OWNER])
                _store(across, st, params[i], obj, a_h, a_v, origin)
                _merge_across(status[owner], across, states[owner], st, objects[owner])
        if storing:
            out[k, :, :] = status
        counters[lay.CNT_ACCEPTED] += 1
        accepted += 1
    return accepted


@kernel
def excitation_run(objects, settings, samples, out):
    """What each object is excited by at each of ``samples`` (m, SAMPLE_COLS), by the
    monitor's own input rule, without stepping any model: ``out`` (m, n, 3) receives
    ``a_h``, ``a_v`` [m/s^2] and ``phi_dd`` [rad/s^2] (NaN for a non-finite sample; a gap
    longer than ``SET_MAX_GAP`` restarts the rotation's difference, as the monitor does)."""
    g = settings[lay.SET_G]
    gravity = settings[lay.SET_GRAVITY_INCLUDED] != 0.0
    rotation = int(settings[lay.SET_ROTATION])
    deck = np.zeros(lay.DECK_COLS)
    t_last = math.nan
    for k in range(samples.shape[0]):
        x = samples[k]
        t, fx, fy, fz, wx, wy, wz = deck_sample(settings, x)
        if not (math.isfinite(t) and math.isfinite(fx + fy + fz + wx + wy + wz)) or t <= t_last:
            out[k, :, :] = math.nan
            continue
        continuing = not math.isnan(t_last) and t - t_last <= settings[lay.SET_MAX_GAP]
        alpha = deck_alpha(settings, deck, t - t_last, wx, wy, wz, continuing)
        omega = (wx, wy, wz) if rotation == c.ROTATION_RATE else (0.0, 0.0, 0.0)
        remember_deck(deck, wx, wy, wz, alpha[0], alpha[1], alpha[2])
        a_z = fz - g if gravity else fz
        for i in range(objects.shape[0]):
            a_h, a_v, r = object_input(objects[i], settings, (fx, fy, a_z), omega, alpha)
            out[k, i, 0] = a_h
            out[k, i, 1] = a_v
            out[k, i, 2] = r
        t_last = t
