"""Compiled ensemble forecasts: deck futures drawn from a vector autoregression, and every
object run through each of them from its current state.

Arrays (float64 unless said otherwise; ``M`` members, ``n`` objects, ``K`` future samples,
``q`` deck channels, ``p`` autoregression order):

* ``mean`` (q,), ``coefs`` (p, q, q), ``chol`` (q, q): the fitted model of the deck channels
  ``x_j = mean + sum_k coefs[k] (x_{j-1-k} - mean) + chol z_j`` with ``z_j`` standard normal;
* ``tail`` (p, q): the last ``p`` observed samples, oldest first;
* ``channels`` of a sample, in order: ``f_x``, ``f_y`` [m/s^2] (deck axes), the vertical
  acceleration ``a_z`` without gravity [m/s^2], then, when the deck's rotation is used,
  ``w_x``, ``w_y``, ``w_z`` (rate [rad/s] or angular acceleration [rad/s^2], as the monitor
  reads it), all in deck axes;
* ``clock`` ``(t0, t_first, dt, horizon)`` [s]: the forecast's start, the time of the first
  future sample (the others follow every ``dt``) and how far the members run;
* ``fleet`` ``(states, params, objects, last, deck)``: the monitor's planes at the forecast's
  start (the n objects' along planes, then the across planes of those with a depth),
  (planes, N_STATE), (planes, N_PARAM), (planes, OBJ_COLS), (planes, LAST_COLS), its deck
  rotation
  (DECK_COLS), and ``settings`` (SET_COLS): how the monitor reads its input
  (``monitor_kernel``); each member steps a sample with the monitor's own input rule, each
  object excited where it stands (:mod:`deck_input`);
* results ``out`` (M, n, RES_COLS): ``layout.RES_*`` columns; ``fan`` (F, n, L): theta/psi of
  the first F members every ``fan_every`` future samples (NaN past an early stop).
"""

import math

import numpy as np
from numba import prange

from rocking_monitor.core import codes as c
from rocking_monitor.core import layout as lay
from rocking_monitor.core.kernels.deck_input import (
    deck_alpha,
    object_input,
    remember,
    remember_deck,
)
from rocking_monitor.core.kernels.drivers import no_buffers, segment
from rocking_monitor.core.kernels.dynamics import energy_ratio
from rocking_monitor.core.kernels.integrator import advance
from rocking_monitor.core.kernels.jit import kernel, parallel_kernel
from rocking_monitor.core.kernels.monitor_kernel import risk_level, share_cone


@kernel
def draw_future(mean, coefs, chol, tail, steps, seed, burn=0, scale=1.0):
    """One future of ``steps`` samples (steps, q) from the autoregression, continuing
    ``tail`` after ``burn`` samples that are thrown away (a burn-in long against the model's
    memory gives a future independent of ``tail``: the stationary law), with the noise
    multiplied by ``scale``. Numba's generator is seeded with ``seed`` on the calling thread,
    so a member depends on its seed alone."""
    np.random.seed(seed)
    p, q = tail.shape
    steps = steps + burn
    buf = np.empty((p + steps, q))
    buf[:p] = tail
    z = np.empty(q)
    for j in range(steps):
        for a in range(q):
            z[a] = scale * np.random.standard_normal()
        for a in range(q):
            x = mean[a]
            for k in range(p):
                row = buf[p + j - 1 - k]
                for b in range(q):
                    x += coefs[k, a, b] * (row[b] - mean[b])
            for b in range(a + 1):
                x += chol[a, b] * z[b]
            buf[p + j, a] = x
    return buf[p + burn:]


@kernel
def run_future(st, P, obj, last, deck, settings, future, clock, res, fan_row, fan_every):
    """Run one object's planes from states ``st`` (k, N_STATE), parameters ``P``
    (k, N_PARAM), rows ``obj`` (k, OBJ_COLS), last samples ``last`` (k, LAST_COLS) and deck
    rotation ``deck`` (all changed in place) through ``future`` with the monitor's input
    rule (``settings``, SET_COLS; the future is in deck axes already). k is 1 (a planar
    object) or 2 (its along and across planes, sharing one friction cone as the monitor
    does: ``monitor_kernel.share_cone``). ``clock`` is ``(t0, t_first, dt, horizon)`` [s]:
    the start, the first future sample's time, the sample interval and how far to run. The
    object's outcome goes into ``res`` (RES_COLS: overturned in either plane, the larger
    plane's |theta/psi|, the slide vector's largest length, on which the clearance is
    judged) and theta/psi of the plane that tilts more every ``fan_every`` samples into
    ``fan_row`` (when it has room)."""
    t0, t_first, dt, horizon = clock
    no_out, no_log, no_count = no_buffers()
    t_end = t0 + horizon
    k = st.shape[0]
    clearance = obj[0, lay.OBJ_CLEARANCE]
    rotation = int(settings[lay.SET_ROTATION])
    rotating = rotation != c.ROTATION_OFF
    has_wz = future.shape[1] > lay.CH_WZ
    # the maxima over the horizon only
    for p in range(k):
        st[p, lay.S_MAX_THETA_NORM] = abs(st[p, lay.S_THETA]) / P[p, lay.P_PSI]
        st[p, lay.S_MAX_SLIDE] = abs(st[p, lay.S_U] - st[p, lay.S_U0])
    slide_max = math.hypot(st[0, lay.S_MAX_SLIDE], st[k - 1, lay.S_MAX_SLIDE] if k > 1 else 0.0)
    res[lay.RES_OVERTURNED] = 0.0
    res[lay.RES_T_OVERTURN] = math.nan
    res[lay.RES_CLEARANCE] = 0.0
    res[lay.RES_WARNING] = 0.0
    res[lay.RES_STALLED] = 0.0
    res[lay.RES_LIFTOFF] = 0.0
    inputs = np.zeros((k, 3))
    for j in range(future.shape[0]):
        t = t_first + j * dt
        if t <= t0:
            continue
        if t > t_end:
            t = t_end
        x = future[j]
        w_x = x[lay.CH_WX] if rotating else 0.0
        w_y = x[lay.CH_WY] if rotating else 0.0
        w_z = x[lay.CH_WZ] if rotating and has_wz else 0.0
        t_last = last[0, lay.LAST_T]
        alpha = deck_alpha(settings, deck, t - t_last, w_x, w_y, w_z, True)
        omega = (w_x, w_y, w_z) if rotation == c.ROTATION_RATE else (0.0, 0.0, 0.0)
        remember_deck(deck, w_x, w_y, w_z, alpha[0], alpha[1], alpha[2])
        for p in range(k):
            inputs[p, 0], inputs[p, 1], inputs[p, 2] = object_input(
                obj[p], settings, (x[lay.CH_FX], x[lay.CH_FY], x[lay.CH_AZ]), omega, alpha)
        if k > 1:
            share_cone(P[0], P[1], obj[0], obj[1], st[0], st[1], last[0], last[1],
                       inputs[0, 0], inputs[1, 0], inputs[0, 1], t - t_last)
        nets = 0.0
        for p in range(k):
            s_p = st[p]
            a_h, a_v, r = inputs[p, 0], inputs[p, 1], inputs[p, 2]
            mode = int(s_p[lay.S_MODE])
            if mode != c.OVERTURNED and mode != c.LIFTOFF and mode != c.STALLED:
                exc = segment(last[p, lay.LAST_T], last[p, lay.LAST_A_H], last[p, lay.LAST_A_V],
                              t, a_h, a_v, last[p, lay.LAST_PHI_DD], r)
                advance(s_p, P[p], exc, t, no_out, no_log, no_count, 1)
            remember(last[p], t, a_h, a_v, r)
            mode = int(s_p[lay.S_MODE])
            if mode == c.OVERTURNED:
                res[lay.RES_OVERTURNED] = 1.0
                if math.isnan(res[lay.RES_T_OVERTURN]):
                    res[lay.RES_T_OVERTURN] = s_p[lay.S_T] - t0
            elif mode == c.LIFTOFF:
                res[lay.RES_LIFTOFF] = 1.0
            elif mode == c.STALLED:
                res[lay.RES_STALLED] = 1.0
            net = s_p[lay.S_U] - s_p[lay.S_U0]
            nets += net * net
        slide = abs(st[0, lay.S_U] - st[0, lay.S_U0]) if k == 1 else math.sqrt(nets)
        slide_max = max(slide_max, slide)
        if slide >= clearance:
            res[lay.RES_CLEARANCE] = 1.0
        for p in range(k):
            if res[lay.RES_WARNING] == 0.0:
                s_p = st[p]
                psi = P[p, lay.P_PSI]
                eta = energy_ratio(s_p[lay.S_THETA], s_p[lay.S_OMEGA],
                                   P[p, lay.P_G] + inputs[p, 1], P[p])
                risk, _ = risk_level(int(s_p[lay.S_MODE]), eta, s_p[lay.S_THETA] / psi,
                                     slide if k > 1 else s_p[lay.S_U] - s_p[lay.S_U0], obj[0])
                if risk >= c.RISK_WARNING:
                    res[lay.RES_WARNING] = 1.0
        if fan_every > 0 and j % fan_every == 0 and j // fan_every < fan_row.shape[0]:
            tn = st[0, lay.S_THETA] / P[0, lay.P_PSI]
            if k > 1 and abs(st[1, lay.S_THETA] / P[1, lay.P_PSI]) > abs(tn):
                tn = st[1, lay.S_THETA] / P[1, lay.P_PSI]
            fan_row[j // fan_every] = tn
        if t >= t_end:
            break
    res[lay.RES_MAX_THETA_NORM] = st[0, lay.S_MAX_THETA_NORM]
    res[lay.RES_MAX_SLIDE] = st[0, lay.S_MAX_SLIDE]
    if k > 1:
        res[lay.RES_MAX_THETA_NORM] = max(st[0, lay.S_MAX_THETA_NORM],
                                          st[1, lay.S_MAX_THETA_NORM])
        # the integrator's in-step peaks per plane, and the vector's length at the samples
        res[lay.RES_MAX_SLIDE] = max(slide_max, st[0, lay.S_MAX_SLIDE], st[1, lay.S_MAX_SLIDE])


@parallel_kernel
def run_ensemble(model, clock, steps, burn, seeds, scales, fleet, settings, out, fan,
                 fan_every):
    """Draw one deck future per seed in ``seeds`` (M,) int64 with its noise scale in
    ``scales`` (M,) from ``model`` ``(mean, coefs, chol, tail)``: ``steps`` samples after
    ``burn`` thrown away (see :func:`draw_future`); run every object of ``fleet`` ``(states,
    params, objects, last, deck)`` (rows per plane, ``monitor_kernel``: the n objects of
    ``out`` (M, n, RES_COLS) first, an across plane paired by ``OBJ_ACROSS``) through it
    from a copy of its planes' states (see :func:`run_future` for ``clock`` and
    ``settings``). Members run in parallel."""
    mean, coefs, chol, tail = model
    states, params, objects, last, deck = fleet
    n = out.shape[1]
    for m in prange(seeds.shape[0]):
        future = draw_future(mean, coefs, chol, tail, steps, seeds[m], burn, scales[m])
        for i in range(n):
            fan_row = fan[m, i] if m < fan.shape[0] else np.empty(0)
            j = int(objects[i, lay.OBJ_ACROSS])
            rows = np.array([i]) if j < 0 else np.array([i, j])
            run_future(states[rows], params[rows], objects[rows], last[rows], deck.copy(),
                       settings, future, clock, out[m, i], fan_row, fan_every)


@kernel
def bin_samples(ts, xs, dt, origin, acc, bins, bin_index, head):
    """Add samples ``ts`` (m,) [s], ``xs`` (m, q) to running bins of width ``dt`` [s]
    aligned on ``origin + k dt`` (the first accepted sample's stamp: the same input gives
    the same bins whatever its absolute stamps).

    ``acc`` (2q + 2,): the open bin's index, sample count, sums (q) and sums of squares (q);
    ``bins`` (B, 2q + 1) a ring of closed bins: each one's sums (q), sums of squares (q) and
    sample count, so that bins of any multiple of ``dt`` are exact sums of these rows;
    ``bin_index`` int64 (B,): each ring row's bin index; ``head`` int64 (1,): the number of
    bins closed so far (row ``head % B`` is the next). A bin with no sample is closed with
    count 0.
    """
    q = xs.shape[1]
    B = bins.shape[0]
    for s in range(ts.shape[0]):
        k = math.floor((ts[s] - origin) / dt)
        if acc[1] > 0.0 and k != acc[0]:
            start = int(acc[0])
            for idx in range(max(start, k - B), k):  # a gap longer than the ring: its end
                row = head[0] % B
                bin_index[row] = idx
                if idx == start:
                    for a in range(2 * q):
                        bins[row, a] = acc[2 + a]
                    bins[row, 2 * q] = acc[1]
                else:
                    bins[row, :] = 0.0
                head[0] += 1
            acc[1] = 0.0
            acc[2:] = 0.0
        acc[0] = k
        acc[1] += 1.0
        for a in range(q):
            acc[2 + a] += xs[s, a]
            acc[2 + q + a] += xs[s, a] * xs[s, a]
