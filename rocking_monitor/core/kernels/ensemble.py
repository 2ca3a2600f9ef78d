"""Compiled ensemble forecasts: deck futures drawn from a vector autoregression, and every
object run through each of them from its current state.

Arrays (float64 unless said otherwise; ``M`` members, ``n`` objects, ``K`` future samples,
``q`` deck channels, ``p`` autoregression order):

* ``mean`` (q,), ``coefs`` (p, q, q), ``chol`` (q, q): the fitted model of the deck channels
  ``x_j = mean + sum_k coefs[k] (x_{j-1-k} - mean) + chol z_j`` with ``z_j`` standard normal;
* ``tail`` (p, q): the last ``p`` observed samples, oldest first;
* ``channels`` of a sample, in order: ``f_x``, ``f_y`` [m/s^2] (deck axes), the vertical
  acceleration ``a_z`` without gravity [m/s^2], then, when the deck's rotation is used,
  ``w_x``, ``w_y`` (rate [rad/s] or angular acceleration [rad/s^2], as the monitor reads it);
* ``t_first`` [s]: the time of the first future sample, the others follow every ``dt`` [s];
* ``states`` (n, N_STATE), ``params`` (n, N_PARAM), ``objects`` (n, OBJ_COLS) and ``last``
  (n, LAST_COLS): the monitor's objects at the forecast's start (``monitor_kernel``);
* results ``out`` (M, n, RES_COLS): ``RES_*`` columns; ``fan`` (F, n, L): theta/psi of the
  first F members every ``fan_every`` future samples (NaN past an early stop).
"""

import math

import numpy as np
from numba import prange

from rocking_monitor.core import codes as c
from rocking_monitor.core.kernels.drivers import segment
from rocking_monitor.core.kernels.dynamics import energy_ratio
from rocking_monitor.core.kernels.integrator import advance
from rocking_monitor.core.kernels.jit import kernel, parallel_kernel
from rocking_monitor.core.kernels.monitor_kernel import (
    LAST_A_H,
    LAST_A_V,
    LAST_PHI_DD,
    LAST_RATE,
    OBJ_CLEARANCE,
    OBJ_COS,
    OBJ_SIN,
    RISK_WARNING,
    ROTATION_ACCEL,
    ROTATION_OFF,
    risk_level,
)

# Result columns per member and object.
(RES_OVERTURNED, RES_T_OVERTURN, RES_MAX_THETA_NORM, RES_MAX_SLIDE, RES_CLEARANCE,
 RES_WARNING, RES_STALLED, RES_LIFTOFF) = range(8)
RES_COLS = 8
CH_FX, CH_FY, CH_AZ, CH_WX, CH_WY = range(5)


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
def run_future(st, P, obj, last, future, t0, t_first, dt, horizon, rotation, res, fan_row,
               fan_every):
    """Run one object from state ``st`` (changed in place) at ``t0`` [s] through ``future``
    up to ``t0 + horizon``; the outcome goes into ``res`` (RES_COLS) and theta/psi every
    ``fan_every`` samples into ``fan_row`` (when it has room)."""
    no_out = np.zeros((0, 8))
    no_log = np.zeros((0, 10))
    no_count = np.zeros(3, dtype=np.int64)
    t_end = t0 + horizon
    cos_y, sin_y = obj[OBJ_COS], obj[OBJ_SIN]
    clearance = obj[OBJ_CLEARANCE]
    psi = P[c.P_PSI]
    # the maxima over the horizon only
    st[c.S_MAX_THETA_NORM] = abs(st[c.S_THETA]) / psi
    st[c.S_MAX_SLIDE] = abs(st[c.S_U] - st[c.S_U0])
    res[RES_OVERTURNED] = 0.0
    res[RES_T_OVERTURN] = math.nan
    res[RES_CLEARANCE] = 0.0
    res[RES_WARNING] = 0.0
    res[RES_STALLED] = 0.0
    res[RES_LIFTOFF] = 0.0
    t_prev, ah_prev, av_prev = t0, last[LAST_A_H], last[LAST_A_V]
    w_prev, r_prev = last[LAST_RATE], last[LAST_PHI_DD]
    for j in range(future.shape[0]):
        t = t_first + j * dt
        if t <= t0:
            continue
        if t > t_end:
            t = t_end
        x = future[j]
        a_h = x[CH_FX] * cos_y + x[CH_FY] * sin_y
        a_v = x[CH_AZ]
        r = 0.0
        w = 0.0
        if rotation != ROTATION_OFF:
            w = -(x[CH_WY] * cos_y - x[CH_WX] * sin_y)
            r = w if rotation == ROTATION_ACCEL else (w - w_prev) / (t - t_prev)
        mode = int(st[c.S_MODE])
        if mode != c.OVERTURNED and mode != c.LIFTOFF and mode != c.STALLED:
            exc = segment(t_prev, ah_prev, av_prev, t, a_h, a_v, r_prev, r)
            advance(st, P, exc, t, no_out, no_log, no_count, 1)
        mode = int(st[c.S_MODE])
        if mode == c.OVERTURNED:
            res[RES_OVERTURNED] = 1.0
            if math.isnan(res[RES_T_OVERTURN]):
                res[RES_T_OVERTURN] = st[c.S_T] - t0
        elif mode == c.LIFTOFF:
            res[RES_LIFTOFF] = 1.0
        elif mode == c.STALLED:
            res[RES_STALLED] = 1.0
        net = st[c.S_U] - st[c.S_U0]
        if abs(net) >= clearance:
            res[RES_CLEARANCE] = 1.0
        if res[RES_WARNING] == 0.0:
            eta = energy_ratio(st[c.S_THETA], st[c.S_OMEGA], P[c.P_G] + a_v, P)
            risk, _ = risk_level(mode, eta, st[c.S_THETA] / psi, net, obj)
            if risk >= RISK_WARNING:
                res[RES_WARNING] = 1.0
        if fan_every > 0 and j % fan_every == 0 and j // fan_every < fan_row.shape[0]:
            fan_row[j // fan_every] = st[c.S_THETA] / psi
        t_prev, ah_prev, av_prev, w_prev, r_prev = t, a_h, a_v, w, r
        if t >= t_end:
            break
    res[RES_MAX_THETA_NORM] = st[c.S_MAX_THETA_NORM]
    res[RES_MAX_SLIDE] = st[c.S_MAX_SLIDE]


@parallel_kernel
def run_ensemble(mean, coefs, chol, tail, t_first, dt, steps, burn, seeds, scales, states,
                 params, objects, last, t0, horizon, rotation, out, fan, fan_every):
    """Draw one deck future per seed in ``seeds`` (M,) int64 with its noise scale in
    ``scales`` (M,) (after ``burn`` samples, see :func:`draw_future`) and run every object
    through it (see the module docstring); members run in parallel."""
    n = states.shape[0]
    for m in prange(seeds.shape[0]):
        future = draw_future(mean, coefs, chol, tail, steps, seeds[m], burn, scales[m])
        for i in range(n):
            st = states[i].copy()
            fan_row = fan[m, i] if m < fan.shape[0] else np.empty(0)
            run_future(st, params[i], objects[i], last[i], future, t0, t_first, dt, horizon,
                       rotation, out[m, i], fan_row, fan_every)


@kernel
def bin_samples(ts, xs, dt, origin, acc, bins, bin_index, head):
    """Add samples ``ts`` (m,) [s], ``xs`` (m, q) to running bin means of width ``dt`` [s]
    aligned on ``origin + k dt`` (the first accepted sample's stamp: the same input gives
    the same bins whatever its absolute stamps).

    ``acc`` (2q + 2,): the open bin's index, sample count, sums (q) and sums of squares (q);
    ``bins`` (B, q + 1) a ring of closed bins: means and the within-bin variance summed over
    the channels; ``bin_index`` int64 (B,): each ring row's bin index; ``head`` int64 (1,): the
    number of bins closed so far (row ``head % B`` is the next). A bin with no sample (a gap)
    is closed as NaN.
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
                    n = acc[1]
                    spread = 0.0
                    for a in range(q):
                        m = acc[2 + a] / n
                        bins[row, a] = m
                        spread += max(acc[2 + q + a] / n - m * m, 0.0)
                    bins[row, q] = spread
                else:
                    bins[row, :] = math.nan
                head[0] += 1
            acc[1] = 0.0
            acc[2:] = 0.0
        acc[0] = k
        acc[1] += 1.0
        for a in range(q):
            acc[2 + a] += xs[s, a]
            acc[2 + q + a] += xs[s, a] * xs[s, a]
