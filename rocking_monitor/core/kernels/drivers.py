"""Compiled loops over :func:`advance`: harmonic runs with stroboscopic samples, sampled
records, and the streaming step of a batch of objects.

The sampled-record loop and the streaming step call :func:`advance` with the same linear
segment between consecutive samples, so a batch run of a record and the same record streamed
sample by sample give bit-identical states.
"""

import numpy as np

from rocking_monitor.core import layout as lay
from rocking_monitor.core.kernels.integrator import advance
from rocking_monitor.core.kernels.jit import kernel


@kernel
def run_strobed(st, P, exc, t_end, period, t_ref, strobe, out, evlog, counters, rec_every):
    """Integrate to ``t_end`` [s], storing the state at every ``t_ref + k period``.

    ``counters`` are the buffers' fills (``BUF_*``). Returns 0 when done, 1 when a buffer
    needs more room (call again to resume).
    """
    while st[lay.S_T] < t_end:
        k = np.floor((st[lay.S_T] - t_ref) / period + 1e-9) + 1.0
        t_next = t_ref + k * period
        hit = t_next <= t_end
        target = t_next if hit else t_end
        if advance(st, P, exc, target, out, evlog, counters, rec_every) != 0:
            return 1
        if hit:
            n = counters[lay.BUF_STROBE]
            if n < strobe.shape[0]:
                strobe[n, lay.STROBE_T] = target
                strobe[n, lay.STROBE_THETA] = st[lay.S_THETA]
                strobe[n, lay.STROBE_OMEGA] = st[lay.S_OMEGA]
                strobe[n, lay.STROBE_U] = st[lay.S_U]
                strobe[n, lay.STROBE_V] = st[lay.S_V]
                counters[lay.BUF_STROBE] = n + 1
    return 0


@kernel
def no_buffers():
    """Empty series and event buffers and their counters: an :func:`advance` that records
    nothing (the monitor's and the forecast members' steps)."""
    return (np.zeros((0, lay.SERIES_COLS)), np.zeros((0, lay.EVENT_COLS)),
            np.zeros(lay.N_BUF, dtype=np.int64))


@kernel
def segment(t0, a_h0, a_v0, t1, a_h1, a_v1, r0=0.0, r1=0.0):
    """Excitation vector of the linear segment between two deck samples (``r``: the deck's
    angular acceleration [rad/s^2], see
    :func:`rocking_monitor.core.kernels.dynamics.deck_accel`)."""
    exc = np.zeros(lay.EXC_LEN)
    exc[lay.EXC_KIND] = lay.EXC_SEGMENT
    exc[lay.EXC_T0] = t0
    exc[lay.EXC_AH0] = a_h0
    exc[lay.EXC_AV0] = a_v0
    exc[lay.EXC_T1] = t1
    exc[lay.EXC_AH1] = a_h1
    exc[lay.EXC_AV1] = a_v1
    exc[lay.EXC_R0] = r0
    exc[lay.EXC_R1] = r1
    return exc


@kernel
def run_sampled(st, P, ts, a_hs, a_vs, rs, t_end, out, evlog, counters, rec_every):
    """Integrate through a sampled record segment by segment up to ``t_end`` [s].

    Outside the record the deck acceleration is zero. Returns 0 when done, 1 when a buffer
    needs more room.
    """
    n = ts.shape[0]
    while st[lay.S_T] < t_end:
        t = st[lay.S_T]
        if t < ts[0]:
            exc = segment(t, 0.0, 0.0, ts[0], 0.0, 0.0)
            target = min(ts[0], t_end)
        elif t >= ts[n - 1]:
            exc = segment(t, 0.0, 0.0, t_end, 0.0, 0.0)
            target = t_end
        else:
            i = np.searchsorted(ts, t, side='right') - 1
            exc = segment(ts[i], a_hs[i], a_vs[i], ts[i + 1], a_hs[i + 1], a_vs[i + 1],
                          rs[i], rs[i + 1])
            target = min(ts[i + 1], t_end)
        if advance(st, P, exc, target, out, evlog, counters, rec_every) != 0:
            return 1
    return 0


@kernel
def stream_batch(states, params, t0, a_h0, a_v0, t1, a_h1, a_v1, r0, r1):
    """Advance every object from deck sample ``(t0, a_h0, a_v0)`` to ``(t1, a_h1, a_v1)``.

    ``states`` (n, N_STATE) and ``params`` (n, N_PARAM); the accelerations are per object
    (arrays of n), as are the deck's angular accelerations ``r0``, ``r1``. Records nothing.
    """
    out, evlog, counters = no_buffers()
    for i in range(states.shape[0]):
        exc = segment(t0, a_h0[i], a_v0[i], t1, a_h1[i], a_v1[i], r0[i], r1[i])
        advance(states[i], params[i], exc, t1, out, evlog, counters, 1)
