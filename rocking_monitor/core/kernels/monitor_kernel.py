"""The compiled loop of the streaming monitor: sample rules, model advance and risk levels.

One kernel, :func:`monitor_run`, takes a block of timestamped deck samples and applies the
monitor's rules to each in turn (see :mod:`rocking_monitor.core.monitor`). The live node calls
it with one sample at a time and the replay tool with a whole bag; both go through the same
code, so a replay reproduces the live outputs bit for bit, and a replay costs no Python per
sample.

Arrays (all float64 unless said otherwise; ``n`` objects, ``m`` samples):

* ``states`` (n, N_STATE), ``params`` (n, N_PARAM): the model (``codes.S_*``, ``codes.P_*``);
* ``objects`` (n, OBJ_COLS): yaw cosine and sine, thresholds and clearance (``OBJ_*``);
* ``settings`` (SET_COLS,): how the input is read (``SET_*``);
* ``last`` (n, LAST_COLS): the last accepted sample (``LAST_*``; ``LAST_T`` is NaN before the
  first) and the running maxima of the energy ratio and the slide;
* ``counters`` int64 (N_COUNTERS,): ``CNT_*``;
* ``ts``, ``fx``, ``fy``, ``fz`` (m,): the samples (time [s], deck-axis acceleration or specific
  force [m/s^2]); ``wx``, ``wy`` (m,): the deck's angular velocity about x and y [rad/s] (gyro)
  or its angular acceleration [rad/s^2], as ``SET_ROTATION`` says, or zeros;
* ``verdict`` int8 (m,): ``ACCEPTED`` or the ``REJECT_*`` reason, per sample;
* ``out`` (m or 0, n, OUT_COLS): each object's status after each accepted sample (``O_*``);
  rows of rejected samples are left as they are. With zero rows nothing is stored.
"""

import math

import numpy as np

from rocking_monitor.core import codes as c
from rocking_monitor.core.kernels.drivers import segment
from rocking_monitor.core.kernels.dynamics import energy_ratio
from rocking_monitor.core.kernels.initial import rest_state
from rocking_monitor.core.kernels.integrator import advance
from rocking_monitor.core.kernels.jit import kernel

OBJ_COS, OBJ_SIN, OBJ_WARN_ETA, OBJ_CRIT_ETA, OBJ_WARN_TN, OBJ_CRIT_TN, OBJ_CLEARANCE = range(7)
OBJ_COLS = 7
SET_GRAVITY_INCLUDED, SET_G, SET_MAX_GAP, SET_MAX_ACCEL, SET_ROTATION, SET_ROT_TAU = range(6)
SET_COLS = 6
ROTATION_OFF, ROTATION_RATE, ROTATION_ACCEL = 0, 1, 2  # SET_ROTATION: the w columns are ...
(LAST_T, LAST_A_H, LAST_A_V, LAST_RATE, LAST_PHI_DD) = range(5)
LAST_COLS = 5
CNT_ACCEPTED, CNT_NONFINITE, CNT_STAMP, CNT_IMPLAUSIBLE, CNT_GAPS, CNT_STALLS = range(6)
N_COUNTERS = 6

ACCEPTED = 0
REJECT_NONFINITE = 1
REJECT_STAMP = 2
REJECT_IMPLAUSIBLE = 3
ACCEPTED_AFTER_GAP = 4  # accepted; the objects restarted from rest here

(O_T, O_MODE, O_RISK, O_REASON, O_FLAGS, O_THETA, O_THETA_DOT, O_THETA_NORM, O_X, O_X_DOT,
 O_NET_SLIDE, O_SLIP_V, O_ETA, O_MAX_THETA_NORM, O_MAX_ETA, O_MAX_SLIDE, O_IMPACTS,
 O_SIG_IMPACTS, O_A_H, O_A_V) = range(20)
OUT_COLS = 20
# Why an object is at its risk level (Risk value in brackets); see monitor.REASON_TEXT.
(WHY_REST, WHY_ROCKING, WHY_SLIDING, WHY_WARN_ETA, WHY_WARN_THETA, WHY_CLEARANCE,
 WHY_CRIT_ETA, WHY_CRIT_THETA, WHY_LIFTOFF, WHY_OVERTURNED, WHY_STALLED) = range(11)
RISK_REST, RISK_ROCKING, RISK_SLIDING, RISK_WARNING, RISK_CRITICAL, RISK_OVERTURNED = range(6)


@kernel
def risk_level(mode, eta, theta_norm, net_slide, obj):
    """``(risk, why)`` from the mode and the spec's measures (§7); thresholds in ``obj``."""
    if mode == c.OVERTURNED:
        return RISK_OVERTURNED, WHY_OVERTURNED
    if mode == c.LIFTOFF:
        return RISK_CRITICAL, WHY_LIFTOFF
    if mode == c.STALLED:
        return RISK_WARNING, WHY_STALLED
    tn = abs(theta_norm)
    finite = math.isfinite(eta)
    if finite and eta >= obj[OBJ_CRIT_ETA]:
        return RISK_CRITICAL, WHY_CRIT_ETA
    if tn >= obj[OBJ_CRIT_TN]:
        return RISK_CRITICAL, WHY_CRIT_THETA
    if finite and eta >= obj[OBJ_WARN_ETA]:
        return RISK_WARNING, WHY_WARN_ETA
    if tn >= obj[OBJ_WARN_TN]:
        return RISK_WARNING, WHY_WARN_THETA
    if abs(net_slide) >= obj[OBJ_CLEARANCE]:
        return RISK_WARNING, WHY_CLEARANCE
    if mode == c.SLIDE or mode == c.ROCK_SLIDE:
        return RISK_SLIDING, WHY_SLIDING
    if mode == c.ROCK:
        return RISK_ROCKING, WHY_ROCKING
    return RISK_REST, WHY_REST


@kernel
def _restart(st, P, t, a_h, a_v, r):
    """Restart one object from rest at ``t`` after a gap or a stall, keeping its history."""
    if st[c.S_MODE] == c.OVERTURNED or st[c.S_MODE] == c.LIFTOFF:
        st[c.S_T] = t
        return
    fresh = rest_state(P, segment(t, a_h, a_v, t + 1.0, a_h, a_v, r, r), t)
    for k in (c.S_U, c.S_IMPACTS, c.S_SIG_IMPACTS, c.S_MAX_THETA_NORM, c.S_U0, c.S_MAX_ETA,
              c.S_MAX_SLIDE, c.S_STALL_REASON):
        fresh[k] = st[k]
    fresh[c.S_FLAGS] = float(int(fresh[c.S_FLAGS]) | int(st[c.S_FLAGS]))
    st[:] = fresh


@kernel
def _store(row, st, P, obj, a_h, a_v):
    """Energy ratio, maxima and risk of one object after a sample, into ``row``
    (OUT_COLS). The maxima are the integrator's, taken inside its steps (exact peaks)."""
    th = st[c.S_THETA]
    om = st[c.S_OMEGA]
    eta = energy_ratio(th, om, P[c.P_G] + a_v, P)
    flags = int(st[c.S_FLAGS])
    if not math.isfinite(eta):
        flags |= c.F_ENERGY_UNDEFINED
    elif eta > st[c.S_MAX_ETA]:
        st[c.S_MAX_ETA] = eta
    net = st[c.S_U] - st[c.S_U0]
    if abs(net) > st[c.S_MAX_SLIDE]:
        st[c.S_MAX_SLIDE] = abs(net)
    theta_norm = th / P[c.P_PSI]
    risk, why = risk_level(int(st[c.S_MODE]), eta, theta_norm, net, obj)
    q = P[c.P_PSI] - abs(th)
    row[O_T] = st[c.S_T]
    row[O_MODE] = st[c.S_MODE]
    row[O_RISK] = risk
    row[O_REASON] = why
    row[O_FLAGS] = flags
    row[O_THETA] = th
    row[O_THETA_DOT] = om
    row[O_THETA_NORM] = theta_norm
    row[O_X] = st[c.S_U] + st[c.S_SIGMA] * (P[c.P_R] * math.sin(q) - P[c.P_B])
    row[O_X_DOT] = st[c.S_V] - P[c.P_R] * math.cos(q) * om
    row[O_NET_SLIDE] = net
    row[O_SLIP_V] = st[c.S_V]
    row[O_ETA] = eta
    row[O_MAX_THETA_NORM] = st[c.S_MAX_THETA_NORM]
    row[O_MAX_ETA] = st[c.S_MAX_ETA]
    row[O_MAX_SLIDE] = st[c.S_MAX_SLIDE]
    row[O_IMPACTS] = st[c.S_IMPACTS]
    row[O_SIG_IMPACTS] = st[c.S_SIG_IMPACTS]
    row[O_A_H] = a_h
    row[O_A_V] = a_v


@kernel
def monitor_run(states, params, objects, settings, last, counters, ts, fx, fy, fz, wx, wy,
                verdict, out, status):
    """Apply the monitor to samples ``ts, fx, fy, fz`` in order (see the module docstring).

    ``status`` (n, OUT_COLS) always receives the statuses after the last accepted sample.
    Returns the number of accepted samples.
    """
    n = states.shape[0]
    storing = out.shape[0] > 0
    no_out = np.zeros((0, 8))
    no_log = np.zeros((0, 10))
    no_count = np.zeros(3, dtype=np.int64)
    g = settings[SET_G]
    gravity = settings[SET_GRAVITY_INCLUDED] != 0.0
    rotation = int(settings[SET_ROTATION])
    tau = settings[SET_ROT_TAU]
    accepted = 0
    for k in range(ts.shape[0]):
        t = ts[k]
        if not (math.isfinite(t) and math.isfinite(fx[k]) and math.isfinite(fy[k])
                and math.isfinite(fz[k]) and (rotation == ROTATION_OFF or (
                    math.isfinite(wx[k]) and math.isfinite(wy[k])))):
            counters[CNT_NONFINITE] += 1
            verdict[k] = REJECT_NONFINITE
            continue
        t_last = last[0, LAST_T]
        started = not math.isnan(t_last)
        if started and t <= t_last:
            counters[CNT_STAMP] += 1
            verdict[k] = REJECT_STAMP
            continue
        a_z = fz[k] - g if gravity else fz[k]
        if max(abs(fx[k]), abs(fy[k]), abs(a_z)) > settings[SET_MAX_ACCEL]:
            counters[CNT_IMPLAUSIBLE] += 1
            verdict[k] = REJECT_IMPLAUSIBLE
            continue
        gap = started and t - t_last > settings[SET_MAX_GAP]
        verdict[k] = ACCEPTED_AFTER_GAP if gap else ACCEPTED
        if gap:
            counters[CNT_GAPS] += 1
        for i in range(n):
            obj = objects[i]
            a_h = fx[k] * obj[OBJ_COS] + fy[k] * obj[OBJ_SIN]
            # rotation about the object's lateral axis (-sin yaw, cos yaw, 0); theta's sense
            # is the opposite of a right-handed turn about it (theta > 0 leans to -x)
            w = -(wy[k] * obj[OBJ_COS] - wx[k] * obj[OBJ_SIN])
            r = 0.0
            if rotation == ROTATION_ACCEL:
                r = w
            elif rotation == ROTATION_RATE and started and not gap:
                r = (w - last[i, LAST_RATE]) / (t - t_last)  # backward difference
            if rotation != ROTATION_OFF and started and not gap and tau > 0.0:
                # first-order low-pass: a differentiated gyro is noisy
                r = last[i, LAST_PHI_DD] + (t - t_last) / (tau + t - t_last) * (
                    r - last[i, LAST_PHI_DD])
            st = states[i]
            if not started:
                st[:] = rest_state(params[i], segment(t, a_h, a_z, t + 1.0, a_h, a_z, r, r), t)
            elif gap:
                _restart(st, params[i], t, a_h, a_z, r)
            elif st[c.S_MODE] == c.STALLED:
                # frozen by the solver's no-progress guard at the last sample: start again
                counters[CNT_STALLS] += 1
                _restart(st, params[i], t, a_h, a_z, r)
            else:
                exc = segment(t_last, last[i, LAST_A_H], last[i, LAST_A_V], t, a_h, a_z,
                              last[i, LAST_PHI_DD], r)
                advance(st, params[i], exc, t, no_out, no_log, no_count, 1)
            last[i, LAST_T] = t
            last[i, LAST_A_H] = a_h
            last[i, LAST_A_V] = a_z
            last[i, LAST_RATE] = w
            last[i, LAST_PHI_DD] = r
            _store(status[i], st, params[i], obj, a_h, a_z)
            if storing:
                out[k, i, :] = status[i]
        counters[CNT_ACCEPTED] += 1
        accepted += 1
    return accepted
